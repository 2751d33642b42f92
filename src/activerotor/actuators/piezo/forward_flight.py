"""Time-varying RAS dynamics in forward flight (thesis Sec. 7.2, eqs. 7.18-7.43).

The local velocity at the flap is ``U = Omega r_f (1 + mu_bar sin psi)``, ``mu_bar = mu / r_f_bar``
(eq. 7.19), so the aerodynamic damping scales with ``(1 + mu_bar sin psi)`` and the aerodynamic
stiffness with ``(1 + mu_bar sin psi)^2`` (eqs. 7.20-7.22)::

    C(psi)   = C0 + Ca (1 + mu_bar sin psi),      K_D(psi) = K0 + Ka (1 + mu_bar sin psi)^2

(``Ca = A_M^2 C_f,aero``, ``Ka = A_M^2 K_f,aero``; structural damping, tube stiffness and the
propeller moment do not scale -- an assumption: Eqs. 7.20-7.22 apply the factor to all of K_f,
which would also scale the U-independent propeller moment h_CF of Eq. 6.32).  With the R-L
network the 2-DOF system (eq. 7.20) is integrated; without it (L = R = 0) the charge is eliminated (eqs. 7.24-7.26)::

    M q'' + C(psi) q' + (K_D(psi) - K_c^2/K^_Q) q = (K_c/K^_Q) V cos(w t)

Steady response by harmonic balance over the frequencies ``w + k Omega`` (k = -K..K; exact for the
quasi-periodic steady state up to truncation) and by time integration from rest (Runge-Kutta
DOP853, the thesis used ode45).  The peak-to-peak flap deflection ``A_M (q_max - q_min)`` over a
window of revolutions replaces the FRF (Sec. 7.2.2).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike
from scipy.integrate import solve_ivp

from activerotor.errors import ConvergenceError, InputError

from .flap import flap_loads
from .network import RASSystem

if TYPE_CHECKING:  # pragma: no cover
    from .cases import ActuatorCase, BuiltActuator

DEG = 180.0 / math.pi


@dataclass(frozen=True)
class PeriodicRAS:
    """Linear periodic RAS model (SI).  ``V`` is the control-voltage amplitude [V]."""

    M: float
    C0: float
    Ca: float
    K0: float
    Ka: float
    Kc: float
    KQh: float
    L: float
    R: float
    Omega: float
    mu_bar: float
    A_M: float
    V: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.mu_bar) and 0 <= self.mu_bar < 1):
            raise InputError("mu/r_f", self.mu_bar,
                             "0 <= mu_bar = mu/r_f_bar < 1 (reverse flow at the flap is not modelled)")

    @property
    def has_network(self) -> bool:
        return self.L > 0

    # --- coefficients --------------------------------------------------------------------------
    def damping(self, psi: ArrayLike) -> np.ndarray:
        return self.C0 + self.Ca * (1 + self.mu_bar * np.sin(psi))

    def stiffness(self, psi: ArrayLike) -> np.ndarray:
        """Open-circuit mechanical stiffness ``K_D(psi)`` (eq. 7.20)."""
        return self.K0 + self.Ka * (1 + self.mu_bar * np.sin(psi)) ** 2

    def short_circuit_stiffness(self, psi: ArrayLike) -> np.ndarray:
        """``K^_E(psi) = K_D(psi) - K_c^2/K^_Q`` (eq. 7.26)."""
        return self.stiffness(psi) - self.Kc**2 / self.KQh

    def instantaneous_frequency(self, psi: ArrayLike) -> np.ndarray:
        """``sqrt(K^_E(psi)/M)`` [rad/s] (Fig. 7.12)."""
        return np.sqrt(np.maximum(self.short_circuit_stiffness(psi), 0.0) / self.M)

    def averaged_frequency(self) -> float:
        """Constant-coefficient average ``sqrt(<K^_E>/M)`` [rad/s], ``<sin^2> = 1/2`` (Sec. 7.2.1)."""
        KEm = self.K0 + self.Ka * (1 + 0.5 * self.mu_bar**2) - self.Kc**2 / self.KQh
        return math.sqrt(KEm / self.M)

    def floquet_frequency(self, n_steps: int = 4000) -> float:
        """Floquet estimate of the averaged frequency [rad/s] of the no-network, undamped equation
        (eq. 7.29): monodromy over one revolution, branch nearest the constant-coefficient value."""
        T = 2 * math.pi / self.Omega

        def rhs(t: float, y: np.ndarray) -> np.ndarray:
            k = self.short_circuit_stiffness(self.Omega * t)
            return np.array([y[1], -k / self.M * y[0], y[3], -k / self.M * y[2]])

        sol = solve_ivp(rhs, (0, T), [1.0, 0.0, 0.0, 1.0], method="DOP853", rtol=1e-11, atol=1e-13)
        if not sol.success:
            raise ConvergenceError("Floquet monodromy integration", [0.0], None, sol.message)
        Phi = sol.y[:, -1].reshape(2, 2).T
        tr = 0.5 * np.trace(Phi)
        if abs(tr) > 1:
            raise ConvergenceError("Floquet frequency (parametric resonance: |trace/2| > 1)", [abs(tr)], 1.0)
        theta = math.acos(tr)  # rotation per revolution, in [0, pi]
        w0 = self.averaged_frequency()
        cands = []
        for n in range(0, int(w0 * T / (2 * math.pi)) + 3):
            cands += [(2 * math.pi * n + theta) / T, (2 * math.pi * n - theta) / T]
        return float(min(cands, key=lambda w: abs(w - w0)))

    # --- matrices --------------------------------------------------------------------------------
    def _dof_matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Constant parts (mass, damping, stiffness, force) of the 1- or 2-DOF model."""
        if self.has_network:
            Mm = np.diag([self.M, self.L])
            Cm = np.diag([self.C0 + self.Ca, self.R])
            Km = np.array([[self.K0 + self.Ka * (1 + 0.5 * self.mu_bar**2), -self.Kc], [-self.Kc, self.KQh]])
            F = np.array([0.0, self.V])
        else:
            Mm = np.array([[self.M]])
            Cm = np.array([[self.C0 + self.Ca]])
            Km = np.array([[self.K0 + self.Ka * (1 + 0.5 * self.mu_bar**2) - self.Kc**2 / self.KQh]])
            F = np.array([self.Kc / self.KQh * self.V])
        return Mm, Cm, Km, F

    # --- harmonic balance ------------------------------------------------------------------------
    def harmonic_balance(self, omega: float, K: int = 12) -> np.ndarray:
        """Complex amplitudes X[k, dof], k = -K..K, with ``x(t) = Re sum_k X_k exp(i(w + k Omega) t)``.

        The periodic coefficients have harmonics 0, +-1, +-2 only, so the balance is a
        block-pentadiagonal linear system of size (2K+1) x ndof.
        """
        Mm, Cm, Km, F = self._dof_matrices()
        n = Mm.shape[0]
        mu, Ca, Ka = self.mu_bar, self.Ca, self.Ka
        # e^{i m psi} coefficients of the time-varying parts (mechanical dof 0 only)
        c_h = {1: Ca * mu / 2j, -1: -Ca * mu / 2j}
        k_h = {1: Ka * mu / 1j, -1: -Ka * mu / 1j, 2: -0.25 * Ka * mu**2, -2: -0.25 * Ka * mu**2}
        N = 2 * K + 1
        A = np.zeros((N * n, N * n), dtype=complex)
        for j in range(-K, K + 1):
            wj = omega + j * self.Omega
            r = (j + K) * n
            A[r:r + n, r:r + n] = -wj**2 * Mm + 1j * wj * Cm + Km
            for m in (-2, -1, 1, 2):
                src = j - m
                if -K <= src <= K:
                    ws = omega + src * self.Omega
                    c = (src + K) * n
                    A[r, c] += k_h.get(m, 0.0) + 1j * ws * c_h.get(m, 0.0)
        b = np.zeros(N * n, dtype=complex)
        b[K * n:(K + 1) * n] = F
        X = np.linalg.solve(A, b)
        return X.reshape(N, n)

    def hb_signal(self, omega: float, t: np.ndarray, K: int = 12) -> np.ndarray:
        """Tip twist q_t(t) [rad] from the harmonic-balance amplitudes."""
        X = self.harmonic_balance(omega, K)[:, 0]
        k = np.arange(-K, K + 1)
        ph = np.exp(1j * np.outer(t, omega + k * self.Omega))
        return (ph @ X).real

    # --- time integration ------------------------------------------------------------------------
    def slowest_decay_rate(self) -> float:
        """Smallest |Re(lambda)| [1/s] of the mean (constant-coefficient) system."""
        Mm, Cm, Km, _ = self._dof_matrices()
        n = Mm.shape[0]
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(Mm, Km), -np.linalg.solve(Mm, Cm)]])
        lam = np.linalg.eigvals(A)
        if np.any(lam.real >= 0):
            raise InputError("system", "unstable", "a stable RAS (positive damping, kappa_hat^2 < 1 + kappa^2)")
        return float(np.min(-lam.real))

    def time_integrate(self, omegas: ArrayLike, t_eval: np.ndarray, rtol: float = 1e-9,
                       atol_scale: float = 1e-12) -> np.ndarray:
        """Integrate from rest for all excitation frequencies at once; returns q_t at t_eval,
        shape (len(t_eval), len(omegas)).  Method DOP853 (explicit Runge-Kutta 8(5,3))."""
        w = np.atleast_1d(np.asarray(omegas, dtype=float))
        nf = w.size
        qs = self.Kc / (self.KQh * (self.K0 + self.Ka - self.Kc**2 / self.KQh)) * self.V  # static twist scale
        M, Om = self.M, self.Omega
        if self.has_network:
            L, R, KQh, Kc, V = self.L, self.R, self.KQh, self.Kc, self.V

            def rhs(t: float, y: np.ndarray) -> np.ndarray:
                q, qd, Q, Qd = y.reshape(4, nf)
                psi = Om * t
                qdd = (-self.damping(psi) * qd - self.stiffness(psi) * q + Kc * Q) / M
                Qdd = (V * np.cos(w * t) - R * Qd - KQh * Q + Kc * q) / L
                return np.concatenate([qd, qdd, Qd, Qdd])
            y0 = np.zeros(4 * nf)
            Qs = qs * self.K0 / self.Kc if self.Kc else 1.0
            atol = np.concatenate([np.full(nf, qs), np.full(nf, qs * w.max()), np.full(nf, Qs),
                                   np.full(nf, Qs * w.max())]) * atol_scale
        else:
            f = self.Kc / self.KQh * self.V
            kq = self.Kc**2 / self.KQh

            def rhs(t: float, y: np.ndarray) -> np.ndarray:
                q, qd = y.reshape(2, nf)
                psi = Om * t
                qdd = (f * np.cos(w * t) - self.damping(psi) * qd - (self.stiffness(psi) - kq) * q) / M
                return np.concatenate([qd, qdd])
            y0 = np.zeros(2 * nf)
            atol = np.concatenate([np.full(nf, qs), np.full(nf, qs * w.max())]) * atol_scale
        sol = solve_ivp(rhs, (0.0, float(t_eval[-1])), y0, method="DOP853", t_eval=t_eval, rtol=rtol, atol=atol)
        if not sol.success:
            raise ConvergenceError("forward-flight time integration (DOP853)", [0.0], rtol, sol.message)
        return sol.y[:nf].T


