"""C81 airfoil tables in the rotor (docs/airfoils.md Sec. 4): the section-load branch of a table
airfoil, the tabulated linear airfoil reproducing the linear model's trim, spanwise segments and
the case-file errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

import activerotor
from activerotor.aero.airfoil import Airfoil
from activerotor.aero.c81 import tabulate, write_c81
from activerotor.aero.quasi_steady import circulatory_loads
from activerotor.aero.section_airfoil import AirfoilSegment, TableAirfoil, linear_airfoil_table
from activerotor.case import parse_case, resolve_airfoil_tables
from activerotor.trim.elastic import trim

from conftest import deep_update, example_dict, run_cli

#: the hingeless rotor with camber, a moment slope, a |alpha| drag term and the aerodynamic centre
#: behind the elastic axis, so that every coefficient and the e_d moment arm carry load
LINEAR = {"c0": 0.05, "c1": 5.73, "d0": 0.0095, "d1": 0.01, "d2": 0.2, "f0": -0.01, "f1": 0.02}
CHANGES = {"airfoil": LINEAR, "blade": {"uniform": {"ed": 0.01}}}


def linear_table(af: Airfoil, path: Path) -> Path:
    """The package's table of ``af`` (section_airfoil.linear_airfoil_table), written by the
    package's writer."""
    write_c81(linear_airfoil_table(af), path)
    return path


def test_full_range_linear_airfoil_gives_the_mirrored_loads():
    """The table branch of the section loads with the linear airfoil written over the full angle
    range equals the mirror treatment of reverse flow, load by load (independent branches of
    circulatory_loads), over normal and reverse flow with offsets and camber."""
    af = Airfoil(**LINEAR)
    rng = np.random.default_rng(3)
    n = 4000
    UT, UP, UR = rng.uniform(-1, 1, n), rng.uniform(-0.6, 0.6, n), rng.uniform(-0.3, 0.3, n)
    assert (UT < 0).sum() > 1000 and (np.abs(UP) > np.abs(UT)).sum() > 500
    ed = rng.uniform(-0.02, 0.03, n)
    a = circulatory_loads(UR, UT, UP, af, 6.34, 5.73, 0.08, ed, 0.58)
    b = circulatory_loads(UR, UT, UP, TableAirfoil(af, (), af.c1), 6.34, 5.73, 0.08, ed, 0.58)
    for name in ("L_u", "L_v", "L_w", "M_phi"):
        np.testing.assert_allclose(getattr(b, name), getattr(a, name), rtol=0, atol=1e-14,
                                   err_msg=name)
    assert not b.folded and np.abs(b.alpha).max() > 3.0


def test_segments_select_by_radius():
    """A segment's table applies on start <= r < end (to the tip when end = 1), the base
    elsewhere."""
    base, other = Airfoil(c1=5.0), Airfoil(c1=6.0, d0=0.02)
    t = tabulate("six", lambda a, m: other.full_range(a, m)[0],
                 lambda a, m: other.full_range(a, m)[1], lambda a, m: other.full_range(a, m)[2],
                 np.arange(-180.0, 181.0, 5.0), [0.0, 0.5])
    ta = TableAirfoil(base, (AirfoilSegment(0.5, 0.7, t), AirfoilSegment(0.9, 1.0, t)), 5.0)
    x = np.array([0.3, 0.5, 0.69, 0.7, 0.85, 0.9, 1.0])
    cl, cd, _ = ta.coefficients(np.full(x.size, 0.1), np.zeros(x.size), x)
    on = np.array([0, 1, 1, 0, 0, 1, 1], bool)
    np.testing.assert_allclose(cl, np.where(on, 0.6, 0.5), atol=1e-12)
    np.testing.assert_allclose(cd, np.where(on, 0.02, 0.01), atol=1e-12)


@pytest.fixture(scope="module")
def linear_trims(tmp_path_factory):
    d = deep_update(example_dict("hingeless"), CHANGES)
    lin = parse_case(d)
    path = linear_table(Airfoil(**LINEAR), tmp_path_factory.mktemp("c81") / "linear.c81")
    dt = dict(d, airfoil={"table": str(path), "c1": 5.73})
    tab = resolve_airfoil_tables(parse_case(dt), path.parent)
    seg = dict(d, blade=dict(d["blade"], airfoil_segments=[
        {"start": 0.5, "end": 1.0, "table": str(path)}]))
    segc = resolve_airfoil_tables(parse_case(seg), path.parent)
    return {k: trim(c, mu=0.35) for k, c in (("linear", lin), ("table", tab), ("segment", segc))}


