# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
What makes the paper different: instant centres, equivalent inertia, instant frequencies.

- :func:`dynamic_instant_centre` -- eq. 1, the fixed polode point of the body's motion.
- :func:`equivalent_inertia` -- eq. 2, the inertia tensor about the instant centre.
- :func:`kinematic_instant_centre` -- the instant centre the links alone allow, with chosen
  dampers treated as rigid links (RC, RC_1, RC_2 of the half car).
- :func:`modes` -- instantaneous natural frequencies and damping ratios of a linearization.
"""

from dataclasses import dataclass

import math

import numpy as np

OMEGA_MIN = 1e-3     # rad/s below which eq. 1 is reported undefined


def dynamic_instant_centre(x_g, v_g, omega, omega_min=OMEGA_MIN):
    """
    Instant centre of rotation x_IC = x_G + (omega x v_G) / |omega|^2 (eq. 1).

    Parameters
    ----------
    x_g : array_like, shape (..., 2)
        Position of the centre of mass.
    v_g : array_like, shape (..., 2)
        Velocity of the centre of mass.
    omega : array_like, shape (...)
        Angular velocity (about the out-of-plane axis).
    omega_min : float
        Below this |omega| the centre runs off to infinity (the paper's RC_D far away,
        Fig. 26) and is reported invalid.

    Returns
    -------
    point : ndarray, shape (..., 2)
        The instant centre where valid; x_G (finite) where not.
    valid : ndarray of bool, shape (...)

    """
    if np.ndim(omega) == 0 and len(x_g) == 2:       # one instant: the same law on scalars
        w, (x, y), (vx, vy) = float(omega), x_g, v_g
        ok = (math.isfinite(w) and abs(w) >= omega_min
              and all(math.isfinite(c) for c in (x, y, vx, vy)))
        if ok:
            return np.array([x - vy / w, y + vx / w]), np.True_
        return np.nan_to_num(np.array([x, y], float)), np.False_
    x_g = np.asarray(x_g, float)
    v_g = np.asarray(v_g, float)
    omega = np.asarray(omega, float)
    valid = np.isfinite(omega) & (np.abs(omega) >= omega_min)
    valid &= np.all(np.isfinite(x_g), axis=-1) & np.all(np.isfinite(v_g), axis=-1)
    safe = np.where(valid, omega, 1.0)
    # omega x v for omega = (0, 0, w): (-w v_y, w v_x) / w^2 = (-v_y, v_x) / w
    offset = np.stack([-v_g[..., 1], v_g[..., 0]], axis=-1) / safe[..., None]
    point = np.where(valid[..., None], x_g + offset, np.nan_to_num(x_g))
    return point, valid


def equivalent_inertia(mass, inertia_g, angle, x_ic, x_g):
    """
    Equivalent inertia tensor about the instant centre (eq. 2), fixed-frame axes.

    ``J_eq = R J'_G R^T + m (|d|^2 I - d d^T)`` with d = x_IC - x_G (in the plane, d_z = 0).

    Parameters
    ----------
    mass : float
        Body mass, kg.
    inertia_g : array_like, shape (3, 3)
        J'_G in the body frame.
    angle : array_like, shape (...)
        Body angle (rotation about z).
    x_ic : array_like, shape (..., 2)
        Instant centre.
    x_g : array_like, shape (..., 2)
        Centre of mass.

    Returns
    -------
    ndarray, shape (..., 3, 3)

    """
    angle = np.asarray(angle, float)
    c, s = np.cos(angle), np.sin(angle)
    rot = np.zeros(angle.shape + (3, 3))
    rot[..., 0, 0], rot[..., 0, 1], rot[..., 1, 0], rot[..., 1, 1] = c, -s, s, c
    rot[..., 2, 2] = 1.0
    d = np.zeros(angle.shape + (3,))
    d[..., :2] = np.asarray(x_ic, float) - np.asarray(x_g, float)
    d2 = np.sum(d * d, axis=-1)
    steiner = mass * (d2[..., None, None] * np.eye(3) - d[..., :, None] * d[..., None, :])
    return rot @ np.asarray(inertia_g, float) @ np.swapaxes(rot, -1, -2) + steiner


def body_inertia_tensor(body):
    """J'_G (3x3) of a body spec: in-plane part if given, J33 = its ``inertia``."""
    j = np.zeros((3, 3))
    if body.inertia_in_plane is not None:
        j11, j22, j12 = body.inertia_in_plane
        j[0, 0], j[1, 1], j[0, 1], j[1, 0] = j11, j22, j12, j12
    j[2, 2] = body.inertia
    return j


def body_motion(mech, q, qdot):
    """Position, velocity, angle and angular velocity of the diagnostics body (batched)."""
    ix, iy, ith = mech.diag_idx
    x_g = np.stack([q[..., ix], q[..., iy]], axis=-1)
    v_g = np.stack([qdot[..., ix], qdot[..., iy]], axis=-1)
    return x_g, v_g, q[..., ith], qdot[..., ith]


@dataclass
class KinematicCentre:
    """Result of :func:`kinematic_instant_centre`."""

    point: np.ndarray
    dof: int
    valid: bool
    j33: float


