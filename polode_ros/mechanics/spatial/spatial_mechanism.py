# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
A 3D body model as the controllers see a mechanism: minimal coordinates, (A.1), A and B.

The controllers (the successive LQR, the baselines) take a mechanism's state names, its
dampers and bounds, and its ``dynamics()``: an evaluator of Phi and Theta and of the
linear problem (A.9, A.10, A.16).  For a body in 3D the state they see is minimal,

    x = (x_G, y_G, z_G, phi, theta, psi, x_G_dot, y_G_dot, z_G_dot, phi_dot, theta_dot,
         psi_dot, z),

where (phi, theta, psi) is the rotation vector of the attitude from the reference pose
(equal to roll, pitch and yaw to first order) and the rates are the quasi-velocities
(v_G in world axes, omega in body axes: their names keep the planar convention).  Its
rate is the engine's through the rotation vector's kinematics,
d(rotvec)/dt = J_r(rotvec)^-1 omega.  The rigid links are not reduced here: a model the
controllers drive has none (the hexapod, the car body on eight links).
"""

import numpy as np
from polode_ros.mechanics.dynamics import Evaluation
from polode_ros.mechanics.spatial import attitude, spatial_dynamics as dyn

COORDINATES = ('x_G', 'y_G', 'z_G', 'phi', 'theta', 'psi')
STEP = 1e-7               # central differences of the linearization (error ~1e-9)


def rotation_vector(q):
    """Return the rotation vector (axis times angle) of a unit quaternion."""
    q = attitude.normalized(q)
    s = float(np.linalg.norm(q[1:]))
    if s < 1e-12:
        return 2.0 * q[1:]
    return 2.0 * np.arctan2(s, q[0]) * q[1:] / s


def rate_map(v):
    """Return J_r(v)^-1: d(rotation vector)/dt = J_r^-1 omega_body."""
    from polode_ros.mechanics.spatial.spatial_kernel import rate_map_into
    out = np.empty((3, 3))
    rate_map_into(np.ascontiguousarray(v, float), out)
    return out


class SpatialMechanism:
    """
    A :class:`.spatial_model.Body3D` with the interface of a planar mechanism.

    Parameters
    ----------
    model : Body3D

    """

    def __init__(self, model):
        if model.rigid_length.size:
            raise ValueError(f'{model.name}: the controllers drive models without rigid '
                             'links (their minimal coordinates are not reduced)')
        self.model = model
        self.name = model.name
        self.coordinates = list(COORDINATES)
        self.independent = list(COORDINATES)
        self.ni = self.n = 6
        self.ind = np.arange(6)
        self.dep = np.arange(0)
        self.q0 = np.concatenate([model.x_g0, np.zeros(3)])
        self.z0 = model.z0.copy()
        self.nx = 12 + self.z0.size
        self.dampers = list(model.dampers)
        self.u_min, self.u_max = model.u_min.copy(), model.u_max.copy()
        self.u_nominal = model.u_nominal.copy()
        self.forces = []
        self.n_inputs = 0
        self.damper_kinds = [model.kinds[e].__name__.rsplit('.', 1)[1]
                             for e in model.damper_index]
        self.state_labels = [f'{model.element_names[e]}.{s}'
                             for e, k in enumerate(model.kinds) for s in k.STATES]

    def state_names(self):
        """Return the state entries' names: coordinates, their rates, then z."""
        return (self.coordinates + [c + '_dot' for c in self.coordinates]
                + self.state_labels)

    def state_at(self, qi, vi=None, z=None):
        """Return x = (q, q_dot, z): rates 0 and internal states at start by default."""
        vi = np.zeros(6) if vi is None else np.asarray(vi, float)
        z = self.z0 if z is None else np.asarray(z, float)
        return np.concatenate([np.asarray(qi, float), vi, z])

    def full_state(self, x):
        """Return the engine's state (x_G, q, v_G, omega, z) of a minimal state."""
        x = np.asarray(x, float)
        return np.concatenate([x[0:3], attitude.exp_map(x[3:6]), x[6:12], x[12:]])

    def minimal_state(self, x_full):
        """Return the minimal state of the engine's state."""
        return np.concatenate([x_full[0:3], rotation_vector(x_full[3:7]), x_full[7:13],
                               x_full[13:]])

    def dynamics(self):
        """Return the evaluator the controllers use."""
        return SpatialDynamics(self)


