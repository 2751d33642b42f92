"""Inflow-model protocol (Kim 2005, Sec. 2.4) and Glauert momentum inflow (Eqs. 2.150, 2.225).

Every inflow model sits behind :class:`InflowModel`: ``update(condition, airloads=None)`` returns an
:class:`InflowField`, a callable ``field(x, psi) -> lambda`` giving the **total** inflow ratio through the
disk (positive down through the disk, nondimensional by Omega R, including the climb/tilt part
mu tan(alpha_s)), vectorized over broadcastable arrays of x (r/R) and psi (rad).

The solver calls ``update`` once per trim/response cycle with the current :class:`FlightCondition` and,
for models that need it (``requires_airloads``), an :class:`Airloads` snapshot of the current solution.
A free wake (bound circulation Gamma(x, psi), blade geometry) or a Peters-He finite-state model
(harmonics of the blade lift / hub thrust and moments) plugs in by subclassing InflowModel and
registering a factory with :func:`register_inflow_model`; the solver is unchanged.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from activerotor._rootfind import bracketed_root
from activerotor.errors import ConvergenceError, InputError

__all__ = ["FlightCondition", "Airloads", "InflowField", "InflowModel", "FrozenInflow", "induced_power",
           "far_field_kappa", "glauert_inflow",
           "register_inflow_model", "get_inflow_model", "available_inflow_models", "check_inflow_name"]


@dataclass(frozen=True)
class FlightCondition:
    """Rotor operating state for the inflow: advance ratio mu (>= 0), shaft tilt alpha_s [rad, positive nose
    down], thrust coefficient C_T (>= 0, normalized by rho pi R^2 (Omega R)^2) and optional aerodynamic roll
    and pitch moment coefficients (C_Mx, C_My, same normalization times R; used by finite-state models)."""

    mu: float
    alpha_s: float
    CT: float
    CMx: float = 0.0
    CMy: float = 0.0

    def __post_init__(self) -> None:
        for name in ("mu", "alpha_s", "CT", "CMx", "CMy"):
            v = getattr(self, name)
            if not isinstance(v, (int, float, np.floating, np.integer)) or not math.isfinite(v):
                raise InputError(f"condition.{name}", v, "a finite real number")
        if self.mu < 0:
            raise InputError("condition.mu", self.mu, ">= 0")
        if abs(self.alpha_s) >= math.pi / 2:
            raise InputError("condition.alpha_s", self.alpha_s, "|alpha_s| < pi/2 rad")
        if self.CT < 0:
            raise InputError("condition.CT", self.CT, ">= 0 (momentum inflow for positive thrust)")


@dataclass(frozen=True)
class Airloads:
    """Snapshot of the current blade solution for airload-dependent inflow models (all optional).

    ``psi`` (n_psi,) and ``x`` (n_x,) are the grids; ``circulation`` Gamma/(Omega R^2) and ``lift`` L_w
    (nondimensional, Table 2.1) have shape (n_psi, n_x); ``geometry`` is blade geometry over the same grid
    (e.g. a (n_psi, n_x, 3) array of section positions); ``extra`` holds anything else (hub-load harmonics).
    """

    psi: NDArray | None = None
    x: NDArray | None = None
    circulation: NDArray | None = None
    lift: NDArray | None = None
    geometry: NDArray | None = None
    extra: dict[str, Any] = field(default_factory=dict)


def induced_power(airloads: Airloads, inflow: "InflowField", mu: float, alpha_s: float
                  ) -> tuple[float, float, float]:
    """(C_T, C_Pi, kappa) of a blade solution: the thrust and the induced power as sums over the
    blade's lift, C_T = N_b s mean_psi int L dx and C_Pi = N_b s mean_psi int lambda_i L dx
    (s the Table 2.1 load-to-coefficient factor, lambda_i = lambda - mu tan alpha_s the induced
    part of the inflow at the lift), and the induced-power factor kappa = C_Pi / (C_T
    lambda_ideal), lambda_ideal = C_T / (2 sqrt(mu^2 + lambda^2)) Glauert's uniform momentum
    inflow (lambda the total Glauert inflow): 1 for uniform momentum inflow, 1.1-1.3 for measured
    rotors (docs/free_wake.md Sec. 6).  Needs ``lift``, ``x_weights``, ``coefficient_scale``
    and ``n_blades``; nondimensional."""
    ex = airloads.extra
    for name in ("x_weights", "coefficient_scale", "n_blades"):
        if name not in ex:
            raise InputError(f"airloads.extra.{name}", None, "the blade solution's value")
    if airloads.lift is None or airloads.x is None or airloads.psi is None:
        raise InputError("airloads.lift", None, "the lift over (psi, x)")
    x, psi = np.asarray(airloads.x, float), np.asarray(airloads.psi, float)
    lc = mu * math.tan(alpha_s)
    lam_i = np.asarray(inflow(x[None, :], psi[:, None]), float) - lc
    scale = float(ex["n_blades"]) * float(ex["coefficient_scale"])
    w = np.asarray(ex["x_weights"], float)
    L = np.asarray(airloads.lift, float)
    CT = scale * float(np.mean(L @ w))
    CPi = scale * float(np.mean((L * lam_i) @ w))
    if CT <= 0.0:
        return CT, CPi, float("nan")
    lam = glauert_inflow(mu, alpha_s, CT)
    return CT, CPi, CPi / (CT * CT / (2.0 * math.hypot(mu, lam)))


def far_field_kappa(airloads: Airloads, n_terms: int = 40) -> float:
    """Induced-power factor of the blade solution's time-mean *lateral* lift distribution in the
    far field: the induced power of an actuator disk (N_b -> infinity) carrying the same
    time-mean loading with a planar wake (edgewise flight, lambda << mu), over Glauert's.

    Munk's stagger theorem (Munk 1921, NACA TR 121) makes the induced drag of a planar lifting system depend only on its
    lift per unit lateral width l(Y) (Y = x sin psi, R units), whatever its streamwise
    distribution; with Glauert's series l(cos theta) ~ sum A_n sin(n theta) over the span 2R the
    drag is ~ sum n A_n^2 (Glauert, *The Elements of Aerofoil and Airscrew Theory*, Ch. XI), and
    its elliptic part A_1^2 is Glauert's momentum value.  A_n is
    computed without forming l(Y): int l U_(n-1)(Y) dY = pi/2 A_n with U the Chebyshev
    polynomials of the second kind, i.e. A_n ~ mean_psi int L(x, psi) U_(n-1)(x sin psi) dx.
    Returns sum n A_n^2 / A_1^2 (1 for a laterally elliptic loading, e.g. uniform disk loading).
    It leaves out the energy of the wake's periodic part (the discrete blades' shed and trailed
    vorticity), which a rotor with N_b blades adds (docs/free_wake.md Sec. 6).  Needs ``lift``
    and ``x_weights``; nondimensional."""
    if airloads.lift is None or airloads.x is None or airloads.psi is None:
        raise InputError("airloads.lift", None, "the lift over (psi, x)")
    if "x_weights" not in airloads.extra:
        raise InputError("airloads.extra.x_weights", None, "the blade solution's value")
    if not (isinstance(n_terms, int) and n_terms >= 1):
        raise InputError("n_terms", n_terms, "an integer >= 1")
    x, psi = np.asarray(airloads.x, float), np.asarray(airloads.psi, float)
    L = np.asarray(airloads.lift, float)
    w = np.asarray(airloads.extra["x_weights"], float)
    y = np.clip(x[None, :] * np.sin(psi)[:, None], -1.0, 1.0)
    A = np.empty(n_terms)
    u_prev, u = np.zeros_like(y), np.ones_like(y)          # U_(-1), U_0
    for k in range(n_terms):
        A[k] = float(np.mean((L * u) @ w))
        u_prev, u = u, 2.0 * y * u - u_prev
    if A[0] <= 0.0:
        return float("nan")
    n = np.arange(1, n_terms + 1)
    return float(np.sum(n * A * A) / (A[0] * A[0]))


class InflowField(ABC):
    """Total inflow ratio lambda(x, psi) (positive down, /Omega R) of one converged inflow state."""

    @abstractmethod
    def __call__(self, x: ArrayLike, psi: ArrayLike) -> NDArray:
        """lambda at broadcast(x, psi); x = r/R, psi in rad."""

    @property
    @abstractmethod
    def mean(self) -> float:
        """Disk-mean total inflow (mu tan alpha_s + lambda_i for the momentum models)."""

    def dataset_variables(self) -> tuple[dict[str, Any], dict[str, Any]] | None:
        """(data_vars, coords) the model adds to a solution's xarray Dataset (a free wake: its
        geometry, strengths, miss distances), or None: nothing beyond the inflow itself."""
        return None


class InflowModel(ABC):
    """An inflow model selectable by name (``get_inflow_model``)."""

    name: str = ""
    requires_airloads: bool = False
    #: the outer inflow cycles' tolerance (deg) the model needs, or None: the caller's
    cycle_tolerance_deg: float | None = None

    @abstractmethod
    def update(self, condition: FlightCondition, airloads: Airloads | None = None) -> InflowField:
        """Inflow field for ``condition`` (and the current ``airloads`` if the model needs them)."""

    # -- staging hooks of the outer inflow cycles (an airload-dependent model's coupling loop
    # calls them after every update; the defaults suit a model without stages) --
    @property
    def cycle_converged(self) -> bool:
        """Whether the last update can be the final answer (a staged model, e.g. a free wake
        still on its coarse grid or at its loose first-cycle tolerance, says False)."""
        return True

    def observe_cycle(self, change_deg: float) -> None:
        """The outer loop's change (deg) after the last update, for a model that stages its
        cycles on it; nothing by default."""
        return None


def glauert_inflow(mu: float, alpha_s: float, CT: float, tol: float = 1e-13, max_iter: int = 50) -> float:
    """Total inflow lambda solving Glauert's lambda = mu tan(alpha_s) + C_T / (2 sqrt(mu^2 + lambda^2)).

    Eqs. 2.150 and 2.225.  Newton from the hover value, with a bracketed fallback
    (:func:`activerotor._rootfind.bracketed_root`, no scipy import on the command's path).  For
    mu tan(alpha_s) >= 0 the root is unique and lies in [mu tan a, mu tan a + sqrt(C_T/2)]; otherwise the
    bracket [mu tan a, mu tan a + C_T/(2 mu)] is used (the root with lambda_i > 0 nearest to it).
    """
    cond = FlightCondition(float(mu), float(alpha_s), float(CT))
    mu, CT = cond.mu, cond.CT
    lc = mu * math.tan(cond.alpha_s)
    if CT == 0.0:
        return lc
    if mu == 0.0 and lc == 0.0:
        return math.sqrt(CT / 2.0)

    def f(lam: float) -> float:
        return lam - lc - CT / (2.0 * math.sqrt(mu * mu + lam * lam))

    def df(lam: float) -> float:
        return 1.0 + CT * lam / (2.0 * (mu * mu + lam * lam) ** 1.5)

    lo = lc
    hi = lc + (math.sqrt(CT / 2.0) if lc >= 0 else CT / (2.0 * mu))
    lam = min(max(lc + math.sqrt(CT / 2.0), lo), hi)
    history: list[float] = []
    for _ in range(max_iter):
        r = f(lam)
        history.append(abs(r))
        if abs(r) <= tol * max(1.0, abs(lam)):
            return lam
        d = df(lam)
        new = lam - r / d if d > 0 else float("nan")
        if not (lo <= new <= hi) or not math.isfinite(new):
            break
        lam = new
    try:
        lam = bracketed_root(f, lo, hi, xtol=1e-15, rtol=4 * np.finfo(float).eps)
    except ValueError as exc:  # no sign change (cannot happen for CT > 0 with the brackets above)
        raise ConvergenceError("Glauert momentum inflow", history, tol, detail=str(exc)) from None
    except RuntimeError:
        raise ConvergenceError("Glauert momentum inflow", history, tol) from None
    return float(lam)


_REGISTRY: dict[str, Callable[..., InflowModel]] = {}


def register_inflow_model(name: str, factory: Callable[..., InflowModel]) -> None:
    """Make ``factory(**options)`` selectable as ``get_inflow_model(name)`` (e.g. "free-wake", "peters-he")."""
    _REGISTRY[name.lower()] = factory


def available_inflow_models() -> list[str]:
    """Names accepted by :func:`get_inflow_model`."""
    return sorted(_REGISTRY)


def check_inflow_name(name: str, field: str = "inflow") -> str:
    """``name`` if it is a registered inflow model; an InputError naming ``field`` (e.g.
    ``--inflow``) otherwise.  The one check of an inflow name."""
    if str(name).lower() not in _REGISTRY:
        raise InputError(field, name, "one of " + ", ".join(available_inflow_models()))
    return name


def get_inflow_model(name: str, **options: Any) -> InflowModel:
    """Inflow model by name ("uniform" | "drees" | any registered later)."""
    check_inflow_name(name)
    return _REGISTRY[str(name).lower()](**options)


class FrozenInflow(InflowModel):
    """A converged inflow field held fixed: ``update`` returns it whatever the condition.  The
    controller uses it to identify and iterate about a baseline whose inflow came from an
    airload-dependent model (a free wake), the wake then frozen at the baseline's geometry
    (control changes to the wake are left out; docs/control.md)."""

    requires_airloads = False

    def __init__(self, field: InflowField, name: str) -> None:
        self.field = field
        self.name = f"frozen {name}"

    def update(self, condition: FlightCondition, airloads: Airloads | None = None) -> InflowField:
        return self.field
