"""The trim with Leishman-Beddoes dynamic stall (``analysis.dynamic_stall: leishman-beddoes``).

Outer loop, like the airload-dependent inflow's (Kim 2005 Fig. 2.7): trim with the
quasi-static section airfoil; from the trimmed response, the periodic L-B response of every
blade station to its alpha(psi), U(psi), M(psi) (response/stall.stall_maps) gives the
dynamic-stall increments Delta C_l, C_d, C_m(psi, r) (dynamic less the model's own static
value, so the static limit stays the airfoil's table); the increments, frozen, are added to the
section coefficients of the equations of motion and the loads, and the rotor is re-trimmed,
until the controls change by less than ``tol_deg`` between cycles.  The increments are
relaxed, Delta_k = Delta_k-1 + w (Delta_new - Delta_k-1) (Delta_0 = 0), with ``relaxation`` w.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import Any

import numpy as np

from activerotor.aero.section_airfoil import StallIncrements, TableAirfoil, section_airfoil
from activerotor.case import Case
from activerotor.errors import ConvergenceError, InputError
from activerotor.response.stall import stall_increments, stall_maps
from activerotor.trim.elastic import TrimResult, trim

__all__ = ["trim_dynamic_stall"]


def trim_dynamic_stall(case: Case, *, relaxation: float = 1.0, tol_deg: float = 1e-3,
                       tol_cl: float = 2e-3, max_cycles: int = 20, n_psi: int = 72,
                       progress: Callable[[str], None] | None = None, **trim_kwargs
                       ) -> TrimResult:
    """Trim of ``case`` with the L-B increments coupled in the outer loop (module docstring);
    ``trim_kwargs`` go to :func:`activerotor.trim.elastic.trim` (mu, inflow, mode, options,
    tol, ...).  Converged when a cycle changes the controls by <= ``tol_deg`` and the C_l
    increment by <= ``tol_cl`` anywhere on the disk.  Returns the last cycle's trim: its
    response's airfoil carries the increments.  Raises :class:`ConvergenceError` with the
    per-cycle changes."""
    if not 0.0 < relaxation <= 1.0:
        raise InputError("relaxation", relaxation, "0 < relaxation <= 1")
    say = progress or (lambda msg: None)
    base = section_airfoil(case.airfoil, case.blade.airfoil_segments, dynamic_stall=True)
    assert isinstance(base, TableAirfoil)
    trim_kwargs.pop("airfoil", None)
    r = trim(case, airfoil=base, progress=progress, **trim_kwargs)
    inc: StallIncrements | None = None
    history: list[float] = []
    for cycle in range(1, max_cycles + 1):
        new = stall_increments(stall_maps(r.response, n_psi=n_psi))
        d_cl = float(np.abs(new.dcl - (inc.dcl if inc is not None else 0.0)).max())
        if relaxation < 1.0:
            prev = inc if inc is not None else StallIncrements(new.x, *(0.0 * new.dcl,) * 3)
            new = StallIncrements(new.x, *(old + relaxation * (nw - old) for old, nw in
                                           ((prev.dcl, new.dcl), (prev.dcd, new.dcd),
                                            (prev.dcm, new.dcm))))
        inc = new
        kw: dict[str, Any] = dict(trim_kwargs, guess=r.controls)
        r_new = trim(case, airfoil=replace(base, increments=inc), progress=progress, **kw)
        change = float(np.degrees(np.max(np.abs(r_new.controls.vector()
                                               - r.controls.vector()))))
        history.append(max(change / tol_deg, d_cl / tol_cl))
        say(f"dynamic-stall cycle {cycle}: controls changed {change:.2e} deg, C_l increment "
            f"{d_cl:.2e}")
        r = r_new
        if change <= tol_deg and d_cl <= tol_cl:
            return r
    raise ConvergenceError("trim with Leishman-Beddoes dynamic stall (outer cycles)", history,
                           1.0, detail="per cycle max(control change / tol_deg, C_l increment "
                           "change / tol_cl)")
