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
from polode_ros.mechanics.spatial import attitude as rotation

BAUMGARTE = 20.0          # 1/s: the rigid links' drift decays at this rate (and squared)


def initial_state(model):
    """Return the reference pose at rest: G at its file position, attitude identity."""
    return np.concatenate([model.x_g0, [1.0, 0.0, 0.0, 0.0], np.zeros(6), model.z0])


def unpack(x):
    """Return (x_G, q, v_G, omega_body, z) of a state."""
    return x[0:3], x[3:7], x[7:10], x[10:13], x[13:]


def link_geometry(rho, anchor, r, x_g, v_g, omega):
    """
    Return (n, w, s, s_dot, v_P, R rho) of one link (eq. 9, 31).

    ``r`` is the attitude's rotation matrix; ``omega`` in body axes.
    """
    arm = r @ rho
    d = x_g + arm - anchor
    s = float(np.linalg.norm(d))
    n = d / s
    v_p = v_g + r @ np.cross(omega, rho)
    w = np.concatenate([n, np.cross(rho, r.T @ n)])
    return n, w, s, float(n @ v_p), v_p, arm


def _law(module, p, s, s_dot, u, z):
    out = np.zeros(elements.OUT_SIZE)
    module.law(p, s, s_dot, u, z, out)
    return out


def element_terms(model, x):
    """
    Return, per force element, (w, s, s_dot, T at u = 0, dT/du, z rates at u = 0, d/du).

    Every element's law is affine in its command u (A.1).
    """
    x_g, q, v_g, omega, z = unpack(x)
    r = rotation.matrix(q)
    terms = []
    for e, module in enumerate(model.kinds):
        n, w, s, s_dot, _, _ = link_geometry(model.rho[e], model.anchor[e], r, x_g, v_g,
                                             omega)
        k0 = model.state_start[e]
        ze = z[k0:k0 + len(module.STATES)]
        zbuf = np.zeros(elements.MAX_STATES)
        zbuf[:ze.size] = ze
        out = _law(module, model.params[e], s, s_dot, 0.0, zbuf)
        dz0 = np.zeros(ze.size)
        dzu = np.zeros(ze.size)
        if ze.size:
            rows = np.zeros((elements.MAX_STATES, elements.OUT_SIZE))
            module.rate(model.params[e], s, s_dot, 0.0, zbuf, rows)
            dz0 = rows[:ze.size, 0].copy()
            dzu = rows[:ze.size, 3].copy()
        terms.append((w, s, s_dot, out[0], out[3], dz0, dzu))
    return terms


def external(model, t, q):
    """Return (force on G, torque in body axes) of the model's loads at time t."""
    force = model.mass * model.gravity
    torque = np.zeros(3)
    if 'force' in model.loads:
        amp, f = model.loads['force']
        force = force + amp * np.sin(2.0 * np.pi * f * t)
    if 'torque' in model.loads:
        amp, f = model.loads['torque']
        torque = rotation.matrix(q).T @ (amp * np.sin(2.0 * np.pi * f * t))
    return force, torque


def applied_forces(model, x, u, t):
    """Return the generalized force (F on G, tau in body axes) of elements and loads."""
    _, q, _, _, _ = unpack(x)
    force, torque = external(model, t, q)
    gen = np.concatenate([force, torque])
    cmd = np.zeros(model.n_elements)
    cmd[model.damper_index] = u
    for e, (w, _, _, t0, dtdu, _, _) in enumerate(element_terms(model, x)):
        gen -= (t0 + dtdu * cmd[e]) * w
    return gen


def constraint_rows(model, x):
    """Return (G, gamma, residual): w_r^T nu_dot = gamma_r, and s_r - L_r, per rigid link."""
    x_g, q, v_g, omega, _ = unpack(x)
    r = rotation.matrix(q)
    rows, gamma, resid = [], [], []
    for k in range(model.rigid_length.size):
        n, w, s, s_dot, v_p, arm = link_geometry(model.rigid_rho[k], model.rigid_anchor[k],
                                                 r, x_g, v_g, omega)
        # s_ddot = w . nu_dot + n . R (omega x (omega x rho)) + (|v_P|^2 - s_dot^2) / s
        centripetal = n @ (r @ np.cross(omega, np.cross(omega, model.rigid_rho[k])))
        curvature = (v_p @ v_p - s_dot * s_dot) / s
        err = s - model.rigid_length[k]
        rows.append(w)
        gamma.append(-centripetal - curvature - 2.0 * BAUMGARTE * s_dot
                     - BAUMGARTE ** 2 * err)
        resid.append(err)
    return np.array(rows).reshape(-1, 6), np.array(gamma), np.array(resid)


def _solve(model, x, rhs_columns):
    """Solve M nu_dot = Q + G^T lambda, G nu_dot = gamma for several right-hand sides."""
    mdiag = np.zeros((6, 6))
    mdiag[:3, :3] = model.mass * np.eye(3)
    mdiag[3:, 3:] = model.inertia
    g, gamma, _ = constraint_rows(model, x)
    nc = g.shape[0]
    kkt = np.zeros((6 + nc, 6 + nc))
    kkt[:6, :6] = mdiag
    kkt[:6, 6:] = -g.T
    kkt[6:, :6] = g
    rhs = np.zeros((6 + nc, len(rhs_columns)))
    for k, (q_gen, with_gamma) in enumerate(rhs_columns):
        rhs[:6, k] = q_gen
        if with_gamma:
            rhs[6:, k] = gamma
    sol = np.linalg.solve(kkt, rhs)
    return sol[:6], sol[6:]


