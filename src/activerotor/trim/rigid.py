"""Rigid-blade flapping, blade-element rotor loads and rigid-blade trims (Kim 2005, Sec. 2.5.2: "a
rigid-blade trim based on blade flap dynamics" is the initial guess of the coupled trim of Eqs. 2.270-2.275).

Model (all nondimensional, Table 2.1; blade mass uniform m = m0):
* rigid blade hinged at r = e with an optional flap spring k_beta = K_beta/(m0 Omega^2 R^3); flap
  frequency nu_beta^2 = 1 + 3e/(2(1-e)) + 3 k_beta/(1-e)^3 (uniform mass); no precone, no lag, no
  pitch-flap coupling;
* pitch theta = theta_75 + (r - 0.75) theta_tw + theta_1c cos psi + theta_1s sin psi (Eq. 2.7);
* linear small-angle blade-element aerodynamics (Johnson, Helicopter Theory, Ch. 5): U_T = r + mu sin psi,
  U_P = lambda(r, psi) + (r - e) beta' + mu beta cos psi, U_R = mu cos psi,
  F_z = (gamma/6)(theta U_T^2 - U_P U_T)  (normal to the flapped blade),
  F_y = -(gamma/6)(theta U_P U_T - U_P^2) - (gamma/6a) c_d0 U_T |U_T|  (in-plane, + toward the LE),
  F_r = -(gamma/6a) c_d0 |U_T| U_R  (radial), lift from max(e, root_cutout) to the tip, no tip loss;
  (|U_T| keeps the profile drag opposing the wind in reverse flow; the lift terms are the classical ones);
* flap equation about the hinge, (1-e)^3 (beta'' + nu^2 beta) = 3 int (r-e) F_z dr, solved by harmonic
  balance with ``n_harmonics`` harmonics (1: the classical first-harmonic solution);
* hub loads by force summation of aerodynamic and exact rigid-body inertial (d'Alembert) loads through
  the hinge, moments = e x (hinge force) + hinge-spring moment (+ transmitted lag/feathering moments),
  summed over blades by :func:`activerotor.response.hub.hub_loads`.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from activerotor.errors import ConvergenceError, InputError
from activerotor.limits import CT_SIGMA_MAX, TRIM_STEP_DEG_MAX, check_advance_ratio
from activerotor.inflow.base import FlightCondition, InflowField, InflowModel, get_inflow_model
from activerotor.response.harmonics import fourier_coefficients, uniform_azimuth
from activerotor.response.hub import HubLoads, blade_to_hub_frame, hub_loads
from activerotor.trim.vehicle import RotorLoads, VehicleModel, equilibrium_residuals

__all__ = ["RigidRotor", "flap_frequency_squared", "classical_flapping", "hover_collective",
           "FlapSolution", "solve_flapping", "rigid_rotor_loads", "RigidTrimResult",
           "rigid_propulsive_trim", "rigid_wind_tunnel_trim", "check_mu"]

def check_mu(mu: float) -> float:
    """Advance ratio must lie in [0, MU_MAX] (attached-flow, linear-lift model)."""
    return check_advance_ratio(mu, "mu")


def flap_frequency_squared(e: float, k_beta: float = 0.0) -> float:
    """nu_beta^2 = 1 + 3e/(2(1-e)) + 3 k_beta/(1-e)^3 of a uniform rigid blade hinged at e (per rev^2)."""
    if not 0.0 <= e < 0.5:
        raise InputError("e", e, "0 <= e < 0.5 (hinge offset / R)")
    if k_beta < 0:
        raise InputError("k_beta", k_beta, ">= 0")
    return 1.0 + 1.5 * e / (1.0 - e) + 3.0 * k_beta / (1.0 - e) ** 3


@dataclass(frozen=True)
class RigidRotor:
    """Rigid flapping rotor: blades, solidity, Lock number, lift slope a (1/rad), profile drag, linear twist
    theta_tw (rad per unit r/R), hinge offset e, root cutout (r/R), hinge spring k_beta."""

    n_blades: int = 4
    sigma: float = 0.1
    gamma: float = 6.34
    a: float = 5.73
    cd0: float = 0.01
    theta_tw: float = 0.0
    e: float = 0.0
    root_cutout: float = 0.0
    k_beta: float = 0.0

    def __post_init__(self) -> None:
        if int(self.n_blades) != self.n_blades or self.n_blades < 1:
            raise InputError("n_blades", self.n_blades, "integer >= 1")
        for name in ("sigma", "gamma", "a"):
            if not getattr(self, name) > 0:
                raise InputError(name, getattr(self, name), "> 0")
        if self.cd0 < 0:
            raise InputError("cd0", self.cd0, ">= 0")
        if not 0.0 <= self.root_cutout < 0.9:
            raise InputError("root_cutout", self.root_cutout, "0 <= root_cutout < 0.9")
        flap_frequency_squared(self.e, self.k_beta)

    @property
    def nu2(self) -> float:
        return flap_frequency_squared(self.e, self.k_beta)

    @property
    def x_aero(self) -> float:
        return max(self.e, self.root_cutout)


def classical_flapping(theta_75: float, theta_tw: float, theta_1c: float, theta_1s: float, mu: float,
                       lam: float, gamma: float) -> tuple[float, float, float]:
    """Closed-form first-harmonic flapping (beta_0, beta_1c, beta_1s), central hinge, nu = 1, no cutout,
    uniform inflow lam (shaft axes), linear twist (Johnson, Helicopter Theory, Sec. 5.x form; re-derived by
    harmonic balance of beta'' + beta = (gamma/2) int_0^1 r (theta U_T^2 - U_P U_T) dr):

        beta_0 = gamma [theta_0 (1 + mu^2)/8 + theta_tw (1/10 + mu^2/12) + mu theta_1s/6 - lam/6]
        beta_1c = -theta_1s - (8 mu/3)[theta_0 + (3/4) theta_tw - (3/4) lam + (3/4) mu theta_1s] / (1 - mu^2/2)
        beta_1s = theta_1c - (4 mu/3) beta_0 / (1 + mu^2/2)

    with theta_0 = theta_75 - 0.75 theta_tw the root pitch.  Sign convention: beta_1c > 0 tilts the tip-path
    plane forward (blade up over the tail), beta_1s > 0 tilts it to port (advancing side up).
    """
    th0 = theta_75 - 0.75 * theta_tw
    b0 = gamma * (th0 * (1 + mu**2) / 8 + theta_tw * (0.1 + mu**2 / 12) + mu * theta_1s / 6 - lam / 6)
    b1c = -theta_1s - (8 * mu / 3) * (th0 + 0.75 * theta_tw - 0.75 * lam + 0.75 * mu * theta_1s) / (1 - mu**2 / 2)
    b1s = theta_1c - (4 * mu / 3) * b0 / (1 + mu**2 / 2)
    return b0, b1c, b1s


def hover_collective(CT: float, sigma: float, a: float, theta_tw: float = 0.0,
                     root_cutout: float = 0.0) -> float:
    """Hover theta_75 from blade-element/momentum theory with uniform inflow lam = sqrt(C_T/2) and lift from
    x_c to 1 (no tip loss): C_T/sigma = (a/2)[theta_0 (1 - x_c^3)/3 + theta_tw (1 - x_c^4)/4 - lam (1 - x_c^2)/2],
    theta_0 = theta_75 - 0.75 theta_tw.  For x_c = 0: theta_75 = 6 C_T/(sigma a) + (3/2) sqrt(C_T/2)."""
    if not CT > 0:
        raise InputError("CT", CT, "> 0")
    xc = root_cutout
    lam = math.sqrt(CT / 2.0)
    th0 = (2 * CT / (sigma * a) - theta_tw * (1 - xc**4) / 4 + lam * (1 - xc**2) / 2) / ((1 - xc**3) / 3)
    return th0 + 0.75 * theta_tw


@dataclass(frozen=True)
class FlapSolution:
    """Flapping harmonics: beta(psi) = beta_0 + sum_n beta_c[n-1] cos n psi + beta_s[n-1] sin n psi (rad)."""

    beta_0: float
    beta_c: NDArray
    beta_s: NDArray

    @property
    def beta_1c(self) -> float:
        return float(self.beta_c[0])

    @property
    def beta_1s(self) -> float:
        return float(self.beta_s[0])

    def evaluate(self, psi: NDArray) -> tuple[NDArray, NDArray, NDArray]:
        """beta, beta', beta'' at psi."""
        n = np.arange(1, self.beta_c.size + 1)
        c, s = np.cos(np.multiply.outer(psi, n)), np.sin(np.multiply.outer(psi, n))
        b = self.beta_0 + c @ self.beta_c + s @ self.beta_s
        bd = (-s * n) @ self.beta_c + (c * n) @ self.beta_s
        bdd = (-c * n**2) @ self.beta_c + (-s * n**2) @ self.beta_s
        return b, bd, bdd


