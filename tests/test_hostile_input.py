"""Hostile or careless input gives one clean line, exit 2.

Each test here reproduced its defect before the fix.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from activerotor.cli import main

from conftest import EXAMPLES, ROOT, example_dict
from conftest import run_cli as _run

RAS = EXAMPLES / "ras"


def _refused(capsys, argv, *fragments):
    """Run ``argv``: exit 2, nothing on stdout, one stderr line holding ``fragments``."""
    code, out, err = _run(capsys, *argv)
    lines = [ln for ln in err.splitlines() if not ln.startswith("activerotor: warning:")]
    assert code == 2, err
    assert out == "" and len(lines) == 1 and "Traceback" not in err, err
    for frag in fragments:
        assert frag in lines[0], (frag, lines[0])
    return lines[0]


# ---- defect 1: YAML aliases (the alias bomb) -------------------------------------------------

def _bomb(levels: int = 10, width: int = 10) -> str:
    """``levels`` levels of ``width`` aliases: width**levels leaves from ~500 bytes."""
    lines = ["a0: &a0 [1.0]"]
    for i in range(1, levels + 1):
        lines.append(f"a{i}: &a{i} [" + ",".join([f"*a{i - 1}"] * width) + "]")
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("argv", [
    ["validate", "{case}"],
    ["modes", "{case}"],
    ["trim", "{case}"],
    ["ras", "analyze", "{case}"],
    ["control", str(EXAMPLES / "hingeless.yaml"), "--actuator", "{case}"],
], ids=["validate", "modes", "trim", "ras", "actuator"])
def test_alias_bomb_refused_quickly(tmp_path, argv):
    """The 10^10-leaf bomb: one line naming the file and 'alias', exit 2, in seconds (it hung)."""
    case = tmp_path / "bomb.yaml"
    case.write_text(_bomb())
    assert len(case.read_bytes()) < 600
    cmd = [sys.executable, "-m", "activerotor.cli"] + [a.format(case=case) for a in argv]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=60,
                          env={"PYTHONPATH": str(ROOT / "src"), "PATH": "/usr/bin:/bin",
                               "OPENBLAS_NUM_THREADS": "1"})
    lines = [ln for ln in proc.stderr.splitlines() if not ln.startswith("activerotor: warning:")]
    assert proc.returncode == 2, proc.stderr
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    assert "bomb.yaml" in lines[0] and "alias" in lines[0], lines[0]


def test_single_alias_in_a_valid_case_refused(capsys, tmp_path):
    """Even one harmless alias in an otherwise valid case is refused (case files do not need
    them; it was accepted): the line names the file, the alias and its line."""
    text = (EXAMPLES / "hingeless.yaml").read_text()
    assert "{c0: 0.0, c1: 5.73, d0: 0.0095, d1: 0.0," in text
    case = tmp_path / "aliased.yaml"
    case.write_text(text.replace("{c0: 0.0, c1: 5.73, d0: 0.0095, d1: 0.0,",
                                 "{c0: &z 0.0, c1: 5.73, d0: 0.0095, d1: *z,"))
    line_no = case.read_text().splitlines().index(
        next(ln for ln in case.read_text().splitlines() if "*z" in ln)) + 1
    line = _refused(capsys, ["validate", case], "aliased.yaml", "alias", f"line {line_no}")
    _refused(capsys, ["modes", case], "aliased.yaml", "alias")
    assert "'&z'" in line


def test_anchor_alone_refused(capsys, tmp_path):
    text = (EXAMPLES / "hingeless.yaml").read_text()
    case = tmp_path / "anchored.yaml"
    case.write_text(text.replace("name: hingeless", "name: &n hingeless"))
    _refused(capsys, ["validate", case], "anchored.yaml", "anchor")


def test_merge_key_refused(capsys, tmp_path):
    text = (EXAMPLES / "hingeless.yaml").read_text()
    old = "airfoil: {c0: 0.0, c1: 5.73,"
    assert old in text
    case = tmp_path / "merge.yaml"
    case.write_text(text.replace(old, "airfoil: {<<: {c0: 0.0}, c1: 5.73,"))
    assert _run(capsys, "validate", case)[0] == 0  # a merge key without an alias is harmless
    case.write_text("zero: &b {c0: 0.0}\n" + text.replace(old, "airfoil: {<<: *b, c1: 5.73,"))
    _refused(capsys, ["validate", case], "merge.yaml", "anchor")


def test_alias_refused_in_ras_case(capsys, tmp_path):
    text = (RAS / "md900_ras.yaml").read_text()
    case = tmp_path / "ras.yaml"
    assert "  radius: 5.1816" in text
    case.write_text(text.replace("  radius: 5.1816", "  radius: &r 5.1816"))
    _refused(capsys, ["ras", "analyze", case], "ras.yaml", "anchor")


# ---- defect 9: smaller items --------------------------------------------------------------
ATR = EXAMPLES / "atr.yaml"
HINGELESS = EXAMPLES / "hingeless.yaml"


def test_negative_voltage_named_as_given(capsys):
    line = _refused(capsys, ["ibc", ATR, "--harmonic", "3", "--voltage", "-6000"], "--voltage",
                    "-6000")
    assert "got 6000" not in line


@pytest.mark.parametrize("argv", [["modes", HINGELESS], ["trim", HINGELESS],
                                  ["control", HINGELESS], ["ibc", ATR, "--harmonic", "3",
                                                           "--voltage", "500"],
                                  ["sweep", HINGELESS, "--param", "flight.mu=0.1"],
                                  ["ras", "analyze", RAS / "md900_ras.yaml"]],
                         ids=["modes", "trim", "control", "ibc", "sweep", "ras"])
def test_empty_out_refused(capsys, argv):
    _refused(capsys, [*argv, "--out", ""], "--out", "''")


def test_flap_key_given_twice_refused(capsys):
    _refused(capsys, ["trim", HINGELESS, "--flap", "0:4c=1,4c=2"], "--flap", "4c", "twice")
    _refused(capsys, ["trim", HINGELESS, "--flap", "0:mean=1,mean=2"], "--flap", "mean",
             "twice")


def test_flap_motion_parsed_as_before():
    from activerotor.commands.forward import parse_flap_option
    assert parse_flap_option("0:mean=1,4c=2,4s=-1,3c=0.5") == {
        "index": 0, "mean": 1.0, "harmonics": {"4": {"cos": 2.0, "sin": -1.0},
                                                 "3": {"cos": 0.5}}}


def test_missing_actuator_file_names_the_flag(capsys):
    line = _refused(capsys, ["control", HINGELESS, "--actuator", "missing.yaml"], "--actuator",
                    "missing.yaml")
    assert "CASE" not in line


def test_ibc_in_hover_refused(capsys):
    """At mu = 0 the baseline has no 4P hub shears: a 'reduction' of -8e14 % was printed."""
    _refused(capsys, ["ibc", ATR, "--harmonic", "3", "--voltage", "500", "--mu", "0"], "--mu",
             "0")


@pytest.mark.parametrize("name", ["\x1b[31mred", "bell\x07", "a\x9bb", "cr\rreturn"],
                         ids=["esc", "bel", "csi", "cr"])
def test_control_characters_in_case_text_refused(capsys, tmp_path, name):
    text = (EXAMPLES / "hingeless.yaml").read_text()
    case = tmp_path / "ctrl.yaml"
    quoted = name.encode("unicode_escape").decode().replace("\\x", "\\x")
    case.write_text(text.replace("name: hingeless", f'name: "{quoted}"'))
    code, out, err = _run(capsys, "validate", case)
    assert code == 2, (out, err)
    assert not any(c in out + err for c in name if not c.isprintable()), repr(err)
    assert "name" in err and "control character" in err
    assert len(err.splitlines()) == 1


def test_tabs_and_newlines_in_text_accepted(capsys, tmp_path):
    text = (EXAMPLES / "hingeless.yaml").read_text()
    case = tmp_path / "ok.yaml"
    case.write_text(text.replace("description: ", 'description: "two\\tparts\\nlines" #', 1))
    code, out, err = _run(capsys, "validate", case)
    assert code == 0, err


def test_param_values_read_as_yaml_12_numbers():
    from activerotor.study.params import parse_values
    assert parse_values("7e-3,0.1,1E2") == (0.007, 0.1, 100.0)
    assert parse_values("6,7") == (6, 7)
    assert parse_values("true,drees") == (True, "drees")


@pytest.mark.parametrize("spec", ["6,6.0", "0.1,1e-1", "7e-3,0.007"])
def test_param_numerically_equal_values_are_duplicates(capsys, tmp_path, spec):
    out = tmp_path / "o"
    _refused(capsys, ["sweep", HINGELESS, "--param", f"rotor.lock_number={spec}", "--out", out],
             "--param", "distinct")
    assert not out.exists()


# ---- defect 5: a full disk ------------------------------------------------------------------

def _enospc():
    import errno
    return OSError(errno.ENOSPC, "No space left on device")


def _no_part_files(d: Path) -> None:
    left = [p.name for p in d.rglob("*") if ".part" in p.name or (p.is_file() and
                                                                    p.stat().st_size == 0)]
    assert not left, left


def test_disk_full_while_drawing_sweep_figures(capsys, tmp_path, monkeypatch):
    """The points are kept; the figures fail: one line, exit 2, no 0-byte PNG (it was a 50-line
    traceback, exit 1); a rerun with space draws them."""
    from matplotlib.figure import Figure
    real = Figure.savefig

    def full(self, fname, *a, **kw):
        Path(fname).write_bytes(b"")        # what a full disk leaves: an empty file
        raise _enospc()

    monkeypatch.setattr(Figure, "savefig", full)
    out = tmp_path / "o"
    argv = ["sweep", HINGELESS, "--param", "flight.mu=0.2,0.3", "--workers", "1", "--out", out]
    _refused(capsys, argv, "--out", "No space left on device")
    _no_part_files(out)
    assert not list(out.glob("*.png"))
    m = json.loads((out / "run.json").read_text())
    assert m["complete"] is False and m["sweep"]["done"] == 2
    monkeypatch.setattr(Figure, "savefig", real)
    code, stdout, err = _run(capsys, *argv, "--json")
    assert code == 0, err
    assert json.loads(stdout)["reused"] == 2
    assert json.loads((out / "run.json").read_text())["complete"] is True
    assert list(out.glob("*.png"))


def test_disk_full_while_saving_sweep_points(capsys, tmp_path, monkeypatch):
    """A disk filling during the points: one line, exit 2, the last complete sweep.nc kept, no
    0-byte .sweep.nc.part left."""
    import xarray as xr
    real = xr.Dataset.to_netcdf
    calls = {"n": 0}

    def filling(self, path=None, *a, **kw):
        calls["n"] += 1
        if calls["n"] == 1:
            return real(self, path, *a, **kw)
        Path(path).write_bytes(b"")
        raise _enospc()

    monkeypatch.setattr(xr.Dataset, "to_netcdf", filling)
    out = tmp_path / "o"
    _refused(capsys, ["sweep", HINGELESS, "--param", "flight.mu=0.2,0.3", "--workers", "1",
                      "--out", out], "--out", "No space left on device")
    _no_part_files(out)
    monkeypatch.setattr(xr.Dataset, "to_netcdf", real)
    assert xr.load_dataset(out / "sweep.nc", engine="scipy")["status"].size == 2


def test_disk_full_while_writing_a_trim_result(capsys, tmp_path, monkeypatch):
    from matplotlib.figure import Figure

    def full(self, fname, *a, **kw):
        Path(fname).write_bytes(b"")
        raise _enospc()

    monkeypatch.setattr(Figure, "savefig", full)
    out = tmp_path / "t"
    _refused(capsys, ["trim", HINGELESS, "--mu", "0.3", "--out", out], "--out",
             "No space left on device")
    assert not out.exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".t.")]


def test_higher_harmonic_amplitudes_can_be_swept(tmp_path):
    """``--param flight.controls_deg.higher_harmonics.3.cos=...`` (it said 'one of 3 (did you
    mean 3?)': the dumped case keys the harmonics by digit strings)."""
    from activerotor.case import load_case
    from activerotor.study.params import as_params, case_at
    data = example_dict("hingeless")
    data["flight"]["controls_deg"] = {"theta_75": 8.0, "higher_harmonics": {3: {"cos": 0.5}}}
    path = tmp_path / "hh.yaml"
    path.write_text(yaml.safe_dump(data))
    case = load_case(path)
    ps = as_params(case, ["flight.controls_deg.higher_harmonics.3.cos=0.1,0.2",
                          "flight.controls_deg.higher_harmonics[3].sin=-0.3"])
    assert [p.path for p in ps] == ["flight.controls_deg.higher_harmonics.3.cos",
                                    "flight.controls_deg.higher_harmonics.3.sin"]
    pt = case_at(case, ps, [0.2, -0.3])
    assert pt.flight.controls_deg.higher_harmonics == {3: (0.2, -0.3)}
    with pytest.raises(Exception, match="one of 3"):
        as_params(case, ["flight.controls_deg.higher_harmonics.4.cos=0.1"])


