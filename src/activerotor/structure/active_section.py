"""Thin-walled active composite cross-sections (ATR paper Sec. 2.1, Eqs. 1-2, after Cesnik &
Shin 2001, "On the modeling of integrally actuated helicopter blades", IJSS 38).

A closed section of one or more cells is a set of straight walls (the wall mid-lines) between
points ``(y, z)`` (m; y chordwise, positive toward the leading edge, z normal, up; x1 along the
span toward the tip, so that (x1, y, z) is right-handed).  Each wall is a laminate of plies;
a ply's fibre direction is cos(theta) e1 + sin(theta) s, s the unit tangent of the wall from its
first to its second point.  Plies of an active material (active fibre composite with
interdigitated electrodes) carry the free strain eps_1 = d11 V / p along the fibre and
eps_2 = d12 V / p across it, V the applied voltage and p the electrode spacing.

Theory (the asymptotic thin-walled closed-section result that Cesnik & Shin extend to two cells
with actuation; Berdichevsky, Armanios & Badir 1992 for one passive cell):

* the hoop stress resultant vanishes, N22 = 0, which leaves per wall
  N11 = A11 eps + A16 gam - N1a V,  N12 = A16 eps + A66 gam - N6a V
  with the reduced membrane stiffnesses A_ij = A_ij - A_i2 A_2j / A22 and actuation resultants
  (laminate N^a = sum_k Qbar_k eps^a_k t_k, reduced the same way);
* the axial strain is eps(s) = gamma11 - z kappa_f - y kappa_l (the paper's Eq. 1 with
  kappa_f = u3'' = w'', kappa_l = u2'' = v'': the blade model's curvatures, structure/section.py);
* the shear flow N12 is constant along each wall, the sum of the cell circulations q_c; each
  cell's warping is single valued, int_cell gam ds = 2 A_c kappa_1.

That gives Eq. 2 in the strains [gamma11, kappa1, kappa_f, kappa_l] of the blade model,

    [F1, M1, M_f, M_l] = K [gamma11, kappa1, kappa_f, kappa_l] - F_a V,

(the paper's kappa_2 = -kappa_f, kappa_3 = kappa_l), with M_f = -int N11 z ds conjugate to w''
and M_l = -int N11 y ds to v''.  All integrals are exact for straight walls with uniform
laminates; curved walls are polygons.  The shear centre is the classical one: the line of
action of a transverse shear force (from the N11 gradient of a bending-moment gradient) that
leaves the cells untwisted.  Units SI throughout (N, N m, N m^2, m, kg/m).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from activerotor.case import ThinWalledSectionSpec
from activerotor.errors import InputError

__all__ = ["Material", "Ply", "Wall", "ThinWalledSection", "SectionProperties",
           "laminate_membrane", "analyze", "section_from_spec"]


@dataclass(frozen=True)
class Material:
    """Orthotropic ply material (Pa, kg/m^3); active if ``d11`` or ``d12`` (m/V) is non-zero,
    with the field V / ``electrode_spacing`` (m) along the fibre (interdigitated electrodes)."""

    E1: float
    E2: float
    G12: float
    nu12: float
    density: float = 0.0
    d11: float = 0.0
    d12: float = 0.0
    electrode_spacing: float = 1.0

    def reduced_stiffness(self) -> NDArray:
        """Plane-stress stiffness Q (3x3) in ply axes, [s1, s2, t12] vs [e1, e2, g12]."""
        nu21 = self.nu12 * self.E2 / self.E1
        den = 1.0 - self.nu12 * nu21
        return np.array([[self.E1 / den, self.nu12 * self.E2 / den, 0.0],
                         [self.nu12 * self.E2 / den, self.E2 / den, 0.0],
                         [0.0, 0.0, self.G12]])


@dataclass(frozen=True)
class Ply:
    material: Material
    thickness: float
    angle_deg: float = 0.0


@dataclass(frozen=True)
class Wall:
    """A straight wall from point ``a`` to point ``b`` (indices into the section's points)."""

    a: int
    b: int
    plies: tuple[Ply, ...]


@dataclass(frozen=True)
class ThinWalledSection:
    """Closed thin-walled section: ``points`` (n, 2) wall mid-line points (y, z) in m; ``cells``
    as counter-clockwise point loops (y right, z up); ``walls`` the laminate of every cell edge
    (each edge once, in either direction); ``masses`` non-structural (y, z, kg/m)."""

    points: tuple[tuple[float, float], ...]
    cells: tuple[tuple[int, ...], ...]
    walls: tuple[Wall, ...]
    masses: tuple[tuple[float, float, float], ...] = ()


@dataclass(frozen=True)
class SectionProperties:
    """Results of :func:`analyze` (SI).  ``K`` (4x4) and ``actuation`` (4,) per volt in the
    strains [gamma11, kappa1, kappa_f, kappa_l] (Eq. 2: F = K eps - actuation V);
    centres as (y, z); ``mass`` kg/m, ``inertia`` (I_yy = int z^2 dm, I_zz = int y^2 dm,
    I_yz = int y z dm) about the mass centroid, kg m."""

    K: NDArray
    actuation: NDArray
    shear_centre: NDArray
    tension_centre: NDArray
    mass_centroid: NDArray
    mass: float
    inertia: NDArray
    cell_areas: NDArray

    def compliance(self) -> NDArray:
        return np.linalg.inv(self.K)

    def free_strain_per_volt(self) -> NDArray:
        """Strains of the unloaded section per volt, K^-1 F_a (1/m per V for curvatures)."""
        return np.linalg.solve(self.K, self.actuation)


def _transformed(Q: NDArray, theta: float) -> NDArray:
    """Qbar (3x3) of a ply at angle theta (rad) from x1 toward s; [N_xx, N_ss, N_xs]."""
    m, n = np.cos(theta), np.sin(theta)
    Q11, Q12, Q22, Q66 = Q[0, 0], Q[0, 1], Q[1, 1], Q[2, 2]
    m2, n2 = m * m, n * n
    b11 = Q11 * m2 * m2 + 2.0 * (Q12 + 2.0 * Q66) * m2 * n2 + Q22 * n2 * n2
    b22 = Q11 * n2 * n2 + 2.0 * (Q12 + 2.0 * Q66) * m2 * n2 + Q22 * m2 * m2
    b12 = (Q11 + Q22 - 4.0 * Q66) * m2 * n2 + Q12 * (m2 * m2 + n2 * n2)
    b66 = (Q11 + Q22 - 2.0 * Q12 - 2.0 * Q66) * m2 * n2 + Q66 * (m2 * m2 + n2 * n2)
    b16 = (Q11 - Q12 - 2.0 * Q66) * m2 * m * n + (Q12 - Q22 + 2.0 * Q66) * m * n2 * n
    b26 = (Q11 - Q12 - 2.0 * Q66) * m * n2 * n + (Q12 - Q22 + 2.0 * Q66) * m2 * m * n
    return np.array([[b11, b12, b16], [b12, b22, b26], [b16, b26, b66]])


def laminate_membrane(plies: tuple[Ply, ...]) -> tuple[NDArray, NDArray, float]:
    """Membrane stiffness A (3x3, N/m), actuation resultant per volt N^a (3,, N/m/V) in the
    wall axes (x1, s) and mass per area (kg/m^2) of a laminate."""
    A = np.zeros((3, 3))
    Na = np.zeros(3)
    rho_t = 0.0
    for p in plies:
        th = np.radians(p.angle_deg)
        Qb = _transformed(p.material.reduced_stiffness(), th)
        A += Qb * p.thickness
        rho_t += p.material.density * p.thickness
        mat = p.material
        if mat.d11 or mat.d12:
            e1 = mat.d11 / mat.electrode_spacing
            e2 = mat.d12 / mat.electrode_spacing
            m, n = np.cos(th), np.sin(th)
            ea = np.array([m * m * e1 + n * n * e2, n * n * e1 + m * m * e2,
                           2.0 * m * n * (e1 - e2)])
            Na += Qb @ ea * p.thickness
    return A, Na, rho_t


def _reduced(A: NDArray, Na: NDArray) -> tuple[float, float, float, float, float]:
    """N22 = 0 condensation: (A11, A16, A66, N1a, N6a) reduced."""
    A11 = A[0, 0] - A[0, 1] ** 2 / A[1, 1]
    A16 = A[0, 2] - A[0, 1] * A[1, 2] / A[1, 1]
    A66 = A[2, 2] - A[1, 2] ** 2 / A[1, 1]
    N1 = Na[0] - A[0, 1] * Na[1] / A[1, 1]
    N6 = Na[2] - A[1, 2] * Na[1] / A[1, 1]
    return A11, A16, A66, N1, N6


def _check(sec: ThinWalledSection) -> tuple[NDArray, dict, NDArray]:
    P = np.asarray(sec.points, float)
    if P.ndim != 2 or P.shape[1] != 2 or len(P) < 3:
        raise InputError("blade.section.points", len(sec.points), "at least 3 points (y, z) in m")
    edges: dict[tuple[int, int], int] = {}
    for k, w in enumerate(sec.walls):
        if not (0 <= w.a < len(P) and 0 <= w.b < len(P)) or w.a == w.b:
            raise InputError(f"blade.section.walls.{k}", [w.a, w.b],
                             f"two different point indices 0 ... {len(P) - 1}")
        if not np.hypot(*(P[w.b] - P[w.a])) > 0.0:
            raise InputError(f"blade.section.walls.{k}", [w.a, w.b], "two distinct points (a "
                             "wall of non-zero length)")
        key = (min(w.a, w.b), max(w.a, w.b))
        if key in edges:
            raise InputError(f"blade.section.walls.{k}", [w.a, w.b], "each wall once")
        if not w.plies or any(p.thickness <= 0 for p in w.plies):
            raise InputError(f"blade.section.walls.{k}.plies", len(w.plies), "at least one ply, "
                             "every thickness > 0")
        edges[key] = k
    areas = []
    used: set[int] = set()
    for c, loop in enumerate(sec.cells):
        if len(loop) < 3:
            raise InputError(f"blade.section.cells.{c}", list(loop),
                             "a loop of >= 3 point indices")
        for a, b in zip(loop, loop[1:] + loop[:1]):
            key = (min(a, b), max(a, b))
            if key not in edges:
                raise InputError(f"blade.section.cells.{c}", [a, b], "an edge with a wall "
                                 "(blade.section.walls)")
            used.add(edges[key])
        yz = P[list(loop)]
        area = 0.5 * float(np.sum(yz[:, 0] * np.roll(yz[:, 1], -1)
                                  - np.roll(yz[:, 0], -1) * yz[:, 1]))
        if area <= 0.0:
            raise InputError(f"blade.section.cells.{c}", list(loop), "a counter-clockwise loop "
                             "(y toward the leading edge to the right, z up): positive area")
        areas.append(area)
    if len(used) != len(sec.walls):
        extra = sorted(set(range(len(sec.walls))) - used)
        raise InputError(f"blade.section.walls.{extra[0]}", [sec.walls[extra[0]].a,
                                                        sec.walls[extra[0]].b],
                         "a wall on the boundary of a cell (open branches are not modelled)")
    return P, edges, np.array(areas)


def analyze(sec: ThinWalledSection) -> SectionProperties:
    """Stiffness matrix, actuation per volt, shear/tension/mass centres of a closed thin-walled
    active section (module docstring; paper Eq. 2)."""
    P, edges, areas = _check(sec)
    nw, nc = len(sec.walls), len(sec.cells)
    # wall-cell incidence: +1 if the cell runs along the wall's direction a -> b
    S = np.zeros((nw, nc))
    for c, loop in enumerate(sec.cells):
        for a, b in zip(loop, loop[1:] + loop[:1]):
            k = edges[(min(a, b), max(a, b))]
            S[k, c] += 1.0 if (sec.walls[k].a, sec.walls[k].b) == (a, b) else -1.0
    # per wall: reduced membrane constants, geometry, exact integrals of e(s) = [1, 0, -z, -y]
    a_ = np.zeros(nw)
    b_ = np.zeros(nw)
    c_ = np.zeros(nw)
    n1 = np.zeros(nw)
    n6 = np.zeros(nw)
    mu = np.zeros(nw)
    L = np.zeros(nw)
    Ie = np.zeros((nw, 4))          # int e ds
    Iee = np.zeros((nw, 4, 4))      # int e e^T ds
    ends = np.zeros((nw, 2, 4))     # e at a and b
    rn = np.zeros(nw)               # (r_a x t) . e1
    tang = np.zeros((nw, 2))
    for k, w in enumerate(sec.walls):
        for p in w.plies:
            m = p.material
            if m.nu12 ** 2 * m.E2 / m.E1 >= 1.0:
                raise InputError(f"blade.section.walls.{k}.plies.material.nu12", m.nu12,
                                 "a Poisson ratio with nu12^2 E2/E1 < 1 (positive-definite "
                                 "ply stiffness)")
        A, Na, rho_t = laminate_membrane(w.plies)
        A11, A16, A66, N1, N6 = _reduced(A, Na)
        a_[k], b_[k], c_[k] = A11 - A16 ** 2 / A66, A16 / A66, 1.0 / A66
        n1[k], n6[k], mu[k] = N1, N6, rho_t
        pa, pb = P[w.a], P[w.b]
        d = pb - pa
        L[k] = float(np.hypot(*d))
        tang[k] = d / L[k]
        rn[k] = pa[0] * tang[k][1] - pa[1] * tang[k][0]
        ea = np.array([1.0, 0.0, -pa[1], -pa[0]])
        eb = np.array([1.0, 0.0, -pb[1], -pb[0]])
        ends[k] = ea, eb
        Ie[k] = 0.5 * L[k] * (ea + eb)
        Iee[k] = L[k] / 6.0 * (2.0 * np.outer(ea, ea) + np.outer(ea, eb) + np.outer(eb, ea)
                               + 2.0 * np.outer(eb, eb))
    # torsional circulations: D q = G E + h V  (cell compatibility)
    D = (S * (c_ * L)[:, None]).T @ S
    G = S.T @ (b_[:, None] * Ie)
    G[:, 1] += 2.0 * areas
    h = -S.T @ (c_ * L * n6)
    Dinv = np.linalg.inv(D)
    Qe = Dinv @ G            # q = Qe E + Qv V
    Qv = Dinv @ h
    qE = S @ Qe              # wall shear flow per strain (nw, 4)
    qV = S @ Qv
    # resultants: [F1, -, M_f, M_l] = sum int N11 e ds, M1 = sum 2 A_c q_c
    # N11 = a e.E + b (q_w + n6 V) - n1 V
    K = np.einsum("k,kij->ij", a_, Iee) + (b_[:, None] * Ie).T @ qE
    Fv = (b_[:, None] * Ie).T @ (qV + n6) - Ie.T @ n1
    K[1, :] = 2.0 * areas @ Qe
    Fv[1] = 2.0 * areas @ Qv
    scale = np.sqrt(np.abs(np.outer(np.diag(K), np.diag(K))))
    if np.max(np.abs(K - K.T) / scale) > 1e-9:   # the energy makes K symmetric
        raise RuntimeError(f"section stiffness not symmetric: {K}")
    K = 0.5 * (K + K.T)
    actuation = -Fv
    # tension centre: the axial force's line of action that leaves the section unbent
    C = np.linalg.inv(K)
    # force F1 at (y, z): M_f = -F1 z, M_l = -F1 y; kappa_f = kappa_l = 0
    Mt = np.array([[C[2, 3], C[2, 2]], [C[3, 3], C[3, 2]]])
    yz_t = np.linalg.solve(Mt, np.array([C[2, 0], C[3, 0]]))
    # mass
    m_w = mu * L
    mass = float(m_w.sum() + sum(m for _, _, m in sec.masses))
    mid = np.array([0.5 * (P[w.a] + P[w.b]) for w in sec.walls])
    first = (m_w[:, None] * mid).sum(axis=0) + sum(np.array([y, z]) * m
                                                   for y, z, m in sec.masses)
    cg = first / mass if mass > 0 else np.full(2, np.nan)
    inertia = np.zeros(3)
    for k, w in enumerate(sec.walls):
        pa, pb = P[w.a] - cg, P[w.b] - cg
        quad = lambda i, j: (2 * pa[i] * pa[j] + pa[i] * pb[j] + pb[i] * pa[j]  # noqa: E731
                             + 2 * pb[i] * pb[j]) / 6.0
        inertia += m_w[k] * np.array([quad(1, 1), quad(0, 0), quad(0, 1)])
    for y, z, m_point in sec.masses:
        dy, dz = y - cg[0], z - cg[1]
        inertia += m_point * np.array([dz * dz, dy * dy, dy * dz])
    sc = _shear_centre(sec, P, S, a_, b_, c_, L, ends, qE, rn, tang, C)
    return SectionProperties(K=K, actuation=actuation, shear_centre=sc,
                             tension_centre=np.array([yz_t[0], yz_t[1]]), mass_centroid=cg,
                             mass=mass, inertia=inertia, cell_areas=areas)


def _shear_centre(sec, P, S, a_, b_, c_, L, ends, qE, rn, tang, C) -> NDArray:
    """Shear centre (y, z): for a gradient of each bending moment, the shear flow that balances
    the N11 gradient (dN11/dx + dq/ds = 0, flow conservation at the points) with untwisted cells;
    the resultant shear force and moment about the origin give the line of action."""
    npnt = len(P)
    rows = []
    for j in range(npnt):          # flow conservation at point j: in - out = 0
        rows.append([(1.0 if w.b == j else 0.0) - (1.0 if w.a == j else 0.0)
                     for w in sec.walls])
    Acons = np.array(rows)
    Acomp = (S * (c_ * L)[:, None]).T     # int c q ds, q = q0 - ... (cells untwisted)
    scale = np.abs(Acomp).max(axis=1, keepdims=True)  # rows of order 1 for the least squares
    Acomp = Acomp / scale
    lines = []
    for load in (2, 3):                    # unit gradient of M_f, of M_l
        dE = C[:, load]
        # N11' at the wall ends (linear along a wall)
        nA = a_ * (ends[:, 0] @ dE) + b_ * (qE @ dE)
        nB = a_ * (ends[:, 1] @ dE) + b_ * (qE @ dE)
        drop = 0.5 * L * (nA + nB)                      # q(a) - q(b)
        intq = L * L * (nA / 3.0 + nB / 6.0)            # q0 L - int q ds
        # unknowns q0 (flow at each wall's start): conservation uses q(b) = q0 - drop
        rhs_cons = np.array([sum(drop[k] for k, w in enumerate(sec.walls) if w.b == j)
                             for j in range(npnt)])
        Amat = np.vstack([Acons, Acomp])
        rhs = np.concatenate([rhs_cons, (S.T @ (c_ * intq)) / scale[:, 0]])
        q0, *_ = np.linalg.lstsq(Amat, rhs, rcond=None)
        intq_w = q0 * L - intq                          # int q ds per wall
        V = (intq_w[:, None] * tang).sum(axis=0)        # (V_y, V_z)
        M = float(np.sum(intq_w * rn))                  # moment about the origin (x1)
        lines.append((V, M))
    # y_s V_z - z_s V_y = M for both load cases
    Amat = np.array([[V[1], -V[0]] for V, _ in lines])
    rhs = np.array([M for _, M in lines])
    return np.linalg.solve(Amat, rhs)


def section_from_spec(spec: ThinWalledSectionSpec) -> ThinWalledSection:
    """The :class:`ThinWalledSection` (SI) of a case file's ``blade.section``."""
    mats = {k: Material(m.E1_Pa, m.E2_Pa, m.G12_Pa, m.nu12, m.density_kg_m3, m.d11_m_V,
                        m.d12_m_V, m.electrode_spacing_m)
            for k, m in spec.materials.items()}
    stacks = {k: tuple(Ply(mats[p.material], p.thickness_m, p.angle_deg) for p in v)
              for k, v in spec.plies.items()}
    return ThinWalledSection(
        tuple((p[0], p[1]) for p in spec.points), tuple(tuple(c) for c in spec.cells),
        tuple(Wall(w.between[0], w.between[1], stacks[w.plies]) for w in spec.walls),
        tuple((m.y_m, m.z_m, m.kg_per_m) for m in spec.masses))
