# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Reduced dynamics in the paper's control-affine form (A.1).

With the state x = (q_i, qdot_i) of the independent coordinates, the velocity transform
``qdot = T(q) qdot_i`` with ``T = [I; -Gamma_d^-1 Gamma_i]`` and ``qddot = T qddot_i + g``::

    T^T M T qddot_i = T^T (Q_gravity + Q_springs - M g) - sum_j u_j T^T grad(l_j)^T ldot_j
                      + T^T Q_external

which is ``xdot = Phi(x) + Theta(x) u + y`` (A.1): column j of Theta is proportional to damper
j's stroke velocity ``ldot_j``, so Theta vanishes at rest.  The mass matrix M is constant and
diagonal in the engine's coordinates.  All functions are batched over a leading axis and
complex-step safe.
"""

from dataclasses import dataclass

import numpy as np

from polode_ros.errors import ConstraintError
from polode_ros.mechanics import kernel
from polode_ros.mechanics.mechanism import NEWTON_TOL

COMPLEX_STEP = 1e-30


@dataclass
class Evaluation:
    """
    One batched evaluation of the reduced dynamics (every array has a leading batch axis).

    Attributes
    ----------
    q, qdot : (B, n) full coordinates and velocities.
    mass_r : (B, ni, ni) reduced mass matrix T^T M T.
    damper_grad_r : (B, nd, ni) reduced damper length gradients grad(l_j) T.
    ldot : (B, nd) damper stroke velocities.
    phi : (B, nx) drift Phi(x) of (A.1).
    theta : (B, nx, nd) control matrix Theta(x) of (A.1).
    y_per_force : (B, nx, nf) external term y of (A.1) per newton of each external force.
    force : (B, nf) the external force magnitudes of this evaluation.

    """

    q: np.ndarray
    qdot: np.ndarray
    mass_r: np.ndarray
    damper_grad_r: np.ndarray
    ldot: np.ndarray
    phi: np.ndarray
    theta: np.ndarray
    y_per_force: np.ndarray
    force: np.ndarray

    @property
    def y(self):
        """External term y of (A.1), shape (B, nx)."""
        return np.einsum('bxf,bf->bx', self.y_per_force, self.force)

    def f(self, u):
        """Return xdot = Phi + Theta u + y for damping ``u`` (nd,) or (B, nd)."""
        u = np.asarray(u)
        return self.phi + np.einsum('bxj,...j->bx', self.theta, u) + self.y


def _velocity_transform(mech, q, pos, jp):
    """T (B, n, ni), link differences and the constraint Jacobian's dependent block."""
    la, lb = mech.link_a, mech.link_b
    batch = q.shape[0]
    t_mat = np.zeros((batch, mech.n, mech.ni), dtype=q.dtype)
    t_mat[:, mech.ind, np.arange(mech.ni)] = 1.0
    if not mech.dep.size:
        return t_mat, None, None
    d = pos[:, la] - pos[:, lb]
    gq = 2.0 * np.einsum('bei,bein->ben', d, jp[:, la] - jp[:, lb])
    gd = gq[:, :, mech.dep]
    t_mat[:, mech.dep, :] = -np.linalg.solve(gd, gq[:, :, mech.ind])
    return t_mat, d, gd


