"""The elastic pitch link with its geometry (rotor.pitch_link; docs/structure.md "Pitch link"):
a rigid link is the present root, the pitch-flap coupling is the geometry's d/a (flap up,
leading edge down), the link load balances the root torsion moment."""

from __future__ import annotations

import math

import numpy as np
import pytest

from activerotor.case import parse_case
from activerotor.errors import InputError
from activerotor.structure.blade import DOF_PER_NODE, BladeModel

from conftest import deep_update, example_dict

ARM, OFFSET = 0.02, 0.01          # horn arm a and offset d (by R): K_p = d / a = 0.5


def _case(link=None, extra=None, **rotor):
    change = {"flaps": [], "rotor": dict(rotor)}
    if link is not None:
        change["rotor"]["pitch_link"] = link
    return parse_case(deep_update(deep_update(example_dict("articulated"), change), extra or {}))


# hinge springs, so that the blade stands without rotation (the static checks are not rotating:
# the propeller moment would load the link)
SPRUNG = {"rotor": {"hub": {"flap_spring": 0.05, "lag_spring": 0.05}}}


def _matrices(case, theta=0.1, speed=1.0):
    m = BladeModel.from_case(case).matrices(theta)
    return m.M, m.stiffness(speed), m.gyro, m.C_struct


@pytest.mark.parametrize("link,rotor", [
    ({"horn_arm": ARM}, {}),                                        # no offset: clamped torsion
    ({"horn_arm": ARM, "horn_offset": OFFSET}, {"hub": {"pitch_flap_coupling": 0.5}}),
    ({"horn_arm": -ARM, "horn_offset": OFFSET}, {"hub": {"pitch_flap_coupling": -0.5}}),
])
def test_rigid_link_is_the_present_root(link, rotor):
    """A rigid link (no stiffness) is the present root exactly: without horn offset the clamped
    torsion, with one the kinematic coupling K_p = d/a of hub.pitch_flap_coupling (a trailing
    horn, a < 0, couples the other way).  Same constraint, same matrices, so the same trim."""
    ours = _matrices(_case(link))
    ref = _matrices(_case(None, **rotor))
    for a, b in zip(ours, ref):
        np.testing.assert_array_equal(a, b)


def _static(case, tip_force=0.0, tip_torque=0.0, theta=0.0):
    """Linear static response, not rotating, to a tip flap force and torsion moment: root
    (w', phi) and the link's force and moment about the feathering axis."""
    model = BladeModel.from_case(case)
    m = model.matrices(theta)
    f_full = np.zeros(model.n_full)
    tip = DOF_PER_NODE * model.n_elements
    f_full[tip + 2] = tip_force            # w at the tip
    f_full[tip + 4] = tip_torque           # phi at the tip
    q = np.linalg.solve(m.stiffness(0.0), model.T.T @ f_full)
    full = model.expand(q[:, None], theta)[:, 0]
    beta, phi = full[3], full[4]
    r = model.root
    force = r.pitch_spring * (phi + r.pitch_flap * beta) / r.link_arm
    return beta, phi, force


@pytest.mark.parametrize("offset", [OFFSET, -OFFSET])
def test_coupling_measured_equals_the_geometry(offset):
    """A flap load alone: the blade is free in torsion but for the link, so the link is
    unloaded and the root pitch follows the flap as the geometry dictates, dtheta/dbeta =
    -d/a = -0.5 (flap up, leading edge down; -0.5 becomes +0.5 with the horn point inboard of
    the hinge), whatever the link's stiffness."""
    for k in (10.0, 1e4):
        case = _case({"stiffness": k, "horn_arm": ARM, "horn_offset": offset}, SPRUNG)
        beta, phi, force = _static(case, tip_force=1e-3)
        assert beta > 1e-3
        assert phi / beta == pytest.approx(-offset / ARM, rel=1e-9)
        assert abs(force * ARM) < 1e-12 * abs(beta)


def test_link_load_balances_the_root_torsion():
    """A torsion moment T at the tip: the link carries it, a F = T, to round-off (a rigid
    rotation of the blade is in the finite-element space, so the global balance is exact), and
    the link's stretch F / k is what the root pitch shows: phi + K_p beta = a F / (k a^2)."""
    k = 50.0
    case = _case({"stiffness": k, "horn_arm": ARM, "horn_offset": OFFSET}, SPRUNG)
    T = -2e-4                                  # nose down
    beta, phi, force = _static(case, tip_force=3e-4, tip_torque=T)
    assert force * ARM == pytest.approx(T, rel=1e-9)
    assert force < 0                           # nose-down moment on a leading-edge horn: compression
    assert phi + 0.5 * beta == pytest.approx(force / (k * ARM), rel=1e-9)


