"""Forward flight (thesis Sec. 7.2, eqs. 7.18-7.43): harmonic balance vs time integration, the
corrected perturbation solution, the side peaks without network and the averaged frequency."""

import math
from pathlib import Path

import numpy as np
import pytest

from activerotor.actuators.piezo.cases import build_actuator, load_case
from activerotor.actuators.piezo.forward_flight import (PeriodicRAS, p2p_sweep, periodic_from_built,
                                                        perturbation_solution)

EX = Path(__file__).resolve().parents[2] / "examples" / "ras"


@pytest.fixture(scope="module")
def md900():
    return build_actuator(load_case(EX / "md900_ras.yaml"))


@pytest.mark.parametrize("network", [True, False])
def test_harmonic_balance_equals_time_integration_1pct(md900, network):
    """Harmonic balance and DOP853 time integration from rest agree to 1 % in peak-to-peak (mu = 0.35)."""
    m = periodic_from_built(md900, 0.35, network=network)
    f = np.array([5.0, 20.0, 26.67, 33.0, 45.0])
    hb, t = p2p_sweep(m, f, "hb", n_rev_window=8)
    ode, _ = p2p_sweep(m, f, "ode", t=t)
    assert np.max(np.abs(hb - ode) / hb) < 0.01


def test_perturbation_matches_harmonic_balance_to_third_order():
    """Eq. 7.39 as corrected here (Sec. 7.2.1, re-derived from eq. 7.29; see perturbation_solution):
    omega_m^2 = 16, gamma_m^2 = 4.8, nu = 3.3, mu_bar = 0.05: error about 3e-5 of 0.21; halving mu_bar
    divides the error by about 8 (O(mu_bar^3))."""
    om2, g2, nu, fm = 16.0, 4.8, 3.3, 1.0

    def model(mu):
        # M = 1, Omega = 1, Kc = K^_Q = 1: K^_E(psi) = om2 + g2 (2 mu sin + mu^2 sin^2), force fm cos(nu psi)
        return PeriodicRAS(M=1.0, C0=0.0, Ca=0.0, K0=om2 - g2 + 1.0, Ka=g2, Kc=1.0, KQh=1.0, L=0.0, R=0.0,
                           Omega=1.0, mu_bar=mu, A_M=1.0, V=fm)

    psi = np.linspace(0, 40 * math.pi, 4001)
    errs = []
    for mu in (0.05, 0.025):
        q_hb = model(mu).hb_signal(nu, psi, K=10)
        q_pt = perturbation_solution(psi, om2, g2, nu, fm, mu)
        errs.append(np.max(np.abs(q_hb - q_pt)))
    assert np.max(np.abs(model(0.05).hb_signal(nu, psi, K=10))) == pytest.approx(0.21, abs=0.01)
    assert errs[0] == pytest.approx(3e-5, rel=0.35)
    assert 6.0 < errs[0] / errs[1] < 10.0


def test_extra_side_peaks_without_network(md900):
    """Fig. 7.11 (Sec. 7.2.2): without circuitry, forward flight adds p-p peaks at 2, 3, 5, 6/rev of the
    4/rev-tuned actuator; hover has a single peak."""
    fr = md900.Omega / (2 * math.pi)
    f = np.linspace(0.5 * fr, 7.5 * fr, 561)
    hover, _ = p2p_sweep(periodic_from_built(md900, 0.0, network=False), f, "hb", n_rev_window=20)
    ff, _ = p2p_sweep(periodic_from_built(md900, 0.35, network=False), f, "hb", n_rev_window=20)

    def peaks(y):
        i = np.flatnonzero((y[1:-1] > y[:-2]) & (y[1:-1] > y[2:])) + 1
        return f[i] / fr

    ph = peaks(hover)
    assert ph.size == 1 and ph[0] == pytest.approx(4.0, abs=0.05)
    pf = peaks(ff)
    for n in (2, 3, 4, 5, 6):
        assert np.min(np.abs(pf - n)) < 0.15, (n, pf)
    # the main 4/rev peak barely moves with mu (Sec. 7.2.2, Fig. 7.11)
    assert pf[np.argmin(np.abs(pf - 4))] == pytest.approx(4.0, abs=0.1)


def test_averaged_frequency_constant_coefficient_vs_floquet(md900):
    """Sec. 7.2.1: the constant-coefficient average and Floquet theory give almost identical results;
    hover gives the tuned 4/rev."""
    m0 = periodic_from_built(md900, 0.0, network=False)
    assert m0.averaged_frequency() / (2 * math.pi) == pytest.approx(400 / 60 * 4, rel=1e-9)
    assert m0.floquet_frequency() / (2 * math.pi) == pytest.approx(400 / 60 * 4, rel=1e-6)
    prev = m0.averaged_frequency()
    for mu in (0.15, 0.35):
        m = periodic_from_built(md900, mu, network=False)
        wa, wf = m.averaged_frequency(), m.floquet_frequency()
        assert wa > prev
        assert abs(wf / wa - 1) < 0.005
        prev = wa


def test_forward_flight_sweep_is_the_periodic_model_s_sweep():
    """forward_flight_sweep (the ``ras forward-flight`` computation) is the harmonic-balance
    sweep of periodic_from_built over the case's band and window (the time-integration sweep,
    ~20 x slower, runs the same loop; test_harmonic_balance_equals_time_integration_1pct)."""
    from activerotor.actuators.piezo.forward_flight import forward_flight_sweep
    case = load_case(EX / "md900_ras.yaml")
    ff = case.forward_flight
    s = forward_flight_sweep(case, 0.15, "hb", n_freq=4)
    built = build_actuator(case)
    m = periodic_from_built(built, 0.15, cmode=ff.cmode)
    f = np.linspace(ff.f_min_hz, ff.f_max_hz, 4)
    hb, _ = p2p_sweep(m, f, "hb", K=ff.harmonics, n_rev_window=ff.n_rev_window)
    assert np.array_equal(s.f_hz, f) and list(s.curves) == ["harmonic balance"]
    assert np.array_equal(s.curves["harmonic balance"], hb)
    r = s.summary()
    assert r["max_p2p_deg"] == pytest.approx(hb.max()) and r["mu_bar"] == pytest.approx(m.mu_bar)
    assert r["f_tuned_Hz"] == pytest.approx(built.omega_ref / (2 * math.pi))
    assert "max_rel_diff_hb_vs_ode" not in r and set(s.seconds) == {"hb"}
    with pytest.raises(Exception, match="method"):
        forward_flight_sweep(case, 0.15, "rk4")