def evaluate(mech, x, force, qd_guess, iterations=None):
    """
    Evaluate Phi, Theta and y of (A.1) at states ``x``.

    Parameters
    ----------
    mech : Mechanism
        The compiled mechanism.
    x : ndarray, shape (B, nx)
        States (q_i, qdot_i).
    force : ndarray, shape (nf,) or (B, nf)
        Magnitudes of the mechanism's external forces along their directions, N.
    qd_guess : ndarray, shape (B, n - ni)
        Start of the Newton solve for the dependent coordinates.
    iterations : int, optional
        Fixed Newton iteration count (complex step); see ``Mechanism.solve_dependent``.

    Returns
    -------
    Evaluation

    """
    ni = mech.ni
    qi, vi = x[:, :ni], x[:, ni:]
    q = mech.solve_dependent(qi, qd_guess, iterations)
    pos, rot = mech.point_positions(q)
    jp = mech.point_jacobians(rot)
    t_mat, d, gd = _velocity_transform(mech, q, pos, jp)
    qdot = np.einsum('bnk,bk->bn', t_mat, vi)

    # Quadratic velocity term of the constraints: Gamma_q qddot + gamma = 0.
    acc = np.zeros_like(q)
    if mech.dep.size:
        la, lb = mech.link_a, mech.link_b
        vp = np.einsum('bpin,bn->bpi', jp[:, np.concatenate([la, lb])], qdot)
        nl = la.size
        qde = np.concatenate([qdot, np.zeros_like(qdot[:, :1])], axis=1)
        w2 = qde[:, mech.p_th] ** 2
        centripetal = -w2[..., None] * rot
        dv = vp[:, :nl] - vp[:, nl:]
        dc = centripetal[:, la] - centripetal[:, lb]
        gamma = 2.0 * (np.sum(dv * dv, axis=-1) + np.sum(d * dc, axis=-1))
        acc[:, mech.dep] = -np.linalg.solve(gd, gamma[..., None])[..., 0]

    # Generalized forces: gravity at each body's centre of mass, springs along their axes.
    gen = np.einsum('bpin,pi->bn', jp[:, mech.com_points], mech.com_weights)
    if mech.springs:
        _, ls, gs = mech.distance_terms(pos, jp, mech.spring_a, mech.spring_b)
        tension = mech.spring_k * ls - mech.spring_offset
        gen = gen - np.einsum('be,ben->bn', tension, gs)
    gen = gen - mech.mass_diag * acc

    _, _, gdamp = mech.distance_terms(pos, jp, mech.damper_a, mech.damper_b)
    grad_r = np.einsum('ben,bnk->bek', gdamp, t_mat)
    ldot = np.einsum('bek,bk->be', grad_r, vi)

    # Generalized force of each external force per newton along its direction (B, n, nf).
    ext = np.einsum('bfin,fi->bnf', jp[:, mech.force_points], mech.force_dirs)
    nf = ext.shape[2]

    mass_r = np.einsum('bnk,n,bnl->bkl', t_mat, mech.mass_diag, t_mat)
    cols = np.concatenate([
        np.einsum('bnk,bn->bk', t_mat, gen)[..., None],
        np.einsum('bnk,bnf->bkf', t_mat, ext),
        -np.swapaxes(grad_r, 1, 2) * ldot[:, None, :],
    ], axis=2)
    sol = np.linalg.solve(mass_r, cols)
    phi = np.concatenate([vi, sol[:, :, 0]], axis=1)
    rest = np.concatenate([np.zeros_like(sol[:, :, 1:]), sol[:, :, 1:]], axis=1)
    force = np.broadcast_to(np.asarray(force, float).reshape(-1, nf) if nf else
                            np.zeros((1, 0)), (x.shape[0], nf))
    return Evaluation(q, qdot, mass_r, grad_r, ldot, phi, rest[:, :, nf:],
                      rest[:, :, :nf], force)


class Dynamics:
    """
    One state at a time, through the compiled kernel (:mod:`.kernel`).

    It keeps the last dependent-coordinate solution as the Newton start, so successive
    calls along a trajectory cost one or two Newton iterations.

    Parameters
    ----------
    mech : Mechanism
        The compiled mechanism.

    """

    def __init__(self, mech):
        self.mech = mech
        self.arrays = kernel.mechanism_arrays(mech)
        self.qd_last = mech.q0[mech.dep].copy()
        self.tol = NEWTON_TOL

    def initial_state(self):
        """Return the state of the given geometry at rest."""
        return np.concatenate([self.mech.q0[self.mech.ind], np.zeros(self.mech.ni)])

    def evaluate(self, x, force):
        """
        Evaluate (A.1) at one state ``x`` (nx,); returns a batch-1 :class:`Evaluation`.

        Raises
        ------
        ConstraintError
            If the rigid links cannot be closed at ``x``.

        """
        x = np.asarray(x, float)
        force = np.asarray(force, float)
        phi, theta, ypf, mass_r, grad_r, q, qdot, ok = kernel.evaluate_one(
            x, force, self.qd_last, 0, self.tol, *self.arrays)
        if not ok:
            raise ConstraintError('the rigid links cannot be closed at this state')
        self.qd_last = q[self.mech.dep]
        ldot = grad_r @ x[self.mech.ni:]
        return Evaluation(q[None], qdot[None], mass_r[None], grad_r[None], ldot[None],
                          phi[None], theta[None], ypf[None], force[None])

    def f(self, x, u, force):
        """Return xdot = Phi(x) + Theta(x) u + y (A.1) at one state."""
        return self.evaluate(x, force).f(u)[0]

    def jacobian(self, x, u, force):
        """
        Return A = d(Phi + Theta u + y)/dx at (x, u) (A.9) by complex-step derivatives.

        Complex steps give the derivative to rounding error (no truncation error, no
        subtractive cancellation), through the same code as the function itself.

        Returns
        -------
        a_mat : ndarray, shape (nx, nx)
        ev : Evaluation
            The real evaluation at ``x`` (its ``theta`` is B of (A.10)).

        """
        ev = self.evaluate(x, force)
        a_mat = kernel.jacobian_one(np.asarray(x, float), np.asarray(u, float),
                                    np.asarray(force, float), self.qd_last, COMPLEX_STEP,
                                    *self.arrays)
        return a_mat, ev


