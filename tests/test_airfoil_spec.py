"""One Airfoil: the aero model built from a case file's airfoil section (Eqs. 2.174-2.176)."""

from types import SimpleNamespace

import numpy as np
import pytest

from activerotor.aero import Airfoil
from activerotor.case import load_case
from activerotor.errors import InputError

from conftest import EXAMPLES


def test_from_spec_equals_explicit_constructor():
    case = load_case(EXAMPLES / "articulated.yaml")
    af = case.airfoil
    a = Airfoil.from_spec(af)
    assert a == Airfoil(c0=af.c0, c1=af.c1, d0=af.d0, d1=af.d1, d2=af.d2, f0=af.f0, f1=af.f1)
    assert a.d2 == pytest.approx(0.2) and a.c1 == pytest.approx(5.73)
    alpha = np.radians([-5.0, 0.0, 7.0, 30.0])
    np.testing.assert_array_equal(a.cl_all_angles(alpha, 0.5),
                                  Airfoil(**{k: getattr(af, k) for k in
                                             ("c0", "c1", "d0", "d1", "d2", "f0", "f1")}
                                          ).cl_all_angles(alpha, 0.5))


def test_from_spec_any_object_defaults_overrides_and_validation():
    a = Airfoil.from_spec(SimpleNamespace(c0=0.1, c1=6.0, d0=0.008), mach_cap=0.8)
    assert (a.c0, a.c1, a.d0, a.d1, a.f1, a.mach_cap) == (0.1, 6.0, 0.008, 0.0, 0.0, 0.8)
    assert a.cl(0.1) == pytest.approx(0.1 + 0.6)
    with pytest.raises(InputError):
        Airfoil.from_spec(SimpleNamespace(c1=-1.0))


def _blend_reference(alpha, mach, c0, c1, f0, f1, cap=0.9):
    """The large-angle blend of Airfoil.cl_all_angles / cm_all_angles on every point, written
    out here: w = 1 to 20 deg, a cosine ramp to 0 at 45 deg, flat plate beyond."""
    a = np.asarray(alpha, float)
    m = np.minimum(np.abs(np.asarray(mach, float)), cap)
    slope = c1 / np.sqrt(1.0 - m * m)
    t = np.clip((np.abs(a) - np.radians(20.0)) / np.radians(25.0), 0.0, 1.0)
    w = 0.5 * (1.0 + np.cos(np.pi * t))
    cl = w * (c0 + slope * a) + (1 - w) * (slope * np.sin(a) * np.cos(a) + c0 * np.cos(a) ** 2)
    cm = f0 + f1 * (w * a + (1 - w) * np.sin(a) * np.cos(a))
    return cl, cm


@pytest.mark.parametrize("coeffs", [dict(c0=0.0, c1=5.73, f0=0.0, f1=0.0),
                                    dict(c0=0.12, c1=6.1, f0=-0.01, f1=0.05)])
def test_large_angle_blend_evaluated_only_where_it_acts(coeffs):
    """cl and cm over attached, blended and flat-plate angles (a Mach field, and scalars) equal
    the blend evaluated at every point: the linear-range shortcut changes no value."""
    af = Airfoil(c0=coeffs["c0"], c1=coeffs["c1"], f0=coeffs["f0"], f1=coeffs["f1"])
    rng = np.random.default_rng(2)
    alpha = rng.uniform(-np.pi / 2, np.pi / 2, (12, 30))
    alpha[:6] *= 0.3                                   # rows all inside +-20 deg
    mach = rng.uniform(0.0, 0.95, alpha.shape)
    cl_ref, cm_ref = _blend_reference(alpha, mach, **coeffs)
    np.testing.assert_allclose(af.cl_all_angles(alpha, mach), cl_ref, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(af.cm_all_angles(alpha), cm_ref, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(af.cl_all_angles(alpha[:6], mach[:6]), cl_ref[:6], rtol=1e-14,
                               atol=1e-15)
    for a in (0.1, 0.6, -1.3):
        cl1, cm1 = _blend_reference(a, 0.5, **coeffs)
        assert af.cl_all_angles(a, 0.5) == pytest.approx(float(cl1), rel=1e-14, abs=1e-15)
        assert af.cm_all_angles(a) == pytest.approx(float(cm1), rel=1e-14, abs=1e-15)
