"""docs/reproduction.md is generated, and its quick rows do not drift: the quick subset of
examples/studies/reproduce.py regenerated here must give every committed value within the row's
stated drift tolerance and the same verdict."""

from __future__ import annotations

import importlib
import math

import pytest

from conftest import ROOT, study_module


@pytest.fixture(scope="module")
def reproduce():
    yield from study_module("reproduce")


def test_row_verdicts(reproduce):
    """A row within its band is *within band*; outside it, *explained* only through a
    counterpart within band, else *open* with what was tried."""
    rows = {r.id: r for r in reproduce.rows()}
    base = "t4.5.baseline.lag.max_abs.flapped"
    cp = rows[base].counterpart
    assert cp == "t4.5.baseline.lag.half_p2p.flapped"
    ours = {base: 3.0e-4, cp: 2.5e-4}
    assert reproduce.verdict(rows[cp], ours, rows) == "within band"
    assert reproduce.verdict(rows[base], ours, rows).startswith("explained: Eq. 4.2")
    ours[cp] = 3.0e-4                                   # the counterpart out of band too
    assert reproduce.verdict(rows[base], ours, rows).startswith("open: ")
    assert reproduce.verdict(rows[cp], ours, rows).startswith("open: both baselines")
    assert rows["dual1.vibration_index.index.flapped"].counterpart is None


@pytest.mark.slow      # a study: the quick subset of reproduce.py recomputed (~15 s quiet)
def test_reproduction_table_quick_rows_do_not_drift(reproduce):
    text = (ROOT / "docs" / "reproduction.md").read_text()
    assert text.startswith(reproduce.HEADER)
    committed = reproduce.committed()
    rows = {r.id: r for r in reproduce.rows()}
    quick = [r for r in rows.values() if r.quick]
    assert {r.id for r in quick} <= set(committed)
    ours = reproduce.compute(quick=True, workers=1)
    assert {r.id for r in quick} <= set(ours)
    full = {**committed, **ours}
    lines = {ln.split("|")[1].strip(): ln for ln in text.splitlines() if ln.count("|") == 11}
    for r in quick:
        kind, tol = r.drift
        old, new = committed[r.id], ours[r.id]
        if math.isnan(old) or math.isnan(new):             # a failed run stays failed
            assert math.isnan(old) and math.isnan(new), (r.id, old, new)
        elif kind == "rel":
            assert new == pytest.approx(old, rel=tol), (r.id, old, new)
        else:
            assert new == pytest.approx(old, abs=tol), (r.id, old, new)
        # the committed verdict is the one the regenerated value gives
        assert lines[r.id].rstrip().rstrip("|").split("|")[-1].strip() \
            == reproduce.verdict(r, full, rows), r.id


def test_range_bound_and_incomplete_rows(reproduce):
    """A source range counts the distance outside it, a bound the excess past it; a row of an
    incomplete model is *open* inside its band too."""
    R = reproduce.Row
    rng = R("x.range", "s", "q", 58.0, "%", ("abs", 5.0), ("abs", 0.2), range=(56.0, 60.0))
    assert rng.difference(57.0) == 0.0 and rng.difference(62.5) == 2.5
    assert rng.difference(50.0) == -6.0 and rng.within(64.9) and not rng.within(50.0)
    le = R("x.le", "s", "q", 0.005, "-", ("abs", 0.0), ("rel", 1e-3), bound="le")
    assert le.within(0.004) and not le.within(0.0051)
    ge = R("x.ge", "s", "q", 0.5, "r/R", ("abs", 0.0), ("abs", 0.01), bound="ge")
    assert ge.within(0.7) and ge.difference(0.3) == pytest.approx(-0.2)
    inc = R("x.inc", "s", "q", 45.4, "N", ("rel", 0.1), ("rel", 1e-3), incomplete="no beam",
            tried="tried: x")
    say = reproduce.verdict(inc, {"x.inc": 45.0}, {})
    assert say.startswith("open: no beam; inside the band, not counted") and "tried: x" in say
    assert reproduce._source(rng) == "56-60" and reproduce._source(le) == "<= 5.0000e-03"


def test_json_rows_are_read_from_the_study_outputs(reproduce, monkeypatch):
    """The Ch. 5, Sec. 7.2.3 and Ch. 4 gap rows come from the committed study JSON (the numbers
    are never typed in): every such row has a value there, and changing the JSON changes it."""
    rows = [r for r in reproduce.rows() if r.json]
    assert {r.json for r in rows} == set(reproduce.STUDY_JSON)
    ours = reproduce.from_study_json()
    assert {r.id for r in rows} <= set(ours)
    real = reproduce._load

    def doubled(name):
        d = real(name)
        if name == "ch5_hingeless_free-wake":
            for r in d["runs"]:
                if (r["mu"], r["layout"], r["run"]) == (0.15, "single", "4rev"):
                    r["controlled"]["hinge_p2p"] = [2 * v for v in r["controlled"]["hinge_p2p"]]
        return d
    monkeypatch.setattr(reproduce, "_load", doubled)
    again = reproduce.from_study_json()
    assert again["t5.4.single.p2p"] == pytest.approx(2 * ours["t5.4.single.p2p"])
    one = again["t5.4.dual1.p2p"]
    assert again["t5.4.dual1.reduction_vs_single"] == pytest.approx(
        100 * (1 - one / again["t5.4.single.p2p"]))


def test_ch4_gaps_moment_profile_on_a_known_history(reproduce):
    """ch4_gaps.moment_profile: the 1 and 2/rev amplitudes, half p-p and max |M| along r of
    M = s + A(r) cos psi + B(r) sin 2 psi; profile_summary's maxima, their stations and the
    0.2-0.4 R maximum."""
    from types import SimpleNamespace

    import numpy as np
    g = importlib.import_module("ch4_gaps")
    psi = np.linspace(0.0, 2 * np.pi, 48, endpoint=False)
    r = np.linspace(0.0, 1.0, 11)
    A = np.sin(np.pi * r)                   # 1/rev, largest at 0.5 R
    B = 0.5 * r                             # 2/rev, largest at the tip
    s = 0.1
    M = s + np.outer(np.cos(psi), A) + np.outer(np.sin(2 * psi), B)
    p = g.moment_profile(SimpleNamespace(flap_moment=M, stations=r))
    assert np.allclose(p["1rev"], A, atol=1e-13) and np.allclose(p["2rev"], B, atol=1e-13)
    assert np.allclose(p["half_p2p"], 0.5 * np.ptp(M, axis=0))
    assert np.allclose(p["max_abs"], np.max(np.abs(M), axis=0))
    q = g.profile_summary(p)
    assert q["1rev_r"] == pytest.approx(0.5) and q["1rev_max"] == pytest.approx(1.0)
    assert q["2rev_r"] == pytest.approx(1.0) and q["2rev_inboard"] == pytest.approx(0.2)
    assert q["1rev_inboard"] == pytest.approx(np.sin(0.4 * np.pi))


def test_ch4_gaps_lag_damper_closed_form(reproduce):
    """c = 2 zeta I_b omega_L, I_b = (1 - e)^3 / 3 of the uniform blade about its lag hinge."""
    g = importlib.import_module("ch4_gaps")
    case = g.dual_case()
    e = case.rotor.hub.offset
    assert g.lag_damper_for(case, 0.2) == pytest.approx(2 * 0.2 * (1 - e) ** 3 / 3 * 0.24988)
    assert g.dual_case(lag_damper=0.03).rotor.hub.lag_damper == 0.03