# ---- defect 8 (part): an ibc march schedule past the step limit -------------------------------

def test_ibc_march_schedule_past_the_step_limit_refused(tmp_path):
    """72 phases of 600 s on and off at 2880 steps/rev: ~2.9e9 time steps with the whole history
    in memory (it would have run for days).  Refused before any work, with the count."""
    from activerotor.commands.ibc import MAX_MARCH_STEPS
    cmd = [sys.executable, "-m", "activerotor.cli", "ibc", str(ATR), "--harmonic", "3",
           "--voltage", "500", "--method", "march", "--phases", "72", "--on", "600", "--off",
           "600", "--settle", "600", "--steps-per-rev", "2880", "--out", str(tmp_path / "o")]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=60,
                          env={"PYTHONPATH": str(ROOT / "src"), "PATH": "/usr/bin:/bin",
                               "OPENBLAS_NUM_THREADS": "1"})
    lines = [ln for ln in proc.stderr.splitlines() if not ln.startswith("activerotor: warning:")]
    assert proc.returncode == 2, proc.stderr
    assert len(lines) == 1 and "--steps-per-rev" in lines[0], lines
    assert f"at most {MAX_MARCH_STEPS}" in lines[0] and "2.9e+09" in lines[0], lines[0]
    assert not (tmp_path / "o").exists()


