# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Compiled h(x, u, F) of one sensor and its Jacobian: the laws of :mod:`.sensors`, once.

An IMU or accelerometer at a point P of a body reads the specific force in the body's axes
and (an IMU) the body's angular rate::

    f_P = R(theta)^T (a_P + a_frame - g),     omega = theta_dot

with a_P the point's acceleration in the road frame from the full accelerations
q_ddot = T q_ddot_i + q_ddot_links (the engine's velocity transform and the links'
quadratic velocity term, as :func:`.kernel.evaluate_one` returns them) and
q_ddot_i = f(x, u, F) of (A.1): a_P = (x_ddot, y_ddot) of P's body + alpha J R r
- omega^2 R r.  A strut travel sensor reads its damper's length (the engine's element
length).  The measurement Jacobian H by central differences of the same law
(:func:`read_jacobian`).

Sensor kinds are integers here: :data:`IMU`, :data:`ACCELEROMETER`, :data:`STRUT_TRAVEL`.
"""

import numpy as np

from polode_ros.mechanics import kernel as K

IMU, ACCELEROMETER, STRUT_TRAVEL = 0, 1, 2


@K._inlined
def _specific_force(m, q, qdot, qdd, force, kind, point, fidx, fdirs, gravity):
    """Return what an IMU or accelerometer at ``point`` reads at (q, q_dot, q_ddot)."""
    pn, ptx, pty, pth = m.n, m.tx, m.ty, m.th
    cq, sq = K._trig(pn, q)
    _, _, rx, ry = K._point(m.base, m.r, ptx, pty, pth, pn, q, cq, sq, point)
    zero = 0.0 * q[0]
    w, alpha, th = zero, zero, zero
    if pth[point] < pn:
        w, alpha, th = qdot[pth[point]], qdd[pth[point]], q[pth[point]]
    fx = -alpha * ry - w * w * rx - gravity[0]
    fy = alpha * rx - w * w * ry - gravity[1]
    if ptx[point] < pn:
        fx += qdd[ptx[point]]
    if pty[point] < pn:
        fy += qdd[pty[point]]
    for j in range(fidx.size):
        fx += fdirs[j, 0] * force[fidx[j]]
        fy += fdirs[j, 1] * force[fidx[j]]
    c, s = np.cos(th), np.sin(th)
    out = np.zeros(3 if kind == IMU else 2, dtype=q.dtype)
    out[0] = c * fx + s * fy
    out[1] = -s * fx + c * fy
    if kind == IMU:
        out[2] = w
    return out


@K._compiled
def read_one(m, x, u, force, qd0, iterations, tol, kind, point, elems, fidx, fdirs,
             gravity):
    """
    Return (channels, q, ok): what one sensor reads at the state x = (q_i, q_dot_i, z).

    ``iterations`` as :func:`.kernel.evaluate_one` (0: close the links to ``tol``; > 0
    that many Newton steps from a converged ``qd0``, for a complex step; < 0: ``qd0`` is
    the solution); a strut travel sensor's links are always closed to ``tol``
    (:func:`.kernel.close_links`).  ``point``: the IMU's or accelerometer's point;
    ``elems``: the damper elements a strut travel sensor reads; ``fidx``, ``fdirs``: the
    frame accelerations' input indices and directions; ``gravity`` (2,).
    """
    pn = m.n
    pb = m.base
    pr = m.r
    ptx = m.tx
    pty = m.ty
    pth = m.th
    dt = x.dtype
    if kind == STRUT_TRAVEL:    # a length: the coordinates alone, the links closed to tol
        q, ok = K.close_links(m, x[:m.ind.size].copy(), qd0, tol)
        cq, sq = K._trig(pn, q)
        g = np.zeros(pn, dtype=dt)
        out = np.zeros(elems.size, dtype=dt)
        for j in range(elems.size):
            e = elems[j]
            out[j] = K._element_length(pb, pr, ptx, pty, pth, pn, q, cq, sq, m.ea[e], m.eb[e],
                                       m.eaxis[e, 0], m.eaxis[e, 1], g)
        return out, q, ok
    res = K.evaluate_one(m, x, force, qd0, iterations, tol)
    phi, theta, ypf, q, qdot, tm, acc, ok = (res[0], res[1], res[2], res[7], res[8], res[9],
                                             res[10], res[11])
    ni = m.ind.size
    xdot = K._rhs(phi, theta, u, ypf, force)
    qdd = acc + K._mv(tm, xdot[ni:2 * ni])
    out = _specific_force(m, q, qdot, qdd, force, kind, point, fidx, fdirs, gravity)
    return out, q, ok


@K._compiled
def read_jacobian(m, x, u, force, qd, eps, tol, kind, point, elems, fidx, fdirs, gravity,
                  inputs):
    """
    Return d channels / d(x, inputs) (channels, nx + inputs.size) by central differences.

    Steps of ``eps`` (times |x_k| where that is larger than 1); ``qd``: the dependent
    coordinates converged at x, the Newton start of a coordinate's steps (closed to
    ``tol``); a rate's, an internal state's or an input's step leaves them as they are.
    ``inputs``: the indices of the kernel's inputs to differentiate too (the road's heights
    and rates under the tires).  Real differences, not complex steps: the complex version of
    the sensor law would be a second compile of it (about 25 s of the set-up) for accuracy
    an H does not need (truncation eps^2, rounding 1e-16 / eps, the links' tol / eps: 1e-8
    of the channels at eps = 1e-6).
    """
    ni = m.ind.size
    nx = x.size
    xp = x.copy()
    fp = force.copy()
    nch = elems.size if kind == STRUT_TRAVEL else (3 if kind == IMU else 2)
    out = np.zeros((nch, nx + inputs.size))
    for k in range(nx + inputs.size):
        if kind == STRUT_TRAVEL and k >= ni:
            continue                        # a length is a function of the coordinates
        its = K.ITERATE if k < ni else np.int64(-1)
        for sign in (1.0, -1.0):
            if k < nx:
                step = eps * max(1.0, abs(x[k]))
                xp[k] = x[k] + sign * step
            else:
                step = eps * max(1.0, abs(force[inputs[k - nx]]))
                fp[inputs[k - nx]] = force[inputs[k - nx]] + sign * step
            z, _, _ = read_one(m, xp, u, fp, qd, its, tol, kind, point, elems, fidx, fdirs,
                               gravity)
            for i in range(nch):
                out[i, k] += sign * z[i] / (2.0 * step)
        xp[:] = x
        fp[:] = force
    return out


@K._compiled
def read_at(m, x, qddi, force, qd0, iterations, tol, kind, point, fidx, fdirs, gravity):
    """
    Return (channels, ok): an IMU's or accelerometer's reading at x with q_ddot_i given.

    The kinematics alone (:func:`.kernel._kinematics`, ``iterations`` as there): no
    dynamics, so a tenth of :func:`read_one`'s cost.
    """
    q, qdot, tm, _, acc, ok = K._kinematics(m, x, qd0, iterations, tol)
    qdd = acc + K._mv(tm, qddi)
    return _specific_force(m, q, qdot, qdd, force, kind, point, fidx, fdirs, gravity), ok


@K._compiled
def accelerometer_jacobian(m, x, u, force, qd, eps, tol, kind, point, fidx, fdirs, gravity):
    """
    Return (H_x, G): an IMU's or accelerometer's d h/dx at q_ddot_i held, and d h/d q_ddot_i.

    The chain rule's two parts: the reading is h(x, q_ddot_i(x)), so H = H_x + G A_i with
    A_i = d q_ddot_i/dx the dynamics Jacobian's acceleration rows, which the filter holds
    for its prediction anyway; H_x by central differences of the kinematics alone
    (:func:`read_at`, steps as :func:`read_jacobian`), G exactly (h is linear in q_ddot_i:
    a central difference has no truncation error).  ``qd``: the dependent coordinates
    converged at x.  Against :func:`read_jacobian`, which differences the whole dynamics
    (28 evaluations of it on the DASS with tires: 0.62 ms), a tenth of the work.
    """
    ni = m.ind.size
    nx = x.size
    res = K.evaluate_one(m, x, force, qd, np.int64(-1), tol)
    xdot = K._rhs(res[0], res[1], u, res[2], force)
    qddi = xdot[ni:2 * ni].copy()
    nch = 3 if kind == IMU else 2
    hx = np.zeros((nch, nx))
    gmat = np.zeros((nch, ni))
    xp = x.copy()
    for k in range(2 * ni):         # the internal states do not move a point
        its = K.ITERATE if k < ni else np.int64(-1)
        step = eps * max(1.0, abs(x[k]))
        for sign in (1.0, -1.0):
            xp[k] = x[k] + sign * step
            z, _ = read_at(m, xp, qddi, force, qd, its, tol, kind, point, fidx, fdirs, gravity)
            for i in range(nch):
                hx[i, k] += sign * z[i] / (2.0 * step)
        xp[k] = x[k]
    ap = qddi.copy()
    for k in range(ni):
        step = max(1.0, abs(qddi[k]))
        for sign in (1.0, -1.0):
            ap[k] = qddi[k] + sign * step
            z, _ = read_at(m, x, ap, force, qd, np.int64(-1), tol, kind, point, fidx, fdirs,
                           gravity)
            for i in range(nch):
                gmat[i, k] += sign * z[i] / (2.0 * step)
        ap[k] = qddi[k]
    return hx, gmat