@functools.lru_cache(maxsize=32)
def _gauss_legendre(n: int) -> tuple[NDArray, NDArray]:
    """Gauss-Legendre nodes and weights on [-1, 1] (cached; read-only arrays)."""
    g, w = np.polynomial.legendre.leggauss(n)
    g.flags.writeable = False
    w.flags.writeable = False
    return g, w


@functools.lru_cache(maxsize=64)
def _grid_of(x0: float, n_psi: int, n_r: int) -> tuple[NDArray, NDArray, NDArray]:
    psi = uniform_azimuth(n_psi)
    g, w = _gauss_legendre(n_r)
    r = x0 + (g + 1) * (1 - x0) / 2
    wr = w * (1 - x0) / 2
    for a in (psi, r, wr):
        a.flags.writeable = False
    return psi, r, wr


def _grid(rotor: RigidRotor, n_psi: int, n_r: int) -> tuple[NDArray, NDArray, NDArray]:
    """Azimuth grid, Gauss radial stations over the lifting span and their weights (cached, read-only)."""
    return _grid_of(float(rotor.x_aero), int(n_psi), int(n_r))


@functools.lru_cache(maxsize=32)
def _flap_basis(n_psi: int, nh: int) -> tuple[NDArray, NDArray, NDArray]:
    """Columns [1, cos n psi, sin n psi] (n = 1..nh) and their first and second psi-derivatives."""
    psi = uniform_azimuth(n_psi)
    n = np.arange(1, nh + 1)
    c, s = np.cos(np.multiply.outer(psi, n)), np.sin(np.multiply.outer(psi, n))
    one, zero = np.ones((n_psi, 1)), np.zeros((n_psi, 1))
    phi = np.hstack([one, c, s])
    dphi = np.hstack([zero, -s * n, c * n])
    ddphi = np.hstack([zero, -c * n**2, -s * n**2])
    for a in (phi, dphi, ddphi):
        a.flags.writeable = False
    return phi, dphi, ddphi