def test_ibc_march_default_schedule_within_the_limit():
    from activerotor.case import load_case
    from activerotor.commands.ibc import MAX_MARCH_STEPS, march_steps
    case = load_case(ATR)
    steps = march_steps(case, settle=3.0, on=0.5, off=0.5, phases=12, steps_per_rev=72)
    assert 12_000 < steps < 13_000 < MAX_MARCH_STEPS        # 15 s at 11.46 rev/s x 72


# ---- defect 8 (part): --workers beyond the machine ---------------------------------------------

class _Stop(Exception):
    pass


@pytest.mark.parametrize("workers, warned", [(1, False), (2, True)])
def test_workers_beyond_the_usable_cores_warned(capsys, tmp_path, monkeypatch, workers, warned):
    """On a 1-core machine (affinity patched) --workers 2 runs with a one-line warning; 257 is
    refused as before."""
    import os

    import activerotor.study.runner as runner

    def stop(*a, **kw):
        raise _Stop

    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0})
    monkeypatch.setattr(runner, "_run", stop)
    with pytest.raises(_Stop):
        main(["sweep", str(HINGELESS), "--param", "flight.mu=0.1,0.2", "--workers",
              str(workers), "--out", str(tmp_path / "o")])
    err = [ln for ln in capsys.readouterr().err.splitlines() if "--workers" in ln]
    assert len(err) == int(warned), err
    if warned:
        assert err[0].startswith("activerotor: warning: --workers 2 is more than the 1 usable")
    _refused(capsys, ["sweep", HINGELESS, "--param", "flight.mu=0.1", "--workers", "257",
                      "--out", tmp_path / "p"], "--workers", "257")


