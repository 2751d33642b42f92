"""Validation of the blade structural model against the thesis and closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

import activerotor
from activerotor.case import parse_case
from activerotor.structure.blade import BladeModel
from activerotor.structure.modes import modes_of_model, solve_modes

from conftest import EXAMPLES, deep_update, example_dict

# Kim (2005) Table 4.4 (articulated) and Table 5.2 (hingeless), /rev.
TABLE_4_4 = {("flap", 1): 1.03072, ("flap", 2): 2.68559, ("flap", 3): 5.03369,
             ("flap", 4): 8.24382, ("lag", 1): 0.24988, ("lag", 2): 3.47887,
             ("lag", 3): 9.24582, ("torsion", 1): 3.99194, ("torsion", 2): 11.6810}
TABLE_5_2 = {("flap", 1): 1.1469, ("flap", 2): 3.4041, ("flap", 3): 7.4938,
             ("flap", 4): 13.4995, ("lag", 1): 0.7499, ("lag", 2): 4.3682,
             ("lag", 3): 11.0249, ("torsion", 1): 3.5546, ("torsion", 2): 10.4414}
# The pitch at which the thesis's "at trim" frequencies are best matched: theta_75 = -6 deg with
# the -8 deg twist, i.e. theta(x) = theta_tw * x (pretwist only, zero pitch at the rotor centre).
BEST_PITCH_DEG = -6.0


@pytest.mark.parametrize("name,table", [("articulated", TABLE_4_4), ("hingeless", TABLE_5_2)])
@pytest.mark.parametrize("elements", [10, 20])
def test_thesis_frequency_tables(name, table, elements):
    """Kim (2005) Tables 4.4 and 5.2: every listed mode within 0.5 %."""
    case = activerotor.load_case(EXAMPLES / f"{name}.yaml")
    res = activerotor.modes(case, pitch_deg=BEST_PITCH_DEG, elements=elements)
    for (kind, order), ref in table.items():
        ours = res.frequency(kind, order)
        assert ours == pytest.approx(ref, rel=5e-3), (kind, order, ours, ref)


def test_hingeless_best_pitch_is_pretwist_only():
    """The RMS error against Table 5.2 is smallest near theta_75 = -6 deg (theta = theta_tw x)."""
    case = activerotor.load_case(EXAMPLES / "hingeless.yaml")
    pitches = np.arange(-10.0, 4.1, 2.0)
    rms = []
    for p in pitches:
        res = activerotor.modes(case, pitch_deg=p, elements=10)
        e = [res.frequency(k, o) / v - 1 for (k, o), v in TABLE_5_2.items()]
        rms.append(math.sqrt(np.mean(np.square(e))))
    assert pitches[int(np.argmin(rms))] == BEST_PITCH_DEG
    assert min(rms) < 2e-4


def test_second_flap_mode_node_hingeless():
    """Kim (2005) Sec. 5.3.5 (discussion of Figs. 5.19-5.20): node of the 2nd flap mode at about 0.785 R."""
    case = activerotor.load_case(EXAMPLES / "hingeless.yaml")
    res = activerotor.modes(case, pitch_deg=BEST_PITCH_DEG, elements=20)
    mode = next(m for m in res.modes if m.kind == "flap" and m.order == 2)
    w = mode.shape["w"]
    x = res.x
    k = np.nonzero(np.sign(w[1:]) != np.sign(w[:-1]))[0]
    k = k[x[k] > 0.3][0]
    node = x[k] - w[k] * (x[k + 1] - x[k]) / (w[k + 1] - w[k])
    assert node == pytest.approx(0.785, abs=0.01)


def _uniform_model(root_kind="hingeless", offset=0.0, n_el=10, **props):
    base = dict(mass=1.0, K22=0.01, K33=0.03, K55=0.002, km1_sq=1e-4, km2_sq=4e-4)
    base.update(props)
    data = deep_update(example_dict("hingeless"),
                       {"rotor": {"hub": {"type": root_kind, "offset": offset}, "twist_deg": 0.0},
                        "blade": {"elements": n_el, "uniform": base}, "flaps": []})
    return BladeModel.from_case(parse_case(data))


def test_nonrotating_cantilever_closed_form():
    """Euler-Bernoulli cantilever: omega_n = (beta_n L)^2 sqrt(EI / (m L^4)), beta_n L = 1.8751,
    4.6941, 7.8548; first three bending frequencies within 0.1 %.  Torsion: (2n-1) pi/2
    sqrt(GJ / (I L^2))."""
    model = _uniform_model(offset=0.0, n_el=10)
    ev, vec = solve_modes(model, 0.0, speed_ratio=0.0)
    freqs = np.sqrt(ev)
    EI_f, EI_l, GJ, I = 0.01, 0.03, 0.002, 5e-4
    beta = np.array([1.875104069, 4.694091133, 7.854757438])
    exact = sorted([*(beta**2 * math.sqrt(EI_f)), *(beta**2 * math.sqrt(EI_l)),
                    *((2 * np.arange(1, 4) - 1) * math.pi / 2 * math.sqrt(GJ / I))])
    for ref in exact:
        nearest = freqs[np.argmin(np.abs(freqs - ref))]
        assert nearest == pytest.approx(ref, rel=1e-3)


def test_rotating_rigid_hinged_blade_closed_form():
    """Very stiff articulated uniform blade with hinge offset e (Johnson, Helicopter Theory):
    nu_beta^2 = 1 + 3e / (2 (1 - e)), nu_zeta^2 = 3e / (2 (1 - e)); torsion with the propeller
    moment: omega^2 = omega_NR^2 + (km2^2 - km1^2) / km^2."""
    e = 0.05
    model = _uniform_model("articulated", e, n_el=8, K22=1e3, K33=1e3)
    res = modes_of_model(model, 0.0)
    assert res.frequency("flap", 1) == pytest.approx(math.sqrt(1 + 1.5 * e / (1 - e)), rel=1e-4)
    assert res.frequency("lag", 1) == pytest.approx(math.sqrt(1.5 * e / (1 - e)), rel=1e-4)
    L = 1 - e
    w_nr2 = (math.pi / (2 * L)) ** 2 * 0.002 / 5e-4
    assert res.frequency("torsion", 1) == pytest.approx(math.sqrt(w_nr2 + 3e-4 / 5e-4), rel=1e-4)


def test_hinge_spring_and_separate_hinges():
    """Rigid blade with flap spring K_beta: nu^2 = 1 + 3e/(2(1-e)) + K_beta / I_beta with
    I_beta = (1-e)^3/3.  A lag hinge outboard of the flap hinge gives the rigid-link result for
    the lag hinge offset."""
    e, kb = 0.05, 0.02
    data = deep_update(example_dict("articulated"),
                       {"rotor": {"hub": {"type": "articulated", "offset": e, "flap_spring": kb},
                                  "twist_deg": 0.0},
                        "blade": {"elements": 8, "uniform": {"K22": 1e3, "K33": 1e3}}})
    res = activerotor.modes(parse_case(data))
    nu2 = 1 + 1.5 * e / (1 - e) + kb / ((1 - e) ** 3 / 3)
    assert res.frequency("flap", 1) == pytest.approx(math.sqrt(nu2), rel=1e-4)
    el = 0.08
    data["rotor"]["hub"] = {"type": "articulated", "offset": e, "lag_hinge_offset": el}
    res = activerotor.modes(parse_case(data))
    assert res.frequency("lag", 1) == pytest.approx(math.sqrt(1.5 * el / (1 - el)), rel=1e-4)
    # flap about the inner hinge at e with the blade from el: the rigid blade still pivots at e
    I_e = ((1 - e) ** 3 - (el - e) ** 3) / 3          # unit mass per length, blade on [el, 1]
    S_e = ((1 - e) ** 2 - (el - e) ** 2) / 2
    nu2_f = 1 + e * S_e / I_e
    assert res.frequency("flap", 1) == pytest.approx(math.sqrt(nu2_f), rel=1e-4)


@pytest.mark.parametrize("name", ["articulated", "hingeless"])
def test_mesh_convergence(name):
    """5, 10, 20 elements: the change from 10 to 20 elements is below 0.1 % for the first three
    modes of each kind."""
    case = activerotor.load_case(EXAMPLES / f"{name}.yaml")
    res = {n: activerotor.modes(case, pitch_deg=BEST_PITCH_DEG, elements=n) for n in (5, 10, 20)}
    for kind in ("flap", "lag", "torsion"):
        for order in (1, 2, 3):
            f10, f20 = res[10].frequency(kind, order), res[20].frequency(kind, order)
            assert abs(f10 / f20 - 1) < 1e-3, (kind, order, f10, f20)
            # and the coarse mesh converges from above or below towards the same value
            f5 = res[5].frequency(kind, order)
            assert abs(f5 - f20) >= abs(f10 - f20) - 1e-9


def test_si_table_equals_nondimensional_uniform():
    """The same blade given as an SI table (kg/m, N m^2, m^2) gives the same frequencies as the
    nondimensional uniform input (Table 2.1 conversion at the boundary)."""
    base = example_dict("hingeless")
    case_nd = parse_case(base)
    R, Vt = base["rotor"]["radius_m"], base["rotor"]["tip_speed_m_s"]
    om = Vt / R
    m0 = 6.0
    u = base["blade"]["uniform"]
    table = {"units": "SI", "r": [0.0, 0.5, 1.0], "mass": [m0] * 3,
             "K22": [u["K22"] * m0 * om**2 * R**4] * 3, "K33": [u["K33"] * m0 * om**2 * R**4] * 3,
             "K55": [u["K55"] * m0 * om**2 * R**4] * 3, "km1_sq": [u["km1_sq"] * R**2] * 3,
             "km2_sq": [u["km2_sq"] * R**2] * 3}
    data = deep_update(base, {"blade": {"table": table}})
    del data["blade"]["uniform"]
    del data["blade"]["m0_kg_per_m"]  # m0 from the table itself, thesis (2.19)
    a = activerotor.modes(case_nd, pitch_deg=-6)
    b = activerotor.modes(parse_case(data), pitch_deg=-6)
    for ma, mb in zip(a.modes[:9], b.modes[:9]):
        assert mb.frequency_per_rev == pytest.approx(ma.frequency_per_rev, rel=1e-9)


def test_generalized_eigh_matches_lapack_sygv():
    """The numpy Cholesky reduction of the modes' K x = lambda M x gives LAPACK's (scipy's
    sygv) eigenvalues and M-orthonormal eigenvectors, on a non-diagonal mass matrix."""
    import numpy as np
    import scipy.linalg

    from activerotor.structure.modes import generalized_eigh
    rng = np.random.default_rng(11)
    A = rng.standard_normal((30, 30))
    K = A @ A.T + 0.1 * np.eye(30)
    B = rng.standard_normal((30, 30))
    M = B @ B.T + 30 * np.eye(30)
    w, x = generalized_eigh(K, M)
    w_ref, x_ref = scipy.linalg.eigh(K, M)
    np.testing.assert_allclose(w, w_ref, rtol=1e-11)
    np.testing.assert_allclose(x.T @ M @ x, np.eye(30), atol=1e-11)
    np.testing.assert_allclose(K @ x, M @ x * w, atol=1e-10)
    # the same vectors up to sign
    s = np.sign(np.sum(x * x_ref, axis=0))
    np.testing.assert_allclose(x * s, x_ref, atol=1e-8)