def test_link_load_of_a_forward_flight_response():
    """Forward flight at fixed controls (mu = 0.2, uniform inflow, cyclic pitch), a link as
    stiff in torsion as the blade (K_theta = k a^2 = 0.004, GJ = 0.0022): the link load
    F = T / a of the response (torsion balance about the feathering axis) against the link's
    own stretch force computed here from the root fields, K_theta (phi + K_p beta) / a: steady
    parts to 1 % (measured 0.24 %), the oscillating part to 5 % rms (1.6 %) with 4 torsion
    modes; against the root torsion moment about the hub's x axis (not the flapped and lagged
    feathering axis) to 5 % (3.5 %).  A stiffer link's stretch converges more slowly with the
    modes (docs/structure.md)."""
    from activerotor.controls import Controls, OperatingPoint
    from activerotor.response.forward import ResponseOptions, build_model, solve_response
    from activerotor.response.loads import blade_loads, smoothed_response
    from activerotor.structure.beam import P, W1

    case = _case({"stiffness": 10.0, "horn_arm": ARM, "horn_offset": OFFSET},
                 {"analysis": {"modes": {"flap": 4, "lag": 3, "torsion": 4}}})
    opts = ResponseOptions.from_case(case)
    ffm = build_model(case, math.radians(8.0), opts)

    class _Uniform:
        def __call__(self, x, psi):
            return np.full(np.broadcast(np.asarray(x), np.asarray(psi)).shape, 0.04)

    op = OperatingPoint(0.2, Controls.of(math.radians(8.0), math.radians(1.5),
                                         math.radians(-4.0), 0.0), _Uniform())
    sol = solve_response(ffm, op, opts).solution
    L = blade_loads(ffm, sol, op)
    p, _, _ = smoothed_response(sol, L.psi, min(3 * ffm.rotor.n_blades, L.psi.size // 2 - 1))
    root = ffm.fields(p, ffm.model.fields_at(ffm.phi_full, np.array([ffm.model.nodes[0]])))
    r = ffm.model.root
    stretch = r.pitch_spring * (root[:, 0, P] + 0.5 * root[:, 0, W1]) / ARM
    assert abs(stretch.mean()) > 1e-4
    force = L.pitch_link_force
    assert force.mean() == pytest.approx(stretch.mean(), rel=1e-2)
    assert np.std(stretch - force) < 0.05 * np.std(force)
    assert ARM * force.mean() == pytest.approx(L.root[:, 3].mean(), rel=5e-2)


def test_pitch_link_input_checks():
    with pytest.raises(InputError, match="horn_arm"):
        _case({"horn_arm": 0.0})
    with pytest.raises(InputError, match="pitch_link"):
        _case({"horn_arm": ARM}, hub={"pitch_flap_coupling": 0.5})
    with pytest.raises(InputError, match="horn_offset"):
        _case({"horn_arm": ARM, "horn_offset": 0.1})           # |d/a| = 5 > 2
    with pytest.raises(InputError, match="horn_offset"):
        parse_case(deep_update(example_dict("hingeless"), {
            "rotor": {"pitch_link": {"horn_arm": ARM, "horn_offset": OFFSET}}}))


@pytest.mark.slow
def test_trim_with_the_elastic_link():
    """Trimmed (articulated example, mu = 0.25, Drees): the elastic link's trim tends to the
    rigid link's as 1/k (theta_75 off by 5.1e-3 deg at k = 1e3, 5.1e-4 at 1e4).  The link
    load F = T / a (torsion balance) against the link's own stretch force: the steady parts
    agree to 5 % (measured 0.03 % with 2 torsion modes, 0.9 % with 8: the stretch of a link
    170 times stiffer than the blade in torsion is a small difference of the modal solution),
    the oscillating residual falls as torsion modes are added (rms 1.0e-5 with 2, 3.9e-6 with
    8, against a 1.0e-4 peak-to-peak torsion moment; docs/structure.md)."""
    from activerotor.trim.elastic import trim
    rigid = trim(_case({"horn_arm": ARM, "horn_offset": OFFSET}), mu=0.25)
    d = []
    for k in (1e3, 1e4):
        tr = trim(_case({"stiffness": k, "horn_arm": ARM, "horn_offset": OFFSET}), mu=0.25)
        d.append(abs(math.degrees(tr.controls.theta_75 - rigid.controls.theta_75)))
    assert d[0] / d[1] == pytest.approx(10.0, rel=0.05)
    assert d[1] < 1e-3
    rms = []
    for torsion in (2, 8):
        case = _case({"stiffness": 1e3, "horn_arm": ARM, "horn_offset": OFFSET},
                     {"analysis": {"modes": {"flap": 4, "lag": 3, "torsion": torsion}}})
        L = trim(case, mu=0.25).response.loads
        torque = ARM * L.pitch_link_force
        stretch = torque + L.pitch_link_residual
        assert stretch.mean() == pytest.approx(torque.mean(), rel=5e-2)
        rms.append(float(np.std(L.pitch_link_residual)))
    assert rms[1] < 0.5 * rms[0]
    # the rigid link's load is the same torsion balance: the same steady load to 1 %
    assert ARM * rigid.response.loads.pitch_link_force.mean() == pytest.approx(torque.mean(),
                                                                               rel=1e-2)
    from activerotor.results import trim_dataset
    ds = trim_dataset(rigid)
    np.testing.assert_allclose(ds["pitch_link_force"].values,
                               rigid.response.loads.pitch_link_force)
    assert ds["pitch_link_force_N"].attrs["units"] == "N"
