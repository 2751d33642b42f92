"""Linear airfoil model of Kim (2005), Eqs. 2.174-2.177 (attached flow, no stall).

C_l = c0 + c1 alpha,  C_d = d0 + d1 |alpha| + d2 alpha^2,  C_m = f0 + f1 alpha  (alpha in rad, C_m about the
aerodynamic centre, f0 = c_mac).  Compressibility (2.177): Prandtl-Glauert on the lift slope only,
c1 -> c1 / sqrt(1 - M^2) with M = M_tip U.  The thesis states validity up to M ~ 0.85; to stay finite for
M -> 1 and beyond, M is capped at ``mach_cap`` (default 0.9, factor 2.294) -- a documented assumption.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from activerotor.errors import InputError

__all__ = ["Airfoil", "prandtl_glauert", "high_angle_weight"]


def prandtl_glauert(mach: ArrayLike, mach_cap: float = 0.9) -> NDArray:
    """Lift-slope factor 1/sqrt(1 - min(|M|, mach_cap)^2) (Eq. 2.177)."""
    if not 0.0 <= mach_cap < 1.0:
        raise InputError("mach_cap", mach_cap, "0 <= mach_cap < 1")
    m = np.minimum(np.abs(np.asarray(mach, dtype=float)), mach_cap)
    return 1.0 / np.sqrt(1.0 - m * m)


ALPHA_LINEAR = np.radians(20.0)
ALPHA_HIGH = np.radians(45.0)


def high_angle_weight(alpha: ArrayLike) -> NDArray:
    """1 for |alpha| <= 20 deg, 0 for |alpha| >= 45 deg, C1 cosine ramp between."""
    a = np.abs(np.asarray(alpha, dtype=float))
    t = np.clip((a - ALPHA_LINEAR) / (ALPHA_HIGH - ALPHA_LINEAR), 0.0, 1.0)
    return 0.5 * (1.0 + np.cos(np.pi * t))


@dataclass(frozen=True)
class Airfoil:
    """Airfoil coefficients (Eqs. 2.174-2.176); defaults: c1 = 2 pi-like 5.73, d0 = 0.01, rest 0."""

    c0: float = 0.0
    c1: float = 5.73
    d0: float = 0.01
    d1: float = 0.0
    d2: float = 0.0
    f0: float = 0.0
    f1: float = 0.0
    mach_cap: float = 0.9

    def __post_init__(self) -> None:
        for name in ("c0", "c1", "d0", "d1", "d2", "f0", "f1"):
            if not np.isfinite(getattr(self, name)):
                raise InputError(f"airfoil.{name}", getattr(self, name), "a finite number")
        if self.c1 <= 0:
            raise InputError("airfoil.c1", self.c1, "> 0 (lift slope per rad)")
        if not 0.0 <= self.mach_cap < 1.0:
            raise InputError("airfoil.mach_cap", self.mach_cap, "0 <= mach_cap < 1")

    @classmethod
    def from_spec(cls, spec: Any, **overrides: float) -> "Airfoil":
        """The model airfoil from any object with the attributes c0, c1, d0, d1, d2, f0, f1
        (Eqs. 2.174-2.176), e.g. the validated ``airfoil`` section of a case file; missing
        attributes take this class's defaults, ``overrides`` (e.g. ``mach_cap``) win."""
        names = ("c0", "c1", "d0", "d1", "d2", "f0", "f1", "mach_cap")
        kw = {n: float(getattr(spec, n)) for n in names if getattr(spec, n, None) is not None}
        kw.update(overrides)
        return cls(**kw)

    def lift_slope(self, mach: ArrayLike = 0.0) -> NDArray:
        """c1 with Prandtl-Glauert (capped) at Mach ``mach``."""
        return self.c1 * prandtl_glauert(mach, self.mach_cap)

    def cl(self, alpha: ArrayLike, mach: ArrayLike = 0.0) -> NDArray:
        return self.c0 + self.lift_slope(mach) * np.asarray(alpha, dtype=float)

    def cl_all_angles(self, alpha: ArrayLike, mach: ArrayLike = 0.0) -> NDArray:
        """Lift coefficient for any |alpha| <= pi/2 (reverse flow folds alpha into that range).

        Linear (c0 + c1 alpha, Eq. 2.174) for |alpha| <= 20 deg -- every attached-flow condition
        of the thesis -- blended with a C1 cosine ramp into the flat-plate-like
        c1 sin(alpha) cos(alpha) + c0 cos^2(alpha) by 45 deg, so that C_l -> 0 at 90 deg.  The
        thesis has no stall or large-angle model; without this the linear C_l = c1 pi/2 at the
        edge of the reverse-flow region makes the in-plane airload jump when U_T changes sign
        (a documented assumption, docs/forward_flight.md)."""
        a = np.asarray(alpha, dtype=float)
        slope = self.lift_slope(mach)
        lin = self.c0 + slope * a
        # the blend only where |alpha| > 20 deg (elsewhere w = 1 and the value is the linear
        # one exactly): the trig of the ramp costs more than the rest of the section's lift
        big = np.abs(a) > ALPHA_LINEAR
        if not big.any():
            return lin
        if a.ndim == 0:
            w = high_angle_weight(a)
            return w * lin + (1.0 - w) * (slope * np.sin(a) * np.cos(a) + self.c0 * np.cos(a) ** 2)
        ab, sb = a[big], (np.broadcast_to(slope, a.shape)[big] if np.ndim(slope) else slope)
        w = high_angle_weight(ab)
        high = sb * np.sin(ab) * np.cos(ab) + self.c0 * np.cos(ab) ** 2
        out = np.array(lin, dtype=float)
        out[big] = w * lin[big] + (1.0 - w) * high
        return out

    def cm_all_angles(self, alpha: ArrayLike) -> NDArray:
        """C_m with the same large-angle blend on the f1 term (f1 sin cos beyond 45 deg)."""
        a = np.asarray(alpha, dtype=float)
        if self.f1 == 0.0:
            return self.f0 + 0.0 * a
        out = self.f0 + self.f1 * a
        big = np.abs(a) > ALPHA_LINEAR      # the blend only where it is not the linear value
        if a.ndim == 0 and big:
            w = high_angle_weight(a)
            return self.f0 + self.f1 * (w * a + (1.0 - w) * np.sin(a) * np.cos(a))
        if big.any():
            ab = a[big]
            w = high_angle_weight(ab)
            out[big] = self.f0 + self.f1 * (w * ab + (1.0 - w) * np.sin(ab) * np.cos(ab))
        return out

    def cd(self, alpha: ArrayLike) -> NDArray:
        a = np.asarray(alpha, dtype=float)
        return self.d0 + self.d1 * np.abs(a) + self.d2 * a * a

    def cm(self, alpha: ArrayLike) -> NDArray:
        return self.f0 + self.f1 * np.asarray(alpha, dtype=float)

    def full_range(self, alpha: ArrayLike, mach: ArrayLike = 0.0
                   ) -> tuple[NDArray, NDArray, NDArray]:
        """(C_l, C_d, C_m about c/4) for any alpha in [-pi, pi], in the convention of a C81
        table (alpha from the chord, leading edge first, to the relative wind; lift normal to the
        wind, C_m nose up about the quarter chord): the loads of the reverse-flow mirror
        treatment of aero/quasi_steady.py written as coefficients of the unfolded angle.

        For |alpha| <= pi/2 these are cl_all_angles, cd, cm_all_angles.  Beyond, with the folded
        angle a_f = sign(alpha) pi - alpha of the mirrored section: C_l = -C_l(a_f),
        C_d = C_d(a_f), C_m = -C_m(a_f) - C_N/2 (C_N = C_l cos alpha + C_d sin alpha: the mirrored
        section's aerodynamic centre is the geometric 3/4 chord, c/2 aft of c/4)."""
        a = np.asarray(alpha, dtype=float)
        rev = np.abs(a) > 0.5 * np.pi
        af = np.where(rev, np.where(a >= 0.0, np.pi, -np.pi) - a, a)
        s = np.where(rev, -1.0, 1.0)
        cl = s * self.cl_all_angles(af, mach)
        cd = self.cd(af)
        cn = cl * np.cos(a) + cd * np.sin(a)
        cm = s * self.cm_all_angles(af) - np.where(rev, 0.5 * cn, 0.0)
        return cl, cd, cm
