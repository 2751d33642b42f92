"""The one inflow coupling loop (activerotor.inflow.coupling) that the trim and the open-loop IBC
states run: the same results as the two loops it replaced, and the free wake's staging hooks
on the IBC path.

The reference numbers in tests/data/coupling_main_e5758d5.json are this module's ``_compute()``
run on main at commit e5758d5 (before the loops were merged), by
``PYTHONPATH=<main>/src python tests/test_coupling_loop.py --write``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from activerotor.case import load_case
from activerotor.control.ibc import ibc_sweep
from activerotor.trim.elastic import trim

HERE = Path(__file__).resolve().parent
REFERENCE = HERE / "data" / "coupling_main_e5758d5.json"
ATR = HERE.parent / "examples" / "atr.yaml"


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
    agree to 1e-4 relative (measured: docs/house_rules.md)."""
    got, ref = computed["ibc"], reference["ibc"]
    assert np.allclose(got["baseline"], ref["baseline"], rtol=1e-4, atol=0)
    for g, r in zip(got["points"], ref["points"], strict=True):
        assert np.allclose(g, r, rtol=1e-4, atol=0)


if __name__ == "__main__" and "--write" in sys.argv:
    REFERENCE.write_text(json.dumps(_compute(), indent=1) + "\n")
    print(f"wrote {REFERENCE}")
