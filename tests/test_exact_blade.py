"""The exact beam built from a case's blade (structure/exact_blade.py) against the Hermite blade
(structure/blade.py, an independent implementation: moderate-deflection energy, cubic Hermite
elements) at small amplitude, on both thesis rotors (Kim 2005, Tables 4.4 and 5.2) and on
coupled, tapered sections; the root release of the exact beam against the rigid hinged blade."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

import activerotor
from activerotor.case import parse_case
from activerotor.errors import InputError
from activerotor.structure.blade import BladeModel
from activerotor.structure.exact_beam import ExactBeam
from activerotor.structure.exact_blade import exact_blade, exact_modes
from activerotor.structure.modes import modes_of_model, solve_modes

from conftest import EXAMPLES, deep_update, example_dict

# the modes of Tables 4.4 / 5.2 (4 flap, 3 lag, 2 torsion) at the tables' pitch
# (tests/test_structure_frequencies.py: theta_75 = -6 deg, i.e. theta = theta_tw x)
TABLE_MODES = [("flap", 1), ("flap", 2), ("flap", 3), ("flap", 4), ("lag", 1), ("lag", 2),
               ("lag", 3), ("torsion", 1), ("torsion", 2)]
PITCH_DEG = -6.0


def _hermite(case, pitch_deg, rotary_inertia=True, elements=20):
    model = replace(BladeModel.from_case(case, n_elements=elements),
                    rotary_inertia=rotary_inertia)
    return modes_of_model(model, math.radians(pitch_deg))


@pytest.fixture(scope="module")
def thesis_rotors():
    out = {}
    for name in ("articulated", "hingeless"):
        case = activerotor.load_case(EXAMPLES / f"{name}.yaml")
        out[name] = (exact_modes(case, pitch_deg=PITCH_DEG, count=12),
                     _hermite(case, PITCH_DEG, True), _hermite(case, PITCH_DEG, False))
    return out


@pytest.mark.parametrize("name", ["articulated", "hingeless"])
def test_thesis_rotor_frequencies_equal_hermite(thesis_rotors, name):
    """Every mode of Tables 4.4 / 5.2 within 0.5 % of the Hermite blade with the same section
    inertia (bending rotary inertia on: the exact beam always has it); measured <= 0.07 %."""
    ex, herm, _ = thesis_rotors[name]
    for kind, order in TABLE_MODES:
        assert ex.frequency(kind, order) == pytest.approx(herm.frequency(kind, order),
                                                          rel=5e-3), (kind, order)


@pytest.mark.parametrize("name", ["articulated", "hingeless"])
def test_difference_from_the_thesis_model_is_the_rotary_inertia(thesis_rotors, name):
    """Against the default Hermite blade (no bending rotary inertia, the thesis's O(eps^2)
    model that reproduces its tables) the exact beam's lag 3 is 1.4-1.6 % low; that difference
    is the rotary inertia's: exact/default - 1 equals RI/default - 1 to 0.1 % points."""
    ex, herm_ri, herm = thesis_rotors[name]
    for kind, order in TABLE_MODES:
        d_exact = ex.frequency(kind, order) / herm.frequency(kind, order) - 1
        d_ri = herm_ri.frequency(kind, order) / herm.frequency(kind, order) - 1
        assert d_exact == pytest.approx(d_ri, abs=1e-3), (kind, order, d_exact, d_ri)
    assert ex.frequency("lag", 3) / herm.frequency("lag", 3) - 1 < -0.01


def _coupled_case(hub, eg=0.0, extensible=True):
    """Tapered (mass 1.2 -> 0.8, stiffnesses x 1.5 -> 0.6), extensible, with every coupling
    of the Hermite section: K13 (extension-lag), K15 (extension-twist), K25 (flap-twist), K35
    (lag-twist); without K11, K13, K15 unless ``extensible``."""
    r = [0.04, 0.5, 1.0]
    table = {"units": "nondimensional", "r": r, "mass": [1.2, 1.0, 0.8],
             "K22": [0.0125, 0.0083, 0.005], "K33": [0.035, 0.023, 0.014],
             "K55": [0.0034, 0.00225, 0.0014], "K11": [1.5e4, 1.0e4, 0.6e4],
             "K13": [5.0, 4.0, 3.0], "K15": [2.0, 1.5, 1.0], "K25": [0.001, 0.001, 0.0005],
             "K35": [0.002, 0.0015, 0.001], "km1_sq": [1e-4, 1e-4, 0.8e-4],
             "km2_sq": [4e-4, 4e-4, 3e-4], "eg": [eg] * 3}
    data = deep_update(example_dict("hingeless"),
                       {"rotor": {"hub": hub}, "blade": {"uniform": None, "table": table},
                        "flaps": []})
    del data["blade"]["uniform"]
    if not extensible:
        for key in ("K11", "K13", "K15"):
            del data["blade"]["table"][key]
    return parse_case(data)


@pytest.mark.parametrize("hub", [{"type": "hingeless", "offset": 0.04},
                                 {"type": "articulated", "offset": 0.04}],
                         ids=["hingeless", "articulated"])
def test_coupled_tapered_section_equals_hermite(hub):
    """Every section coupling and a taper, 4 deg collective: the first eight modes within
    0.5 % of the Hermite blade (measured <= 0.12 %).  A wrong sign of K13, K15, K25 or K35 in
    the 6x6 map fails it (docs/validation.md, mutations)."""
    case = _coupled_case(hub)
    ex = exact_modes(case, pitch_deg=4.0, count=9)
    herm = _hermite(case, 4.0)
    n = 0
    for f, kind, order in zip(ex.frequencies, ex.kinds, ex.orders):
        if kind == "axial":
            continue
        assert f == pytest.approx(herm.frequency(kind, order), rel=5e-3), (kind, order)
        n += 1
    assert n >= 8


