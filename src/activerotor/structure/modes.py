"""Coupled rotating natural frequencies and mode shapes; fan-plot data (thesis Sec. 2.5.1, 6.1).

The undamped eigenproblem  K x = omega^2 M x  of the constrained blade (structural + centrifugal
stiffness, no aerodynamics, no Coriolis -- as the thesis's modal reduction 2.238-2.244) is solved
at a given collective pitch theta_75 (the twist and pitch enter through the rotated section
stiffness and the propeller moment).  Each mode is classified by the fraction of its kinetic
energy (diagonal blocks of M: lag, flap, torsion, axial) and numbered within its kind.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from activerotor.case import Case
from activerotor.errors import InputError
from activerotor.structure.blade import BladeModel

KINDS = ("flap", "lag", "torsion", "axial")


@dataclass(frozen=True)
class Mode:
    index: int
    kind: str
    order: int
    frequency_per_rev: float
    energy_fraction: dict[str, float]
    vector: np.ndarray          # reduced-DOF eigenvector, mass-normalized
    shape: dict[str, np.ndarray]  # v, w, phi (and u) on ModesResult.x, max |component| = 1

    def as_dict(self) -> dict:
        ef = {k: round(float(self.energy_fraction[k]), 6) for k in ("flap", "lag", "torsion")}
        if self.energy_fraction.get("axial", 0.0) > 0.0:
            ef["axial"] = round(float(self.energy_fraction["axial"]), 6)
        return {"index": self.index, "kind": self.kind, "order": self.order,
                "frequency_per_rev": float(self.frequency_per_rev), "energy_fraction": ef}


@dataclass(frozen=True)
class ModesResult:
    case: str
    pitch_deg: float
    speed_ratio: float
    modes: list[Mode]
    nodes: np.ndarray
    x: np.ndarray               # stations of the mode shapes (r/R)
    model: BladeModel

    def as_dict(self) -> dict:
        return {"case": self.case, "pitch_deg": float(self.pitch_deg),
                "modes": [m.as_dict() for m in self.modes]}

    def frequency(self, kind: str, order: int) -> float:
        for m in self.modes:
            if m.kind == kind and m.order == order:
                return m.frequency_per_rev
        raise KeyError(f"no {kind} mode {order}")

    def basis(self, flap: int = 4, lag: int = 3, torsion: int = 2,
              axial: int = 0) -> list[Mode]:
        """The lowest ``flap`` flap modes, ``lag`` lag modes ... (the thesis's 4F + 3L + 2T)."""
        want = {"flap": flap, "lag": lag, "torsion": torsion, "axial": axial}
        chosen = [m for m in self.modes if m.order <= want[m.kind]]
        for kind, n in want.items():
            have = sum(1 for m in chosen if m.kind == kind)
            if have < n:
                raise InputError(f"analysis.modes.{kind}", n,
                                 f"at most {have} {kind} modes among the {len(self.modes)} "
                                 "computed (increase blade.elements)")
        return sorted(chosen, key=lambda m: m.frequency_per_rev)


def generalized_eigh(K: np.ndarray, M: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenpairs of K x = lambda M x (K symmetric, M symmetric positive definite), ascending,
    with x^T M x = 1: the Cholesky reduction of LAPACK's sygv (M = L L^T, eigh of
    L^-1 K L^-T, x = L^-T y) in numpy, so that the modes need no scipy import."""
    L = np.linalg.cholesky(M)
    Li = np.linalg.inv(L)
    A = Li @ K @ Li.T
    evals, y = np.linalg.eigh(0.5 * (A + A.T))
    return evals, Li.T @ y


def solve_modes(model: BladeModel, theta_75: float = 0.0, speed_ratio: float = 1.0,
                n_modes: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues omega^2 (in units of Omega_ref^2) and mass-normalized eigenvectors."""
    mats = model.matrices(theta_75)
    K = mats.stiffness(speed_ratio)
    M = mats.M
    K = 0.5 * (K + K.T)
    evals, evecs = generalized_eigh(K, M)
    if n_modes is not None:
        evals, evecs = evals[:n_modes], evecs[:, :n_modes]
    return evals, evecs


def energy_fractions(model: BladeModel, vectors: np.ndarray,
                     theta_75: float = 0.0) -> dict[str, np.ndarray]:
    """Kinetic-energy fractions x_k^T M_kk x_k / sum_k (...) of reduced eigenvectors (columns)
    in the lag, flap, torsion and axial DOFs (diagonal blocks of the full mass matrix)."""
    M = model.full_matrices(theta_75)["M"]
    Q = model.expand(np.atleast_2d(vectors.T).T, theta_75)
    energy = {}
    for kind, idx in model.field_dof_groups().items():
        Qi = Q[idx]
        energy[kind] = (np.einsum("im,ij,jm->m", Qi, M[np.ix_(idx, idx)], Qi) if idx.size
                        else np.zeros(Q.shape[1]))
    total = sum(energy.values())
    total = np.where(total > 0, total, 1.0)
    return {k: energy.get(k, np.zeros(Q.shape[1])) / total for k in KINDS}


def first_frequency(model: BladeModel, kind: str, theta_75: float = 0.0) -> float:
    """Frequency (/rev) of the lowest mode of ``kind`` (by kinetic-energy fraction), without
    the mode shapes of :func:`modes_of_model`."""
    evals, evecs = solve_modes(model, theta_75)
    fractions = energy_fractions(model, evecs, theta_75)
    for i in range(evecs.shape[1]):
        if max(KINDS, key=lambda k: fractions[k][i]) == kind:
            return float(np.sqrt(max(evals[i], 0.0)))
    raise InputError("kind", kind, "a mode kind the blade has: " + ", ".join(KINDS))


def modes_of_model(model: BladeModel, theta_75: float = 0.0, speed_ratio: float = 1.0,
                   n_modes: int | None = None, name: str = "blade",
                   pitch_deg: float | None = None) -> ModesResult:
    """Modes of a :class:`BladeModel` at collective ``theta_75`` (rad), frequencies in /rev of
    the actual rotor speed Omega = speed_ratio * Omega_ref."""
    if speed_ratio <= 0:
        raise InputError("speed_ratio", speed_ratio, "a rotor speed ratio > 0")
    evals, evecs = solve_modes(model, theta_75, speed_ratio, n_modes)
    if np.any(evals < -1e-8 * max(1.0, float(np.abs(evals).max()))):
        k = int(np.argmin(evals))
        raise InputError("pitch_deg", math.degrees(theta_75),
                         f"a state with a stable blade (mode {k + 1} has omega^2 = "
                         f"{evals[k]:.3e} < 0: divergence)")
    freqs = np.sqrt(np.clip(evals, 0.0, None)) / speed_ratio
    fractions = energy_fractions(model, evecs, theta_75)
    xs = np.linspace(model.nodes[0], 1.0, 8 * model.n_elements + 1)
    F = model.fields_at(model.expand(evecs, theta_75), xs)      # (nx, 11, n_modes)
    counts = {k: 0 for k in KINDS}
    out: list[Mode] = []
    for i in range(evecs.shape[1]):
        frac = {k: float(fractions[k][i]) for k in KINDS}
        kind = max(KINDS, key=lambda k: frac[k])
        counts[kind] += 1
        nodal = {"v": F[:, 0, i], "w": F[:, 3, i], "phi": F[:, 6, i]}
        if model.axial != "rigid":
            nodal["u"] = F[:, 9, i]
        scale = max(float(np.max(np.abs(a))) for a in nodal.values()) or 1.0
        # sign convention for plots: the dominant component is positive at its largest value
        dom = nodal[{"flap": "w", "lag": "v", "torsion": "phi", "axial": "u"}[kind]]
        sign = 1.0 if dom[np.argmax(np.abs(dom))] >= 0 else -1.0
        shape = {k: sign * a / scale for k, a in nodal.items()}
        out.append(Mode(index=i + 1, kind=kind, order=counts[kind],
                        frequency_per_rev=float(freqs[i]), energy_fraction=frac,
                        vector=sign * evecs[:, i], shape=shape))
    pitch = math.degrees(theta_75) if pitch_deg is None else float(pitch_deg)
    return ModesResult(case=name, pitch_deg=pitch, speed_ratio=speed_ratio,
                       modes=out, nodes=model.nodes.copy(), x=xs, model=model)


def modes(case: Case, pitch_deg: float | None = None, elements: int | None = None,
          speed_ratio: float = 1.0, n_modes: int | None = None) -> ModesResult:
    """Coupled rotating modes of the blade of ``case`` at collective ``pitch_deg`` (theta_75;
    default 0), sorted by frequency.  Frequencies are in /rev (nondimensional)."""
    if not isinstance(case, Case):
        raise InputError("case", type(case).__name__, "an activerotor Case (load_case(path))")
    pitch = 0.0 if pitch_deg is None else float(pitch_deg)
    if not math.isfinite(pitch) or abs(pitch) > 60.0:
        raise InputError("pitch_deg", pitch_deg, "a collective pitch between -60 and 60 deg")
    model = BladeModel.from_case(case, n_elements=elements)
    return modes_of_model(model, math.radians(pitch), speed_ratio, n_modes, name=case.name,
                          pitch_deg=pitch)


@dataclass(frozen=True)
class FanPlotData:
    speed_ratio: np.ndarray        # Omega / Omega_ref
    frequency: np.ndarray          # (n_speed, n_modes) in units of Omega_ref (/rev nominal)
    kinds: list[list[str]]         # kind of each mode at each speed
    pitch_deg: float


def fan_plot_data(case: Case, speed_ratios: np.ndarray | None = None,
                  pitch_deg: float | None = None, n_modes: int = 9,
                  elements: int | None = None) -> FanPlotData:
    """Natural frequencies over rotor speed (fan plot).  Frequencies in units of the nominal
    rotor speed; the structural stiffness is fixed in physical units, so K = K_s + s^2 K_rot with
    s = Omega/Omega_ref."""
    s = np.linspace(0.0, 1.2, 25) if speed_ratios is None else np.asarray(speed_ratios, float)
    if np.any(s < 0):
        raise InputError("speed_ratios", s.min(), "rotor speed ratios >= 0")
    theta = math.radians(0.0 if pitch_deg is None else pitch_deg)
    model = BladeModel.from_case(case, n_elements=elements)
    freq = np.zeros((s.size, n_modes))
    kinds: list[list[str]] = []
    for i, si in enumerate(s):
        ev, vecs = solve_modes(model, theta, si, n_modes)
        freq[i] = np.sqrt(np.clip(ev, 0.0, None))
        frac = energy_fractions(model, vecs, theta)
        kinds.append([max(KINDS, key=lambda k: frac[k][j]) for j in range(vecs.shape[1])])
    return FanPlotData(speed_ratio=s, frequency=freq, kinds=kinds, pitch_deg=math.degrees(theta))