def _section_forces(rotor: RigidRotor, th75: float, th1c: float, th1s: float, mu: float,
                    inflow: InflowField, beta: NDArray, beta_d: NDArray, psi: NDArray, r: NDArray):
    P, Rr = psi[:, None], r[None, :]
    theta = th75 + (Rr - 0.75) * rotor.theta_tw + th1c * np.cos(P) + th1s * np.sin(P)
    UT = Rr + mu * np.sin(P)
    UP = inflow(Rr, P) + (Rr - rotor.e) * beta_d[:, None] + mu * beta[:, None] * np.cos(P)
    g6 = rotor.gamma / 6.0
    Fz = g6 * (theta * UT**2 - UP * UT)
    Fy = -g6 * (theta * UP * UT - UP**2) - g6 / rotor.a * rotor.cd0 * UT * np.abs(UT)
    Fr = -g6 / rotor.a * rotor.cd0 * np.abs(UT) * mu * np.cos(P)
    return Fr, Fy, Fz


def solve_flapping(rotor: RigidRotor, theta_75: float, theta_1c: float, theta_1s: float, mu: float,
                   inflow: InflowField, n_harmonics: int = 1, n_psi: int = 64, n_r: int = 12) -> FlapSolution:
    """Harmonic balance of the rigid flap equation (1-e)^3 (beta'' + nu^2 beta) = 3 int (r-e) F_z dr.

    The equation is linear in beta (small-angle aerodynamics), so the balance is one exact linear solve of
    size 2 n_harmonics + 1; quadrature is exact for uniform/linear inflow (Gauss in r, uniform in psi).
    """
    check_mu(mu)
    if int(n_harmonics) != n_harmonics or not 1 <= n_harmonics < n_psi // 4:
        raise InputError("n_harmonics", n_harmonics, f"integer in [1, {n_psi // 4 - 1}]")
    psi, r, w = _grid(rotor, n_psi, n_r)
    nh = int(n_harmonics)
    # E(psi) = E_0(psi) + M(psi) coef: F_z is affine in (beta, beta'), so the balance matrix is built in
    # closed form (U_P = lambda + (r-e) beta' + mu beta cos psi, U_T = r + mu sin psi)
    zero = np.zeros(psi.size)
    _, _, Fz0 = _section_forces(rotor, theta_75, theta_1c, theta_1s, mu, inflow, zero, zero, psi, r)
    E0 = -3.0 * (Fz0 * (r - rotor.e)) @ w
    phi, dphi, ddphi = _flap_basis(psi.size, nh)
    re = r - rotor.e
    sinp, cosp = np.sin(psi), np.cos(psi)
    S1 = float(re @ w) * mu * sinp + float((re * r) @ w)            # int (r-e) U_T dr
    S2 = float((re**2) @ w) * mu * sinp + float((re**2 * r) @ w)    # int (r-e)^2 U_T dr
    g3 = 3.0 * rotor.gamma / 6.0
    M = (1 - rotor.e) ** 3 * (ddphi + rotor.nu2 * phi) \
        + g3 * (S2[:, None] * dphi + (mu * cosp * S1)[:, None] * phi)
    a0, b0 = fourier_coefficients(E0, nh)
    aM, bM = fourier_coefficients(M, nh)
    r0 = np.concatenate([a0, b0[1:]])
    A = np.vstack([aM, bM[1:]])
    coef = np.linalg.solve(A, -r0)
    check = A @ coef + r0
    if not np.all(np.isfinite(coef)) or np.max(np.abs(check)) > 1e-9 * max(1.0, np.max(np.abs(r0))):
        raise ConvergenceError("rigid flap harmonic balance", [float(np.max(np.abs(r0))),
                                                                float(np.max(np.abs(check)))], 1e-9)
    return FlapSolution(float(coef[0]), coef[1:nh + 1].copy(), coef[nh + 1:].copy())