def test_mass_offset_nonrotating_equals_hermite():
    """The chordwise c.g. offset e_g (12.5 % chord ahead of the elastic axis) with lag-twist
    and the flap- and lag-twist couplings at 4 deg pitch, not rotating, axially rigid: first
    eight frequencies to 0.01 %.  Rotating, the two differ (flap 2 +2.7 % on a uniform blade,
    docs/validation.md: open)."""
    case = _coupled_case({"type": "hingeless", "offset": 0.04}, eg=0.01, extensible=False)
    beam = exact_blade(case, math.radians(4.0))
    f = beam.modes(rotor_speed=0.0, count=8).frequencies
    model = replace(BladeModel.from_case(case, n_elements=20), rotary_inertia=True)
    ev, _ = solve_modes(model, math.radians(4.0), speed_ratio=0.0)
    ev = ev[ev > 1e-6][:8]          # the condensed axial blade has no zero modes; guard only
    np.testing.assert_allclose(f, np.sqrt(ev), rtol=1e-4)


def test_hinged_blade_with_mass_offset():
    """An articulated blade with its c.g. 12.5 % chord ahead of the elastic axis, 4 deg pitch:
    the centrifugal static state is found (the load steps run on the clamped root, the hinges
    are released at full load: at the unstressed start a hinge has no stiffness), and the
    modes the c.g. offset hardly couples equal the Hermite blade's to 0.1 % (measured <=
    0.06 %; flap 2 is +1.75 %, the open rotating c.g.-offset difference, docs/validation.md)."""
    uniform = dict(mass=1.0, K22=0.008345, K33=0.023198, K55=0.00225, km1_sq=1e-4,
                   km2_sq=4e-4, eg=0.01)
    case = parse_case(deep_update(example_dict("hingeless"), {
        "rotor": {"hub": {"type": "articulated", "offset": 0.04}},
        "blade": {"uniform": uniform}, "flaps": []}))
    ex = exact_modes(case, pitch_deg=4.0, count=8)
    herm = _hermite(case, 4.0)
    for kind, order in (("lag", 1), ("flap", 1), ("lag", 2), ("lag", 3)):
        assert ex.frequency(kind, order) == pytest.approx(herm.frequency(kind, order),
                                                          rel=1e-3), (kind, order)


@pytest.mark.parametrize("offset", [0.04, 0.15])
def test_root_release_is_a_hinge(offset):
    """A nearly rigid uniform blade hinged at e (flap and lag hinges about the hub's y and z
    axes): nu_beta^2 = 1 + 3 e / (2 (1 - e)), nu_zeta^2 = 3 e / (2 (1 - e)) (rigid-blade
    closed forms, e.g. Johnson, *Rotorcraft Aeromechanics* 2013, Sec. 5.4), to 1e-4."""
    K = np.diag([1e7, 1e7, 1e7, 1e5, 1e5, 1e5])
    M = np.diag([1.0, 1.0, 1.0, 2e-6, 1e-6, 1e-6])
    beam = ExactBeam.straight(1.0 - offset, K, M, elements=2, order=4,
                              root=(offset, 0.0, 0.0), root_release=(4, 5))
    f = beam.modes(rotor_speed=1.0, count=2).frequencies
    ratio = 1.5 * offset / (1.0 - offset)
    np.testing.assert_allclose(f, [math.sqrt(ratio), math.sqrt(1.0 + ratio)], rtol=1e-4)
    clamped = ExactBeam.straight(1.0 - offset, K, M, elements=2, order=4,
                                 root=(offset, 0.0, 0.0))
    assert clamped.modes(rotor_speed=1.0, count=1).frequencies[0] > 10.0


def test_root_release_and_mass_bad_input():
    K = np.eye(6)
    M = np.eye(6)
    M[5, 0] = 0.1          # not m xi~ (skew): the exact beam reads xi from one triangle
    with pytest.raises(InputError, match="mass"):
        ExactBeam.straight(1.0, K, M + M.T - np.diag(np.diag(M)))
    with pytest.raises(InputError, match="root_release"):
        ExactBeam.straight(1.0, K, root_release=(6,))
    with pytest.raises(InputError, match="root_release"):
        ExactBeam.straight(1.0, K, root_release=(4, 4))
    with pytest.raises(InputError, match="root_release"):
        ExactBeam.straight(1.0, K, np.eye(6), root_release=(4,)).free_vibration(steps=1)


@pytest.mark.parametrize("change,field", [
    ({"rotor": {"hub": {"flap_spring": 0.1}}}, "rotor.hub.flap_spring"),
    ({"rotor": {"hub": {"pitch_flap_coupling": 0.5}}}, "rotor.hub.pitch_flap_coupling"),
    ({"rotor": {"hub": {"lag_hinge_offset": 0.05}}}, "rotor.hub.lag_hinge_offset"),
    ({"rotor": {"pitch_link_stiffness": 1.0}}, "rotor.pitch_link_stiffness"),
    ({"blade": {"uniform": {"K44": 1e-5}}}, "blade.K44"),
])
def test_root_retention_not_yet_in_the_exact_beam_is_refused(change, field):
    """What the exact beam's root cannot represent yet is refused naming the field."""
    case = parse_case(deep_update(example_dict("articulated"), change))
    with pytest.raises(InputError) as err:
        exact_blade(case)
    assert field in str(err.value)