class SpatialDynamics:
    """Phi, Theta and the successive LQR's linear problem in the minimal coordinates."""

    def __init__(self, mech):
        self.mech = mech
        self.model = mech.model

    def reset(self):
        """Nothing to forget: no dependent coordinates."""

    def carry_from(self, other):
        """Nothing to carry over."""

    def initial_state(self):
        """Return the reference pose at rest."""
        return self.mech.state_at(self.mech.q0)

    def _phi_theta(self, x):
        xf = self.mech.full_state(x)
        phi_f, theta_f = dyn.evaluate(self.model, xf)
        jr_inv = rate_map(x[3:6])
        phi = np.concatenate([phi_f[0:3], jr_inv @ xf[10:13], phi_f[7:13], phi_f[13:]])
        theta = np.vstack([theta_f[0:3], np.zeros((3, theta_f.shape[1])), theta_f[7:]])
        return phi, theta, xf

    def evaluate(self, x, force=None):
        """Evaluate (A.1) at one minimal state; returns a batch-1 evaluation."""
        x = np.asarray(x, float)
        phi, theta, xf = self._phi_theta(x)
        model = self.model
        grads, ldots = [], []
        for e in model.damper_index:
            w, _, s_dot = dyn.link_rate(model.rho[e], model.anchor[e], xf)
            grads.append(w)
            ldots.append(s_dot)
        mass = np.zeros((6, 6))
        mass[:3, :3] = model.mass * np.eye(3)
        mass[3:, 3:] = model.inertia
        return Evaluation(
            q=x[None, 0:6], qdot=x[None, 6:12], mass_r=mass[None],
            damper_grad_r=np.array(grads)[None], ldot=np.array(ldots)[None],
            phi=phi[None], theta=theta[None], y_per_force=np.zeros((1, x.size, 0)),
            force=np.zeros((1, 0)))

    def f(self, x, u, force=None):
        """Return xdot = Phi(x) + Theta(x) u at one minimal state."""
        phi, theta, _ = self._phi_theta(np.asarray(x, float))
        return phi + theta @ np.asarray(u, float)

    def linearized_problem(self, x, u_last, force, ctrl, fixed, scale, x_r, xdot_r):
        """
        Return the successive LQR's linear problem at x (A.9, A.10, A.16).

        (a, b scaled by ``scale``, ybar without B u_r, drift, x~ = x - x_r, the controlled
        dampers' largest stroke speed, ok): A by central differences of (A.1), compiled
        (:func:`.spatial_kernel.minimal_jacobian`).
        """
        from polode_ros.mechanics.spatial import spatial_kernel as kern
        x = np.ascontiguousarray(x, float)
        u = np.ascontiguousarray(u_last, float)
        m = self.model
        a = np.empty((x.size, x.size))
        phi = np.empty(x.size)
        theta = np.empty((x.size, u.size))
        fa, fh, ta, th = m.load_terms()
        kern.minimal_jacobian(x, u, STEP, m.mass, m.inertia, m.inv_inertia, m.gravity,
                              m.kind_index, m.params, m.rho, m.anchor, m.state_start,
                              m.state_count, m.damper_of, m.rigid_rho, m.rigid_anchor,
                              m.rigid_length, fa, fh, ta, th, dyn.BAUMGARTE, a, phi, theta)
        b = theta[:, ctrl] * scale
        drift = phi + theta[:, fixed] @ u[fixed]
        # the controlled dampers' stroke speeds: w_j . nu (eq. 31)
        xf = self.mech.full_state(x)
        speed = max((abs(dyn.link_rate(m.rho[m.damper_index[j]], m.anchor[m.damper_index[j]],
                                       xf)[2]) for j in ctrl), default=0.0)
        return a, b, drift - xdot_r + a @ (x_r - x), drift, x - x_r, speed, True