def _flap_residual(rotor: RigidRotor, theta_75: float, theta_1c: float, theta_1s: float, mu: float,
                   inflow: InflowField, flap: FlapSolution, n_psi: int = 64, n_r: int = 12) -> NDArray:
    """Harmonic-balance residual [a_0..a_nh, b_1..b_nh] of the flap equation at ``flap``, evaluated
    directly from the section forces (independent of the closed-form matrix of solve_flapping)."""
    psi, r, w = _grid(rotor, n_psi, n_r)
    b, bd, bdd = flap.evaluate(psi)
    _, _, Fz = _section_forces(rotor, theta_75, theta_1c, theta_1s, mu, inflow, b, bd, psi, r)
    E = (1 - rotor.e) ** 3 * (bdd + rotor.nu2 * b) - 3.0 * (Fz * (r - rotor.e)) @ w
    a_, b_ = fourier_coefficients(E, flap.beta_c.size)
    return np.concatenate([a_, b_[1:]])


def _root_loads(rotor: RigidRotor, theta_75: float, theta_1c: float, theta_1s: float, mu: float,
                inflow: InflowField, flap: FlapSolution, n_psi: int, n_r: int) -> NDArray:
    """Blade root loads (n_psi, 6) [Fx, Fy, Fz, Mx, My, Mz] of blade 1 by force summation."""
    psi, r, w = _grid(rotor, n_psi, n_r)
    e = rotor.e
    b, bd, bdd = flap.evaluate(psi)
    Fr, Fy, Fz = _section_forces(rotor, theta_75, theta_1c, theta_1s, mu, inflow, b, bd, psi, r)
    cb, sb = np.cos(b)[:, None], np.sin(b)[:, None]
    aero = np.stack([(Fr * cb - Fz * sb) @ w, Fy @ w, (Fr * sb + Fz * cb) @ w], axis=1)
    # inertial loads -m a on the rigid blade, s = r - e in [0, 1 - e], m = 1 (exact: polynomial in s)
    L = 1.0 - e
    S1 = L**2 / 2
    c0, s0 = np.cos(b), np.sin(b)
    inert = np.stack([e * L + S1 * c0 + S1 * (c0 * bd**2 + s0 * bdd),
                      2.0 * S1 * s0 * bd,
                      -S1 * (c0 * bdd - s0 * bd**2)], axis=1)
    F = aero + inert
    # transmitted moments: about the lag axis (torque) and the feathering axis in full, flap axis via spring
    Rr = r[None, :]
    rx = e + (Rr - e) * cb
    rz = (Rr - e) * sb
    Mz_aero = (rx * Fy) @ w
    Mx_aero = (-rz * Fy) @ w
    g8, w8 = _gauss_legendre(8)
    ss = (g8 + 1) * L / 2
    sw = w8 * L / 2
    f2_in = 2.0 * ss[None, :] * (s0 * bd)[:, None]                   # per unit s, in-plane inertia
    Mz_in = ((e + ss[None, :] * c0[:, None]) * f2_in) @ sw
    Mx_in = (-(ss[None, :] * s0[:, None]) * f2_in) @ sw
    My = -e * F[:, 2] - rotor.k_beta * b
    return np.column_stack([F, Mx_aero + Mx_in, My, Mz_aero + Mz_in])


