# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Dynamics of a rigid body on telescopic links (§2.3), in the control-affine form (A.1).

State x = (x_G, q, v_G, omega, z): G in world axes, the attitude quaternion (body to
world, scalar first), G's velocity in world axes, the angular velocity in body axes, then
the elements' internal states.  nu = (v_G, omega) are the generalized velocities.

Link j joins the body point P_j (G to P_j is rho_j in body axes) to the anchor A_j; its
length s_j = |P_j - A_j| and unit direction n_j = (P_j - A_j) / s_j.  Eq. 9 and 31:

    v_Pj = v_G + R (omega x rho_j),   s_dot_j = n_j . v_Pj = w_j^T nu,
    w_j = (n_j, rho_j x R^T n_j),

so eq. 8/11 hold by construction.  A force element of tension T_j (its law, shared with
the planar engine) adds -T_j w_j to the generalized forces.  The Newton-Euler equations

    m dv_G/dt = F,   J domega/dt + omega x J omega = tau (body axes)

with the rigid links' constraints s_r = L_r at acceleration level (w_r^T dnu/dt = gamma_r,
their multipliers the links' tensions) give dnu/dt affine in the damping commands u:
dx/dt = Phi(x, t) + Theta(x) u.
"""

import numpy as np
from polode_ros.mechanics import elements
from polode_ros.mechanics.kernel import element_law
from polode_ros.mechanics.spatial import attitude as rotation, spatial_kernel as kern

BAUMGARTE = 20.0          # 1/s: the rigid links' drift decays at this rate (and squared)


def initial_state(model):
    """Return the reference pose at rest: G at its file position, attitude identity."""
    return np.concatenate([model.x_g0, [1.0, 0.0, 0.0, 0.0], np.zeros(6), model.z0])


def link_rate(rho, anchor, x):
    """Return (w, s, s_dot) of a link at state x: s_dot = w . nu (eq. 31)."""
    w = np.zeros(6)
    s, s_dot, _ = kern.link(np.asarray(rho, float), np.asarray(anchor, float),
                            kern.matrix(x[3:7]), x[0:3], x[7:10], x[10:13], w)
    return w, s, s_dot


def tension(model, e, s, s_dot, u, x):
    """Return the tension of element e by its law (shared with the planar engine)."""
    out = np.zeros(elements.OUT_SIZE)
    zout = np.zeros((elements.MAX_STATES, elements.OUT_SIZE))
    z = np.zeros(elements.MAX_STATES)
    k0, m = model.state_start[e], model.state_count[e]
    z[:m] = x[13 + k0:13 + k0 + m]
    element_law(model.kind_index[e], model.params[e], s, s_dot, float(u), z, out, zout, False)
    return float(out[0])


def evaluate(model, x, t=0.0):
    """
    Return (phi, theta): dx/dt = phi + theta u (A.1) at state x and time t.

    ``theta`` has one column per damper: the state rates per unit of its command.
    """
    phi = np.zeros(model.n_states)
    theta = np.zeros((model.n_states, len(model.dampers)))
    _evaluate(model, np.asarray(x, float), t, phi, theta)
    return phi, theta


def _evaluate(model, x, t, phi, theta):
    fa, fh, ta, th = model.load_terms()
    return kern.evaluate(x, float(t), model.mass, model.inertia, model.inv_inertia,
                         model.gravity,
                         model.kind_index, model.params, model.rho, model.anchor,
                         model.state_start, model.state_count, model.damper_of,
                         model.rigid_rho, model.rigid_anchor, model.rigid_length, fa, fh, ta,
                         th, BAUMGARTE, phi, theta)


def xdot(model, x, u, t=0.0):
    """Return dx/dt = phi + theta u."""
    phi, theta = evaluate(model, x, t)
    return phi + theta @ np.asarray(u, float)


def energy(model, x):
    """Return (kinetic, potential) energy: the elements' stored energy and gravity's."""
    k, p = kern.energy(np.asarray(x, float), model.mass, model.inertia, model.gravity,
                       model.kind_index, model.params, model.rho, model.anchor,
                       model.state_start, model.state_count)
    return float(k), float(p)


def potential_hessian(model, h=1e-4):
    """
    Return the potential energy's Hessian at the reference pose (6x6; the static stiffness).

    In (dx_G, d theta): G's displacement and a small rotation vector, world axes; a
    central second difference of the elements' and gravity's energy (error of order h^2).
    The pose is statically stable where it is positive definite.
    """
    x0 = initial_state(model)

    def potential(xi):
        x = x0.copy()
        x[0:3] += xi[:3]
        x[3:7] = rotation.exp_map(xi[3:])
        return energy(model, x)[1]

    e = np.eye(6) * h
    hess = np.zeros((6, 6))
    for i in range(6):
        for j in range(i, 6):
            hess[i, j] = hess[j, i] = (potential(e[i] + e[j]) - potential(e[i] - e[j])
                                       - potential(e[j] - e[i]) + potential(-e[i] - e[j])
                                       ) / (4.0 * h * h)
    return hess


def damper_powers(model, x, u):
    """Return the power each force element puts into the body, W (<= 0 for a damper)."""
    cmd = np.zeros(model.n_elements)
    cmd[model.damper_index] = u
    out = np.zeros(model.n_elements)
    for e in range(model.n_elements):
        _, s, s_dot = link_rate(model.rho[e], model.anchor[e], x)
        out[e] = -tension(model, e, s, s_dot, cmd[e], x) * s_dot
    return out


def constraint_rows(model, x):
    """Return (G, residual): the rigid links' rows w_r and their length errors s_r - L_r."""
    rows, resid = [], []
    for k in range(model.rigid_length.size):
        w, s, _ = link_rate(model.rigid_rho[k], model.rigid_anchor[k], x)
        rows.append(w)
        resid.append(s - model.rigid_length[k])
    return np.array(rows).reshape(-1, 6), np.array(resid)


