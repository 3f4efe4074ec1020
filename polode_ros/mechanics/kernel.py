# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Compiled kernel of the reduced dynamics (A.1), its linearization and the ROS2 step.

Every function takes the mechanism as one :class:`~polode_ros.mechanics.model.Model` and
one state at a time: the integrator and the controller's linearization call it thousands
of times per simulated second, where numpy's per-call overhead would cost more than the
arithmetic.  The physics is not written here: rigid links, point loads and the force
elements are the laws of :mod:`polode_ros.mechanics.elements`, which this kernel
dispatches on each element's kind.  The batched functions of
:mod:`polode_ros.mechanics.dynamics` run this same code row by row.

The functions are dtype-generic (float64 and complex128), so complex-step derivatives run
through the same code.
"""

import numba as nb
from numba import literal_unroll
import numpy as np

from polode_ros.mechanics.elements import DISSIPATIONS, ENERGIES, LAWS, MAX_STATES, OUT_SIZE
from polode_ros.mechanics.elements import point_load, rigid_link
from polode_ros.mechanics.jit import follow_laws, JIT

MAX_BRANCH_JUMP = 0.05     # rad or m of a dependent coordinate in one step
NEWTON_TOL = 1e-12         # constraint residual in metres
NEWTON_MAX_ITER = 25       # then a residual below 1e3 NEWTON_TOL is accepted (near a toggle)
# ``iterations`` 0 (iterate to the tolerance) as a typed int64: a literal 0 or 2 at a call
# would compile a specialization of evaluate_one per literal (about 15 s each, precompile)
ITERATE = np.int64(0)


def as_row(a):
    """
    Return a writable, contiguous float copy of ``a``, for a call from Python.

    numba compiles one version per argument's layout and writability: a row of a broadcast
    (read-only) array would compile another at run time, after precompile (a report's rows
    did, about 20 s, in the main job's first run).
    """
    return np.array(a, dtype=float)


def _compiled(fn):
    return follow_laws(nb.njit(**JIT)(fn))


def _inlined(fn):
    """
    Compile a small helper that takes the model, inlined into its callers.

    A call passes the Model tuple by value with a reference-count update per array; for
    the helpers called hundreds of times per evaluation that cost more than their work
    (measured: 4 links' constraints 10 us instead of under 1).
    """
    return follow_laws(nb.njit(inline='always', **JIT)(fn))


# ------------------------------------------------------------------------ dispatch
@_compiled
def element_law(kind, p, length, ldot, u, z, out, zout, rates):
    """Element law of ``kind`` into ``out``; with ``rates``, its state rates into zout."""
    k = 0
    for pair in literal_unroll(LAWS):
        if k == kind:
            pair[0](p, length, ldot, u, z, out)
            if rates:
                pair[1](p, length, ldot, u, z, zout)
        k += 1


@_compiled
def element_energy(kind, p, length, z):
    k = 0
    e = 0.0 * length
    for energy in literal_unroll(ENERGIES):
        if k == kind:
            e = energy(p, length, z)
        k += 1
    return e


@_compiled
def element_dissipation(kind, p, length, ldot, u, z):
    k = 0
    d = 0.0 * length
    for dissipation in literal_unroll(DISSIPATIONS):
        if k == kind:
            d = dissipation(p, length, ldot, u, z)
        k += 1
    return d


# ---------------------------------------------------------------- small linear algebra
@_compiled
def solve(a, b):
    """
    Solve a x = b for a small dense ``a`` (m, m) and ``b`` (m, k).

    Gaussian elimination with partial pivoting in compiled code, kept where numba's
    LAPACK ``np.linalg.solve`` would do because these systems are tiny (at most 8 x 8,
    real and complex) and LAPACK's per-call copies cost more than the arithmetic:
    ``bench`` times both on a 4 x 4 (the figures are in docs/performance.md).  An exactly zero
    pivot raises ZeroDivisionError (numba's Python error model); a near-singular system
    gives non-finite values, which the callers detect.
    """
    m = a.shape[0]
    lu = a.copy()
    x = b.copy()
    for c in range(m):
        p = c
        best = abs(lu[c, c])
        for i in range(c + 1, m):
            v = abs(lu[i, c])
            if v > best:
                best, p = v, i
        if p != c:
            for j in range(m):
                lu[c, j], lu[p, j] = lu[p, j], lu[c, j]
            for j in range(x.shape[1]):
                x[c, j], x[p, j] = x[p, j], x[c, j]
        piv = lu[c, c]
        for i in range(c + 1, m):
            f = lu[i, c] / piv
            if f != 0.0:
                for j in range(c + 1, m):
                    lu[i, j] -= f * lu[c, j]
                for j in range(x.shape[1]):
                    x[i, j] -= f * x[c, j]
    for c in range(m - 1, -1, -1):
        for j in range(x.shape[1]):
            acc = x[c, j]
            for k in range(c + 1, m):
                acc -= lu[c, k] * x[k, j]
            x[c, j] = acc / lu[c, c]
    return x


@_compiled
def _mv(a, v):
    """Return a @ v for a small matrix (explicit loops: no BLAS call overhead)."""
    out = np.zeros(a.shape[0], dtype=a.dtype)
    for i in range(a.shape[0]):
        acc = out[i]
        for j in range(a.shape[1]):
            acc += a[i, j] * v[j]
        out[i] = acc
    return out


@_compiled
def _vm(v, a):
    """Return v @ a for a small matrix."""
    out = np.zeros(a.shape[1], dtype=a.dtype)
    for j in range(a.shape[0]):
        vj = v[j]
        if vj != 0.0:
            for i in range(a.shape[1]):
                out[i] += vj * a[j, i]
    return out


@_compiled
def _rhs(phi, theta, u, ypf, force):
    """Phi + Theta u + y (A.1)."""
    return phi + _mv(theta, u) + _mv(ypf, force)


@_compiled
def _solve1(a, b):
    """:func:`solve` for a vector right-hand side."""
    return solve(a, b.reshape(b.size, 1)).reshape(b.size)


# ------------------------------------------------------------------------ kinematics
@_inlined
def _trig(pn, q):
    """Cosine and sine of every coordinate (those of the angles are what points need)."""
    cq = np.empty(pn, dtype=q.dtype)
    sq = np.empty(pn, dtype=q.dtype)
    for j in range(pn):
        cq[j] = np.cos(q[j])
        sq[j] = np.sin(q[j])
    return cq, sq


@_inlined
def _point(pb, pr, ptx, pty, pth, pn, q, cq, sq, k):
    """Position and rotated offset R r of point k (cq, sq: :func:`_trig` of q)."""
    n = pn
    px = pb[k, 0] + 0.0 * q[0]
    py = pb[k, 1] + 0.0 * q[0]
    if ptx[k] < n:
        px = px + q[ptx[k]]
    if pty[k] < n:
        py = py + q[pty[k]]
    rx, ry = pr[k, 0] + 0.0 * q[0], pr[k, 1] + 0.0 * q[0]
    if pth[k] < n:
        c, s = cq[pth[k]], sq[pth[k]]
        rx, ry = c * pr[k, 0] - s * pr[k, 1], s * pr[k, 0] + c * pr[k, 1]
    return px + rx, py + ry, rx, ry


@_inlined
def _point_motion(pb, pr, ptx, pty, pth, pn, q, cq, sq, qdot, k):
    """Position, velocity and centripetal acceleration of point k."""
    n = pn
    px, py, rx, ry = _point(pb, pr, ptx, pty, pth, pn, q, cq, sq, k)
    vx = 0.0 * q[0]
    vy = 0.0 * q[0]
    w = 0.0 * q[0]
    if ptx[k] < n:
        vx = vx + qdot[ptx[k]]
    if pty[k] < n:
        vy = vy + qdot[pty[k]]
    if pth[k] < n:
        w = w + qdot[pth[k]]
    return px, py, vx - w * ry, vy + w * rx, -w * w * rx, -w * w * ry


@_inlined
def _scatter(ptx, pty, pth, pn, g, k, sign, wx, wy, rx, ry):
    """Add sign * (wx, wy) . d(point k)/dq to the gradient row g (a point load's law)."""
    qx, qy, qa = point_load.generalized(wx, wy, rx, ry)
    if ptx[k] < pn:
        g[ptx[k]] += sign * qx
    if pty[k] < pn:
        g[pty[k]] += sign * qy
    if pth[k] < pn:
        g[pth[k]] += sign * qa


@_inlined
def _segment(pb, pr, ptx, pty, pth, pn, q, cq, sq, a, b, g):
    """Return the length of segment (a, b) and a - b; the length's gradient into g."""
    ax, ay, arx, ary = _point(pb, pr, ptx, pty, pth, pn, q, cq, sq, a)
    bx, by, brx, bry = _point(pb, pr, ptx, pty, pth, pn, q, cq, sq, b)
    dx, dy = ax - bx, ay - by
    length = np.sqrt(dx * dx + dy * dy)
    ux, uy = dx / length, dy / length
    g[:] = 0.0
    _scatter(ptx, pty, pth, pn, g, a, 1.0, ux, uy, arx, ary)
    _scatter(ptx, pty, pth, pn, g, b, -1.0, ux, uy, brx, bry)
    return length, dx, dy


@_inlined
def _element_length(pb, pr, ptx, pty, pth, pn, q, cq, sq, a, b, ax, ay, g):
    """Return an element's length, along its axis (ax, ay) if it has one; gradient into g."""
    if ax == 0.0 and ay == 0.0:
        length, _, _ = _segment(pb, pr, ptx, pty, pth, pn, q, cq, sq, a, b, g)
        return length
    pax, pay, arx, ary = _point(pb, pr, ptx, pty, pth, pn, q, cq, sq, a)
    pbx, pby, brx, bry = _point(pb, pr, ptx, pty, pth, pn, q, cq, sq, b)
    g[:] = 0.0
    _scatter(ptx, pty, pth, pn, g, a, 1.0, ax, ay, arx, ary)
    _scatter(ptx, pty, pth, pn, g, b, -1.0, ax, ay, brx, bry)
    return ax * (pax - pbx) + ay * (pay - pby)


@_inlined
def _road(ew, nf, nw, force, e):
    """Return the road height and its rate under element e (0, 0 without a track)."""
    zero = 0.0 * force[0] if force.size else 0.0
    if ew[e] >= 0 and force.size >= nf + 2 * nw:
        return force[nf + ew[e]], force[nf + nw + ew[e]]
    return zero, zero


@_compiled
def constraints(m, q, gam, jac):
    """Gamma (eq. 42) and dGamma/dq of every rigid link, written into gam and jac."""
    pn = m.n
    pb = m.base
    pr = m.r
    ptx = m.tx
    pty = m.ty
    pth = m.th
    la = m.la
    lb = m.lb
    llen = m.llen
    _links(pb, pr, ptx, pty, pth, pn, la, lb, llen, q, gam, jac)


@_inlined
def _links(pb, pr, ptx, pty, pth, pn, la, lb, llen, q, gam, jac):
    """:func:`constraints` on the arrays it needs (inlined into the Newton loop)."""
    g = np.zeros(pn, dtype=q.dtype)
    cq, sq = _trig(pn, q)
    for k in range(la.size):
        length, dx, dy = _segment(pb, pr, ptx, pty, pth, pn, q, cq, sq, la[k], lb[k], g)
        gam[k] = rigid_link.residual(dx, dy, llen[k])
        for j in range(pn):
            jac[k, j] = 2.0 * length * g[j]


@_compiled
def _close_links(m, q, iterations, tol, gam, jac):
    """
    Newton on Gamma(q_i, q_d) = 0 for the dependent coordinates of q, in place.

    ``iterations`` > 0: that many steps (complex step from a converged start), then gam
    and jac at the result; 0: iterate to ``tol`` (gam and jac at the last iterate).
    Returns False when the iteration did not converge.
    """
    pn = m.n
    dep = m.dep
    pb = m.base
    pr = m.r
    ptx = m.tx
    pty = m.ty
    pth = m.th
    la = m.la
    lb = m.lb
    llen = m.llen
    nc = dep.size
    limit = iterations if iterations > 0 else NEWTON_MAX_ITER
    ok = iterations > 0
    for it in range(limit):
        _links(pb, pr, ptx, pty, pth, pn, la, lb, llen, q, gam, jac)
        if iterations <= 0:
            err = 0.0
            for k in range(nc):
                e = abs(rigid_link.residual_metres(gam[k].real, llen[k]))
                if e != e:
                    err = np.inf
                elif e > err:
                    err = e
            if err < tol or (it == limit - 1 and err < 1e3 * tol):
                ok = True
                break
        jd = np.empty((nc, nc), dtype=q.dtype)
        for k in range(nc):
            for j in range(nc):
                jd[k, j] = jac[k, dep[j]]
        step = _solve1(jd, gam)
        for j in range(nc):
            q[dep[j]] -= step[j]
    if iterations > 0:
        _links(pb, pr, ptx, pty, pth, pn, la, lb, llen, q, gam, jac)
    return ok


@_compiled
def close_links(m, qi, qd0, tol):
    """Full coordinates q with the links closed from (q_i, start q_d0); returns (q, ok)."""
    pn = m.n
    ind = m.ind
    dep = m.dep
    q = np.zeros(pn, dtype=qi.dtype)
    for i in range(ind.size):
        q[ind[i]] = qi[i]
    for i in range(dep.size):
        q[dep[i]] = qd0[i]
    ok = True
    if dep.size:
        gam = np.zeros(dep.size, dtype=qi.dtype)
        jac = np.zeros((dep.size, pn), dtype=qi.dtype)
        ok = _close_links(m, q, ITERATE, tol, gam, jac)
    return q, ok


@_inlined
def _states(ez, enz, ni, x, e):
    """Return the internal states of element e in x (a view, possibly empty)."""
    start = 2 * ni + ez[e]
    return x[start:start + enz[e]]


@_inlined
def _command(eu, u, e):
    """Return the damping command element e takes (0 when it takes none)."""
    if eu[e] >= 0:
        return u[eu[e]]
    return 0.0


@_inlined
def _transform(ind, dep, pn, jac):
    """
    Return the velocity transform T (n, ni), q_dot = T q_dot_i, and G_d (nc, nc).

    From the links' Jacobian ``jac`` = dGamma/dq: G_d q_dot_d + G_i q_dot_i = 0.
    """
    ni, nc = ind.size, dep.size
    tm = np.zeros((pn, ni), dtype=jac.dtype)
    for i in range(ni):
        tm[ind[i], i] = 1.0
    gd = np.empty((nc, nc), dtype=jac.dtype)
    if nc > 0:
        gi = np.empty((nc, ni), dtype=jac.dtype)
        for k in range(nc):
            for j in range(nc):
                gd[k, j] = jac[k, dep[j]]
            for j in range(ni):
                gi[k, j] = jac[k, ind[j]]
        td = solve(gd, gi)
        for k in range(nc):
            for j in range(ni):
                tm[dep[k], j] = -td[k, j]
    return tm, gd


@_inlined
def _link_accelerations(pb, pr, ptx, pty, pth, pn, la, lb, dep, q, cq, sq, qdot, gd):
    """
    Return q_ddot at q_ddot_i = 0 (n,): the dependent coordinates' share of the links' motion.

    The constraints' quadratic velocity term: G_d q_ddot_d = -gamma(q, q_dot), so that the
    full accelerations are q_ddot = T q_ddot_i + this.
    """
    nc = dep.size
    acc = np.zeros(pn, dtype=q.dtype)
    if nc > 0:
        gv = np.zeros(nc, dtype=q.dtype)
        for k in range(nc):
            ax, ay, avx, avy, acx, acy = _point_motion(pb, pr, ptx, pty, pth, pn, q, cq, sq,
                                                       qdot, la[k])
            bx, by, bvx, bvy, bcx, bcy = _point_motion(pb, pr, ptx, pty, pth, pn, q, cq, sq,
                                                       qdot, lb[k])
            gv[k] = rigid_link.velocity_term(ax - bx, ay - by, avx - bvx, avy - bvy,
                                             acx - bcx, acy - bcy)
        sol = _solve1(gd, gv)
        for k in range(nc):
            acc[dep[k]] = -sol[k]
    return acc


@_inlined
def _kinematics(m, x, qd0, iterations, tol):
    """
    Return (q, qdot, tm, gd, acc, ok) at x = (q_i, q_dot_i, z): the kinematic half of (A.1).

    The links closed as :func:`evaluate_one` has it (``iterations``), the velocity
    transform T, the full rates T q_dot_i and the links' accelerations at q_ddot_i = 0.
    """
    pn = m.n
    ind = m.ind
    dep = m.dep
    ni = ind.size
    nc = dep.size
    dt = x.dtype
    q = np.zeros(pn, dtype=dt)
    for i in range(ni):
        q[ind[i]] = x[i]
    for i in range(nc):
        q[dep[i]] = qd0[i]
    gam = np.zeros(nc, dtype=dt)
    jac = np.zeros((nc, pn), dtype=dt)
    ok = True
    if nc > 0 and iterations < 0:
        _links(m.base, m.r, m.tx, m.ty, m.th, pn, m.la, m.lb, m.llen, q, gam, jac)
    elif nc > 0:
        ok = _close_links(m, q, iterations, tol, gam, jac)
    cq, sq = _trig(pn, q)
    tm, gd = _transform(ind, dep, pn, jac)
    qdot = _mv(tm, x[ni:2 * ni])
    acc = _link_accelerations(m.base, m.r, m.tx, m.ty, m.th, pn, m.la, m.lb, dep, q, cq, sq,
                              qdot, gd)
    return q, qdot, tm, gd, acc, ok


# --------------------------------------------------------------------------- dynamics
@_compiled
def evaluate_one(m, x, force, qd0, iterations, tol):
    """
    Evaluate (A.1) at one state x = (q_i, q_dot_i, z).

    ``iterations`` > 0: that many Newton iterations (complex step from a converged start);
    0: iterate to ``tol``; < 0: take ``qd0`` as the solution (velocity-only perturbations).

    Returns
    -------
    phi (nx,), theta (nx, nu), ypf (nx, nf), mass_r (ni, ni), grad_e (E, ni) the reduced
    length gradients of the force elements, lengths (E,), ldots (E,), q (n,), qdot (n,),
    tm (n, ni) the velocity transform and acc (n,) the links' accelerations (the full
    accelerations are q_ddot = tm q_ddot_i + acc), ok (bool: Newton converged)

    """
    pn = m.n
    ind = m.ind
    mass = m.mass
    pb = m.base
    pr = m.r
    ptx = m.tx
    pty = m.ty
    pth = m.th
    com = m.com
    comw = m.comw
    fp = m.fp
    fdir = m.fdir
    ff = m.ff
    ea = m.ea
    eb = m.eb
    eaxis = m.eaxis
    ew = m.ew
    ekind = m.ekind
    eparam = m.eparam
    eu = m.eu
    ez = m.ez
    enz = m.enz
    uel = m.uel
    n = pn
    ni = ind.size
    nx = x.size
    nu = uel.size
    dt = x.dtype
    q, qdot, tm, _, acc, ok = _kinematics(m, x, qd0, iterations, tol)
    cq, sq = _trig(pn, q)
    vi = x[ni:2 * ni]

    # Generalized forces: gravity, minus M g, then the force elements at u = 0.
    gen = np.zeros(n, dtype=dt)
    for b in range(com.size):
        p = com[b]
        px, py, rx, ry = _point(pb, pr, ptx, pty, pth, pn, q, cq, sq, p)
        _scatter(ptx, pty, pth, pn, gen, p, 1.0, comw[b, 0], comw[b, 1], rx, ry)
    for j in range(n):
        gen[j] -= mass[j] * acc[j]

    ne = ea.size
    nf = m.nf
    ncol = 1 + nf + nu
    rhs = np.zeros((ni, ncol), dtype=dt)
    phi = np.zeros(nx, dtype=dt)
    theta = np.zeros((nx, nu), dtype=dt)
    grad_e = np.zeros((ne, ni), dtype=dt)
    lens = np.zeros(ne, dtype=dt)
    ldots = np.zeros(ne, dtype=dt)
    g = np.zeros(n, dtype=dt)
    out = np.zeros(OUT_SIZE, dtype=dt)
    zout = np.zeros((MAX_STATES, OUT_SIZE), dtype=dt)
    zero = 0.0 * x[0]
    for e in range(ne):
        length = _element_length(pb, pr, ptx, pty, pth, pn, q, cq, sq, ea[e], eb[e],
                                 eaxis[e, 0], eaxis[e, 1], g)
        grad_e[e] = _vm(g, tm)
        w, wdot = _road(ew, nf, m.nw, force, e)
        length = length - w
        ld = zero - wdot
        for i in range(ni):
            ld += grad_e[e, i] * vi[i]
        lens[e] = length
        ldots[e] = ld
        z = _states(ez, enz, ind.size, x, e)
        element_law(ekind[e], eparam[e], length, ld, zero, z, out, zout, enz[e] > 0)
        for j in range(n):
            gen[j] -= out[0] * g[j]
        if eu[e] >= 0:
            for i in range(ni):
                rhs[i, 1 + nf + eu[e]] -= out[3] * grad_e[e, i]
        if enz[e] > 0:
            for k in range(enz[e]):
                row = 2 * ni + ez[e] + k
                phi[row] = zout[k, 0]
                if eu[e] >= 0:
                    theta[row, eu[e]] = zout[k, 3]

    rhs[:, 0] = _vm(gen, tm)
    for row in range(fp.size):
        p = fp[row]
        px, py, rx, ry = _point(pb, pr, ptx, pty, pth, pn, q, cq, sq, p)
        g[:] = 0.0
        _scatter(ptx, pty, pth, pn, g, p, 1.0, fdir[row, 0], fdir[row, 1], rx, ry)
        rhs[:, 1 + ff[row]] += _vm(g, tm)
    mass_r = np.zeros((ni, ni), dtype=dt)
    for i in range(ni):
        for j in range(ni):
            s = zero
            for k in range(n):
                s += tm[k, i] * mass[k] * tm[k, j]
            mass_r[i, j] = s
    sol = solve(mass_r, rhs)
    phi[:ni] = vi
    phi[ni:2 * ni] = sol[:, 0]
    ypf = np.zeros((nx, nf), dtype=dt)
    ypf[ni:2 * ni, :] = sol[:, 1:1 + nf]
    theta[ni:2 * ni, :] = sol[:, 1 + nf:]
    return phi, theta, ypf, mass_r, grad_e, lens, ldots, q, qdot, tm, acc, ok


@_compiled
def jacobian_one(m, x, u, force, qd, h):
    """Complex-step A = d(Phi + Theta u + y)/dx at x (nx, nx), from a converged ``qd``."""
    ind = m.ind
    nx = x.size
    a = np.empty((nx, nx))
    xc = x.astype(np.complex128)
    qc = qd.astype(np.complex128)
    uc = u.astype(np.complex128)
    fc = force.astype(np.complex128)
    ni = ind.size
    for k in range(nx):
        xc[k] += 1j * h
        # a velocity or internal-state perturbation leaves the (converged) dependent
        # coordinates as they are
        res = evaluate_one(m, xc, fc, qc, 2 if k < ni else -1, 0.0)
        phi, theta, ypf = res[0], res[1], res[2]
        fx = _rhs(phi, theta, uc, ypf, fc)
        for i in range(nx):
            a[i, k] = fx[i].imag / h
        xc[k] -= 1j * h
    return a


@_compiled
def jacobian_inputs(m, x, u, force, qd, h, inputs):
    """
    Complex-step d(Phi + Theta u + y)/d(x, force[inputs]) at x (nx, nx + inputs.size).

    :func:`jacobian_one`'s columns, then one per input of ``inputs`` (a road's height or
    rate under a tire: the dependent coordinates stay, as for a rate), in one call.
    """
    nx = x.size
    a = np.empty((nx, nx + inputs.size))
    a[:, :nx] = jacobian_one(m, x, u, force, qd, h)
    xc = x.astype(np.complex128)
    qc = qd.astype(np.complex128)
    uc = u.astype(np.complex128)
    fc = force.astype(np.complex128)
    for k in range(inputs.size):
        fc[inputs[k]] += 1j * h
        res = evaluate_one(m, xc, fc, qc, -1, 0.0)
        fx = _rhs(res[0], res[1], uc, res[2], fc)
        for i in range(nx):
            a[i, nx + k] = fx[i].imag / h
        fc[inputs[k]] -= 1j * h
    return a


@_compiled
def stroke_hessian_along(m, x, qd, h):
    """
    H_e = (d^2 l_e / dq_i^2) qdot_i for every force element (E, ni), by one complex step.

    G_e = dl_e/dq_i is the gradient of the element lengths as functions of the
    independent coordinates, so its derivative along qdot_i is the Hessian times qdot_i:
    one complex evaluation at q_i + i h qdot_i gives it for all elements.
    """
    ind = m.ind
    ni = ind.size
    xc = x.astype(np.complex128)
    for i in range(ni):
        xc[i] += 1j * h * x[ni + i]
    _, _, _, _, grad_c, _, _, _, _, _, _, _ = evaluate_one(
        m, xc, np.zeros(m.nf, dtype=np.complex128), qd.astype(np.complex128), np.int64(2),
        0.0)
    return grad_c.imag / h


@_compiled
def stiff_jacobian(m, x, u, qd1, mass_r, grad_e, lens, ldots, gh, stiff):
    """
    Return the part of d(x_dot)/dx that the ROS2 step's W carries (``simulation.integrator``).

    From each element's law at the applied command: the damping block -M_r^-1 G^T C G
    (C = dT/dl_dot), the internal states' own block dz_dot/dz with their couplings to
    l and l_dot and through dT/dz to the accelerations, and, when gamma h C_e G_e M_r^-1
    G_e^T exceeds ``stiff`` for some element, the coupling -M_r^-1 G^T C H of the stroke
    velocity to the position (H from :func:`stroke_hessian_along`), which a nearly rigid
    damper makes stiff.
    """
    ind = m.ind
    ea = m.ea
    ekind = m.ekind
    eparam = m.eparam
    eu = m.eu
    ez = m.ez
    enz = m.enz
    ni = ind.size
    nx = x.size
    ne = ea.size
    minv_g = solve(mass_r, grad_e.T.copy())                   # M_r^-1 G^T (ni, E)
    jw = np.zeros((nx, nx))
    for i in range(ni):
        jw[i, ni + i] = 1.0
    out = np.zeros(OUT_SIZE)
    zout = np.zeros((MAX_STATES, OUT_SIZE))
    damp = np.zeros(ne)
    worst = 0.0
    for e in range(ne):
        z = _states(ez, enz, ind.size, x, e)
        ue = _command(eu, u, e)
        element_law(ekind[e], eparam[e], lens[e], ldots[e], ue, z, out, zout, enz[e] > 0)
        c = out[2]
        damp[e] = c
        s = 0.0
        for i in range(ni):
            s += grad_e[e, i] * minv_g[i, e]
        worst = max(worst, gh * c * s)
        for i in range(ni):
            for k in range(ni):
                jw[ni + i, ni + k] -= minv_g[i, e] * c * grad_e[e, k]
        zo = 2 * ni + ez[e]
        for kz in range(enz[e]):
            for i in range(ni):
                jw[ni + i, zo + kz] -= minv_g[i, e] * out[4 + kz]
        if enz[e] > 0:
            for kz in range(enz[e]):
                for kk in range(enz[e]):
                    jw[zo + kz, zo + kk] = zout[kz, 4 + kk]
                for i in range(ni):
                    jw[zo + kz, i] += zout[kz, 1] * grad_e[e, i]
                    jw[zo + kz, ni + i] += zout[kz, 2] * grad_e[e, i]
    if worst > stiff:
        hv = stroke_hessian_along(m, x, qd1, 1e-30)
        for e in range(ne):
            if damp[e] != 0.0:
                for i in range(ni):
                    for k in range(ni):
                        jw[ni + i, k] -= minv_g[i, e] * damp[e] * hv[e, k]
    return jw


@_compiled
def ros2_step(m, x, u, f0, f1, ft, h, gamma, qd, tol, stiff):
    """One ROS2 step (see ``simulation.integrator``); returns (x_new, qd_new, ok)."""
    dep = m.dep
    nx = x.size
    phi, theta, ypf, mass_r, grad_e, lens, ldots, q, _, _, _, ok1 = evaluate_one(
        m, x, f0, qd, ITERATE, tol)
    gh = gamma * h
    qd1 = np.empty(dep.size)
    for i in range(dep.size):
        qd1[i] = q[dep[i]]
    jw = stiff_jacobian(m, x, u, qd1, mass_r, grad_e, lens, ldots, gh, stiff)
    w = np.eye(nx) - gh * jw
    yt = _mv(ypf, ft)
    k1 = _solve1(w, _rhs(phi, theta, u, ypf, f0) + gh * yt)
    phi2, theta2, ypf2, _, _, _, _, q2, _, _, _, ok2 = evaluate_one(m, x + h * k1, f1,
                                                                    qd1, ITERATE, tol)
    k2 = _solve1(w, _rhs(phi2, theta2, u, ypf2, f1) - 2.0 * k1 - gh * yt)
    for i in range(dep.size):
        qd1[i] = q2[dep[i]]
    return x + 1.5 * h * k1 + 0.5 * h * k2, qd1, ok1 and ok2


@_compiled
def ros2_run(m, x, u, forces, rates, h, gamma, qd, tol, stiff, q_lo, q_hi):
    """
    ``forces.shape[0] - 1`` ROS2 steps with damping ``u`` held, in compiled code.

    ``forces`` (k + 1, nf) are the force magnitudes at the step times, ``rates`` (k, nf)
    their time derivatives, ``q_lo``, ``q_hi`` (n,) the physical range of the coordinates
    (leaving it ends the run); the other arguments are those of :func:`ros2_step`.

    Returns
    -------
    xs (k + 1, nx) states, qds (k + 1, nc) dependent coordinates (row 0: the start),
    failed: the index of the first step that could not close the links, or -1.

    """
    ind = m.ind
    dep = m.dep
    steps = forces.shape[0] - 1
    xs = np.empty((steps + 1, x.size))
    qds = np.empty((steps + 1, dep.size))
    xs[0] = x
    qds[0] = qd
    for k in range(steps):
        xn, qn, ok = ros2_step(m, xs[k], u, forces[k], forces[k + 1], rates[k], h, gamma,
                               qds[k], tol, stiff)
        ok = ok and np.isfinite(xn).all()
        # a jump of the dependent coordinates in one step means Newton left the assembly
        # branch (the linkage went through a toggle): the mechanism has left its range
        for i in range(dep.size):
            if not abs(qn[i] - qds[k, i]) < MAX_BRANCH_JUMP:
                ok = False
            if not q_lo[dep[i]] <= qn[i] <= q_hi[dep[i]]:
                ok = False
        for i in range(ind.size):
            if not q_lo[ind[i]] <= xn[i] <= q_hi[ind[i]]:
                ok = False
        if not ok:
            return xs[:k + 1], qds[:k + 1], k
        xs[k + 1] = xn
        qds[k + 1] = qn
    return xs, qds, -1


@_compiled
def linearize_one(m, x, u, force, qd, tol, h):
    """
    Evaluate (A.1) at x and linearize it at (x, u): what one controller step needs.

    Returns
    -------
    phi (nx,), theta (nx, nu) = B (A.10), ypf (nx, nf), grad_e (E, ni), q (n,), qdot (n,),
    a (nx, nx) = A (A.9) by complex step, ok (bool: the links closed).

    """
    dep = m.dep
    res = evaluate_one(m, x, force, qd, ITERATE, tol)
    phi, theta, ypf, grad_e, q, qdot, ok = res[0], res[1], res[2], res[4], res[7], res[8], res[11]
    qd1 = np.empty(dep.size)
    for i in range(dep.size):
        qd1[i] = q[dep[i]]
    if not ok:
        return phi, theta, ypf, grad_e, q, qdot, np.zeros((x.size, x.size)), False
    a = jacobian_one(m, x, u, force, qd1, h)
    return phi, theta, ypf, grad_e, q, qdot, a, True


# ------------------------------------------------------------------ energy and power
@_compiled
def report_one(m, q, qdot, u, x, force):
    """
    Every element's length, rate, tension, energy and dissipation at full (q, q_dot).

    ``u`` are the applied damping commands, ``x`` the state (for its internal states z),
    ``force`` the input vector (for the road heights under the tires).

    Returns
    -------
    lens, ldots, tension, energy, dissipation (E,) each; the gravity potential (J); the
    power of each external force per unit magnitude (F,): its point's velocity along its
    direction, m/s (for a frame acceleration, kg m/s).

    """
    pn = m.n
    ind = m.ind
    pb = m.base
    pr = m.r
    ptx = m.tx
    pty = m.ty
    pth = m.th
    com = m.com
    comw = m.comw
    fp = m.fp
    fdir = m.fdir
    ea = m.ea
    eb = m.eb
    ekind = m.ekind
    eparam = m.eparam
    eu = m.eu
    ez = m.ez
    enz = m.enz
    ne = ea.size
    g = np.zeros(pn)
    cq, sq = _trig(pn, q)
    out = np.zeros(OUT_SIZE)
    lens = np.zeros(ne)
    ldots = np.zeros(ne)
    tension = np.zeros(ne)
    energy = np.zeros(ne)
    dissipation = np.zeros(ne)
    for e in range(ne):
        length = _element_length(pb, pr, ptx, pty, pth, pn, q, cq, sq, ea[e], eb[e],
                                 m.eaxis[e, 0], m.eaxis[e, 1], g)
        w, wdot = _road(m.ew, m.nf, m.nw, force, e)
        length = length - w
        ld = 0.0 - wdot
        for j in range(pn):
            ld += g[j] * qdot[j]
        z = _states(ez, enz, ind.size, x, e)
        ue = _command(eu, u, e)
        element_law(ekind[e], eparam[e], length, ld, ue, z, out, out.reshape(1, -1), False)
        lens[e] = length
        ldots[e] = ld
        tension[e] = out[0]
        energy[e] = element_energy(ekind[e], eparam[e], length, z)
        dissipation[e] = element_dissipation(ekind[e], eparam[e], length, ld, ue, z)
    gravity = 0.0
    for b in range(com.size):
        px, py, _, _ = _point(pb, pr, ptx, pty, pth, pn, q, cq, sq, com[b])
        gravity += point_load.potential(comw[b, 0], comw[b, 1], px, py)
    speed = np.zeros(m.nf)
    for row in range(fp.size):
        _, _, vx, vy, _, _ = _point_motion(pb, pr, ptx, pty, pth, pn, q, cq, sq, qdot,
                                           fp[row])
        speed[m.ff[row]] += point_load.power(fdir[row, 0], fdir[row, 1], vx, vy)
    return lens, ldots, tension, energy, dissipation, gravity, speed