def rigid_rotor_loads(rotor: RigidRotor, theta_75: float, theta_1c: float, theta_1s: float, mu: float,
                      inflow: InflowField, flap: FlapSolution, n_psi: int = 64,
                      n_r: int = 12) -> tuple[HubLoads, RotorLoads]:
    """Blade root loads by force summation (aero + rigid-body inertia) -> fixed-frame hub loads (Eqs.
    2.262-2.269) and the steady shaft-frame coefficients (C_H, C_Y, C_T, C_Mx, C_My, C_Q)."""
    root = _root_loads(rotor, theta_75, theta_1c, theta_1s, mu, inflow, flap, n_psi, n_r)
    h = hub_loads(root, rotor.n_blades)
    return h, RotorLoads.from_hub_steady(h.steady, rotor.n_blades, rotor.sigma, rotor.gamma, rotor.a)


def _steady_rotor_loads(rotor: RigidRotor, theta_75: float, theta_1c: float, theta_1s: float, mu: float,
                        inflow: InflowField, flap: FlapSolution, n_psi: int = 64,
                        n_r: int = 12) -> RotorLoads:
    """The steady coefficients of :func:`rigid_rotor_loads` only (the trim Newton needs nothing else).

    With n_psi a multiple of N_b the blades' samples are whole-sample shifts of blade 1's, so the steady
    hub load is N_b times the azimuth mean of blade 1's hub-frame loads (equal to hub_loads' 0/rev term
    to rounding); otherwise the full hub-load summation is used."""
    if n_psi % rotor.n_blades:
        return rigid_rotor_loads(rotor, theta_75, theta_1c, theta_1s, mu, inflow, flap, n_psi, n_r)[1]
    root = _root_loads(rotor, theta_75, theta_1c, theta_1s, mu, inflow, flap, n_psi, n_r)
    steady = rotor.n_blades * blade_to_hub_frame(root, uniform_azimuth(n_psi)).mean(axis=0)
    return RotorLoads.from_hub_steady(steady, rotor.n_blades, rotor.sigma, rotor.gamma, rotor.a)


@dataclass(frozen=True)
class RigidTrimResult:
    """Trimmed rigid-blade state: controls (rad), flapping, steady loads, inflow field, Newton history."""

    theta_75: float
    theta_1c: float
    theta_1s: float
    alpha_s: float
    phi_s: float
    theta_tr: float
    mu: float
    flap: FlapSolution
    rotor_loads: RotorLoads
    hub: HubLoads
    inflow: InflowField
    iterations: int
    history: list[float] = field(default_factory=list)

    @property
    def controls(self) -> NDArray:
        return np.array([self.theta_75, self.theta_1c, self.theta_1s, self.alpha_s, self.phi_s, self.theta_tr])

    @property
    def CT(self) -> float:
        return self.rotor_loads.CT