def project(model, x, iterations=4):
    """Return x with the rigid links' lengths and rates restored (position, then velocity)."""
    x = x.copy()
    x[3:7] = rotation.normalized(x[3:7])
    if model.rigid_length.size == 0:
        return x
    for _ in range(iterations):
        g, resid = constraint_rows(model, x)
        if np.max(np.abs(resid)) < 1e-14:
            break
        # a small displacement (dx_G, d theta_body) along G's rows: least norm
        delta = -g.T @ np.linalg.solve(g @ g.T, resid)
        x[0:3] += delta[:3]
        x[3:7] = rotation.normalized(rotation.product(x[3:7], rotation.exp_map(delta[3:])))
    g, _ = constraint_rows(model, x)
    nu = x[7:13]
    x[7:13] = nu - g.T @ np.linalg.solve(g @ g.T, g @ nu)
    return x


def step_rk4(model, x, u, t, h):
    """Return the state after one classical Runge-Kutta step of h, projected (SO(3), links)."""
    k1 = xdot(model, x, u, t)
    k2 = xdot(model, x + 0.5 * h * k1, u, t + 0.5 * h)
    k3 = xdot(model, x + 0.5 * h * k2, u, t + 0.5 * h)
    k4 = xdot(model, x + h * k3, u, t + h)
    return project(model, x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4))


def simulate(model, x0, duration, h, u=None, policy=None):
    """
    Return (t, X, U) of a run from x0: constant command ``u`` or ``policy(t, x)``.

    A body without rigid links at a constant command runs in one compiled loop
    (:func:`.spatial_kernel.run`); otherwise each step is projected back onto the links.
    """
    n = int(round(duration / h))
    xs = np.zeros((n + 1, x0.size))
    us = np.zeros((n + 1, len(model.dampers)))
    xs[0] = project(model, x0)
    u_now = model.u_nominal if u is None else np.asarray(u, float)
    if policy is None and model.rigid_length.size == 0:
        fa, fh, ta, th = model.load_terms()
        kern.run(xs[0].copy(), n, float(h), np.ascontiguousarray(u_now, float), model.mass,
                 model.inertia, model.inv_inertia, model.gravity, model.kind_index,
                 model.params, model.rho, model.anchor, model.state_start,
                 model.state_count, model.damper_of, model.rigid_rho, model.rigid_anchor,
                 model.rigid_length, fa, fh, ta, th, BAUMGARTE, xs)
        us[:] = u_now
        return np.arange(n + 1) * h, xs, us
    for k in range(n):
        if policy is not None:
            u_now = np.clip(policy(k * h, xs[k]), model.u_min, model.u_max)
        us[k] = u_now
        xs[k + 1] = step_rk4(model, xs[k], u_now, k * h, h)
    us[n] = u_now
    return np.arange(n + 1) * h, xs, us