# ---- defect 7: validate makes the commands' checks, naming the user's field -------------------

def _with(d: dict, path: str, value) -> dict:
    """``d`` (a copy) with the dotted ``path`` set to ``value`` (digits index lists)."""
    import copy
    out = copy.deepcopy(d)
    keys = [int(k) if k.isdigit() else k for k in path.split(".")]
    cur = out
    for k in keys[:-1]:
        cur = cur[k]
    cur[keys[-1]] = value
    return out


def _hingeless(*changes) -> dict:
    d = example_dict("hingeless")
    for path, value in changes:
        d = _with(d, path, value)
    return d


def _atr_section(change) -> dict:
    from activerotor.yaml_input import read_yaml
    d = read_yaml(EXAMPLES / "atr.yaml")  # its 21.7e9 are numbers (YAML 1.2), not strings
    change(d)
    return d


def _dup_point(d):
    p = d["blade"]["section"]["points"]
    p[2] = list(p[1])


_VALIDATE_CASES = {
    # flap motion the response does not take (the trim said so; validate passed it)
    "flap-motion-off": (_hingeless(("flight.controls_deg", {"theta_75": 8.0, "flaps": [
        {"index": 0, "mean": 2.0}]}), ("analysis.flaps_in_response", False)),
        ["flight.controls_deg.flaps", "flaps_in_response"]),
    # hinge 0.99 c aft of the elastic axis at the quarter chord: behind the trailing edge
    # (the flap model then said 'flap hinge c: got 1.48')
    "hinge-off-chord": (_hingeless(("flaps.0.hinge_offset", 0.99), ("flaps.0.chord_ratio", 0.99)),
                        ["flaps.0.hinge_offset", "0.99", "d/c < 0.75"]),
    # 360/9.5 is not an integer (refused after 21 s of trim as 'free_wake.dpsi_deg')
    "dpsi-9.5": (_hingeless(("flight.inflow", "free-wake"), ("analysis.free_wake",
                                                             {"dpsi_deg": 9.5})),
                 ["analysis.free_wake.dpsi_deg", "9.5", "360/4"]),
    # the coarse start's step too (used while it is larger than dpsi_deg)
    "coarse-dpsi": (_hingeless(("flight.inflow", "free-wake"), ("analysis.free_wake",
                                                                {"dpsi_deg": 5.0,
                                                                 "coarse_dpsi_deg": 9.5})),
                    ["analysis.free_wake.coarse_dpsi_deg", "9.5"]),
    # 360/15 = 24 steps: 12 harmonics are not fewer than half of them
    "fw-harmonics": (_hingeless(("analysis.free_wake", {"dpsi_deg": 15.0,
                                                        "coarse_dpsi_deg": 15.0,
                                                        "inflow_harmonics": 12})),
                     ["analysis.free_wake.inflow_harmonics", "12", "24 per rev"]),
    # section walls/cells naming a point that does not exist (refused later as section.walls.71)
    "wall-index": (_atr_section(lambda d: d["blade"]["section"]["walls"][0].update(
        between=[0, 999])), ["blade.section.walls.0.between", "999", "0 ... 69"]),
    "cell-index": (_atr_section(lambda d: d["blade"]["section"]["cells"][0].__setitem__(0, 999)),
                   ["blade.section.cells.0", "999"]),
    # a duplicated point: a wall of zero length (NaN in the section analysis, exit 0)
    "dup-point": (_atr_section(_dup_point), ["blade.section.walls.", "two distinct points"]),
    # defect 9: a flap in the root cut-out, a 0.1 m ply in a 13 mm section, G12 = 1 Pa
    "flap-in-cutout": (_hingeless(("rotor.root_cutout", 0.3), ("flaps.0.start", 0.1),
                                  ("flaps.0.end", 0.25)),
                       ["flaps.0.start", "0.1", "rotor.root_cutout"]),
    "thick-ply": (_atr_section(lambda d: d["blade"]["section"]["plies"]["web"][0].update(
        thickness_m=0.1)), ["blade.section.plies.web", "half the section's depth"]),
    "G12-1Pa": (_atr_section(lambda d: d["blade"]["section"]["materials"]["eglass"].update(
        G12_Pa=1.0)), ["blade.section.materials.eglass.G12_Pa", ">= 1000000"]),
}