def _rotor_state(rotor: RigidRotor, th75: float, th1c: float, th1s: float, mu: float, alpha_s: float,
                 model: InflowModel, CT_inflow: float, n_psi: int, n_harm: int
                 ) -> tuple[FlapSolution, InflowField, RotorLoads]:
    """Flapping and steady loads with the inflow evaluated at the thrust ``CT_inflow`` (one flap solve;
    the thrust/inflow consistency is an unknown of the trim Newton, not an inner loop)."""
    field_ = model.update(FlightCondition(mu, alpha_s, max(CT_inflow, 0.0)))
    flap = solve_flapping(rotor, th75, th1c, th1s, mu, field_, n_harm, n_psi)
    return flap, field_, _steady_rotor_loads(rotor, th75, th1c, th1s, mu, field_, flap, n_psi)


MAX_STEP = math.radians(TRIM_STEP_DEG_MAX)


def _fd_jacobian(fun: Callable[[NDArray], NDArray], x: NDArray, F: NDArray, steps: list[float]) -> NDArray:
    J = np.empty((F.size, x.size))
    for j in range(x.size):
        xp = x.copy()
        xp[j] += steps[j]
        J[:, j] = (fun(xp) - F) / steps[j]
    return J


def _newton(fun: Callable[[NDArray], NDArray], x0: NDArray, tol: float, max_iter: int, what: str,
            steps: list[float], n_angles: int | None = None) -> tuple[NDArray, int, list[float]]:
    """Newton with a forward-difference Jacobian at the start, Broyden rank-one updates while the
    residual norm at least halves per iteration (a fresh FD Jacobian otherwise), a 3 deg step limit on
    the first ``n_angles`` unknowns (all by default) and backtracking on the residual norm."""
    x = np.array(x0, dtype=float)
    na = x.size if n_angles is None else n_angles
    F = fun(x)
    hist = [float(np.linalg.norm(F))]
    J = None
    for it in range(1, max_iter + 1):
        if J is None:
            J = _fd_jacobian(fun, x, F, steps)
        try:
            dx = -np.linalg.solve(J, F)
        except np.linalg.LinAlgError:
            raise ConvergenceError(what, hist, tol, detail="singular trim Jacobian") from None
        # limit the step to 3 deg per angle: a full step at high mu can leave the small-angle
        # attached-flow model (and |alpha_s| < 90 deg) before the quadratic convergence sets in
        dx *= min(1.0, MAX_STEP / max(float(np.max(np.abs(dx[:na]))), 1e-300))
        for _ in range(8):          # backtracking on the residual norm
            try:
                F_new = fun(x + dx)
            except InputError as exc:
                raise ConvergenceError(what, hist, tol, detail=f"the iterate left the model's "
                                       f"range ({exc})") from None
            if not np.all(np.isfinite(F_new)) or np.linalg.norm(F_new) < hist[-1]:
                break
            dx = 0.5 * dx
        x = x + dx
        hist.append(float(np.linalg.norm(F_new)))
        if not np.all(np.isfinite(F_new)):
            raise ConvergenceError(what, hist, tol, detail="NaN in the trim residual")
        if hist[-1] <= tol and np.max(np.abs(dx)) <= 1e-7:
            return x, it, hist
        if hist[-1] > 0.5 * hist[-2]:
            J = None                                   # poor progress: fresh FD Jacobian
        else:                                          # Broyden rank-one update
            J = J + np.outer(F_new - F - J @ dx, dx) / float(dx @ dx)
        F = F_new
    raise ConvergenceError(what, hist, tol)


def _check_weight(CT: float, sigma: float, field_name: str) -> None:
    if not (math.isfinite(CT) and 0.0 < CT / sigma <= CT_SIGMA_MAX):
        raise InputError(field_name, CT, f"0 < C_T/sigma <= {CT_SIGMA_MAX} (attached-flow linear-lift trim), "
                         f"sigma = {sigma}")


