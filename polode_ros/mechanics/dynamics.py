# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Reduced dynamics in the paper's control-affine form (A.1).

With the state x = (q_i, qdot_i, z) -- the independent coordinates, their rates and the
force elements' internal states -- the velocity transform ``qdot = T(q) qdot_i`` with
``T = [I; -Gamma_d^-1 Gamma_i]`` and ``qddot = T qddot_i + g``::

    T^T M T qddot_i = T^T (Q_gravity - M g) - sum_e T^T grad(l_e)^T T_e + T^T Q_external
    z_dot = Z(x, u)

with T_e each element's tension, affine in its damping command.  That is ``xdot = Phi(x) +
Theta(x) u + y`` (A.1): for an ideal damper, column j of Theta is proportional to its stroke
velocity, so Theta vanishes at rest.  The mass matrix M is constant and diagonal in the
engine's coordinates.

Everything is computed by the compiled kernel (:mod:`.kernel`) from the element laws; the
batched functions here run it row by row for post-processing.
"""

from dataclasses import dataclass

import numba as nb
import numpy as np

from polode_ros.errors import ConstraintError
from polode_ros.mechanics import kernel
from polode_ros.mechanics.jit import follow_laws, JIT
from polode_ros.mechanics.kernel import NEWTON_TOL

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
    element_grad_r : (B, E, ni) reduced length gradients of every force element.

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
    element_grad_r: np.ndarray = None

    @property
    def y(self):
        """External term y of (A.1), shape (B, nx)."""
        nf = self.y_per_force.shape[-1]         # the force part of the inputs
        return np.einsum('bxf,bf->bx', self.y_per_force, self.force[:, :nf])

    def f(self, u):
        """Return xdot = Phi + Theta u + y for damping ``u`` (nd,) or (B, nd)."""
        u = np.asarray(u)
        return self.phi + np.einsum('bxj,...j->bx', self.theta, u) + self.y


def _forces(mech, force, batch):
    """Return the inputs as (batch, width): force magnitudes, then road heights, rates."""
    force = np.asarray(force, float)
    width = force.shape[-1] if force.ndim else 1
    if not force.size:
        width = 0
    if width not in (len(mech.forces), mech.n_inputs):
        raise ValueError(f'expected {len(mech.forces)} force magnitudes (or '
                         f'{mech.n_inputs} inputs with the road tracks), got {width}')
    if width == 0:
        return np.zeros((batch, 0))
    return np.broadcast_to(force.reshape(-1, width), (batch, width))


def evaluate(mech, x, force, qd_guess):
    """
    Evaluate Phi, Theta and y of (A.1) at states ``x``, one kernel call per row.

    Parameters
    ----------
    mech : Mechanism
        The compiled mechanism.
    x : ndarray, shape (B, nx)
        States (q_i, qdot_i, z).
    force : ndarray, shape (nf,) or (B, nf)
        Magnitudes of the mechanism's external forces along their directions, N.
    qd_guess : ndarray, shape (B, n - ni)
        Start of the Newton solve for the dependent coordinates.

    Returns
    -------
    Evaluation

    Raises
    ------
    ConstraintError
        If the rigid links cannot be closed at some row.

    """
    x = np.atleast_2d(np.asarray(x, float))
    if x.shape[1] != mech.nx:           # the kernel reads nx entries: refuse, never overrun
        raise ValueError(f'{mech.name}: a state has {mech.nx} entries, got {x.shape[1]}')
    forces = _forces(mech, force, x.shape[0])
    guess = np.broadcast_to(np.asarray(qd_guess, float), (x.shape[0], mech.dep.size))
    rows = []
    for k in range(x.shape[0]):
        res = kernel.evaluate_one(mech.model, kernel.as_row(x[k]),
                                  kernel.as_row(forces[k]),
                                  kernel.as_row(guess[k]), 0, NEWTON_TOL)
        if not res[-1]:
            raise ConstraintError('the rigid links cannot be closed at this state')
        rows.append(res)
    return _evaluation(mech, x, forces, rows)


def _evaluation(mech, x, forces, rows):
    if len(rows) == 1:          # one state (the controllers, every step): views, no copies
        phi, theta, ypf, mass_r, grad_e, _, ldots, q, qdot = (v[None] for v in rows[0][:9])
    else:
        phi, theta, ypf, mass_r, grad_e, _, ldots, q, qdot = (np.array(v) for v in
                                                              list(zip(*rows))[:9])
    uel = mech.model.uel
    return Evaluation(q, qdot, mass_r, grad_e[:, uel], ldots[:, uel], phi, theta, ypf, forces,
                      grad_e)


@follow_laws
@nb.njit(**JIT)
def linearized_problem(m, x, u_last, force, qd, tol, h, ctrl, fixed, scale, x_r, xdot_r):
    """
    Run steps 1-3 in compiled code: A, scaled B, ybar (A.16) but B u_r, x~, stroke speeds.

    ``drift`` = Phi(x) + Theta_fixed u_fixed + y at the measured state, for u_r (A.4) there.
    Returns (a, b, ybar_without_b_ur, drift, x_err, max_stroke_speed, q, ok).
    """
    phi, theta, ypf, grad_e, q, _, a, ok = kernel.linearize_one(
        m, x, u_last, force, qd, tol, h)
    ni = m.ind.size
    nx = x.size
    b = np.empty((nx, ctrl.size))
    for j in range(ctrl.size):
        for i in range(nx):
            b[i, j] = theta[i, ctrl[j]] * scale[j]
    speed = 0.0
    for j in range(ctrl.size):
        ld = 0.0
        for i in range(ni):
            ld += grad_e[m.uel[ctrl[j]], i] * x[ni + i]
        speed = max(speed, abs(ld))
    drift = phi + ypf @ force
    for j in range(fixed.size):
        drift += theta[:, fixed[j]] * u_last[fixed[j]]
    return a, b, drift - xdot_r + a @ (x_r - x), drift, x - x_r, speed, q, ok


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
        self.model = mech.model
        self.qd_last = mech.q0[mech.dep].copy()
        self.tol = NEWTON_TOL

    def reset(self):
        """Start the dependent coordinates' Newton iteration from the given geometry."""
        self.qd_last = self.mech.q0[self.mech.dep].copy()

    def carry_from(self, other):
        """Continue from another's last solution (a controller carried over)."""
        self.qd_last = other.qd_last.copy()

    def linearized_problem(self, x, u_last, force, ctrl, fixed, scale, x_r, xdot_r):
        """
        Return the successive LQR's linear problem at x (A.9, A.10, A.16), compiled.

        (a, b scaled by ``scale``, ybar without B u_r, drift, x~ = x - x_r, the controlled
        dampers' largest stroke speed, ok); see :func:`linearized_problem`.
        """
        a, b, ybar, drift, x_err, speed, q, ok = linearized_problem(
            self.model, x, u_last, force, self.qd_last, self.tol, COMPLEX_STEP, ctrl, fixed,
            scale, x_r, xdot_r)
        if ok:
            self.qd_last = q[self.mech.dep]
        return a, b, ybar, drift, x_err, speed, ok

    def initial_state(self):
        """Return the state of the given geometry at rest, internal states at their start."""
        mech = self.mech
        return np.concatenate([mech.q0[mech.ind], np.zeros(mech.ni), mech.z0])

    def evaluate(self, x, force):
        """
        Evaluate (A.1) at one state ``x`` (nx,); returns a batch-1 :class:`Evaluation`.

        Raises
        ------
        ConstraintError
            If the rigid links cannot be closed at ``x``.

        """
        x, force = kernel.as_row(x), kernel.as_row(force)
        res = kernel.evaluate_one(self.model, x, force, self.qd_last, 0, self.tol)
        if not res[-1]:
            raise ConstraintError('the rigid links cannot be closed at this state')
        self.qd_last = res[7][self.mech.dep]
        return _evaluation(self.mech, x[None], force[None], [res])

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
        a_mat = kernel.jacobian_one(self.model, kernel.as_row(x), kernel.as_row(u),
                                    kernel.as_row(force), self.qd_last, COMPLEX_STEP)
        return a_mat, ev


