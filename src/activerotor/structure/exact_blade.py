r"""The geometrically exact beam of a case's blade: the seam for ``blade.model: exact``.

:func:`exact_blade` builds an :class:`~activerotor.structure.exact_beam.ExactBeam` from the
case's section properties (``case.sections()``, nondimensional, Kim 2005 Table 2.1: lengths by
R, masses by m0, time by 1/Omega, so the rotor turns at Omega = 1 about +z) with the root
retention of the Hermite blade (``structure/blade.py``):

* the reference line is the elastic axis, straight from the rotation centre along
  ``(cos beta_p, 0, sin beta_p)`` (precone beta_p), the elastic blade from ``x_root``
  (the hub offset; the outermost hinge of an articulated hub) to the tip, x = x_root + s;
* the section frame (e1 along the blade, e2 toward the leading edge, e3 up at zero pitch) is
  turned about e1 by the rigid pitch theta(x) = theta_75 + (x - 0.75) theta_tw (thesis 2.7);
  positive nose up;
* section stiffness (order of the exact beam: extension, shear 2, shear 3, torsion, bending
  about e2, bending about e3).  The Hermite strains are [u', kappa_f, kappa_l, phi'', phi']
  (thesis 2.51, A.33-A.40); with kappa_2 = -kappa_f (a positive flap curvature w'' turns e1
  toward +e3, a negative rotation about e2) and kappa_3 = kappa_l:
  ``K[0,0] = K11``, ``K[0,5] = K13``, ``K[0,3] = K15``, ``K[3,3] = K55``, ``K[4,4] = K22``,
  ``K[4,3] = -K25``, ``K[5,5] = K33``, ``K[5,3] = K35``.  An axially rigid blade (no K11) and
  the shear stiffnesses (the Hermite beam is Euler-Bernoulli) get ``rigid_ratio`` times the
  largest bending/torsion stiffness; the warping stiffness K44 has no counterpart (refused);
* section mass about the reference line, ``[[m I, -m xi~], [m xi~, J]]`` with the c.g. offset
  xi = (0, e_g, 0) (toward the leading edge) and J = m diag(km1^2 + km2^2, km1^2, km2^2)
  (km1 the radius of gyration about the chord line e2, km2 about e3): the exact beam has the
  bending rotary inertia, which the Hermite blade keeps only with ``blade.rotary_inertia``;
* root: hingeless -- clamped; articulated -- flap and lag hinges about the hub's y and z axes
  at the blade root (hub.root; only coincident hinges at the root are representable: a hinge
  inboard of the elastic blade's first node needs the rigid link of the Hermite model), torsion
  clamped (rigid pitch link).  Hinge springs and dampers, pitch-flap coupling and an elastic
  pitch link are not yet in the exact beam's root and are refused.

:func:`exact_modes` gives the rotating modes about the centrifugally loaded state (Coriolis and
gyroscopic terms included, exact_beam.ExactBeam.modes), classified as flap / lag / torsion /
axial by kinetic energy as ``structure/modes.py`` classifies the Hermite modes.  The comparison
with the Hermite blade on both thesis rotors is in docs/validation.md ("Exact beam against the
Hermite blade") and tests/test_exact_blade.py.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from activerotor.case import ArticulatedHub, Case
from activerotor.errors import InputError
from activerotor.structure.exact_beam import ExactBeam, Modes

__all__ = ["ExactBladeModes", "exact_blade", "exact_modes", "section_matrices"]

KINDS = ("flap", "lag", "torsion", "axial")


def section_matrices(props: dict[str, NDArray], rigid_ratio: float = 1e6,
                     extensible: bool = False) -> tuple[NDArray, NDArray]:
    """6x6 stiffness and mass of the exact beam (..., 6, 6) from the Hermite section
    properties ``props`` (``SectionData.at``, nondimensional; module docstring for the map).
    ``rigid_ratio`` times the largest of K22, K33, K55 stands for the shear stiffnesses and,
    unless ``extensible``, for EA."""
    k22, k33, k55 = (np.asarray(props[k], float) for k in ("K22", "K33", "K55"))
    shape = k22.shape
    big = rigid_ratio * np.maximum(np.maximum(k22, k33), k55)
    K = np.zeros(shape + (6, 6))
    K[..., 0, 0] = props["K11"] if extensible else big
    K[..., 1, 1] = K[..., 2, 2] = big
    K[..., 3, 3] = k55
    K[..., 4, 4] = k22
    K[..., 5, 5] = k33
    for (i, j), key, sign in (((0, 5), "K13", 1.0), ((0, 3), "K15", 1.0),
                              ((4, 3), "K25", -1.0), ((5, 3), "K35", 1.0)):
        K[..., i, j] = K[..., j, i] = sign * np.asarray(props[key], float)
    m = np.asarray(props["mass"], float)
    k1, k2, eg = (np.asarray(props[k], float) for k in ("km1_sq", "km2_sq", "eg"))
    M = np.zeros(shape + (6, 6))
    M[..., 0, 0] = M[..., 1, 1] = M[..., 2, 2] = m
    # m xi~ with xi = (0, eg, 0): [[0, 0, eg], [0, 0, 0], [-eg, 0, 0]] m
    M[..., 3, 2] = M[..., 2, 3] = m * eg
    M[..., 5, 0] = M[..., 0, 5] = -m * eg
    M[..., 3, 3] = m * (k1 + k2)
    M[..., 4, 4] = m * k1
    M[..., 5, 5] = m * k2
    return K, M


def exact_blade(case: Case, theta_75: float = 0.0, elements: int = 6, order: int = 5,
                rigid_ratio: float = 1e6) -> ExactBeam:
    """The exact beam of the blade of ``case`` at collective ``theta_75`` (rad), nondimensional
    (Omega = 1 about +z), root retention as the Hermite blade's (module docstring)."""
    if not isinstance(case, Case):
        raise InputError("case", type(case).__name__, "an activerotor Case (load_case(path))")
    if not (math.isfinite(theta_75) and abs(theta_75) <= math.radians(60.0)):
        raise InputError("theta_75", theta_75, "a collective pitch between -60 and 60 deg (rad)")
    rotor = case.rotor
    hub = rotor.hub
    release: tuple[int, ...] = ()
    if isinstance(hub, ArticulatedHub):
        if hub.lag_hinge_offset is not None and hub.lag_hinge_offset != hub.offset:
            raise InputError("rotor.hub.lag_hinge_offset", hub.lag_hinge_offset,
                             f"the flap hinge offset {hub.offset} with blade.model exact "
                             "(coincident hinges at the blade root)")
        for name in ("flap_spring", "lag_spring", "flap_damper", "lag_damper",
                     "pitch_flap_coupling"):
            if getattr(hub, name):
                raise InputError(f"rotor.hub.{name}", getattr(hub, name),
                                 "0 with blade.model exact (not yet in its root)")
        release = (4, 5)
    if rotor.pitch_link_stiffness is not None:
        raise InputError("rotor.pitch_link_stiffness", rotor.pitch_link_stiffness,
                         "unset (rigid) with blade.model exact (not yet in its root)")
    sec = case.sections()
    if np.any(np.asarray(sec.K44) != 0.0):
        raise InputError("blade.K44", float(np.max(np.abs(sec.K44))),
                         "0 with blade.model exact (no warping degree of freedom)")
    x_root = hub.root
    twist = case.twist_rad
    beta = case.precone_rad
    d = (math.cos(beta), 0.0, math.sin(beta))
    extensible = not sec.axial_rigid

    def matrices(s: float) -> tuple[NDArray, NDArray]:
        props = sec.at(np.array([x_root + s]))
        K, M = section_matrices(props, rigid_ratio, extensible)
        return K[0], M[0]

    return ExactBeam.straight(
        length=1.0 - x_root, stiffness=lambda s: matrices(s)[0], mass=lambda s: matrices(s)[1],
        elements=elements, order=order, twist_rate=twist,
        root=tuple(x_root * c for c in d), direction=d, root_release=release,
        pitch=theta_75 + (x_root - 0.75) * twist)