def kinematic_instant_centre(mech, q, locked=()):
    """
    Instant centre of the diagnostics body that the rigid links (and locked dampers) allow.

    With the named dampers treated as rigid links, the admissible velocities at ``q`` form a
    space of dimension ``dof``; when it is one, every admissible motion is a rotation of the
    body about one point, found here with eq. 1 from that velocity.

    Returns
    -------
    KinematicCentre
        ``valid`` is False where dof != 1 or the body only translates; ``j33`` is the body's
        polar moment of inertia about the centre (eq. 2, J33_eq).

    """
    q = np.asarray(q, float)
    basis = mech.velocity_space(q, locked)
    dof = basis.shape[1]
    body, _ = mech.bodies[mech.diagnostics_body]
    x_g, _, _, _ = body_motion(mech, q, q)
    if dof != 1:
        return KinematicCentre(np.asarray(x_g), dof, False, float('nan'))
    x_g, v_g, _, omega = body_motion(mech, q, basis[:, 0])
    scale = max(np.hypot(*v_g), abs(omega), 1e-300)
    point, valid = dynamic_instant_centre(x_g, v_g / scale, omega / scale, 1e-9)
    j33 = body.inertia + body.mass * float(np.sum((point - x_g) ** 2)) if valid else np.nan
    return KinematicCentre(point, dof, bool(valid), j33)


@dataclass
class Modes:
    """Instantaneous modes of a linearization: one entry per eigenvalue."""

    eigenvalues: np.ndarray
    frequency_hz: np.ndarray
    natural_hz: np.ndarray
    damping_ratio: np.ndarray
    roll_participation: np.ndarray

    def roll(self):
        """Index of the oscillatory mode with the largest roll participation, or None."""
        osc = np.flatnonzero(self.frequency_hz > 0)
        if not osc.size:
            return None
        return int(osc[np.argmax(self.roll_participation[osc])])


def modes(a_mat, roll_index=None):
    """
    Damped frequency |Im lambda|/2pi and damping ratio -Re lambda/|lambda| of ``a_mat``.

    Parameters
    ----------
    a_mat : array_like, shape (nx, nx)
        The linearization at the current state and damping.
    roll_index : int, optional
        Position of the roll angle in the state, used to rank modes by roll participation.

    Returns
    -------
    Modes
        Sorted by increasing damped frequency; real eigenvalues have frequency 0.

    """
    lam, vec = np.linalg.eig(np.asarray(a_mat, float))
    keep = lam.imag >= 0.0          # one of each conjugate pair
    lam, vec = lam[keep], vec[:, keep]
    nq = a_mat.shape[0] // 2
    pos = vec[:nq]
    norm = np.linalg.norm(pos, axis=0)
    norm[norm == 0.0] = 1.0
    part = np.abs(pos[roll_index]) / norm if roll_index is not None else np.zeros(lam.size)
    mag = np.abs(lam)
    zeta = np.where(mag > 0, -lam.real / np.where(mag > 0, mag, 1.0), 0.0)
    freq = np.abs(lam.imag) / (2 * np.pi)
    freq[np.abs(lam.imag) <= 1e-9 * np.maximum(mag, 1.0)] = 0.0
    order = np.argsort(freq, kind='stable')
    return Modes(lam[order], freq[order], mag[order] / (2 * np.pi), zeta[order], part[order])


def mode_instant_centre(mech, q, mode):
    """
    Instant centre of the diagnostics body moving in one mode of a linearization (eq. 1).

    Parameters
    ----------
    mech : Mechanism
        The model.
    q : array_like, shape (n,)
        Full coordinates the linearization was taken at.
    mode : array_like, shape (2 ni,)
        A (complex) eigenvector of A; its rate half gives the independent velocities.

    Returns
    -------
    point : ndarray, shape (2,)
        The instant centre of the mode's motion, phase-normalized so that the body's angular
        velocity is real.  NaN where the mode does not rotate the body.
    spread : float
        Size of the imaginary part of the normalized centre (m): 0 when every point of the
        body moves in phase and the centre stays put over the cycle; large when it wanders.

    """
    q = np.asarray(q, float)
    basis = mech.velocity_space(q)
    t_mat = basis @ np.linalg.inv(basis[mech.ind])      # qdot = T qdot_i
    qdot = t_mat @ np.asarray(mode)[mech.ni:]
    x_g, v_g, _, omega = body_motion(mech, q, qdot)
    if abs(omega) <= 1e-12 * max(1.0, float(np.max(np.abs(qdot)))):
        return np.full(2, np.nan), float('inf')
    w = v_g / omega                     # the body's velocity field at unit real rotation
    centre, _ = dynamic_instant_centre(x_g, w.real, 1.0)             # eq. 1
    return centre, float(np.hypot(*w.imag))


def linearize(mech, x, u, force=None):
    """
    Return A = df/dx (A.9), B = Theta (A.10) and the per-newton force input at (x, u).

    Returns
    -------
    a_mat : (nx, nx)
    b_mat : (nx, nd)
    y_per_force : (nx, nf)

    """
    from polode_ros.mechanics.dynamics import Dynamics
    force = np.zeros(len(mech.forces)) if force is None else force
    a_mat, ev = Dynamics(mech).jacobian(x, u, force)
    return a_mat, ev.theta[0], ev.y_per_force[0]


def rest_modes(mech, u=None):
    """Modes at the given geometry at rest with damping ``u`` (nominal by default)."""
    from polode_ros.mechanics.dynamics import Dynamics
    x0 = Dynamics(mech).initial_state()
    u = mech.u_nominal if u is None else np.asarray(u, float)
    a_mat, _, _ = linearize(mech, x0, u)
    return modes(a_mat, mech.independent.index('phi') if 'phi' in mech.independent else None)


def roll_frequency(mech, u=None):
    """Damped roll frequency (Hz) and damping ratio at rest; raises if no oscillatory mode."""
    m = rest_modes(mech, u)
    k = m.roll()
    if k is None:
        raise ValueError(f'{mech.name}: no oscillatory mode at this damping')
    return float(m.frequency_hz[k]), float(m.damping_ratio[k])
