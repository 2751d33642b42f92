"""Stall over the rotor disk of a periodic response: the section angle of attack and lift
coefficient maps over (psi, r), the stall region, and the Leishman-Beddoes dynamic-stall
response of each station to the trimmed alpha(psi) (docs/airfoils.md Sec. 5).

The dynamic-stall response is **one-way**: the L-B states are made periodic over the azimuth at
each station for the section history alpha(psi), U(psi), M(psi) of the converged response
(aero/dynamic_stall.periodic_leishman_beddoes); the loads of that response are those of the
case's quasi-static airfoil (linear, or its C81 table with its static stall).  Feeding the
dynamic increments back into the equations of motion (an outer loop like the airload-dependent
inflow's) is not done.

Stations whose angle leaves |alpha| <= 45 deg somewhere on the revolution (reverse flow, the
region around it) are outside the L-B model's range: their dynamic values are NaN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from activerotor.aero.airfoil import Airfoil
from activerotor.aero.blade_element import airloads
from activerotor.aero.dynamic_stall import (NACA0012_M03, LBConstants, kirchhoff_f,
                                            periodic_leishman_beddoes)
from activerotor.response.loads import smoothed_response

if TYPE_CHECKING:
    from activerotor.response.forward import Response

__all__ = ["StallMaps", "stall_maps"]

#: the largest |alpha| (rad) of a station's revolution for which the L-B model is run
LB_ALPHA_MAX = math.radians(45.0)


@dataclass(frozen=True)
class StallMaps:
    """Maps over the azimuths ``psi`` (n_psi,) and aerodynamic stations ``x`` (n_x,), arrays
    (n_psi, n_x): ``alpha`` (rad; the mirrored section's angle in reverse flow for the linear
    airfoil, the unfolded angle for a table), ``mach``, ``U`` (/Omega R), ``cl``, ``cm`` of the
    quasi-static airfoil the response was solved with; the L-B dynamic ``cl_dynamic``,
    ``cm_dynamic``, separation point ``f_dynamic`` (f'') and vortex lift ``cn_vortex`` (NaN at
    the stations outside the model, ``lb_station`` False); ``static_stall``: |alpha| beyond the
    break alpha1 of the constants (f(alpha) < 0.7); ``dynamic_stall``: f'' < 0.7 or vortex lift
    present."""

    psi: NDArray
    x: NDArray
    alpha: NDArray
    mach: NDArray
    U: NDArray
    cl: NDArray
    cm: NDArray
    cl_dynamic: NDArray
    cm_dynamic: NDArray
    f_dynamic: NDArray
    cn_vortex: NDArray
    lb_station: NDArray
    static_stall: NDArray
    dynamic_stall: NDArray
    constants: LBConstants

    def loop(self, station: float) -> dict[str, NDArray | float]:
        """The hysteresis loop at the station nearest ``station`` (r/R): its radius and, over the
        revolution, alpha, the quasi-static and dynamic C_l, C_m."""
        j = int(np.argmin(np.abs(self.x - station)))
        return {"x": float(self.x[j]), "psi": self.psi, "alpha": self.alpha[:, j],
                "cl": self.cl[:, j], "cl_dynamic": self.cl_dynamic[:, j],
                "cm": self.cm[:, j], "cm_dynamic": self.cm_dynamic[:, j]}

    def summary(self) -> dict[str, float]:
        """Extremes and the stalled fractions of the disk (stations with the L-B model)."""
        s = self.lb_station
        return {"alpha_max_deg": float(np.degrees(np.abs(self.alpha[:, s]).max())),
                "cl_max": float(np.abs(self.cl[:, s]).max()),
                "cl_dynamic_max": float(np.nanmax(np.abs(self.cl_dynamic[:, s]))),
                "cm_min": float(self.cm[:, s].min()),
                "cm_dynamic_min": float(np.nanmin(self.cm_dynamic[:, s])),
                "static_stall_fraction": float(self.static_stall[:, s].mean()),
                "dynamic_stall_fraction": float(self.dynamic_stall[:, s].mean())}


def _quasi_static(airfoil, alpha: NDArray, mach: NDArray, x: NDArray
                  ) -> tuple[NDArray, NDArray]:
    """C_l, C_m of the response's airfoil at its own angle convention."""
    if isinstance(airfoil, Airfoil):
        return airfoil.cl_all_angles(alpha, mach), airfoil.cm_all_angles(alpha)
    cl, _, cm = airfoil.coefficients(alpha, mach, x)
    return cl, cm


def stall_maps(response: "Response", constants: LBConstants = NACA0012_M03, n_psi: int = 72,
               vortex: bool = True) -> StallMaps:
    """The disk maps of ``response`` on ``n_psi`` azimuths at the aerodynamic quadrature
    stations, with the L-B response of every station in the model's range (module docstring).
    ``constants``: the L-B constants of the airfoil (one Mach number; the section's Mach number
    still sets beta and C_Na)."""
    ffm, op = response.model, response.op
    psi = 2.0 * np.pi * np.arange(n_psi) / n_psi
    p, pd, pdd = smoothed_response(response.solution, psi, min(3 * ffm.rotor.n_blades,
                                                               n_psi // 2 - 1))
    kin = ffm.kinematics(p, pd, pdd, psi, op)
    lam = np.asarray(op.inflow(kin.x[None, :], psi[:, None]), float) * np.ones((n_psi, 1))
    a = airloads(kin, op.mu, lam, ffm.rotor, ffm.ed)
    ia = ffm.aero_index
    x = ffm.x[ia]
    alpha, mach = a["alpha"][:, ia], a["mach"][:, ia]
    U = np.hypot(a["U_T"][:, ia], a["U_P"][:, ia])
    cl, cm = _quasi_static(ffm.rotor.airfoil, alpha, mach, x[None, :])
    nan = np.full(alpha.shape, np.nan)
    cld, cmd, fd, cnv = nan.copy(), nan.copy(), nan.copy(), nan.copy()
    ok = (np.abs(alpha).max(axis=0) <= LB_ALPHA_MAX) & (U.min(axis=0) > 0.0)
    for j in np.nonzero(ok)[0]:
        r = periodic_leishman_beddoes(alpha[:, j], U[:, j], np.minimum(mach[:, j], 0.95),
                                      ffm.rotor.cbar, constants, vortex=vortex)
        cld[:, j], cmd[:, j], fd[:, j], cnv[:, j] = r.cl, r.cm, r.f2, r.cn_v
    static = kirchhoff_f(alpha, constants.alpha1, constants.S1, constants.S2) < 0.7
    dyn = np.where(ok[None, :], (fd < 0.7) | (np.abs(cnv) > 1e-3), False)
    return StallMaps(psi=psi, x=x, alpha=alpha, mach=mach, U=U, cl=cl, cm=cm, cl_dynamic=cld,
                     cm_dynamic=cmd, f_dynamic=fd, cn_vortex=cnv, lb_station=ok,
                     static_stall=static & ok[None, :], dynamic_stall=dyn, constants=constants)
