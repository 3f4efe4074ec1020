# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The 3D engine's compiled evaluation: Phi and Theta of (A.1) at one state (§2.3).

The equations are those of :mod:`.spatial_dynamics` (its docstring); the element laws are
the planar engine's, dispatched by kind through :func:`polode_ros.mechanics.kernel.
element_law`.  Everything is in flat arrays so one call costs a few microseconds.
"""

import numba as nb
import numpy as np
from polode_ros.mechanics.elements import MAX_STATES, OUT_SIZE
from polode_ros.mechanics.jit import follow_laws, JIT
from polode_ros.mechanics.kernel import element_energy, element_law


def _compiled(fn):
    return follow_laws(nb.njit(**JIT)(fn))


@_compiled
def matrix(q):
    """Return R (body to world) of the unit quaternion q = (w, x, y, z)."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    r = np.empty((3, 3))
    r[0, 0] = 1 - 2 * (y * y + z * z)
    r[0, 1] = 2 * (x * y - w * z)
    r[0, 2] = 2 * (x * z + w * y)
    r[1, 0] = 2 * (x * y + w * z)
    r[1, 1] = 1 - 2 * (x * x + z * z)
    r[1, 2] = 2 * (y * z - w * x)
    r[2, 0] = 2 * (x * z - w * y)
    r[2, 1] = 2 * (y * z + w * x)
    r[2, 2] = 1 - 2 * (x * x + y * y)
    return r


@_compiled
def link(rho, anchor, r, x_g, v_g, omega, w):
    """
    Write w_j (eq. 31) into ``w``; return (s, s_dot, centripetal + curvature term).

    The last is n . R (omega x (omega x rho)) + (|v_P|^2 - s_dot^2) / s: what s_ddot has
    beside w . nu_dot.  Scalar arithmetic: no array is allocated.
    """
    # omega x rho and omega x (omega x rho), body axes
    c0 = omega[1] * rho[2] - omega[2] * rho[1]
    c1 = omega[2] * rho[0] - omega[0] * rho[2]
    c2 = omega[0] * rho[1] - omega[1] * rho[0]
    e0 = omega[1] * c2 - omega[2] * c1
    e1 = omega[2] * c0 - omega[0] * c2
    e2 = omega[0] * c1 - omega[1] * c0
    d0 = x_g[0] - anchor[0]
    d1 = x_g[1] - anchor[1]
    d2 = x_g[2] - anchor[2]
    v0, v1, v2 = v_g[0], v_g[1], v_g[2]
    a0 = a1 = a2 = 0.0
    for i in range(3):
        d0 += r[0, i] * rho[i]
        d1 += r[1, i] * rho[i]
        d2 += r[2, i] * rho[i]
    v0 += r[0, 0] * c0 + r[0, 1] * c1 + r[0, 2] * c2
    v1 += r[1, 0] * c0 + r[1, 1] * c1 + r[1, 2] * c2
    v2 += r[2, 0] * c0 + r[2, 1] * c1 + r[2, 2] * c2
    a0 = r[0, 0] * e0 + r[0, 1] * e1 + r[0, 2] * e2
    a1 = r[1, 0] * e0 + r[1, 1] * e1 + r[1, 2] * e2
    a2 = r[2, 0] * e0 + r[2, 1] * e1 + r[2, 2] * e2
    s = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    n0, n1, n2 = d0 / s, d1 / s, d2 / s
    # R^T n, then rho x R^T n
    b0 = r[0, 0] * n0 + r[1, 0] * n1 + r[2, 0] * n2
    b1 = r[0, 1] * n0 + r[1, 1] * n1 + r[2, 1] * n2
    b2 = r[0, 2] * n0 + r[1, 2] * n1 + r[2, 2] * n2
    w[0], w[1], w[2] = n0, n1, n2
    w[3] = rho[1] * b2 - rho[2] * b1
    w[4] = rho[2] * b0 - rho[0] * b2
    w[5] = rho[0] * b1 - rho[1] * b0
    s_dot = n0 * v0 + n1 * v1 + n2 * v2
    extra = (n0 * a0 + n1 * a1 + n2 * a2
             + (v0 * v0 + v1 * v1 + v2 * v2 - s_dot * s_dot) / s)
    return s, s_dot, extra


@_compiled
def evaluate(x, t, mass, inertia, inv_inertia, gravity, kinds, params, rho, anchor, state_start,
             state_count, damper_of, rigid_rho, rigid_anchor, rigid_length, force_amp,
             force_hz, torque_amp, torque_hz, baumgarte, phi, theta):
    """
    Write Phi (nx) and Theta (nx, nd) of (A.1) at x and time t; return the multipliers.

    ``damper_of[e]`` is the damper index of element e (-1 if it takes no command).
    """
    x_g = x[0:3]
    q = x[3:7]
    v_g = x[7:10]
    omega = x[10:13]
    z = x[13:]
    r = matrix(q)
    nd = theta.shape[1]
    ne = kinds.size
    nc = rigid_length.size
    # right-hand sides: column 0 the drift, column 1 + j the command of damper j
    rhs = np.zeros((6 + nc, 1 + nd))
    f = mass * gravity + force_amp * np.sin(2.0 * np.pi * force_hz * t)
    tau = r.T @ (torque_amp * np.sin(2.0 * np.pi * torque_hz * t))
    rhs[0:3, 0] = f
    j0 = inertia[0, 0] * omega[0] + inertia[0, 1] * omega[1] + inertia[0, 2] * omega[2]
    j1 = inertia[1, 0] * omega[0] + inertia[1, 1] * omega[1] + inertia[1, 2] * omega[2]
    j2 = inertia[2, 0] * omega[0] + inertia[2, 1] * omega[1] + inertia[2, 2] * omega[2]
    rhs[3, 0] = tau[0] - (omega[1] * j2 - omega[2] * j1)
    rhs[4, 0] = tau[1] - (omega[2] * j0 - omega[0] * j2)
    rhs[5, 0] = tau[2] - (omega[0] * j1 - omega[1] * j0)
    w = np.zeros(6)
    out = np.zeros(OUT_SIZE)
    zout = np.zeros((MAX_STATES, OUT_SIZE))
    zbuf = np.zeros(MAX_STATES)
    phi[:] = 0.0
    theta[:, :] = 0.0
    for e in range(ne):
        s, s_dot, _ = link(rho[e], anchor[e], r, x_g, v_g, omega, w)
        k0 = state_start[e]
        m = state_count[e]
        zbuf[:] = 0.0
        zbuf[:m] = z[k0:k0 + m]
        element_law(kinds[e], params[e], s, s_dot, 0.0, zbuf, out, zout, m > 0)
        for i in range(6):
            rhs[i, 0] -= out[0] * w[i]
        j = damper_of[e]
        if j >= 0:
            for i in range(6):
                rhs[i, 1 + j] -= out[3] * w[i]
        for k in range(m):
            phi[13 + k0 + k] = zout[k, 0]
            if j >= 0:
                theta[13 + k0 + k, j] = zout[k, 3]
    if nc == 0:                  # M is block-diagonal: no linear system to solve
        sol = np.empty((6, 1 + nd))
        sol[0:3] = rhs[0:3] / mass
        sol[3:6] = inv_inertia @ rhs[3:6]
        return _finish(q, v_g, omega, sol, phi, theta)
    kkt = np.zeros((6 + nc, 6 + nc))
    kkt[0:3, 0:3] = mass * np.eye(3)
    kkt[3:6, 3:6] = inertia
    for c in range(nc):
        s, s_dot, extra = link(rigid_rho[c], rigid_anchor[c], r, x_g, v_g, omega, w)
        for i in range(6):
            kkt[i, 6 + c] = -w[i]
            kkt[6 + c, i] = w[i]
        rhs[6 + c, 0] = (-extra - 2.0 * baumgarte * s_dot
                         - baumgarte * baumgarte * (s - rigid_length[c]))
    sol = np.linalg.solve(kkt, rhs)
    return _finish(q, v_g, omega, sol, phi, theta)


@_compiled
def _finish(q, v_g, omega, sol, phi, theta):
    """Write the kinematic rates and the solved accelerations; return the multipliers."""
    phi[0:3] = v_g
    phi[3] = -0.5 * (q[1] * omega[0] + q[2] * omega[1] + q[3] * omega[2])
    phi[4] = 0.5 * (q[0] * omega[0] + q[2] * omega[2] - q[3] * omega[1])
    phi[5] = 0.5 * (q[0] * omega[1] + q[3] * omega[0] - q[1] * omega[2])
    phi[6] = 0.5 * (q[0] * omega[2] + q[1] * omega[1] - q[2] * omega[0])
    phi[7:13] = sol[0:6, 0]
    theta[7:13, :] = sol[0:6, 1:]
    return sol[6:, 0].copy()


@_compiled
def energy(x, mass, inertia, gravity, kinds, params, rho, anchor, state_start,
           state_count):
    """Return (kinetic, potential): the elements' stored energy and gravity's."""
    x_g = x[0:3]
    v_g = x[7:10]
    omega = x[10:13]
    z = x[13:]
    r = matrix(x[3:7])
    kinetic = 0.5 * mass * (v_g @ v_g) + 0.5 * (omega @ (inertia @ omega))
    potential = -mass * (gravity @ x_g)
    w = np.zeros(6)
    zbuf = np.zeros(MAX_STATES)
    for e in range(kinds.size):
        s, _, _ = link(rho[e], anchor[e], r, x_g, v_g, omega, w)
        zbuf[:] = 0.0
        zbuf[:state_count[e]] = z[state_start[e]:state_start[e] + state_count[e]]
        potential += element_energy(kinds[e], params[e], s, zbuf)
    return kinetic, potential


@_compiled
def run(x0, n, h, u, mass, inertia, inv_inertia, gravity, kinds, params, rho, anchor, state_start,
        state_count, damper_of, rigid_rho, rigid_anchor, rigid_length, force_amp, force_hz,
        torque_amp, torque_hz, baumgarte, xs):
    """
    Write n classical Runge-Kutta steps of h from x0 at constant command u into xs.

    The quaternion is renormalized after each step (the attitude stays on SO(3)); the
    rigid links' drift is held by the Baumgarte terms of :func:`evaluate`.
    """
    nx = x0.size
    nd = u.size
    phi = np.zeros(nx)
    theta = np.zeros((nx, nd))
    ks = np.zeros((4, nx))
    xt = np.zeros(nx)
    xs[0] = x0
    for step in range(n):
        x = xs[step]
        t = step * h
        for stage in range(4):
            ts = t + (0.0 if stage == 0 else (0.5 * h if stage < 3 else h))
            c = 0.0 if stage == 0 else (0.5 * h if stage < 3 else h)
            for i in range(nx):
                xt[i] = x[i] + (c * ks[stage - 1, i] if stage > 0 else 0.0)
            evaluate(xt, ts, mass, inertia, inv_inertia, gravity, kinds, params, rho, anchor,
                     state_start, state_count, damper_of, rigid_rho, rigid_anchor,
                     rigid_length, force_amp, force_hz, torque_amp, torque_hz, baumgarte,
                     phi, theta)
            for i in range(nx):
                acc = phi[i]
                for j in range(nd):
                    acc += theta[i, j] * u[j]
                ks[stage, i] = acc
        nxt = xs[step + 1]
        for i in range(nx):
            nxt[i] = x[i] + h / 6.0 * (ks[0, i] + 2.0 * ks[1, i] + 2.0 * ks[2, i] + ks[3, i])
        qn = np.sqrt(nxt[3] ** 2 + nxt[4] ** 2 + nxt[5] ** 2 + nxt[6] ** 2)
        if nxt[3] < 0.0:
            qn = -qn
        for i in range(3, 7):
            nxt[i] = nxt[i] / qn


@_compiled
def exp_map_into(v, q):
    """Write the unit quaternion of the rotation vector v into q."""
    angle = np.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    if angle < 1e-12:
        norm = np.sqrt(1.0 + 0.25 * angle * angle)
        q[0] = 1.0 / norm
        for i in range(3):
            q[1 + i] = 0.5 * v[i] / norm
    else:
        q[0] = np.cos(0.5 * angle)
        s = np.sin(0.5 * angle) / angle
        for i in range(3):
            q[1 + i] = s * v[i]


@_compiled
def rate_map_into(v, out):
    """Write J_r(v)^-1 (d rotation vector / dt = J_r^-1 omega) into out (3x3)."""
    angle = np.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    k = np.zeros((3, 3))
    k[0, 1], k[0, 2], k[1, 0] = -v[2], v[1], v[2]
    k[1, 2], k[2, 0], k[2, 1] = -v[0], -v[1], v[0]
    if angle < 1e-8:
        c = 1.0 / 12.0
    else:
        c = 1.0 / angle ** 2 - (1.0 + np.cos(angle)) / (2.0 * angle * np.sin(angle))
    kk = k @ k
    for i in range(3):
        for j in range(3):
            out[i, j] = (1.0 if i == j else 0.0) + 0.5 * k[i, j] + c * kk[i, j]


@_compiled
def minimal_rates(xm, u, mass, inertia, inv_inertia, gravity, kinds, params, rho, anchor,
                  state_start, state_count, damper_of, rigid_rho, rigid_anchor,
                  rigid_length, force_amp, force_hz, torque_amp, torque_hz, baumgarte,
                  phi_m, theta_m):
    """
    Write Phi and Theta of the minimal state (G, rotation vector, v_G, omega, z) at t = 0.

    The engine's (A.1) at the full state, the rotation vector's rate J_r^-1 omega.
    """
    nz = xm.size - 12
    nd = theta_m.shape[1]
    xf = np.empty(13 + nz)
    xf[0:3] = xm[0:3]
    q = np.empty(4)
    exp_map_into(xm[3:6], q)
    xf[3:7] = q
    xf[7:13] = xm[6:12]
    xf[13:] = xm[12:]
    phi = np.empty(13 + nz)
    theta = np.empty((13 + nz, nd))
    evaluate(xf, 0.0, mass, inertia, inv_inertia, gravity, kinds, params, rho, anchor,
             state_start, state_count, damper_of, rigid_rho, rigid_anchor, rigid_length,
             force_amp, force_hz, torque_amp, torque_hz, baumgarte, phi, theta)
    jr = np.empty((3, 3))
    rate_map_into(xm[3:6], jr)
    phi_m[0:3] = phi[0:3]
    phi_m[3:6] = jr @ xm[9:12]
    phi_m[6:] = phi[7:]
    theta_m[0:3] = theta[0:3]
    theta_m[3:6] = 0.0
    theta_m[6:] = theta[7:]


@_compiled
def minimal_jacobian(xm, u, step, mass, inertia, inv_inertia, gravity, kinds, params, rho,
                     anchor, state_start, state_count, damper_of, rigid_rho, rigid_anchor,
                     rigid_length, force_amp, force_hz, torque_amp, torque_hz, baumgarte,
                     a, phi_m, theta_m):
    """Write A = d(Phi + Theta u)/dx (A.9) by central differences, and Phi, Theta at xm."""
    nx = xm.size
    nd = u.size
    ph = np.empty(nx)
    th = np.empty((nx, nd))
    xp = xm.copy()
    for i in range(nx):
        xp[i] = xm[i] + step
        minimal_rates(xp, u, mass, inertia, inv_inertia, gravity, kinds, params, rho,
                      anchor, state_start, state_count, damper_of, rigid_rho, rigid_anchor,
                      rigid_length, force_amp, force_hz, torque_amp, torque_hz, baumgarte,
                      ph, th)
        fp = ph + th @ u
        xp[i] = xm[i] - step
        minimal_rates(xp, u, mass, inertia, inv_inertia, gravity, kinds, params, rho,
                      anchor, state_start, state_count, damper_of, rigid_rho, rigid_anchor,
                      rigid_length, force_amp, force_hz, torque_amp, torque_hz, baumgarte,
                      ph, th)
        a[:, i] = (fp - (ph + th @ u)) / (2.0 * step)
        xp[i] = xm[i]
    minimal_rates(xm, u, mass, inertia, inv_inertia, gravity, kinds, params, rho, anchor,
                  state_start, state_count, damper_of, rigid_rho, rigid_anchor, rigid_length,
                  force_amp, force_hz, torque_amp, torque_hz, baumgarte, phi_m, theta_m)
