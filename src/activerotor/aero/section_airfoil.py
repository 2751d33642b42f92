"""The blade's airfoils when the case gives C81 tables (``airfoil: {table: FILE}``, optionally
``blade.airfoil_segments: [{start, end, table}]``).

:class:`TableAirfoil` returns C_l, C_d, C_m (about the quarter chord) for any angle of attack in
[-pi, pi] at the section's Mach number and radius: from the C81 table of the segment holding the
radius, else from the base airfoil (a table, or the linear airfoil of Kim 2005 Eqs. 2.174-2.177
written over the full angle range by :meth:`Airfoil.full_range`).  Interpolation is the table's
(aero/c81.py: PCHIP in alpha, C1; linear in Mach, clamped).  Reverse flow (|alpha| > 90 deg) comes
from the table's own rows; no mirroring.  The segments are piecewise constant in r (a step at a
segment edge, a property of the blade, not of the solution).

The quarter chord of the table is the section's aerodynamic centre of the thesis's model (the
offset ``e_d`` behind the elastic axis); for the linear airfoil the two coincide (thin-airfoil
theory), for a table it is the table's moment reference.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from activerotor.aero.airfoil import Airfoil
from activerotor.aero.c81 import C81Table, read_c81
from activerotor.errors import InputError

__all__ = ["AirfoilSegment", "TableAirfoil", "read_airfoil_table", "section_airfoil"]


@lru_cache(maxsize=32)
def _read_cached(path: str, mtime_ns: int, size: int) -> C81Table:
    return read_c81(path)


def read_airfoil_table(path: str | os.PathLike, field: str) -> C81Table:
    """The C81 table at ``path`` (cached on path, modification time and size; tables are
    immutable values).  Errors name the case field: ``airfoil.table (file: line L, column C)``."""
    p = Path(path)
    try:
        st = p.stat()
    except OSError as exc:
        raise InputError(field, str(p), f"an existing C81 file ({exc.strerror})") from None
    try:
        return _read_cached(str(p), st.st_mtime_ns, st.st_size)
    except InputError as exc:
        where = "" if exc.field == "airfoil table" else f" ({exc.field})"
        raise InputError(f"{field}{where}", exc.value, exc.allowed) from None


@dataclass(frozen=True)
class AirfoilSegment:
    """The table of the span start <= r < end (r/R)."""

    start: float
    end: float
    table: C81Table


@dataclass(frozen=True)
class TableAirfoil:
    """Section coefficients over the full angle range from C81 tables (module docstring).

    ``c1`` is the lift slope (per rad) the Lock number refers to, gamma = rho c1 c R^4 / I_b: it
    sets the dynamic-pressure scale gamma/(6 c1) of the airloads (Eq. 2.183), not the lift."""

    base: C81Table | Airfoil
    segments: tuple[AirfoilSegment, ...] = ()
    c1: float = 5.73

    def coefficients(self, alpha: ArrayLike, mach: ArrayLike, x: ArrayLike | None = None
                     ) -> tuple[NDArray, NDArray, NDArray]:
        """(C_l, C_d, C_m about c/4) at alpha (rad, any), Mach and radius ``x`` (broadcast;
        None: the base airfoil everywhere)."""
        a, m = np.broadcast_arrays(np.asarray(alpha, dtype=float),
                                   np.asarray(mach, dtype=float))
        cl, cd, cm = _coefficients(self.base, a, m)
        if not self.segments or x is None:
            return cl, cd, cm
        xb = np.broadcast_to(np.asarray(x, dtype=float), a.shape)
        cl, cd, cm = cl.copy(), cd.copy(), cm.copy()
        for seg in self.segments:
            on = (xb >= seg.start) & (xb < seg.end) if seg.end < 1.0 else (xb >= seg.start)
            if np.any(on):
                sl, sd, sm = _coefficients(seg.table, a[on], m[on])
                cl[on], cd[on], cm[on] = sl, sd, sm
        return cl, cd, cm


def _coefficients(af: C81Table | Airfoil, alpha: NDArray, mach: NDArray
                  ) -> tuple[NDArray, NDArray, NDArray]:
    if isinstance(af, Airfoil):
        return af.full_range(alpha, mach)
    return af.cl(alpha, mach), af.cd(alpha, mach), af.cm(alpha, mach)


def section_airfoil(airfoil: Any, segments: Any = ()) -> Airfoil | TableAirfoil:
    """The section model of a case's validated ``airfoil`` section and
    ``blade.airfoil_segments``: the linear :class:`Airfoil` (the default, the thesis's model,
    unchanged) when neither names a table, else a :class:`TableAirfoil`."""
    linear = airfoil.table is None
    base: C81Table | Airfoil = (Airfoil.from_spec(airfoil) if linear
                                else read_airfoil_table(airfoil.table, "airfoil.table"))
    if linear and not segments:
        assert isinstance(base, Airfoil)
        return base
    segs = tuple(AirfoilSegment(float(s.start), float(s.end),
                                read_airfoil_table(s.table, f"blade.airfoil_segments.{i}.table"))
                 for i, s in enumerate(segments))
    return TableAirfoil(base, segs, float(airfoil.c1))