def rigid_wind_tunnel_trim(rotor: RigidRotor, CT: float, mu: float, alpha_s: float,
                           inflow: str = "uniform", n_psi: int = 64, n_harmonics: int = 1,
                           tol: float = 1e-11, max_iter: int = 30) -> RigidTrimResult:
    """Wind-tunnel trim: theta_75, theta_1c, theta_1s for target C_T (hub thrust) and beta_1c = beta_1s = 0 at
    the given shaft tilt alpha_s (rad, nose down +); phi_s and theta_tr are not trimmed (returned as 0)."""
    check_mu(mu)
    _check_weight(CT, rotor.sigma, "CT")
    model = get_inflow_model(inflow)
    # unknowns: theta_75, theta_1c, theta_1s and the thrust C_T of the inflow (consistency residual last)
    x0 = np.array([hover_collective(CT, rotor.sigma, rotor.a, rotor.theta_tw, rotor.x_aero), 0.0, 0.0, CT])

    def fun(x: NDArray) -> NDArray:
        flap, _, loads = _rotor_state(rotor, x[0], x[1], x[2], mu, alpha_s, model, x[3], n_psi, n_harmonics)
        return np.array([(loads.CT - CT) / rotor.sigma, flap.beta_1c, flap.beta_1s,
                         (x[3] - max(loads.CT, 0.0)) / rotor.sigma])

    x, it, hist = _newton(fun, x0, tol, max_iter, "rigid wind-tunnel trim", [1e-6] * 3 + [1e-7], n_angles=3)
    f = model.update(FlightCondition(mu, alpha_s, max(x[3], 0.0)))
    flap = solve_flapping(rotor, x[0], x[1], x[2], mu, f, n_harmonics, n_psi)
    hub, loads = rigid_rotor_loads(rotor, x[0], x[1], x[2], mu, f, flap, n_psi)
    return RigidTrimResult(x[0], x[1], x[2], alpha_s, 0.0, 0.0, mu, flap, loads, hub, f, it, hist)


def rigid_propulsive_trim(rotor: RigidRotor, vehicle: VehicleModel, mu: float, inflow: str = "uniform",
                          x0: NDArray | None = None, n_psi: int = 64, n_harmonics: int = 1,
                          tol: float = 1e-11, max_iter: int = 30) -> RigidTrimResult:
    """Propulsive trim of the rigid-blade rotor with the vehicle of Table 2.3 (Eqs. 2.270-2.275): solve
    (theta_75, theta_1c, theta_1s, alpha_s, phi_s, theta_tr) so that the six c.g. equilibrium residuals
    vanish; Newton with a forward-difference Jacobian (Eq. 2.275); residuals in coefficient form."""
    check_mu(mu)
    _check_weight(vehicle.CW, rotor.sigma, "vehicle.CW")
    if x0 is None:
        th75 = hover_collective(vehicle.CW, rotor.sigma, rotor.a, rotor.theta_tw, rotor.x_aero)
        D = mu**2 * vehicle.f / (2 * math.pi)
        x0 = np.array([th75, 0.0, 0.0, math.atan2(D, vehicle.CW), 0.0, 0.1])
    model = get_inflow_model(inflow)
    # unknowns: the six trim variables and the thrust C_T of the inflow (consistency residual last,
    # in the coefficient form of the equilibrium residuals)
    y0 = np.append(np.asarray(x0, dtype=float)[:6], vehicle.CW)

    seen: dict[tuple[float, ...], RotorLoads] = {}

    def fun(y: NDArray) -> NDArray:
        # phi_s and theta_tr move only the vehicle balance, not the rotor: their Jacobian
        # columns reuse the rotor state of the point they perturb (the same loads, exactly)
        key = (float(y[0]), float(y[1]), float(y[2]), float(y[3]), float(y[6]))
        loads = seen.get(key)
        if loads is None:
            _, _, loads = _rotor_state(rotor, y[0], y[1], y[2], mu, y[3], model, y[6], n_psi,
                                       n_harmonics)
            if len(seen) > 64:
                seen.clear()
            seen[key] = loads
        return np.append(equilibrium_residuals(loads, mu, y[3], y[4], y[5], vehicle),
                         y[6] - max(loads.CT, 0.0))

    y, it, hist = _newton(fun, y0, tol * vehicle.CW / 0.007, max_iter, "rigid propulsive trim",
                          [1e-6] * 6 + [1e-7], n_angles=6)
    f = model.update(FlightCondition(mu, y[3], max(y[6], 0.0)))
    flap = solve_flapping(rotor, y[0], y[1], y[2], mu, f, n_harmonics, n_psi)
    hub, loads = rigid_rotor_loads(rotor, y[0], y[1], y[2], mu, f, flap, n_psi)
    return RigidTrimResult(y[0], y[1], y[2], y[3], y[4], y[5], mu, flap, loads, hub, f, it, hist)
