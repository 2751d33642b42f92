"""The one coupling loop of an airload-dependent inflow model with the blade response (Kim 2005,
Fig. 2.7): the inflow updated from the current solution's airloads, then held fixed while the
rotor is solved again (re-trimmed, or re-solved at prescribed controls), until the change per
cycle is within the tolerance *and* the model calls its last update final.

The trim (trim/elastic.py, every trim mode) and the open-loop IBC states (control/ibc.py) run
this loop; they differ only in what they solve at a frozen inflow and in what "change" means
(the controls, or the inflow over the disk).  The model's staging hooks
(:meth:`InflowModel.observe_cycle`, :attr:`InflowModel.cycle_converged`) and its own cycle
tolerance (:attr:`InflowModel.cycle_tolerance_deg`) are honoured here, for every caller.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Generic, TypeVar

import numpy as np

from activerotor.errors import ConvergenceError, InputError
from activerotor.inflow.base import Airloads, FlightCondition, InflowField, InflowModel

__all__ = ["INFLOW_GRID", "CoupledInflow", "couple_inflow", "inflow_change_deg"]

S = TypeVar("S")

#: where successive inflows are compared: 17 radii from 0.2 R to the tip by 24 azimuths
INFLOW_GRID = (np.linspace(0.2, 1.0, 17)[:, None],
               np.linspace(0.0, 2.0 * math.pi, 24, endpoint=False)[None, :])


def inflow_change_deg(new: InflowField, old: InflowField, norm: str) -> float:
    """The change of the inflow between two cycles as an inflow angle (deg; d lambda in rad at
    the tip) over :data:`INFLOW_GRID`: its RMS (``norm="rms"``) or its largest value (``"max"``)."""
    gx, gpsi = INFLOW_GRID
    d = np.asarray(new(gx, gpsi), float) - np.asarray(old(gx, gpsi), float)
    if norm == "rms":
        return float(np.degrees(np.sqrt(np.mean(d * d))))
    if norm == "max":
        return float(np.degrees(np.max(np.abs(d))))
    raise InputError("norm", norm, "rms | max")


@dataclass(frozen=True)
class CoupledInflow(Generic[S]):
    """The converged coupled state: the caller's solution at the final inflow, that inflow, and
    the change of every cycle (deg)."""

    solution: S
    field: InflowField
    changes: tuple[float, ...]


def couple_inflow(model: InflowModel, start: S, field: InflowField,
                  solve: Callable[[InflowField, S], S],
                  airloads: Callable[[S], tuple[FlightCondition, Airloads]],
                  change: Callable[[S, S, InflowField, InflowField], float],
                  tol_deg: float, max_cycles: int, what: str, detail: str,
                  say: Callable[[str], None] | None = None, quantity: str = "") -> CoupledInflow[S]:
    """Iterate the inflow of ``model`` with the airloads of the solution to its fixed point.

    ``start``: the solution flown with the inflow ``field``.  Each cycle: the new inflow
    ``model.update(*airloads(previous))``; ``solve(new inflow, previous)`` the solution with it
    held fixed; ``change(previous, solution, old inflow, new inflow)`` the cycle's change (deg),
    told to the model (``observe_cycle``).  Converged when the change is within the tolerance --
    the model's ``cycle_tolerance_deg`` when it states one, else ``tol_deg`` -- and the model
    calls the update final (``cycle_converged``: a free wake still on its coarse grid or at its
    loose first-cycle tolerance is not).  Raises ConvergenceError (``what``, the change history,
    ``detail``) after ``max_cycles``."""
    tol = model.cycle_tolerance_deg if model.cycle_tolerance_deg is not None else tol_deg
    changes: list[float] = []
    sol = start
    for cycle in range(1, max_cycles + 1):
        new_field = model.update(*airloads(sol))
        new = solve(new_field, sol)
        d = float(change(sol, new, field, new_field))
        changes.append(d)
        if say is not None:
            say(f"inflow cycle {cycle} ({model.name}): {quantity} changed {d:.2e} deg")
        model.observe_cycle(d)                       # a model may stage its own cycles
        sol, field = new, new_field
        if d <= tol and model.cycle_converged:
            return CoupledInflow(sol, field, tuple(changes))
    raise ConvergenceError(what, changes, tol, detail=detail)