def batch_jacobian(mech, x, u, force, qd):
    """Compute the complex-step Jacobian with the batched numpy :func:`evaluate` (tests)."""
    nx = mech.nx
    xc = np.asarray(x, complex)[None] + 1j * COMPLEX_STEP * np.eye(nx)
    qdc = np.repeat(np.asarray(qd, complex)[None], nx, axis=0)
    evc = evaluate(mech, xc, force, qdc, iterations=2)
    return evc.f(np.asarray(u, float)).imag.T / COMPLEX_STEP


def mechanical_energy(mech, q, qdot):
    """Kinetic, spring and gravity energy at full coordinates (B, n); each (B,)."""
    pos, _ = mech.point_positions(q)
    kinetic = 0.5 * np.sum(mech.mass_diag * qdot * qdot, axis=1)
    spring = np.zeros(q.shape[0])
    if mech.springs:
        d = pos[:, mech.spring_a] - pos[:, mech.spring_b]
        stretch = np.sqrt(np.sum(d * d, axis=-1)) - mech.spring_len0
        spring = np.sum(0.5 * mech.spring_k * stretch ** 2 - mech.spring_preload * stretch,
                        axis=1)
    gravity = -np.einsum('bpi,pi->b', pos[:, mech.com_points], mech.com_weights)
    return kinetic, spring, gravity


def stroke_velocities(mech, q, qdot):
    """Stroke velocity of every damper at full coordinates (B, n): (B, nd), m/s."""
    pos, rot = mech.point_positions(q)
    jp = mech.point_jacobians(rot)
    _, _, gd = mech.distance_terms(pos, jp, mech.damper_a, mech.damper_b)
    return np.einsum('ben,bn->be', gd, qdot)


def powers(mech, q, qdot, u, force):
    """Power of the external forces and power dissipated by the dampers (B,) each (W)."""
    external = np.zeros(q.shape[0])
    if mech.forces:
        _, rot = mech.point_positions(q)
        jp = mech.point_jacobians(rot)
        vp = np.einsum('bfin,bn->bfi', jp[:, mech.force_points], qdot)
        external = np.einsum('bfi,fi,bf->b', vp, mech.force_dirs, np.atleast_2d(force))
    ldot = stroke_velocities(mech, q, qdot)
    dissipated = np.sum(np.atleast_2d(u) * ldot * ldot, axis=1)
    return external, dissipated


def static_generalized_forces(mech, preload, auto):
    """
    Reduced static forces at the given geometry, for preload resolution.

    Returns the reduced generalized force of gravity and the fixed preloads, and the
    reduced force per newton of compression of each spring in ``auto``.
    """
    q = mech.q0[None]
    pos, rot = mech.point_positions(q)
    jp = mech.point_jacobians(rot)
    t_mat, _, _ = _velocity_transform(mech, q, pos, jp)
    gen = np.einsum('bpin,pi->bn', jp[:, mech.com_points], mech.com_weights)[0]
    _, _, gs = mech.distance_terms(pos, jp, mech.spring_a, mech.spring_b)
    gen = gen + np.einsum('e,en->n', np.asarray(preload) * (1 - np.isin(
        np.arange(len(preload)), auto)), gs[0])
    per_unit = gs[0, auto].T
    return t_mat[0].T @ gen, t_mat[0].T @ per_unit
