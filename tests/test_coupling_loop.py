"""The one inflow coupling loop (activerotor.inflow.coupling) that the trim and the open-loop IBC
states run: the same results as the two loops it replaced, and the free wake's staging hooks
on the IBC path.

The reference numbers in tests/data/coupling_main_e5758d5.json are this module's ``_compute()``
run on main at commit e5758d5 (before the loops were merged), by
``PYTHONPATH=<main>/src python tests/test_coupling_loop.py --write``.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from activerotor.case import load_case
from activerotor.control import ibc
from activerotor.control.ibc import ibc_sweep
from activerotor.errors import ConvergenceError
from activerotor.inflow.base import Airloads, FlightCondition, InflowField, InflowModel
from activerotor.inflow.coupling import INFLOW_GRID, couple_inflow, inflow_change_deg
from activerotor.inflow.free_wake_options import FreeWakeSettings
from activerotor.trim.elastic import trim

HERE = Path(__file__).resolve().parent
REFERENCE = HERE / "data" / "coupling_main_e5758d5.json"
#: the ATR case as it was at e5758d5, where the reference numbers were made (the shipped
#: examples/atr.yaml has since gained the elastic pitch link)
ATR = HERE / "data" / "atr_e5758d5.yaml"


def _small_atr(inflow_options: dict | None = None):
    """The ATR with a small modal basis and Peters-He 2 x 2 states (speed)."""
    atr = load_case(ATR)
    a = atr.analysis
    return atr.model_copy(update={"analysis": a.model_copy(update={
        "modes": a.modes.model_copy(update={"flap": 3, "lag": 1, "torsion": 2}),
        "peters_he": a.peters_he.model_copy(update={"harmonics": 2, "radial": 2}),
        **(inflow_options or {})})})


def _trim_numbers(r) -> dict:
    return {"controls_deg": [float(v) for v in np.degrees(r.controls.vector())],
            "CT": float(r.CT), "hub_vibratory": [float(v) for v in r.response.hub.vibratory]}


def _point_numbers(p) -> list[float]:
    return [p.vertical_N, p.forward_N, p.sideward_N, *(p.flap_moment_Nm[n] for n in (3, 4, 5))]


def _compute() -> dict:
    """Peters-He (airload-dependent) runs through both former loops: the wind-tunnel trim (the
    trim's outer cycles on the controls), the prescribed-control state (its outer cycles on the
    disk-RMS inflow) and an actuated IBC sweep (the open-loop loop, disk-max inflow, 1e-7)."""
    case = _small_atr()
    wt = trim(case, inflow="peters-he")
    none = trim(case, inflow="peters-he", mode="none", guess=wt.controls)
    s = ibc_sweep(case, 3, 300.0, 2, inflow="peters-he")
    return {"wind_tunnel": _trim_numbers(wt), "none": _trim_numbers(none),
            "ibc": {"baseline": _point_numbers(s.baseline),
                    "points": [_point_numbers(p) for p in s.points]}}


@pytest.fixture(scope="module")
def computed() -> dict:
    return _compute()


@pytest.fixture(scope="module")
def reference() -> dict:
    return json.loads(REFERENCE.read_text())


@pytest.mark.slow
@pytest.mark.parametrize("key", ["wind_tunnel", "none"])
def test_trims_through_the_one_loop_equal_main(computed, reference, key):
    """The trim's outer cycles moved into the shared loop unchanged: main's numbers to rounding
    (the same operations in the same order)."""
    got, ref = computed[key], reference[key]
    assert np.allclose(got["controls_deg"], ref["controls_deg"], rtol=1e-10, atol=1e-12)
    assert got["CT"] == pytest.approx(ref["CT"], rel=1e-10)
    assert np.allclose(got["hub_vibratory"], ref["hub_vibratory"], rtol=1e-8, atol=1e-14)


@pytest.mark.slow
def test_ibc_states_through_the_one_loop_equal_main(computed, reference):
    """The open-loop IBC states keep their fixed point (disk-max inflow change <= 1e-7 Omega R):
    the shared loop returns the state flown with the last inflow, main's loop the one before it,
    both on the same fixed point to 1e-7 in lambda (~2e-6 of the ATR's lambda): the loads
    agree to 3e-5 relative (measured 3.1e-6 at most, docs/ibc.md)."""
    got, ref = computed["ibc"], reference["ibc"]
    assert np.allclose(got["baseline"], ref["baseline"], rtol=3e-5, atol=0)
    for g, r in zip(got["points"], ref["points"], strict=True):
        assert np.allclose(g, r, rtol=3e-5, atol=0)


class _Level(InflowField):
    """lambda = level * (1 + x cos psi) (a non-uniform field)."""

    def __init__(self, level: float) -> None:
        self.level = level

    def __call__(self, x, psi):
        return self.level * (1.0 + np.asarray(x) * np.cos(np.asarray(psi)))

    @property
    def mean(self) -> float:
        return self.level


class _Contraction(InflowModel):
    """lambda_{k+1} = 0.05 + (lambda_k - 0.05) / 2 from the airloads' level, with a stage that
    ends when it is told a change below ``switch`` (as a free wake's coarse start), and an
    optional tolerance of its own."""

    name = "contraction"
    requires_airloads = True

    def __init__(self, switch: float, own_tol: float | None = None) -> None:
        self.switch, self.cycle_tolerance_deg = switch, own_tol
        self.told: list[float] = []
        self.final_stage = False

    def update(self, condition, airloads=None):
        return _Level(0.05 + (airloads.extra["level"] - 0.05) / 2.0)

    def observe_cycle(self, change_deg: float) -> None:
        self.told.append(change_deg)
        self.final_stage = self.final_stage or change_deg < self.switch

    @property
    def cycle_converged(self) -> bool:
        return self.final_stage


def _run(model: InflowModel, tol_deg: float, max_cycles: int = 60):
    """The loop with a 'solution' that is its inflow level; the change: disk-max inflow."""
    solves = []

    def solve(field, prev):
        solves.append(field.level)
        return field.level

    out = couple_inflow(model, 0.09, _Level(0.09), solve,
                        lambda lev: (FlightCondition(0.2, 0.0, 0.005),
                                     Airloads(extra={"level": lev})),
                        lambda a, b, old, new: inflow_change_deg(new, old, "max"),
                        tol_deg, max_cycles, "synthetic", "disk-max change, deg")
    return out, solves


def test_the_coupling_loop_stops_at_the_tolerance_only_on_a_final_stage():
    """Each cycle: update from the previous solution, solve at the new inflow, the change told to
    the model; the loop ends at the first cycle within the tolerance *after* the model calls its
    stage final; the change is the disk-max inflow change as an angle at the tip (deg), computed
    here independently (max over the grid of |d lambda| (1 + x cos psi), x = 1, psi = 0)."""
    m = _Contraction(switch=1e-2)
    out, solves = _run(m, tol_deg=1e-1)
    levels = [0.05 + 0.04 / 2 ** k for k in range(len(solves) + 1)]
    assert solves == pytest.approx(levels[1:], rel=1e-14)
    expected = [math.degrees(2.0 * (a - b)) for a, b in zip(levels, levels[1:])]
    assert list(out.changes) == pytest.approx(expected, rel=1e-12) and m.told == list(out.changes)
    # the tolerance (0.1 deg) is met cycles before the stage ends (the first change < 1e-2):
    # the loop runs on to that cycle and stops there
    within = next(i for i, c in enumerate(out.changes) if c <= 0.1)
    k = next(i for i, c in enumerate(out.changes) if c < 1e-2)
    assert within < k and len(out.changes) == k + 1 and out.solution == solves[-1]
    assert out.field.level == out.solution


def test_the_model_s_own_cycle_tolerance_overrides_the_caller_s():
    m = _Contraction(switch=1.0, own_tol=1e-3)          # final from the first cycle
    out, _ = _run(m, tol_deg=1.0)
    assert out.changes[-1] <= 1e-3 < out.changes[-2]


def test_the_coupling_loop_raises_with_its_history():
    m = _Contraction(switch=0.0)                         # never final
    with pytest.raises(ConvergenceError) as e:
        _run(m, tol_deg=1.0, max_cycles=5)
    assert len(m.told) == 5 and "synthetic" in str(e.value)


def test_inflow_change_norms_on_the_grid():
    gx, gpsi = INFLOW_GRID
    a, b = _Level(0.03), _Level(0.02)
    d = 0.01 * (1.0 + gx * np.cos(gpsi))
    assert inflow_change_deg(a, b, "rms") == pytest.approx(math.degrees(np.sqrt(np.mean(d * d))))
    assert inflow_change_deg(a, b, "max") == pytest.approx(math.degrees(0.02))
    with pytest.raises(Exception, match="norm"):
        inflow_change_deg(a, b, "mean")


@pytest.mark.slow
def test_ibc_free_wake_state_runs_the_wake_stages_to_its_final_tolerance(monkeypatch):
    """An open-loop IBC state with the free wake (coarse 30 deg start, 15 deg answer, one turn)
    goes through the model's staging hooks: its first update is on the coarse grid at the
    loose first-cycle tolerance (10 x), its last on the fine grid at the wake's own tolerance,
    and each cycle's change was told to the model.  (Before the loops were one, this path ended
    at 1e-7 Omega R or never.)"""
    s = FreeWakeSettings(dpsi_deg=15.0, coarse_dpsi_deg=30.0, turns=1.0, free_turns=1.0,
                         inflow_harmonics=5, near_wake_deg=30.0)
    case = _small_atr({"free_wake": s})
    made = []
    real = ibc.case_inflow_model

    def recording(c, name):
        m = real(c, name)
        made.append(m)
        told = []
        m.observe_cycle = lambda d, _f=m.observe_cycle: (told.append(d), _f(d))[1]
        m.told = told
        return m

    monkeypatch.setattr(ibc, "case_inflow_model", recording)
    r = ibc_sweep(case, 3, 300.0, 1, inflow="free-wake")
    assert r.points[0].shear_N > 0
    staged = [m for m in made if m.solutions]        # the models the loop iterated
    assert len(staged) == 2                           # the baseline state and the one phase
    for m in staged:
        first, last = m.solutions[0].extra, m.solutions[-1].extra
        assert first["dpsi_deg"] == 30.0 and first["tolerance"] == pytest.approx(10 * s.tolerance)
        assert last["dpsi_deg"] == 15.0 and last["tolerance"] == s.tolerance
        assert last["core_growth_a1"] == s.core_growth_a1 and m.cycle_converged
        assert len(m.told) == len(m.solutions) and m.told[-1] <= s.coupling_tolerance_deg


if __name__ == "__main__" and "--write" in sys.argv:
    REFERENCE.write_text(json.dumps(_compute(), indent=1) + "\n")
    print(f"wrote {REFERENCE}")