@dataclass
class Report:
    """
    Every force element's state and the energy terms along a trajectory (B rows).

    Attributes
    ----------
    lengths, rates, tension, energy, dissipation : (B, E)
        Length (m), elongation rate (m/s), tension (N, positive pulls), stored energy (J)
        and dissipated power (W) of each element.
    kinetic, gravity : (B,)
        Kinetic energy and gravity potential, J.
    external : (B,)
        Power of the external forces, W.
    road : (B,)
        Power the road's motion puts into the tires, sum of F_z w_dot, W (0 on a flat
        road).  The energy balance: d(kinetic + gravity + element energies)/dt = external
        + road - the elements' dissipation.

    """

    lengths: np.ndarray
    rates: np.ndarray
    tension: np.ndarray
    energy: np.ndarray
    dissipation: np.ndarray
    kinetic: np.ndarray
    gravity: np.ndarray
    external: np.ndarray
    road: np.ndarray = None

    def power(self):
        """Power each element delivers to the mechanism, -T l_dot (B, E), W."""
        return -self.tension * self.rates


def report(mech, q, qdot, u, x, force):
    """
    Evaluate the element laws' :class:`Report` at full coordinates (B, n).

    ``u`` (B, nd) or (nd,) are the applied commands, ``x`` (B, nx) the states (for their
    internal states), ``force`` (B, nf) or (nf,) the external force magnitudes (or the
    whole input vector with the road tracks, :attr:`Mechanism.n_inputs`).  The road's
    power on the tires is in the elements' :meth:`Report.power`, not in ``external``.
    """
    q = np.atleast_2d(np.asarray(q, float))
    qdot = np.atleast_2d(np.asarray(qdot, float))
    batch = q.shape[0]
    u = np.broadcast_to(np.asarray(u, float), (batch, len(mech.dampers)))
    x = np.broadcast_to(np.asarray(x, float), (batch, mech.nx))
    forces = _forces(mech, force, batch)
    rows = [kernel.report_one(mech.model, kernel.as_row(q[k]),
                              kernel.as_row(qdot[k]), kernel.as_row(u[k]),
                              kernel.as_row(x[k]), kernel.as_row(forces[k]))
            for k in range(batch)]
    lens, rates, tension, energy, diss, gravity, speed = (np.array(v) for v in zip(*rows))
    kinetic = 0.5 * np.sum(mech.mass_diag * qdot * qdot, axis=1)
    nf = len(mech.forces)
    external = np.sum(speed.reshape(batch, -1) * forces[:, :nf], axis=1)
    road = np.zeros(batch)
    if forces.shape[1] == mech.n_inputs and mech.roads:
        ew = mech.model.ew
        on = np.flatnonzero(ew >= 0)
        wdot = forces[:, nf + len(mech.roads) + ew[on]]
        road = np.sum(-tension[:, on] * wdot, axis=1)
    return Report(lens, rates, tension, energy, diss, kinetic, gravity, external, road)


def damper_powers(mech, x, u, force, qd_guess):
    """
    Power of each damper's generalized force as the dynamics applies it (B, nd), W.

    u_j q_dot_i^T M_r Theta_j: column j of Theta (A.1) is the acceleration per unit damping
    of damper j, so this is the power of the force the reduced dynamics gives the damper --
    negative when the damper dissipates, whatever sign slip (A.17) the form might carry.  A
    damper whose command acts through an internal state (an actuator lag) has a zero
    column; its power is :meth:`Report.power`.
    """
    x = np.atleast_2d(np.asarray(x, float))
    ev = evaluate(mech, x, force, qd_guess)
    ni = mech.ni
    u = np.broadcast_to(np.asarray(u, float), (x.shape[0], len(mech.dampers)))
    acc = np.einsum('bij,bjd->bid', ev.mass_r, ev.theta[:, ni:2 * ni, :])
    return u * np.einsum('bi,bid->bd', x[:, ni:2 * ni], acc)
