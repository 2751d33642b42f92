"""Dynamic stall over the rotor disk (docs/airfoils.md Sec. 5): the periodic Leishman-Beddoes
response of a station, attached flow against the package's indicial and Theodorsen responses,
the disk maps of a trimmed response, and the hingeless rotor's retreating-blade stall (slow)."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

import activerotor
from activerotor.aero.c81 import read_c81
from activerotor.aero.dynamic_stall import (NACA0012_M03, leishman_beddoes,
                                            periodic_leishman_beddoes)
from activerotor.aero.flap_indicial import IndicialConstants, circulatory_deficiency
from activerotor.aero.theodorsen import theodorsen_function
from activerotor.case import parse_case, resolve_airfoil_tables
from activerotor.errors import ConvergenceError
from activerotor.response.stall import stall_maps
from activerotor.trim.elastic import trim

from conftest import example_dict

NACA = Path(activerotor.__file__).parent / "data/airfoils/naca0012.c81"
N = 360
PSI = 2 * math.pi * np.arange(N) / N


def _first_harmonic(x):
    return 2 * np.mean(x * np.exp(-1j * PSI))


@pytest.mark.parametrize("U,M", [(0.5, 0.3), (0.8, 0.5)])
def test_periodic_attached_circulatory_equals_indicial(U, M):
    """alpha = 2 + 1 sin(psi) deg at constant U: k = cbar / (2 U); the periodic C_N^C's first
    harmonic is C_Na C~(k, M) alpha_hat with the constants' own indicial function (the forcing is
    the rotor's 3/4-chord angle itself)."""
    cbar = 0.08
    ah = math.radians(1.0)
    r = periodic_leishman_beddoes(math.radians(2.0) + ah * np.sin(PSI), U, M, cbar)
    c = NACA0012_M03
    ind = IndicialConstants((c.A1, c.A2), (c.b1, c.b2))
    ref = c.cn_alpha(M) * circulatory_deficiency(cbar / (2 * U), M, ind) * (-1j * ah)
    assert abs(_first_harmonic(r.cn_c) / ref - 1) < 2e-3
    assert abs(np.mean(r.cn_c) - c.cn_alpha(M) * math.radians(2.0)) < 1e-6


def test_periodic_attached_equals_theodorsen_at_low_mach():
    """Incompressible limit with the Jones constants and C_Na = 2 pi: the circulatory lift is
    2 pi C(k) alpha_hat to the accuracy of the Jones fit of C(k) (1.2 %, docs/airfoils.md)."""
    c = dataclasses.replace(NACA0012_M03, cn_alpha0=2 * math.pi, A1=0.165, b1=0.0455,
                            A2=0.335, b2=0.3)
    cbar, U = 0.08, 0.4
    k = cbar / (2 * U)
    ah = math.radians(1.0)
    r = periodic_leishman_beddoes(ah * np.sin(PSI), U, 0.0, cbar, c)
    th = 2 * math.pi * theodorsen_function(k) * (-1j * ah)
    assert abs(_first_harmonic(r.cn_c) / th - 1) < 0.015


def test_periodic_response_is_the_marched_one_and_fails_with_history():
    """Deep stall at a station with U varying over the revolution: the periodic result is the
    last revolution of an independent march (S built here), and an unreachable tolerance raises
    with the per-revolution changes."""
    cbar = 0.08
    U = 0.55 + 0.3 * np.sin(PSI)
    alpha = np.radians(12.0 - 9.0 * np.sin(PSI))
    mach = 0.58 * U
    r = periodic_leishman_beddoes(alpha, U, mach, cbar)
    revs = 8
    Uc = np.tile(U, revs)
    S = np.concatenate([[0.0], np.cumsum(2 * 0.5 * (Uc[:-1] + Uc[1:]) * (2 * math.pi / N) / cbar)])
    ref = leishman_beddoes(np.tile(alpha, revs), S, np.tile(mach, revs), NACA0012_M03,
                           q=np.zeros(S.size), impulsive=False)
    last = slice((revs - 1) * N, revs * N)
    np.testing.assert_allclose(r.cl, ref.cl[last], atol=1e-5)
    np.testing.assert_allclose(r.cm, ref.cm[last], atol=1e-5)
    assert r.cn_v.max() > 0.05 and r.f2.min() < 0.3          # vortex lift and separation
    with pytest.raises(ConvergenceError, match="revolution"):
        periodic_leishman_beddoes(alpha, U, mach, cbar, tol=0.0, max_revolutions=6)


def _naca_case(ct_sigma: float, mu: float):
    d = example_dict("hingeless")
    d["flight"] = dict(d["flight"], CT=ct_sigma * d["rotor"]["solidity"], mu=mu)
    d["airfoil"] = {"table": str(NACA), "c1": 5.73}
    return resolve_airfoil_tables(parse_case(d), NACA.parent)


def test_disk_maps_of_a_trimmed_response():
    """Hingeless rotor with the NACA 0012 table, C_T/sigma = 0.08, mu = 0.3: the map's quasi-static
    C_l is the table at the map's alpha and Mach, and a station's dynamic C_l is the L-B march of
    its own alpha(psi), U(psi), M(psi) (independent march here)."""
    r = trim(_naca_case(0.08, 0.3))
    m = stall_maps(r.response, n_psi=72)
    t = read_c81(NACA)
    np.testing.assert_allclose(m.cl, t.cl(m.alpha, m.mach), atol=1e-12)
    assert m.lb_station.sum() > 0.6 * m.x.size and not m.lb_station[0]   # reverse flow inboard
    j = int(np.argmin(np.abs(m.x - 0.75)))
    n = m.psi.size
    revs = 8
    Uc = np.tile(m.U[:, j], revs)
    S = np.concatenate([[0.0], np.cumsum((Uc[:-1] + Uc[1:]) * (2 * math.pi / n)
                                         / r.response.model.rotor.cbar)])
    ref = leishman_beddoes(np.tile(m.alpha[:, j], revs), S, np.tile(m.mach[:, j], revs),
                           NACA0012_M03, q=np.zeros(S.size), impulsive=False)
    np.testing.assert_allclose(m.cl_dynamic[:, j], ref.cl[-n:], atol=1e-5)
    lp = m.loop(0.75)
    assert lp["x"] == m.x[j] and lp["cl_dynamic"].shape == (n,)
