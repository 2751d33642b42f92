"""Section loads of the blade structure: elastic generalized stresses and rigid-section inertia
(Kim 2005, Sec. 2.2 and App. A-B).

* :func:`elastic_stress` -- strains eps = [u_e', kappa_f, kappa_l, phi'', tau] with the exact
  rotation of the section by theta_1 = theta + phi, kappa_f = w'' cos theta_1 - v'' sin theta_1,
  kappa_l = v'' cos theta_1 + w'' sin theta_1 (A.33-A.40) and the kinematic twist rate
  tau = phi' + w' v''; the generalized stress Q = (d eps / d F)^T K eps conjugate to the fields
  F (Eq. 2.51).  Linearised, it gives the strain energy of structure/blade.py (Eqs. 2.52-2.61).
* :func:`inertial_loads` -- d'Alembert loads of a rigid cross-section with mass m per length,
  chordwise c.g. offset e_g (toward the leading edge) and mass radii of gyration km1 (about the
  chord) and km2 (about the normal), all about the elastic axis: a mass element at
  d = eta e2 + zeta e3 has the absolute acceleration a(r) + a(d), so that

      f = -m [a(r) + e_g a(e2)],     moment about the elastic axis
      M = -m e_g e2 x a(r) - m [km2^2 e2 x a(e2) + km1^2 e3 x a(e3)],

  with a(.) the absolute acceleration of a point or of a body-fixed director in the rotating
  frame.  The thesis's ordering drops the bending rotary inertia (km^2 ~ eps, Table 2.2); with
  ``rotary_inertia=False`` (its default) the km terms are kept only as the torsional inertia and
  propeller moment -m km^2 theta_1'' - m (km2^2 - km1^2) cos^2(beta_p) sin theta_1 cos theta_1
  about e1 (the energy of structure/blade.py), returned separately as ``twist_moment``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from activerotor.structure.beam import P, P1, P2, U1, V2, W1, W2

__all__ = ["elastic_stress", "inertial_loads"]


def _cross(a: NDArray, b: NDArray) -> NDArray:
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def elastic_stress(F: NDArray, theta1: NDArray, Kc: NDArray,
                   cos_sin: tuple[NDArray, NDArray] | None = None) -> NDArray:
    """Elastic generalized stress Q (..., 11) conjugate to the fields F (..., 11) for the
    section stiffness Kc (n_x, 5, 5) of (2.51) and the total pitch theta1 (rad); ``cos_sin``:
    cos and sin of theta1 if the caller has them."""
    c1, s1 = (np.cos(theta1), np.sin(theta1)) if cos_sin is None else cos_sin
    v2, w2, w1 = F[..., V2], F[..., W2], F[..., W1]
    kf = w2 * c1 - v2 * s1
    kl = v2 * c1 + w2 * s1
    tau = F[..., P1] + w1 * v2
    eps = (F[..., U1], kf, kl, F[..., P2], tau)
    # sig = K eps over the nonzero entries of the section stiffness
    sig = [0.0] * 5
    nonzero = np.any(Kc, axis=0).tolist()
    for a in range(5):
        for b in range(5):
            if nonzero[a][b]:
                sig[a] = sig[a] + Kc[:, a, b] * eps[b]
    Q = np.zeros(F.shape)
    Q[..., U1] = sig[0]
    Q[..., W2] = c1 * sig[1] + s1 * sig[2]
    Q[..., V2] = -s1 * sig[1] + c1 * sig[2] + w1 * sig[4]
    Q[..., P] = -kl * sig[1] + kf * sig[2]
    Q[..., P2] = sig[3]
    Q[..., P1] = sig[4]
    Q[..., W1] = v2 * sig[4]
    return Q


def inertial_loads(kin, mass: NDArray, eg: NDArray, km1_sq: NDArray, km2_sq: NDArray,
                   rotary_inertia: bool) -> tuple[NDArray, NDArray, NDArray]:
    """d'Alembert force (n_t, n_x, 3), moment about the elastic axis (n_t, n_x, 3) and twist
    moment about e1 conjugate to theta_1 (n_t, n_x) of the rigid sections, from the exact
    kinematics ``kin`` (aero.blade_element.SectionKinematics).  Per unit length, nondimensional
    by m0 Omega^2 R (forces) and m0 Omega^2 R^2 (moments)."""
    m = mass[None, :, None]
    e2, e3 = kin.T[..., 1, :], kin.T[..., 2, :]
    a_r = kin.accel
    g = (m * eg[None, :, None])
    if np.any(eg):
        a2 = kin.accel_e2
        force = -m * a_r - g * a2
        moment = -g * _cross(e2, a_r)
    else:
        force = -m * a_r
        moment = np.zeros(force.shape)
    k1, k2 = km1_sq[None, :, None], km2_sq[None, :, None]
    if rotary_inertia:
        a2, a3 = kin.accel_e2, kin.accel_e3
        moment = moment - m * (k2 * _cross(e2, a2) + k1 * _cross(e3, a3))
        twist = np.zeros(kin.theta1.shape)
    else:
        cb2 = np.cos(kin.precone) ** 2
        s1 = np.sin(kin.theta1) if kin.sin_theta1 is None else kin.sin_theta1
        c1 = np.cos(kin.theta1) if kin.cos_theta1 is None else kin.cos_theta1
        twist = -mass * (km1_sq + km2_sq) * kin.theta1_dd \
            - mass * (km2_sq - km1_sq) * cb2 * s1 * c1
    return force, moment, twist


class SectionLoads:
    """External section loads per unit length at the quadrature points, undeformed blade frame:
    ``force`` (n_t, n_x, 3) on the elastic axis, ``moment`` (n_t, n_x, 3) about it, and
    ``twist`` (n_t, n_x), a moment conjugate to the total pitch theta_1 alone.  Contributions
    (inertia, aerodynamics, flaps, actuation) add up with ``+``; ``diagnostics`` carries named
    per-point arrays of a contribution (angle of attack, circulation ...)."""

    __slots__ = ("force", "moment", "twist", "diagnostics")

    def __init__(self, force: NDArray, moment: NDArray, twist: NDArray | None = None,
                 diagnostics: dict | None = None) -> None:
        self.force = force
        self.moment = moment
        self.twist = np.zeros(force.shape[:-1]) if twist is None else twist
        self.diagnostics = dict(diagnostics or {})

    def __add__(self, other: "SectionLoads") -> "SectionLoads":
        return SectionLoads(self.force + other.force, self.moment + other.moment,
                            self.twist + other.twist, {**self.diagnostics, **other.diagnostics})