@pytest.mark.parametrize("which", ["table", "segment"])
def test_tabulated_linear_airfoil_gives_the_linear_trim(linear_trims, which):
    """Hingeless rotor, mu = 0.35 (reverse flow on the retreating side), propulsive trim: a C81
    table of the linear airfoil (as the whole airfoil, or as a segment 0.5-1 R over the linear
    base) gives the linear model's controls, power and 4/rev hub loads to interpolation accuracy
    (the 7-column rounding and PCHIP between the rows; measured values in docs/airfoils.md
    Sec. 4)."""
    ref, r = linear_trims["linear"], linear_trims[which]
    c0, c1 = ref.controls.degrees(), r.controls.degrees()
    for k in c0:
        assert abs(c1[k] - c0[k]) < 2e-3, (k, c0[k], c1[k])
    assert r.power_coefficient == pytest.approx(ref.power_coefficient, rel=1e-3)
    np.testing.assert_allclose(r.response.hub.vibratory, ref.response.hub.vibratory, rtol=1.5e-2)
    # the bound circulation the free wake and finite-state inflow take, reverse flow included
    g0, g1 = ref.response.airloads().circulation, r.response.airloads().circulation
    assert np.abs(g1 - g0).max() < 1e-3 * np.abs(g0).max()


# ---- case-file errors ------------------------------------------------------------------------
def _one_line(capsys, tmp_path, data, *fragments, cmd="trim"):
    p = tmp_path / "case.yaml"
    p.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    code, stdout, err = run_cli(capsys, cmd, p, "--out", out)
    lines = [ln for ln in err.splitlines() if "warning" not in ln]
    assert code == 2 and len(lines) == 1 and "Traceback" not in err, err
    for f in fragments:
        assert f in lines[0], (f, lines[0])
    assert not out.exists()


def test_table_errors_name_the_field(capsys, tmp_path):
    d = example_dict("hingeless")
    _one_line(capsys, tmp_path, dict(d, airfoil={"table": "missing.c81", "c1": 5.73}),
              "airfoil.table", "missing.c81")
    bad = tmp_path / "bad.c81"
    good = Path(activerotor.__file__).parent / "data/airfoils/naca0012.c81"
    lines = good.read_text().splitlines()
    lines[3] = lines[3][:21] + "  abcd " + lines[3][28:]
    bad.write_text("\n".join(lines) + "\n")
    _one_line(capsys, tmp_path, dict(d, airfoil={"table": "bad.c81", "c1": 5.73}),
              "airfoil.table", "line 4, column 22", "abcd")
    _one_line(capsys, tmp_path, dict(d, airfoil={"table": str(good), "c1": 5.73, "d0": 0.01}),
              "airfoil.d0", "no linear coefficient with airfoil.table")
    seg = [{"start": 0.5, "end": 0.9, "table": str(good)}, {"start": 0.8, "end": 1.0,
                                                             "table": str(good)}]
    _one_line(capsys, tmp_path, dict(d, blade=dict(d["blade"], airfoil_segments=seg)),
              "blade.airfoil_segments.1.start", "overlap")
    seg = [{"start": 0.01, "end": 0.5, "table": str(good)}]
    _one_line(capsys, tmp_path, dict(d, blade=dict(d["blade"], airfoil_segments=seg)),
              "blade.airfoil_segments.0.start", "blade root")
    seg = [{"start": 0.5, "end": 0.9, "table": "nope.c81"}]
    _one_line(capsys, tmp_path, dict(d, blade=dict(d["blade"], airfoil_segments=seg)),
              "blade.airfoil_segments.0.table", "nope.c81")


def test_table_path_is_relative_to_the_case_file(tmp_path, monkeypatch):
    sub = tmp_path / "cases"
    sub.mkdir()
    linear_table(Airfoil(**LINEAR), sub / "lin.c81")
    d = dict(example_dict("hingeless"), airfoil={"table": "lin.c81", "c1": 5.73})
    (sub / "c.yaml").write_text(yaml.safe_dump(d))
    monkeypatch.chdir(tmp_path)
    case = activerotor.load_case(sub / "c.yaml")
    assert case.airfoil.table == str((sub / "lin.c81").resolve())
