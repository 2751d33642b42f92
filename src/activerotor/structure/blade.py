"""Blade finite-element model: section energy densities, assembly and root conditions.

Nondimensional throughout (Kim 2005, Table 2.1; Omega = 1 at the reference rotor speed).
Linear matrices about the undeformed, pitched blade (thesis 2.62-2.71 / B.20-B.82), derived here
from the energy densities rather than copied from the garbled appendix:

* Strain energy (2.51): U = 1/2 int eps^T K eps dx with the beam strains
  eps = [u', kappa_f, kappa_l, phi'', phi'], kappa_f = w'' cos(theta) - v'' sin(theta),
  kappa_l = v'' cos(theta) + w'' sin(theta)  (A.33-A.40), and K the symmetric 5x5 matrix holding
  K11, K13 (u'-kappa_l), K15 (u'-phi'), K22, K25 (kappa_f-phi'), K33, K35 (kappa_l-phi'), K44,
  K55.  The pitch rotation of (2.52)-(2.61) follows from the kappa definitions: the w''-phi'
  coefficient is K25 cos(theta) + K35 sin(theta) (derived here; the printed (2.57) has cos twice,
  read as a typo).
* Centrifugal potential  V_c = -1/2 int rho |Omega x R|^2 (Omega = e3, rotating frame):
  foreshortening gives the stiffening 1/2 F_A (v'^2 + w'^2) with F_A(x) = int_x^1 m xi dxi
  (2.147); -1/2 m v^2 is the lag softening; -1/2 int rho y^2 gives the propeller moment
  1/2 m (km2^2 - km1^2) cos(2 theta) phi^2 plus the constant moment -m (km2^2 - km1^2) sin theta
  cos theta; the chordwise c.g. offset e_g (positive toward the leading edge) couples
  m x e_g phi (c w' - s v') and m e_g s v phi.  Precone beta_p adds the flap force -beta_p m x.
* Kinetic energy 1/2 int rho |dR/dt|^2: translation m (v_dot^2 + w_dot^2), torsion m km^2, the
  e_g couplings -m e_g s v_dot phi_dot, m e_g c w_dot phi_dot, and (only if
  ``rotary_inertia=True``) the bending rotary inertia m km^2 w_dot'^2 ... of (B.56)/(B.61).  With
  k_m^2 ~ eps (Table 2.2) those terms are O(eps^3) and fall outside the thesis's O(eps^2)
  ordering; the thesis's frequencies (Tables 4.4, 5.2) are matched only without them (lag 3 is
  1.2-1.4 % low with them), see docs/validation.md.
* Gyroscopic (Coriolis) terms int rho (X Ydot - Y Xdot): 2 beta_p m (w-row, v-dot column) and
  -2 beta_p m (v-row, w-dot), and 2 m / -2 m between v and u when the axial DOF is dynamic.

Signs were checked by the physical tests in tests/test_structure_*.py (lag softening lowers L1,
the propeller moment raises T1, the e_g flap-torsion coupling makes a c.g. ahead of the EA
twist nose-down under positive flap slope ...).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from activerotor.case import Case, SectionData, constitutive_matrix
from activerotor.errors import InputError
from activerotor.structure import beam
from activerotor.structure.beam import P, P1, P2, U, U1, V, V1, V2, W, W1, W2

N_GAUSS = 6
DOF_PER_NODE = 6  # v, v', w, w', phi, phi'


@dataclass(frozen=True)
class RootConditions:
    """Root of the elastic blade at ``x_root`` (r/R).

    ``kind='hingeless'``: cantilever (v = v' = w = w' = phi = 0 there; phi' free).
    ``kind='articulated'``: flap hinge at ``flap_hinge`` and lag hinge at ``lag_hinge``
    (<= x_root); the segment between an inner hinge and x_root is a rigid massless link, so the
    constraint is  w(x_root) = (x_root - flap_hinge) w'(x_root)  (and likewise for v); springs act
    on the hinge rotations w'(x_root), v'(x_root).  Torsion is clamped unless ``pitch_spring`` is
    given (root torsion spring from pitch-link flexibility); with a ``pitch_flap`` coupling
    K_p and a rigid link the root twist follows the flap hinge, phi(x_root) = -K_p w'(x_root)
    (a rigid feathering rotation, no strain energy); with an elastic link (``pitch_spring``
    K_theta = k a^2 and ``pitch_flap`` K_p = d/a, docs/structure.md "Pitch link") the link's
    energy is 1/2 K_theta (phi(x_root) + K_p w'(x_root))^2 and its axial load (tension
    positive) K_theta (phi + K_p w') / a, ``link_arm`` = a.  Springs are nondimensional by
    m0 Omega^2 R^3 per radian, dampers by m0 Omega R^3.
    """

    kind: Literal["articulated", "hingeless"]
    x_root: float
    flap_hinge: float | None = None
    lag_hinge: float | None = None
    flap_spring: float = 0.0
    lag_spring: float = 0.0
    flap_damper: float = 0.0
    lag_damper: float = 0.0
    pitch_spring: float | None = None
    pitch_flap: float = 0.0
    link_arm: float | None = None

    @classmethod
    def from_case(cls, case: Case) -> "RootConditions":
        hub = case.rotor.hub
        ps = case.rotor.pitch_link_stiffness
        link = case.rotor.pitch_link
        arm = None
        kp = 0.0 if hub.type == "hingeless" else hub.pitch_flap_coupling
        if link is not None:
            ps, kp, arm = link.torsion_spring, link.pitch_flap, link.horn_arm
        if hub.type == "hingeless":
            return cls("hingeless", hub.offset, pitch_spring=ps, link_arm=arm)
        lag = hub.offset if hub.lag_hinge_offset is None else hub.lag_hinge_offset
        return cls("articulated", hub.root, flap_hinge=hub.offset, lag_hinge=lag,
                   flap_spring=hub.flap_spring, lag_spring=hub.lag_spring,
                   flap_damper=hub.flap_damper, lag_damper=hub.lag_damper, pitch_spring=ps,
                   pitch_flap=kp, link_arm=arm)


@dataclass(frozen=True)
class Matrices:
    """Reduced (constrained, axially condensed) linear matrices in reference-speed units.

    At rotor speed ratio s = Omega/Omega_ref the stiffness is K_s + s^2 K_rot and frequencies
    from eig(K, M) are in units of Omega_ref.  ``f_rot`` is the constant load vector (precone and
    propeller moment) per s^2.  ``gyro`` is the Coriolis matrix per s; ``C_struct`` holds the
    hinge dampers.
    """

    M: np.ndarray
    K_s: np.ndarray
    K_rot: np.ndarray
    gyro: np.ndarray
    C_struct: np.ndarray
    f_rot: np.ndarray

    def stiffness(self, speed_ratio: float = 1.0) -> np.ndarray:
        return self.K_s + speed_ratio**2 * self.K_rot


@dataclass
class BladeModel:
    """Finite-element model of one blade (thesis Sec. 2.2, 2.5.1, App. B).

    Parameters are nondimensional.  ``twist`` is the linear pretwist (rad, root to tip, i.e.
    theta_tw of (2.7)); the pitch is theta(x) = theta_75 + (x - 0.75) theta_tw.
    """

    sections: SectionData
    root: RootConditions
    n_elements: int = 5
    twist: float = 0.0
    precone: float = 0.0
    axial: Literal["rigid", "condensed", "dynamic"] = "rigid"
    rotary_inertia: bool = False
    n_gauss: int = N_GAUSS
    _cache: dict = field(default_factory=dict, repr=False)

    # ---- construction --------------------------------------------------------------------
    @classmethod
    def from_case(cls, case: Case, n_elements: int | None = None) -> "BladeModel":
        sec = case.sections()
        axial = "rigid" if sec.axial_rigid else case.blade.axial
        return cls(sections=sec, root=RootConditions.from_case(case),
                   n_elements=n_elements or case.blade.elements, twist=case.twist_rad,
                   precone=case.precone_rad, axial=axial,
                   rotary_inertia=case.blade.rotary_inertia)

    def __post_init__(self) -> None:
        if self.n_elements < 1:
            raise InputError("blade.elements", self.n_elements, "an integer >= 1")
        x0 = self.root.x_root
        self.nodes = np.linspace(x0, 1.0, self.n_elements + 1)
        self.lengths = np.diff(self.nodes)
        xi, wg = beam.gauss_legendre(self.n_gauss)
        self.xg = self.nodes[:-1, None] + xi[None, :] * self.lengths[:, None]   # (ne, ng)
        self.wg = wg[None, :] * self.lengths[:, None]                           # (ne, ng)
        has_u = self.axial != "rigid"
        self.G = np.stack([beam.field_operator(xi, L, has_u) for L in self.lengths])  # ne,ng,11,d
        self.props = self.sections.at(self.xg)
        # centrifugal tension F_A(x) = int_x^1 m xi dxi, integrated exactly on the Gauss grid of
        # each element plus the elements outboard (2.147)
        self.tension = self._tension(self.xg)
        self.n_bend = DOF_PER_NODE * (self.n_elements + 1)
        self.n_axial = (3 * self.n_elements + 1) if has_u else 0
        self.n_full = self.n_bend + self.n_axial
        self._dofs = np.array([self._element_dofs(e) for e in range(self.n_elements)])
        self._build_constraints()

    def _tension(self, x: np.ndarray) -> np.ndarray:
        return centrifugal_tension(self.sections, x)

    def _element_dofs(self, e: int) -> np.ndarray:
        bend = np.arange(DOF_PER_NODE * e, DOF_PER_NODE * e + 12)
        if self.axial == "rigid":
            return bend
        ax = self.n_bend + 3 * e + np.arange(4)
        return np.concatenate([bend, ax])

    def _build_constraints(self) -> None:
        """Transformation q_full = T q_red for the root conditions."""
        r = self.root
        n = self.n_full
        fixed: set[int] = set()
        relations: dict[int, tuple[int, float]] = {}   # dof -> (master dof, coefficient)
        v0, vs, w0, ws, p0 = 0, 1, 2, 3, 4
        if r.kind == "hingeless":
            fixed |= {v0, vs, w0, ws}
        else:
            for dof, slope, hinge in ((v0, vs, r.lag_hinge), (w0, ws, r.flap_hinge)):
                arm = r.x_root - (hinge if hinge is not None else r.x_root)
                if arm < 0:
                    raise InputError("rotor.hub", hinge, "hinge offsets <= the blade root")
                relations[dof] = (slope, arm)
        if r.pitch_spring is None and r.pitch_flap:
            relations[p0] = (ws, -r.pitch_flap)          # phi(root) = -K_p w'(root)
        elif r.pitch_spring is None:
            fixed.add(p0)
        if self.n_axial:
            fixed.add(self.n_bend)  # u(root) = 0
        free = [i for i in range(n) if i not in fixed and i not in relations]
        col = {d: j for j, d in enumerate(free)}
        T = np.zeros((n, len(free)))
        for d in free:
            T[d, col[d]] = 1.0
        for d, (master, coef) in relations.items():
            T[d, col[master]] = coef
        self.T = T
        self.free = np.array(free)
        self.is_axial_red = np.array([d >= self.n_bend for d in free])

    # ---- section energy densities ----------------------------------------------------------
    def pitch(self, theta_75: float) -> np.ndarray:
        """Rigid pitch theta(x) = theta_75 + (x - 0.75) theta_tw at the Gauss points (2.7)."""
        return theta_75 + (self.xg - 0.75) * self.twist

    def densities(self, theta_75: float) -> dict[str, np.ndarray]:
        """Coefficient matrices D (ne, ng, 11, 11) of the energy densities 1/2 F^T D F.

        ``K_s`` structural strain energy; ``K_rot`` centrifugal/inertial potential (per Omega^2);
        ``M`` kinetic energy; ``A_gyro`` the gyroscopic bilinear form F_dot^T A F (per Omega);
        ``f_rot`` (ne, ng, 11) linear potential terms (-generalized force) per Omega^2.
        """
        p = self.props
        th = self.pitch(theta_75)
        c, s = np.cos(th), np.sin(th)
        x = self.xg
        m = p["mass"]
        k1, k2 = p["km1_sq"], p["km2_sq"]
        eg = p["eg"]
        shape = x.shape + (11, 11)

        # strain operator E (ne, ng, 5, 11): eps = [u', kappa_f, kappa_l, phi'', phi']
        E = np.zeros(x.shape + (5, 11))
        E[..., 0, U1] = 1.0
        E[..., 1, W2] = c
        E[..., 1, V2] = -s
        E[..., 2, V2] = c
        E[..., 2, W2] = s
        E[..., 3, P2] = 1.0
        E[..., 4, P1] = 1.0
        Kc = constitutive_matrix(p, self.axial != "rigid")
        Ds = np.einsum("...ai,...ab,...bj->...ij", E, Kc, E)

        # exact precone: Omega = (sin b_p, 0, cos b_p) in the blade frame
        S, C = math.sin(self.precone), math.cos(self.precone)
        ext = self.axial == "dynamic"   # a condensed stretch has no inertia
        Dr = np.zeros(shape)
        # -1/2 m |Omega x r|^2 of the elastic axis r = (x + u, v, w)
        t_eg = self._outboard(lambda xx: self._eg_tension_density(xx, theta_75))
        Dr[..., V1, V1] = C * C * self.tension - S * C * t_eg
        Dr[..., W1, W1] = C * C * self.tension - S * C * t_eg
        Dr[..., V, V] = -m
        Dr[..., W, W] = -m * S * S
        if ext:
            Dr[..., U, U] = -m * C * C
            Dr[..., U, W] = Dr[..., W, U] = m * S * C
        # torsion: propeller moment, with -1/2 km^2 |Omega x e|^2 of the section's mass
        Dr[..., P, P] = m * C * C * (k2 - k1) * np.cos(2 * th)
        # chordwise c.g. offset e_g: -m e_g [r . e2 - (Omega . r)(Omega . e2)]
        Dr[..., P, V1] = Dr[..., V1, P] = -m * C * C * x * eg * s
        Dr[..., P, W1] = Dr[..., W1, P] = m * C * C * x * eg * c
        Dr[..., V, P] = Dr[..., P, V] = m * eg * s
        Dr[..., W, P] = Dr[..., P, W] = -m * eg * S * S * c
        Dr[..., P, P] += -m * eg * S * C * x * s
        Dr[..., W1, W1] += -m * eg * S * C * x * s
        Dr[..., W, V1] = Dr[..., V1, W] = -m * eg * S * C * c
        Dr[..., W, W1] = Dr[..., W1, W] = -m * eg * S * C * s
        if ext:
            Dr[..., U, V1] = Dr[..., V1, U] = m * eg * C * C * c
            Dr[..., U, W1] = Dr[..., W1, U] = m * eg * C * C * s
            Dr[..., P, U] = Dr[..., U, P] = m * eg * S * C * c
        if self.rotary_inertia:
            if S != 0.0:
                raise InputError("blade.rotary_inertia", True,
                                 "rotary inertia with zero precone (its precone terms are not "
                                 "in the linear model)")
            # 1/2 m (km2^2 e2_z^2 + km1^2 e3_z^2) with e_z of the bent section
            Dr[..., W1, W1] += -m * (k2 * s**2 + k1 * c**2)

        Dm = np.zeros(shape)
        Dm[..., V, V] = m
        Dm[..., W, W] = m
        Dm[..., P, P] = m * (k1 + k2)
        Dm[..., V, P] = Dm[..., P, V] = -m * eg * s
        Dm[..., W, P] = Dm[..., P, W] = m * eg * c
        if ext:
            Dm[..., U, V1] = Dm[..., V1, U] = -m * eg * c
            Dm[..., U, W1] = Dm[..., W1, U] = -m * eg * s
        if self.rotary_inertia:  # O(eps^3) in the thesis ordering (k_m^2 ~ eps): off by default
            Dm[..., V1, V1] = m * (k2 * c**2 + k1 * s**2)
            Dm[..., W1, W1] = m * (k2 * s**2 + k1 * c**2)
            Dm[..., V1, W1] = Dm[..., W1, V1] = m * (k2 - k1) * s * c
        if self.axial == "dynamic":
            Dm[..., U, U] = m

        # gyroscopic Lagrangian int rho R_dot . (Omega x R): coefficient of F_dot[i] F[j]
        Ag = np.zeros(shape)
        Ag[..., W, V] = S * m
        Ag[..., V, W] = -S * m
        if self.axial == "dynamic":
            Ag[..., V, U] = C * m
            Ag[..., U, V] = -C * m
        Ag[..., P, V] = m * eg * S * c
        Ag[..., P, W] = m * eg * S * s
        Ag[..., V1, V] = m * eg * C * c
        Ag[..., W1, V] = m * eg * C * s
        Ag[..., W, P] = -m * eg * S * s
        Ag[..., V, P] = -m * eg * S * c
        Ag[..., V, V1] = -m * eg * C * c
        Ag[..., V, W1] = -m * eg * C * s
        if self.axial == "dynamic":
            Ag[..., P, U] = -m * eg * C * s
            Ag[..., U, P] = m * eg * C * s
        if self.rotary_inertia:
            Ag[..., P, W1] += m * (k1 + k2)
            Ag[..., V1, P] += -2.0 * s * c * m * (k2 - k1)
            Ag[..., W1, P] += np.cos(2 * th) * m * (k2 - k1)

        f = np.zeros(x.shape + (11,))  # potential V = f . F  (generalized load = -f)
        f[..., W] = S * C * m * x - m * eg * S * S * s          # precone: flap load
        f[..., P] = 0.5 * m * C * C * (k2 - k1) * np.sin(2 * th) \
            + m * eg * S * C * x * c                             # propeller moment, nose down
        f[..., V] = -m * eg * c                                  # e_g: chordwise centrifugal
        f[..., V1] = m * C * C * x * eg * c
        f[..., W1] = m * C * C * x * eg * s
        if ext:
            f[..., U] = -m * C * C * x + m * eg * S * C * s      # axial centrifugal load
        return {"K_s": Ds, "K_rot": Dr, "M": Dm, "A_gyro": Ag, "f_rot": f}

    def _eg_tension_density(self, xx: np.ndarray, theta_75: float) -> np.ndarray:
        """m e_g sin(theta): the radial-force density of the c.g. offset under precone."""
        p = self.sections.at(xx)
        return p["mass"] * p["eg"] * np.sin(theta_75 + (xx - 0.75) * self.twist)

    def _outboard(self, density) -> np.ndarray:
        """int_x^1 density(xi) dxi at the Gauss points (8-point Gauss per element piece)."""
        gp, gw = beam.gauss_legendre(8)
        out = np.zeros_like(self.xg)
        full = np.array([np.sum(density(a + gp * (b - a)) * gw) * (b - a)
                         for a, b in zip(self.nodes[:-1], self.nodes[1:])])
        beyond = np.concatenate([np.cumsum(full[::-1])[::-1][1:], [0.0]])
        for e in range(self.n_elements):
            lo = self.xg[e]
            hi = self.nodes[e + 1]
            pts = lo[:, None] + gp[None, :] * (hi - lo)[:, None]
            out[e] = np.sum(density(pts) * gw, axis=1) * (hi - lo) + beyond[e]
        return out

    # ---- assembly ---------------------------------------------------------------------------
    def _assemble(self, D: np.ndarray) -> np.ndarray:
        Gt = np.swapaxes(self.G, -1, -2) * self.wg[..., None, None]     # w_g G^T
        Ke = (Gt @ D @ self.G).sum(axis=1)
        K = np.zeros((self.n_full, self.n_full))
        for e in range(self.n_elements):
            idx = self._dofs[e]
            K[np.ix_(idx, idx)] += Ke[e]
        return K

    def _assemble_vec(self, f: np.ndarray) -> np.ndarray:
        fe = np.einsum("eg,egai,ega->ei", self.wg, self.G, f)
        out = np.zeros(self.n_full)
        for e in range(self.n_elements):
            out[self._dofs[e]] += fe[e]
        return out

    def full_matrices(self, theta_75: float = 0.0) -> dict[str, np.ndarray]:
        """Unconstrained matrices (n_full x n_full) including root springs/dampers (cached per
        pitch; treat the arrays as read-only)."""
        key = ("full", float(theta_75))
        if key not in self._cache:
            self._cache[key] = self._full_matrices(theta_75)
        return self._cache[key]

    def _full_matrices(self, theta_75: float) -> dict[str, np.ndarray]:
        D = self.densities(theta_75)
        K_s = self._assemble(D["K_s"])
        K_rot = self._assemble(D["K_rot"])
        M = self._assemble(D["M"])
        A = self._assemble(D["A_gyro"])
        gyro = A - A.T
        f_rot = -self._assemble_vec(D["f_rot"])
        K_spring, K_link, C_struct = self.root_matrices()
        return {"M": M, "K_s": K_s + K_spring, "K_rot": K_rot + K_link, "gyro": gyro,
                "C_struct": C_struct, "f_rot": f_rot}

    def root_matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Root terms on the full DOFs: hinge and pitch-link springs (structural), the
        centrifugal stiffness of the rigid link between an inner hinge and the root node (per
        Omega^2), and the hinge dampers."""
        n = self.n_full
        K_spring, K_link, C = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
        r = self.root
        ws, vs, p0 = 3, 1, 4
        if r.kind == "articulated":
            if r.flap_hinge is None or r.lag_hinge is None:
                raise InputError("rotor.hub", r.kind, "an articulated root with its flap and lag hinges")
            K_spring[ws, ws] += r.flap_spring
            K_spring[vs, vs] += r.lag_spring
            C[ws, ws] += r.flap_damper
            C[vs, vs] += r.lag_damper
            t_root = float(self._tension(np.array([r.x_root]))[0])
            K_link[ws, ws] += t_root * (r.x_root - r.flap_hinge)
            K_link[vs, vs] += t_root * (r.x_root - r.lag_hinge)
        if r.pitch_spring is not None:
            # 1/2 K_theta (phi + K_p w')^2 at the root: the elastic pitch link (K_p = 0: a
            # torsion spring)
            link = np.zeros(n)
            link[p0], link[ws] = 1.0, r.pitch_flap
            K_spring += r.pitch_spring * np.outer(link, link)
        return K_spring, K_link, C

    def matrices(self, theta_75: float = 0.0) -> Matrices:
        """Constrained matrices; the axial DOFs are condensed unless ``axial='dynamic'``."""
        key = ("mat", float(theta_75))
        if key in self._cache:
            return self._cache[key]
        full = self.full_matrices(theta_75)
        T = self.T
        red = {k: (T.T @ v @ T if v.ndim == 2 else T.T @ v) for k, v in full.items()}
        if self.axial == "condensed":
            # static condensation of the (massless, unloaded) axial stretch: u_b follows the
            # bending through R = -K_aa^-1 K_ab, the other matrices keep their bending block
            a = self.is_axial_red
            b = ~a
            Kaa = red["K_s"][np.ix_(a, a)]
            Kab = red["K_s"][np.ix_(a, b)]
            recover = -np.linalg.solve(Kaa, Kab)
            self._cache[("recover", float(theta_75))] = recover
            Ks = red["K_s"][np.ix_(b, b)] + red["K_s"][np.ix_(b, a)] @ recover
            out = Matrices(M=red["M"][np.ix_(b, b)], K_s=0.5 * (Ks + Ks.T),
                           K_rot=red["K_rot"][np.ix_(b, b)], gyro=red["gyro"][np.ix_(b, b)],
                           C_struct=red["C_struct"][np.ix_(b, b)], f_rot=red["f_rot"][b])
        else:
            out = Matrices(M=red["M"], K_s=red["K_s"], K_rot=red["K_rot"], gyro=red["gyro"],
                           C_struct=red["C_struct"], f_rot=red["f_rot"])
        self._cache[key] = out
        return out

    @property
    def n_dof(self) -> int:
        """Number of DOFs of the reduced model."""
        n = self.T.shape[1]
        return n - int(self.is_axial_red.sum()) if self.axial == "condensed" else n

    def expand(self, q: np.ndarray, theta_75: float = 0.0) -> np.ndarray:
        """Full DOF vector(s) (n_full, ...) from reduced DOF vector(s) (n_dof, ...)."""
        q = np.asarray(q, float)
        if self.axial == "condensed":
            self.matrices(theta_75)
            recover = self._cache[("recover", float(theta_75))]
            a = self.is_axial_red
            qr = np.zeros((self.T.shape[1],) + q.shape[1:])
            qr[~a] = q
            qr[a] = np.tensordot(recover, q, axes=(1, 0))
            return np.tensordot(self.T, qr, axes=(1, 0))
        return np.tensordot(self.T, q, axes=(1, 0))

    def fields_at_nodes(self, q_full: np.ndarray) -> dict[str, np.ndarray]:
        """Nodal v, w, phi (and u) from a full DOF vector (n_full,) or (n_full, k)."""
        nb = self.n_bend
        out = {"v": q_full[0:nb:6], "w": q_full[2:nb:6], "phi": q_full[4:nb:6]}
        if self.n_axial:
            out["u"] = q_full[nb::3]
        return out

    def fields_at(self, q_full: np.ndarray, x: np.ndarray) -> np.ndarray:
        """Field vectors F = [v, v', v'', w, w', w'', phi, phi', phi'', u, u'] at points ``x``
        (r/R within the blade) from full DOF vector(s): returns (len(x), 11[, k])."""
        x = np.atleast_1d(np.asarray(x, float))
        op = self.field_operator_at(x)                       # (n_x, 11, n_full)
        return np.tensordot(op, np.asarray(q_full, float), axes=(2, 0))

    def field_operator_at(self, x: np.ndarray) -> np.ndarray:
        """Matrix (len(x), 11, n_full) mapping a full DOF vector to the fields at ``x`` (cached
        per set of points; treat as read-only)."""
        x = np.atleast_1d(np.asarray(x, float))
        key = ("fields_at", x.tobytes())
        if key in self._cache:
            return self._cache[key]
        if np.any(x < self.nodes[0] - 1e-12) or np.any(x > 1.0 + 1e-12):
            raise InputError("x", [float(x.min()), float(x.max())],
                             f"points on the blade span [{self.nodes[0]}, 1]")
        e = np.clip(np.searchsorted(self.nodes, x, side="right") - 1, 0, self.n_elements - 1)
        op = np.zeros((x.size, beam.N_FIELDS, self.n_full))
        has_u = self.axial != "rigid"
        for el in np.unique(e):
            sel = np.nonzero(e == el)[0]
            xi = (x[sel] - self.nodes[el]) / self.lengths[el]
            G = beam.field_operator(xi, self.lengths[el], has_u)
            op[np.ix_(sel, np.arange(beam.N_FIELDS), self._dofs[el])] = G
        op.setflags(write=False)
        self._cache[key] = op
        return op

    def field_dof_groups(self) -> dict[str, np.ndarray]:
        """Full-DOF indices of each field (for energy fractions)."""
        nb = self.n_bend
        idx = np.arange(self.n_full)
        loc = idx % 6
        groups = {"lag": idx[(idx < nb) & (loc < 2)],
                  "flap": idx[(idx < nb) & (loc >= 2) & (loc < 4)],
                  "torsion": idx[(idx < nb) & (loc >= 4)]}
        groups["axial"] = idx[idx >= nb]
        return groups


def centrifugal_tension(sections: SectionData, x: np.ndarray) -> np.ndarray:
    """F_A(x) = int_x^1 m(xi) xi dxi (nondimensional centrifugal tension, thesis 2.147).

    Exact for mass varying linearly between the table stations (3-point Gauss per segment).
    """
    x = np.asarray(x, float)
    brk = np.unique(np.concatenate([np.asarray(sections.r, float), [1.0]]))
    brk = brk[brk <= 1.0]
    gp, gw = beam.gauss_legendre(3)
    total = np.zeros_like(x)
    for a, b in zip(brk[:-1], brk[1:]):
        lo = np.clip(x, a, b)
        span = b - lo
        pts = lo[..., None] + gp * span[..., None]
        mass = np.interp(pts, sections.r, sections.mass)
        total = total + np.sum(mass * pts * gw, axis=-1) * span
    return total