@pytest.mark.parametrize("name", sorted(_VALIDATE_CASES))
def test_validate_makes_the_commands_checks(capsys, tmp_path, name):
    """Each was 'valid' before (and refused later by a command, under an internal name, or
    not at all); now one line naming the user's field, exit 2, from validate and from trim's
    case load alike."""
    data, fragments = _VALIDATE_CASES[name]
    case = tmp_path / f"{name}.yaml"
    case.write_text(yaml.safe_dump(data, sort_keys=False))
    line = _refused(capsys, ["validate", case], *fragments)
    if name != "fw-harmonics":
        assert _refused(capsys, ["modes", case, "--elements", "2"], *fragments) == line


def test_section_geometry_checked_by_the_api_too():
    """A zero-length wall built without the case schema is refused by the section analysis
    (it gave NaN properties)."""
    from activerotor.structure.active_section import analyze, section_from_spec
    from activerotor.case import load_case
    spec = load_case(EXAMPLES / "atr.yaml").blade.section
    sec = section_from_spec(spec)
    w = sec.walls[0]
    pts = list(sec.points)
    pts[w.b] = pts[w.a]
    import dataclasses
    from activerotor.errors import InputError
    with pytest.raises(InputError, match="blade.section.walls.0.*two distinct points"):
        analyze(dataclasses.replace(sec, points=tuple(pts)))