@dataclass(frozen=True)
class ExactBladeModes:
    """Rotating modes of the exact blade: ``frequencies`` (/rev, ascending), the ``kinds`` and
    ``orders`` (numbered within each kind) and the kinetic-energy ``fractions`` (n, 4: flap,
    lag, torsion, axial) of each mode, and the exact beam's :class:`Modes`."""

    frequencies: NDArray
    kinds: tuple[str, ...]
    orders: tuple[int, ...]
    fractions: NDArray
    modes: Modes

    def frequency(self, kind: str, order: int) -> float:
        for f, k, o in zip(self.frequencies, self.kinds, self.orders):
            if k == kind and o == order:
                return float(f)
        raise KeyError(f"no {kind} mode {order}")


def exact_modes(case: Case, pitch_deg: float = 0.0, count: int = 12, elements: int = 6,
                order: int = 5, rigid_ratio: float = 1e6) -> ExactBladeModes:
    """Rotating modes (/rev) of the exact beam of ``case``'s blade at collective ``pitch_deg``
    (theta_75), about the centrifugally loaded state at Omega = 1; classified by the kinetic
    energy q^H M q in the flap (z translation, rotation about y), lag (y, about z), torsion
    (about x) and axial (x) dofs of the hub frame."""
    beam = exact_blade(case, math.radians(pitch_deg), elements, order, rigid_ratio)
    res = beam.modes(rotor_speed=1.0, count=count)
    M = res.matrices[0]
    free = beam.free_dofs
    group = {0: 3, 1: 1, 2: 0, 3: 2, 4: 0, 5: 1}      # dof within the node -> KINDS index
    gid = np.array([group[int(k) % 6] for k in free])
    fractions = np.zeros((len(res.frequencies), 4))
    for i in range(len(res.frequencies)):
        q = res.shapes[i].ravel()[free]
        for g in range(4):
            sel = gid == g
            qs = q[sel]
            fractions[i, g] = float(np.real(np.conj(qs) @ M[np.ix_(sel, sel)] @ qs))
        fractions[i] /= fractions[i].sum()
    kinds = tuple(KINDS[int(np.argmax(f))] for f in fractions)
    count_of = {k: 0 for k in KINDS}
    orders = []
    for k in kinds:
        count_of[k] += 1
        orders.append(count_of[k])
    return ExactBladeModes(res.frequencies.copy(), kinds, tuple(orders), fractions, res)
