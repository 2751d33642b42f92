"""C81 reader/writer, interpolation and the shipped NACA 0012 table."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from activerotor.aero.airfoil import Airfoil
from activerotor.aero.c81 import (
    format_c81,
    generate_naca0012,
    parse_c81,
    read_c81,
    tabulate,
    write_c81,
)
from activerotor.errors import InputError

SHIPPED = Path(__file__).resolve().parents[1] / "src/activerotor/data/airfoils/naca0012.c81"
ALPHA = [float(a) for a in range(-180, -20, 10)] + [float(a) for a in range(-20, 21)] \
    + [float(a) for a in range(30, 181, 10)]
MACH = [round(0.05 * i, 2) for i in range(19)]          # 19 Mach numbers: 3 lines per row


@pytest.fixture(scope="module")
def linear():
    af = Airfoil(c0=0.1, c1=5.73, d0=0.01, d1=0.02, d2=0.5, f0=-0.01, f1=0.03)
    tab = tabulate("linear airfoil", lambda a, m: af.cl_all_angles(a, m),
                   lambda a, m: af.cd(a), lambda a, m: af.cm_all_angles(a), ALPHA, MACH)
    return af, parse_c81(format_c81(tab), "linear.c81")


def test_linear_airfoil_reproduced(linear):
    af, t = linear
    a = np.radians(np.linspace(-15.0, 15.0, 61))[:, None]
    m = np.linspace(0.0, 0.85, 35)[None, :]
    # in alpha PCHIP is exact on linear data; in Mach the table is linear between rows, so the
    # exact reference is the Mach-linear interpolant of the model's PG factor; error = 7-column
    # rounding (5e-5)
    mm = np.asarray(MACH)
    j = np.clip(np.searchsorted(mm, m, side="right") - 1, 0, mm.size - 2)
    w = (m - mm[j]) / (mm[j + 1] - mm[j])
    slope = (1 - w) * af.lift_slope(mm[j]) + w * af.lift_slope(mm[j + 1])
    assert np.max(np.abs(t.cl(a, m) - (af.c0 + slope * a))) < 6e-5
    assert np.max(np.abs(t.cd(a, m) - af.cd(a))) < 2e-3   # d1|a| kink at 0: PCHIP rounds it
    assert np.max(np.abs(t.cm(a, m) - af.cm(a))) < 6e-5
    # against the exact Prandtl-Glauert model: interpolation error of 0.05 Mach steps
    err = np.max(np.abs(t.cl(a, m) - af.cl(a, m)))
    assert err < 0.025, err              # measured 0.0195 (alpha 15 deg, M ~ 0.83)
    err07 = np.max(np.abs(t.cl(a, m[m <= 0.7][None, :]) - af.cl(a, m[m <= 0.7][None, :])))
    print("linear-table error", err, err07)
    assert err07 < 5e-3, err07           # measured 0.0041 (0.2 % of C_l at 15 deg, M 0.7)


def test_cd_kink_only_near_zero(linear):
    af, t = linear
    a = np.radians(np.linspace(2.0, 15.0, 27))
    assert np.max(np.abs(t.cd(a, 0.3) - af.cd(a))) < 6e-5


def test_round_trip(tmp_path, linear):
    _, t = linear
    p = tmp_path / "x.c81"
    write_c81(t, p)
    t2 = read_c81(p)
    assert format_c81(t2) == p.read_text()
    assert t2.lift.mach == t.lift.mach and t2.lift.alpha_deg == t.lift.alpha_deg
    assert np.allclose(t2.lift.values, t.lift.values, atol=5e-5, rtol=0)


def test_continuity_and_C1_in_alpha(linear):
    t = read_c81(SHIPPED)
    for deg in (10.0, 15.0, 16.0, 30.0, -170.0):          # knots of the alpha grid
        h = 1e-7
        a = math.radians(deg)
        for fn in (t.cl, t.cd, t.cm):
            left, _mid, right = fn(np.array([a - h, a, a + h]), 0.33)
            assert abs(right - left) < 1e-5
            dl = (fn(a, 0.33) - fn(a - 1e-6, 0.33)) / 1e-6
            dr = (fn(a + 1e-6, 0.33) - fn(a, 0.33)) / 1e-6
            assert abs(dl - dr) < 0.01 * max(1.0, abs(dl)), (deg, dl, dr)   # C1 (PCHIP)
    # Mach: continuous across a Mach row, clamped outside the range
    assert abs(t.cl(0.1, 0.3 - 1e-9) - t.cl(0.1, 0.3 + 1e-9)) < 1e-8
    assert t.cl(0.1, 0.95) == t.cl(0.1, 0.75) and t.cl(0.1, -0.1) == t.cl(0.1, 0.0)
    # wrap: alpha and alpha + 2 pi
    assert np.allclose(t.cl(np.array([0.2, -3.0]), 0.4), t.cl(np.array([0.2 + 2 * math.pi,
                                                                        -3.0 - 2 * math.pi]), 0.4))


def test_reverse_flow_from_table_rows():
    t = read_c81(SHIPPED)
    # |alpha| > 90 deg comes from the rows at -175 ... 175; check against the rows themselves
    j = t.lift.mach.index(0.3)
    i = t.lift.alpha_deg.index(170.0)
    assert t.cl(math.radians(170.0), 0.3) == pytest.approx(t.lift.values[i][j], abs=1e-12)
    assert t.cl(math.radians(175.0), 0.3) < 0.0            # trailing edge first: slope > 0
    assert t.cl(math.radians(-175.0), 0.3) > 0.0


def test_shipped_table_is_generator_output():
    assert SHIPPED.read_text() == format_c81(generate_naca0012())
    t = read_c81(SHIPPED)
    a = np.radians([0.0, 5.0, 15.0])
    cl = t.cl(a, 0.3)
    assert cl[0] == 0.0 and 0.55 < cl[1] < 0.58 and 1.4 < cl[2] < 1.55
    assert t.cd(0.0, 0.3) == pytest.approx(0.008, abs=1e-4)


def _replace(text: str, line: int, col: int, new: str) -> str:
    lines = text.splitlines()
    s = lines[line - 1].ljust(col - 1 + len(new))
    lines[line - 1] = s[:col - 1] + new + s[col - 1 + len(new):]
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("line,col,new,where", [
    (1, 31, "x8", "line 1, column 31"),            # bad count
    (2, 15, "  0.x00", "line 2, column 15"),        # bad Mach field
    (4, 22, "  abcd ", "line 4, column 22"),        # bad value
    (4, 1, "  -abc ", "line 4, column 1"),          # bad alpha
])
def test_malformed_entries_name_line_and_column(line, col, new, where):
    text = SHIPPED.read_text()
    bad = _replace(text, line, col, new)
    with pytest.raises(InputError) as ei:
        parse_c81(bad, "naca.c81")
    msg = str(ei.value)
    assert "\n" not in msg and "naca.c81" in msg and where in msg, msg


def test_truncated_and_range_errors():
    text = SHIPPED.read_text()
    with pytest.raises(InputError, match="line"):
        parse_c81("\n".join(text.splitlines()[:50]), "short.c81")
    # alpha not covering -180..180
    small = tabulate("t", lambda a, m: a, lambda a, m: 0 * a, lambda a, m: 0 * a,
                     [-10.0, 0.0, 10.0], [0.0, 0.5])
    with pytest.raises(InputError, match=r"-180 \.\.\. 180"):
        parse_c81(format_c81(small), "s.c81")


def test_continuation_lines(linear):
    _, t = linear
    text = format_c81(t)
    lines = text.splitlines()
    assert len(lines[1]) == 70 and lines[2].startswith(" " * 7) and len(lines[3]) == 14
    bad = _replace(text, 3, 1, "  9    ")                 # alpha field on a continuation line
    with pytest.raises(InputError, match="line 3, column 1"):
        parse_c81(bad, "lin.c81")
    bad = _replace(text, 6, 57, "   1.x ")                 # continuation of an alpha row
    with pytest.raises(InputError, match="line 6, column 57"):
        parse_c81(bad, "lin.c81")


def test_shipped_table_static_limit_of_lb_model():
    """At M = 0.3 the table is the L-B model's static curve (same Kirchhoff constants) up to
    the blend into the flat plate at 25 deg: the dynamic-stall static limit and the table agree."""
    from activerotor.aero.dynamic_stall import NACA0012_M03, static_coefficients

    t = read_c81(SHIPPED)
    a = np.radians(np.linspace(-24.0, 24.0, 97))
    st = static_coefficients(a, 0.3, NACA0012_M03)
    assert np.max(np.abs(t.cl(a, 0.3) - st["cl"])) < 0.02      # PCHIP across the f break
    assert np.max(np.abs(t.cd(a, 0.3) - st["cd"])) < 0.01
    grid = np.radians(np.arange(-20.0, 21.0))                   # on the table's own rows
    assert np.max(np.abs(t.cl(grid, 0.3) - static_coefficients(grid, 0.3, NACA0012_M03)["cl"])) \
        < 6e-5