def window_times(model: PeriodicRAS, n_rev_window: int, omega_max: float, K: int,
                 transient_tol: float = 1e-5, samples_per_period: int = 40) -> np.ndarray:
    """Sampling times of the steady window: starts after the slowest transient has decayed by
    ``transient_tol``, lasts ``n_rev_window`` revolutions, resolves the fastest harmonic."""
    sigma = model.slowest_decay_rate()
    T = 2 * math.pi / model.Omega
    t0 = math.ceil(math.log(1.0 / transient_tol) / sigma / T) * T
    wmax = omega_max + K * model.Omega
    n = int(math.ceil(n_rev_window * T * wmax / (2 * math.pi) * samples_per_period)) + 1
    return np.linspace(t0, t0 + n_rev_window * T, n)


def p2p_sweep(model: PeriodicRAS, f_hz: ArrayLike, method: str = "hb", K: int = 12, n_rev_window: int = 40,
              t: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Peak-to-peak flap deflection [deg] vs excitation frequency (Figs. 7.11, 7.14).

    ``method`` "hb" (harmonic balance) or "ode" (time integration); both are evaluated on the same
    window of ``n_rev_window`` revolutions after the transient.  Returns (p2p_deg, t).
    """
    f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    if np.any(f <= 0):
        raise InputError("frequency", float(f.min()), "> 0 Hz")
    w = 2 * math.pi * f
    if t is None:
        t = window_times(model, n_rev_window, float(w.max()), K)
    if method == "hb":
        out = np.empty(f.size)
        k = np.arange(-K, K + 1)
        E = np.exp(1j * np.outer(t, k * model.Omega))  # shared by all excitation frequencies
        for i, wi in enumerate(w):
            X = model.harmonic_balance(wi, K)[:, 0]
            q = (np.exp(1j * wi * t) * (E @ X)).real
            out[i] = q.max() - q.min()
    elif method == "ode":
        tt = np.concatenate([[0.0], t]) if t[0] > 0 else t
        q = model.time_integrate(w, tt)[-t.size:]
        out = q.max(axis=0) - q.min(axis=0)
    else:
        raise InputError("method", method, "hb or ode")
    return out * model.A_M * DEG, t


def perturbation_solution(psi: ArrayLike, omega_m2: float, gamma_m2: float, nu: float, f_m: float,
                          mu_bar: float) -> np.ndarray:
    """Second-order straightforward expansion of eq. 7.29 (eqs. 7.33-7.43, corrected).

    ``q'' + [w_m^2 + g_m^2 (2 mu sin psi + mu^2 sin^2 psi)] q = f_m cos(nu psi)``, undamped, no
    network.  The extracted eq. 7.39 prints sin and (1 -+ nu) in the second-order terms; the
    consistent result (re-derived order by order from eq. 7.29) has cos and (2 -+ nu)::

        q0 = A0 cos nu psi,  A0 = f_m/(w_m^2 - nu^2)
        q1 = a1 [sin(1-nu)psi/(w_m^2-(1-nu)^2) + sin(1+nu)psi/(w_m^2-(1+nu)^2)],  a1 = -g_m^2 A0
        q2 = c2 cos nu psi/(w_m^2-nu^2) + a2 cos(2-nu)psi/(w_m^2-(2-nu)^2) + b2 cos(2+nu)psi/(w_m^2-(2+nu)^2)
    """
    p = np.asarray(psi, dtype=float)
    w2 = omega_m2
    A0 = f_m / (w2 - nu**2)
    a1 = b1 = -gamma_m2 * A0
    dm, dp = w2 - (1 - nu) ** 2, w2 - (1 + nu) ** 2
    q0 = A0 * np.cos(nu * p)
    q1 = a1 / dm * np.sin((1 - nu) * p) + b1 / dp * np.sin((1 + nu) * p)
    a2 = a1 * (gamma_m2 / dm - 0.25)
    b2 = b1 * (gamma_m2 / dp - 0.25)
    c2 = -a1 * (gamma_m2 / dm + gamma_m2 / dp - 0.5)
    q2 = (c2 / (w2 - nu**2) * np.cos(nu * p) + a2 / (w2 - (2 - nu) ** 2) * np.cos((2 - nu) * p)
          + b2 / (w2 - (2 + nu) ** 2) * np.cos((2 + nu) * p))
    return q0 + mu_bar * q1 + mu_bar**2 * q2


def periodic_from_built(built: "BuiltActuator", mu: float, cmode: str = "fixed_k", network: bool = True) -> PeriodicRAS:
    """Periodic model of a built case at advance ratio ``mu`` (hover-optimal network reused, Sec. 7.2.2)."""
    if not (isinstance(mu, (int, float)) and math.isfinite(mu) and mu >= 0):
        raise InputError("mu", mu, "a finite advance ratio >= 0")
    ref: RASSystem = built.reference
    fl = built.flap
    A2 = ref.A_M**2
    Mf, Cf, Kf = flap_loads(fl, built.Omega, [built.omega_ref], cmode=cmode, omega_ref=built.omega_ref)
    hcf = fl.m_f * built.Omega**2 * fl.d * fl.r_I * fl.span
    Ma = float(Mf[0]) - fl.I_delta
    M = built.tube.Mp + A2 * (fl.I_delta + Ma)
    # structural part of the hover damping (the aerodynamic part is rebuilt with the chosen cmode)
    hinge = flap_loads(fl, built.Omega, [built.omega_ref], cmode="fixed_k", omega_ref=built.omega_ref)[1][0]
    Cs = ref.C - A2 * float(hinge)
    Ca = A2 * float(Cf[0]) if fl.aero else 0.0
    Ka = A2 * (float(Kf[0]) - hcf) if fl.aero else 0.0
    K0 = built.tube.KpD + A2 * hcf
    rbar = built.case.flap.r_over_R
    L, R, KQa = (ref.L, ref.R, ref.KQa) if network else (0.0, 0.0, ref.KQa)
    return PeriodicRAS(M=M, C0=Cs, Ca=Ca, K0=K0, Ka=Ka, Kc=ref.Kc, KQh=ref.KQ + KQa, L=L, R=R,
                       Omega=built.Omega, mu_bar=mu / rbar, A_M=ref.A_M, V=built.voltage)


def with_mu(model: PeriodicRAS, mu_bar: float) -> PeriodicRAS:
    return replace(model, mu_bar=mu_bar)


#: the sweep methods of :func:`forward_flight_sweep`: harmonic balance, time integration, both
SWEEP_METHODS = ("hb", "ode", "both")


@dataclass(frozen=True)
class ForwardFlightSweep:
    """A peak-to-peak flap deflection sweep in forward flight (Sec. 7.2.2): the excitation
    frequencies (Hz), the curve of each method (deg), the periodic model, the tuned frequency
    (rad/s), the Floquet frequency (Hz; None at a parametric resonance) and the seconds each
    method took."""

    name: str
    mu: float
    model: PeriodicRAS
    omega_ref: float
    f_hz: np.ndarray
    curves: dict[str, np.ndarray]
    seconds: dict[str, float]
    floquet_frequency_hz: float | None

    def summary(self) -> dict[str, Any]:
        """The report of ``activerotor ras forward-flight`` (frequencies in Hz, deflections in
        deg): the resonances (constant-coefficient averaged, Floquet, instantaneous range over a
        revolution, Fig. 7.12) and the peak-to-peak curves, their maximum and the value at the
        tuned frequency."""
        m, f = self.model, self.f_hz
        res: dict[str, Any] = {"name": self.name, "mu": self.mu, "mu_bar": m.mu_bar,
                               "network": m.has_network, "n_freq": int(f.size)}
        res.update({f"time_{k}_s": v for k, v in self.seconds.items()})
        if len(self.curves) == 2:
            a, b = self.curves["harmonic balance"], self.curves["time integration"]
            res["max_rel_diff_hb_vs_ode"] = float(np.max(np.abs(a - b) / np.abs(a)))
        main = next(iter(self.curves.values()))
        i = int(np.argmax(main))
        w = m.instantaneous_frequency(np.linspace(0, 2 * math.pi, 721))
        f_tuned = self.omega_ref / (2 * math.pi)
        res.update({
            "f_Hz": f, "p2p_deg": dict(self.curves),
            "max_p2p_deg": float(main[i]), "f_at_max_Hz": float(f[i]),
            "p2p_at_tuned_deg": float(np.interp(f_tuned, f, main)), "f_tuned_Hz": f_tuned,
            "averaged_frequency_Hz": m.averaged_frequency() / (2 * math.pi),
            "instantaneous_frequency_range_Hz": [float(w.min() / (2 * math.pi)),
                                                 float(w.max() / (2 * math.pi))],
            "floquet_frequency_Hz": self.floquet_frequency_hz})
        return res

    def tuned_time_history(self, harmonics: int, revolutions: int = 4,
                           n: int = 1441) -> tuple[np.ndarray, np.ndarray]:
        """Azimuth (deg) and flap deflection (deg) over ``revolutions`` at the tuned excitation
        frequency, by harmonic balance with ``harmonics`` (the steady periodic response)."""
        m = self.model
        t = np.linspace(0, revolutions * 2 * math.pi / m.Omega, n)
        q = m.hb_signal(self.omega_ref, t, harmonics) * m.A_M * DEG
        return np.degrees(m.Omega * t), q


def forward_flight_sweep(case: "ActuatorCase", mu: float, method: str = "hb",
                         n_freq: int | None = None, network: bool = True) -> ForwardFlightSweep:
    """Peak-to-peak flap deflection against excitation frequency at advance ratio ``mu`` of an
    actuator case with a ``forward_flight`` section (its band, harmonics, window and flap
    aerodynamics; ``n_freq`` frequencies, default the section's): ``method`` "hb" (harmonic
    balance), "ode" (time integration) or "both"; ``network``: with the case's R-L network
    when it has one (Eqs. 7.18-7.43)."""
    from .cases import build_actuator
    if method not in SWEEP_METHODS:
        raise InputError("method", method, " | ".join(SWEEP_METHODS))
    ff = case.forward_flight
    if ff is None:
        raise InputError("forward_flight", "missing", "a forward_flight: section")
    built = build_actuator(case)
    model = periodic_from_built(built, mu, cmode=ff.cmode,
                                network=network and built.reference.has_network)
    f = np.linspace(ff.f_min_hz, ff.f_max_hz, ff.n_freq if n_freq is None else n_freq)
    curves: dict[str, np.ndarray] = {}
    seconds: dict[str, float] = {}
    t = None
    for key, label in (("hb", "harmonic balance"), ("ode", "time integration")):
        if method in (key, "both"):
            t0 = time.perf_counter()
            curves[label], t = p2p_sweep(model, f, key, K=ff.harmonics,
                                         n_rev_window=ff.n_rev_window, t=t)
            seconds[key] = time.perf_counter() - t0
    try:
        floquet: float | None = model.floquet_frequency() / (2 * math.pi)
    except ConvergenceError:   # parametric resonance: no averaged frequency, reported as None
        floquet = None
    return ForwardFlightSweep(case.name, mu, model, built.omega_ref, f, curves, seconds, floquet)