def test_free_wake_grid_not_checked_for_other_inflows(capsys, tmp_path):
    """A 5-bladed rotor with the default 10 deg wake step (36 steps, not a multiple of 5) is
    valid while the case neither uses the free wake nor sets analysis.free_wake."""
    case = tmp_path / "five.yaml"
    d = _hingeless(("rotor.blades", 5), ("rotor.solidity", 5 * 0.08 / 3.141592653589793))
    case.write_text(yaml.safe_dump(d, sort_keys=False))
    code, out, err = _run(capsys, "validate", case)
    assert code == 0 and "valid" in out, err
    d["flight"]["inflow"] = "free-wake"
    case.write_text(yaml.safe_dump(d, sort_keys=False))
    _refused(capsys, ["validate", case], "analysis.free_wake.dpsi_deg", "360/5")


@pytest.mark.parametrize("name", sorted(str(p.relative_to(EXAMPLES)) for p in
                                         [*EXAMPLES.glob("*.yaml"), *EXAMPLES.glob("ras/*.yaml")]))
def test_validate_accepts_every_shipped_case(capsys, name):
    """validate takes every case a command takes: the ground-resonance case of `stability`
    (examples/hammond1974.yaml) was refused with 'source: ... not a known key'."""
    code, out, err = _run(capsys, "validate", EXAMPLES / name)
    assert code == 0 and ": valid (" in out and err == "", err


def test_validate_checks_a_ground_resonance_case(capsys, tmp_path):
    """... and makes its checks, naming the field."""
    d = yaml.safe_load((EXAMPLES / "hammond1974.yaml").read_text())
    d["ground_resonance"]["blade"]["mass_kg"] = -1.0
    case = tmp_path / "ground.yaml"
    case.write_text(yaml.safe_dump(d, sort_keys=False))
    _refused(capsys, ["validate", case], "mass_kg", "-1")


@pytest.mark.parametrize("ed, accepted", [(0.008, True), (-0.008, False)])
def test_flap_hinge_limit_follows_the_elastic_axis(capsys, tmp_path, ed, accepted):
    """d/c = 0.8 from the elastic axis: with the axis 0.1 c ahead of the quarter chord
    (e_d = +0.1 c) the trailing edge is 0.85 c aft of it and the hinge on the chord; 0.1 c
    behind, the limit is 0.65 c (the response's own geometry, a = -1/2 - 2 e_d/c)."""
    d = _hingeless(("blade.uniform.ed", ed), ("flaps.0.hinge_offset", 0.8))
    case = tmp_path / "ed.yaml"
    case.write_text(yaml.safe_dump(d, sort_keys=False))
    if accepted:
        code, out, err = _run(capsys, "validate", case)
        assert code == 0 and "valid" in out, err
    else:
        _refused(capsys, ["validate", case], "flaps.0.hinge_offset", "d/c < 0.65")
