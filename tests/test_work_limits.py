"""Work and memory limits estimated before any work, and the vortex
kernel's bounded calls that let Ctrl-C act inside a large free wake.

Each test reproduced its defect before the fix: a 50-turn wake at 1 deg, a 12 x 12 Peters-He
case were 'valid' and ran (hours, 100 s a trim) without a word; one kernel call took the whole
wake, so a Ctrl-C waited for it (9 s in the issue's run)."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import yaml

from conftest import ROOT, as_from_a_shell, example_dict
from conftest import run_cli as _run


def _case(tmp_path, inflow: str, analysis: dict) -> str:
    d = example_dict("hingeless")
    d["flight"]["inflow"] = inflow
    d["analysis"].update(analysis)
    p = tmp_path / "case.yaml"
    p.write_text(yaml.safe_dump(d, sort_keys=False))
    return str(p)


def test_free_wake_size_is_the_kernel_work_of_an_iteration(monkeypatch):
    """free_wake_size's pair count equals the point-segment pairs the node velocities of one
    wake iteration hand to the kernel (counted here), for two different wakes."""
    from activerotor.inflow import free_wake as fw
    from activerotor.inflow import vortex
    from activerotor.inflow.base import FlightCondition
    from activerotor.inflow.free_wake_options import FreeWakeSettings, free_wake_size
    from test_free_wake import SHAPES, ff_blade
    counted = []
    real = vortex.grouped_segment_velocity

    def count(points, po, a, b, g, c, so, **kw):
        counted.append(int(np.sum(np.diff(po) * np.diff(so))))
        return real(points, po, a, b, g, c, so, **kw)

    monkeypatch.setattr(vortex, "grouped_segment_velocity", count)
    for kw in (dict(dpsi_deg=30.0, turns=1.0, free_turns=1.0, coarse_dpsi_deg=30.0),
               dict(dpsi_deg=15.0, turns=2.0, free_turns=1.5, coarse_dpsi_deg=15.0,
                    free_lines=3, wake_lines=9)):
        s = FreeWakeSettings(**kw)
        blade = ff_blade(SHAPES["x sqrt(1-x^2)"], 0.2, 0.006, dpsi=s.dpsi_deg)
        su = fw._setup(blade, FlightCondition(0.2, 0.0, 0.006), s, 1e-5)
        counted.clear()
        fw.wake_velocities(su, fw.rigid_wake(su, 0.2, 0.05))
        assert counted == [free_wake_size(s, 4)[0]], kw


def test_free_wake_past_the_memory_limit_refused(capsys, tmp_path):
    """50 turns at 1 deg (about 8 GiB of wake arrays, hours an iteration): one line naming
    analysis.free_wake.turns, from validate and from the inflow options any command builds
    (a --inflow free-wake flag goes through them too)."""
    big = {"free_wake": {"dpsi_deg": 1.0, "coarse_dpsi_deg": 1.0, "turns": 50.0,
                         "free_turns": 50.0}}
    code, out, err = _run(capsys, "validate", _case(tmp_path, "free-wake", big))
    assert code == 2 and out == "" and len(err.splitlines()) == 1, err
    assert "analysis.free_wake.turns: got 50.0" in err and "GiB" in err
    from activerotor.case import load_case
    from activerotor.errors import InputError
    from activerotor.inflow.free_wake_options import case_inflow_options
    drees = load_case(_case(tmp_path, "drees", {}))
    huge = drees.analysis.free_wake.model_copy(update={"turns": 50.0, "free_turns": 50.0,
                                                        "dpsi_deg": 1.0})
    case = drees.model_copy(update={"analysis": drees.analysis.model_copy(
        update={"free_wake": huge})})
    with pytest.raises(InputError, match="analysis.free_wake.turns"):
        case_inflow_options(case, "free-wake")
    assert case_inflow_options(drees, "free-wake")["settings"] == drees.analysis.free_wake


@pytest.mark.parametrize("inflow, analysis, warned", [
    ("free-wake", {"free_wake": {"dpsi_deg": 2.0, "coarse_dpsi_deg": 2.0, "turns": 10.0,
                                 "free_turns": 10.0}}, "analysis.free_wake"),
    ("free-wake", {}, None),
    ("peters-he", {"peters_he": {"harmonics": 12, "radial": 12}}, "300 inflow states"),
    ("peters-he", {"peters_he": {"harmonics": 4, "radial": 4}}, None),
], ids=["wake-10-turns-2deg", "wake-default", "peters-he-12x12", "peters-he-4x4"])
def test_long_inflow_runs_warned(capsys, tmp_path, inflow, analysis, warned):
    """Past the work limits a one-line warning (a user may mean it), the case stays valid."""
    code, out, err = _run(capsys, "validate", _case(tmp_path, inflow, analysis))
    assert code == 0 and "valid" in out, err
    lines = [ln for ln in err.splitlines() if "a long run" in ln]
    assert len(lines) == (warned is not None), err
    if warned:
        assert lines[0].startswith("activerotor: warning: ") and warned in lines[0]


def _problem(p: int, s: int):
    rng = np.random.default_rng(7)
    pts = rng.normal(size=(p, 3))
    a = rng.normal(size=(s, 3))
    return pts, a, a + 0.2 * rng.normal(size=(s, 3)), rng.normal(size=s), np.full(s, 0.02)


def test_kernel_calls_are_bounded_and_bit_identical(monkeypatch):
    """With the per-call bound made small, the kernels make many calls, none over the bound,
    each with a task for every thread (2 here) but the last, and give bit-identical
    velocities (a point's sum does not depend on its task or call)."""
    from activerotor.inflow import vortex
    if not vortex.HAVE_NUMBA:
        pytest.skip("numba kernel only")
    pts, a, b, g, c = _problem(1500, 700)
    po, so = [0, 600, 1500], [0, 300, 700]
    whole = vortex.grouped_segment_velocity(pts, po, a, b, g, c, so)
    plain = vortex.segment_velocity_numba(pts, a, b, g, c)
    calls, tasks = [], []
    grouped, loops = vortex._grouped_compiled, vortex._loops_compiled

    def grouped_spy(*args):
        lo, hi, s0, s1 = args[-4:]
        calls.append(int(np.sum((hi - lo) * (s1 - s0))))
        tasks.append(len(lo))
        return grouped(*args)

    def loops_spy(*args):
        calls.append(args[0].shape[0] * args[3].shape[0])
        return loops(*args)

    bound = 256 * 700
    monkeypatch.setattr(vortex, "_CALL_PAIRS", bound)
    monkeypatch.setattr(vortex, "_threads", lambda: 2)
    monkeypatch.setattr(vortex, "_grouped_compiled", grouped_spy)
    monkeypatch.setattr(vortex, "_loops_compiled", loops_spy)
    chunked = vortex.grouped_segment_velocity(pts, po, a, b, g, c, so)
    assert len(calls) > 2 and max(calls) <= bound and sum(calls) == 600 * 300 + 900 * 400
    assert min(tasks[:-1]) >= 2
    assert np.array_equal(chunked, whole)
    # a bound below one task per thread: calls of one task per thread, tasks made smaller
    calls.clear()
    tasks.clear()
    monkeypatch.setattr(vortex, "_CALL_PAIRS", 64 * 700)
    assert np.array_equal(vortex.grouped_segment_velocity(pts, po, a, b, g, c, so), whole)
    assert min(tasks[:-1]) >= 2 and max(calls) <= 64 * 700
    monkeypatch.setattr(vortex, "_CALL_PAIRS", bound)
    monkeypatch.setattr(vortex, "_threads", lambda: 1)
    calls.clear()
    assert np.array_equal(vortex.segment_velocity_numba(pts, a, b, g, c), plain)
    assert len(calls) == 6 and max(calls) <= bound


_INTERRUPTED = """
import sys
import numpy as np
from activerotor.inflow.vortex import grouped_segment_velocity
p, s = 200_000, 500_000      # 1e11 pairs: many minutes in one call
rng = np.random.default_rng(0)
pts = rng.normal(size=(p, 3)); a = rng.normal(size=(s, 3))
grouped_segment_velocity(pts[:4], [0, 4], a[:4], a[:4] + 1, np.ones(4), np.ones(4), [0, 4])
try:
    print("started", flush=True)
    grouped_segment_velocity(pts, [0, p], a, a + 0.1, np.ones(s), np.full(s, 0.01), [0, s])
except KeyboardInterrupt:
    print("interrupted", flush=True)
    sys.exit(130)
print("finished", flush=True)
"""


@pytest.mark.slow  # ~9 s (a process with numba, 3 s of wait); the default suite has the test above
def test_ctrl_c_inside_a_large_kernel_call():
    """SIGINT during a 1e11-pair kernel call (tens of minutes in one compiled call before)
    is a KeyboardInterrupt at the next bounded call: the process is gone well within the
    generous 60 s allowed here (on a loaded box a bounded call is a fraction of a second)."""
    proc = subprocess.Popen([sys.executable, "-c", _INTERRUPTED], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, cwd=str(ROOT),
                            env={"PYTHONPATH": str(ROOT / "src"), "PATH": "/usr/bin:/bin",
                                 "NUMBA_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"},
                            preexec_fn=as_from_a_shell)
    try:
        assert proc.stdout is not None
        assert proc.stdout.readline().strip() == "started"
        # not a measurement: let the child get through the call's few ms of Python set-up into
        # the compiled loops (a signal before them is handled there, with or without the fix)
        time.sleep(3.0)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 130 and "interrupted" in out, (out, err)