def evaluate(model, x, t=0.0):
    """
    Return (phi, theta): dx/dt = phi + theta u (A.1) at state x and time t.

    ``theta`` has one column per damper: the state rates per unit of its command.
    """
    x_g, q, v_g, omega, z = unpack(x)
    force, torque = external(model, t, q)
    terms = element_terms(model, x)
    q0 = np.concatenate([force, torque - np.cross(omega, model.inertia @ omega)])
    cols = [(q0 - sum(t0 * w for (w, _, _, t0, _, _, _) in terms), True)]
    for e in model.damper_index:
        w, _, _, _, dtdu, _, _ = terms[e]
        cols.append((-dtdu * w, False))
    nu_dot, _ = _solve(model, x, cols)
    nx = model.n_states
    phi = np.zeros(nx)
    theta = np.zeros((nx, len(model.damper_index)))
    phi[0:3] = v_g
    phi[3:7] = rotation.rate(q, omega)
    phi[7:13] = nu_dot[:, 0]
    theta[7:13] = nu_dot[:, 1:]
    for e, module in enumerate(model.kinds):
        k0 = 13 + model.state_start[e]
        _, _, _, _, _, dz0, dzu = terms[e]
        phi[k0:k0 + dz0.size] = dz0
        if dzu.size and e in set(model.damper_index):
            j = int(np.flatnonzero(model.damper_index == e)[0])
            theta[k0:k0 + dzu.size, j] = dzu
    return phi, theta


def xdot(model, x, u, t=0.0):
    """Return dx/dt = phi + theta u."""
    phi, theta = evaluate(model, x, t)
    return phi + theta @ np.asarray(u, float)


def tensions(model, x, u):
    """Return the rigid links' multipliers (their tensions) at state x and command u."""
    _, q, _, omega, _ = unpack(x)
    gen = applied_forces(model, x, u, 0.0)
    gen[3:] -= np.cross(omega, model.inertia @ omega)
    _, lam = _solve(model, x, [(gen, True)])
    return lam[:, 0]


def energy(model, x):
    """Return (kinetic, potential) energy: the elements' stored energy and gravity's."""
    x_g, q, v_g, omega, z = unpack(x)
    kinetic = 0.5 * model.mass * v_g @ v_g + 0.5 * omega @ model.inertia @ omega
    potential = -model.mass * model.gravity @ x_g
    r = rotation.matrix(q)
    for e, module in enumerate(model.kinds):
        _, _, s, _, _, _ = link_geometry(model.rho[e], model.anchor[e], r, x_g, v_g, omega)
        k0 = model.state_start[e]
        zbuf = np.zeros(elements.MAX_STATES)
        zbuf[:len(module.STATES)] = z[k0:k0 + len(module.STATES)]
        potential += float(module.energy(model.params[e], s, zbuf))
    return float(kinetic), float(potential)


def damper_powers(model, x, u):
    """Return the power each force element puts into the body, W (<= 0 for a damper)."""
    cmd = np.zeros(model.n_elements)
    cmd[model.damper_index] = u
    return np.array([-(t0 + dtdu * cmd[e]) * s_dot for e, (_, _, s_dot, t0, dtdu, _, _)
                     in enumerate(element_terms(model, x))])


def project(model, x, iterations=4):
    """Return x with the rigid links' lengths and rates restored (position, then velocity)."""
    if model.rigid_length.size == 0:
        x = x.copy()
        x[3:7] = rotation.normalized(x[3:7])
        return x
    x = x.copy()
    x[3:7] = rotation.normalized(x[3:7])
    for _ in range(iterations):
        g, _, resid = constraint_rows(model, x)
        if np.max(np.abs(resid)) < 1e-14:
            break
        # a small displacement (dx_G, d theta_body) along G's rows: least norm
        delta = -g.T @ np.linalg.solve(g @ g.T, resid)
        x[0:3] += delta[:3]
        x[3:7] = rotation.normalized(rotation.product(x[3:7], rotation.exp_map(delta[3:])))
    g, _, _ = constraint_rows(model, x)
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
    """Return (t, X, U) of a run from x0: constant command ``u`` or ``policy(t, x)``."""
    n = int(round(duration / h))
    xs = np.zeros((n + 1, x0.size))
    us = np.zeros((n + 1, len(model.dampers)))
    xs[0] = project(model, x0)
    u_now = model.u_nominal if u is None else np.asarray(u, float)
    for k in range(n):
        if policy is not None:
            u_now = np.clip(policy(k * h, xs[k]), model.u_min, model.u_max)
        us[k] = u_now
        xs[k + 1] = step_rk4(model, xs[k], u_now, k * h, h)
    us[n] = u_now
    return np.arange(n + 1) * h, xs, us
