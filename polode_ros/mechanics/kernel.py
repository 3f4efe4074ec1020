# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Compiled single-state kernel of the reduced dynamics (A.1) and of the ROS2 step.

The batched numpy implementation in :mod:`polode_ros.mechanics.dynamics` is the reference:
clear, vectorized over many states, used for post-processing.  For one state at a time --
the integrator and the controller's linearization, run thousands of times per simulated
second -- numpy's per-call overhead (~1-5 us for each of ~100 small-array operations) costs
more than the arithmetic, so this module computes the same quantities with numba, element by
element, exploiting that each point depends on at most three coordinates.  The tests check
both implementations against each other to rounding error.

The functions are dtype-generic (float64 and complex128), so complex-step derivatives run
through the same code.
"""

import numba as nb
import numpy as np

_JIT = {'cache': True, 'nogil': True}
MAX_BRANCH_JUMP = 0.05     # rad or m of a dependent coordinate in one step


@nb.njit(**_JIT)
def _solve(a, b):
    """
    Solve a x = b for a small dense ``a`` (m, m) and ``b`` (m, k).

    Gaussian elimination with partial pivoting, without LAPACK's call overhead (the
    matrices here are at most 8 x 8).

    A zero pivot leaves inf/nan in the result, which the callers detect.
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


@nb.njit(**_JIT)
def _mv(a, v):
    """Return a @ v for a small matrix (explicit loops: no BLAS call overhead)."""
    out = np.zeros(a.shape[0], dtype=a.dtype)
    for i in range(a.shape[0]):
        acc = out[i]
        for j in range(a.shape[1]):
            acc += a[i, j] * v[j]
        out[i] = acc
    return out


@nb.njit(**_JIT)
def _vm(v, a):
    """Return v @ a for a small matrix."""
    out = np.zeros(a.shape[1], dtype=a.dtype)
    for j in range(a.shape[0]):
        vj = v[j]
        if vj != 0.0:
            for i in range(a.shape[1]):
                out[i] += vj * a[j, i]
    return out


@nb.njit(**_JIT)
def _rhs(phi, theta, u, ypf, force):
    """Phi + Theta u + y (A.1)."""
    return phi + _mv(theta, u) + _mv(ypf, force)


@nb.njit(**_JIT)
def _solve1(a, b):
    """:func:`_solve` for a vector right-hand side."""
    return _solve(a, b.reshape(b.size, 1)).reshape(b.size)


@nb.njit(**_JIT)
def _point(q, k, base, r, tx, ty, th, n):
    """Position and rotated offset R r of point k."""
    px = base[k, 0] + 0.0 * q[0]
    py = base[k, 1] + 0.0 * q[0]
    if tx[k] < n:
        px = px + q[tx[k]]
    if ty[k] < n:
        py = py + q[ty[k]]
    rx, ry = r[k, 0] + 0.0 * q[0], r[k, 1] + 0.0 * q[0]
    if th[k] < n:
        c, s = np.cos(q[th[k]]), np.sin(q[th[k]])
        rx, ry = c * r[k, 0] - s * r[k, 1], s * r[k, 0] + c * r[k, 1]
    return px + rx, py + ry, rx, ry


@nb.njit(**_JIT)
def _point_motion(q, qdot, k, base, r, tx, ty, th, n):
    """Position, velocity (q-dependent part) and centripetal acceleration of point k."""
    px, py, rx, ry = _point(q, k, base, r, tx, ty, th, n)
    vx = 0.0 * q[0]
    vy = 0.0 * q[0]
    w = 0.0 * q[0]
    if tx[k] < n:
        vx = vx + qdot[tx[k]]
    if ty[k] < n:
        vy = vy + qdot[ty[k]]
    if th[k] < n:
        w = w + qdot[th[k]]
    return px, py, vx - w * ry, vy + w * rx, -w * w * rx, -w * w * ry


@nb.njit(**_JIT)
def _scatter(g, k, sign, wx, wy, rx, ry, tx, ty, th, n):
    """Add sign * (wx, wy) . d(point k)/dq to the gradient row g."""
    if tx[k] < n:
        g[tx[k]] += sign * wx
    if ty[k] < n:
        g[ty[k]] += sign * wy
    if th[k] < n:
        g[th[k]] += sign * (-ry * wx + rx * wy)


@nb.njit(**_JIT)
def _grad_length(q, a, b, base, r, tx, ty, th, n, g):
    """Length of element (a, b) and its gradient with respect to q (written into g)."""
    ax, ay, arx, ary = _point(q, a, base, r, tx, ty, th, n)
    bx, by, brx, bry = _point(q, b, base, r, tx, ty, th, n)
    dx, dy = ax - bx, ay - by
    length = np.sqrt(dx * dx + dy * dy)
    ux, uy = dx / length, dy / length
    g[:] = 0.0
    _scatter(g, a, 1.0, ux, uy, arx, ary, tx, ty, th, n)
    _scatter(g, b, -1.0, ux, uy, brx, bry, tx, ty, th, n)
    return length


@nb.njit(**_JIT)
def _constraints(q, la, lb, llen, base, r, tx, ty, th, n, gam, jac):
    """Gamma (eq. 42) and dGamma/dq for all links."""
    g = np.zeros(n, dtype=q.dtype)
    for k in range(la.size):
        length = _grad_length(q, la[k], lb[k], base, r, tx, ty, th, n, g)
        gam[k] = length * length - llen[k] * llen[k]
        for j in range(n):
            jac[k, j] = 2.0 * length * g[j]


@nb.njit(**_JIT)
def evaluate_one(x, force, qd0, iterations, tol,
                 n, ind, dep, mass, base, r, tx, ty, th,
                 la, lb, llen, sa, sb, sk, soff, da, db,
                 com, comw, fp, fdir):
    """
    Evaluate (A.1) at one state; see ``dynamics.evaluate`` for the meaning.

    ``iterations`` > 0: that many Newton iterations (complex step from a converged start);
    0: iterate to ``tol``; < 0: take ``qd0`` as the solution (velocity-only perturbations).

    Returns
    -------
    phi (nx,), theta (nx, nd), ypf (nx, nf), mass_r (ni, ni), grad_r (nd, ni), q (n,),
    qdot (n,), ok (bool: Newton converged)

    """
    ni = ind.size
    nc = dep.size
    dt = x.dtype
    q = np.zeros(n, dtype=dt)
    for i in range(ni):
        q[ind[i]] = x[i]
    for i in range(nc):
        q[dep[i]] = qd0[i]
    gam = np.zeros(nc, dtype=dt)
    jac = np.zeros((nc, n), dtype=dt)
    ok = True
    if nc > 0 and iterations < 0:
        _constraints(q, la, lb, llen, base, r, tx, ty, th, n, gam, jac)
    elif nc > 0:
        limit = iterations if iterations > 0 else 25
        ok = iterations > 0
        for it in range(limit):
            _constraints(q, la, lb, llen, base, r, tx, ty, th, n, gam, jac)
            if iterations <= 0:
                err = 0.0
                for k in range(nc):
                    e = abs(gam[k].real) / (2.0 * llen[k])
                    if e != e:
                        err = np.inf
                    elif e > err:
                        err = e
                if err < tol or (it == limit - 1 and err < 1e3 * tol):
                    ok = True
                    break
            jd = np.empty((nc, nc), dtype=dt)
            for k in range(nc):
                for j in range(nc):
                    jd[k, j] = jac[k, dep[j]]
            step = _solve1(jd, gam)
            for j in range(nc):
                q[dep[j]] -= step[j]
        if iterations > 0:
            _constraints(q, la, lb, llen, base, r, tx, ty, th, n, gam, jac)

    # Velocity transform T (n, ni) and qdot.
    tm = np.zeros((n, ni), dtype=dt)
    for i in range(ni):
        tm[ind[i], i] = 1.0
    gd = np.empty((nc, nc), dtype=dt)
    if nc > 0:
        gi = np.empty((nc, ni), dtype=dt)
        for k in range(nc):
            for j in range(nc):
                gd[k, j] = jac[k, dep[j]]
            for j in range(ni):
                gi[k, j] = jac[k, ind[j]]
        td = _solve(gd, gi)
        for k in range(nc):
            for j in range(ni):
                tm[dep[k], j] = -td[k, j]
    vi = x[ni:]
    qdot = _mv(tm, vi)

    # Constraint quadratic velocity term gamma and the dependent accelerations g.
    acc = np.zeros(n, dtype=dt)
    if nc > 0:
        gv = np.zeros(nc, dtype=dt)
        for k in range(nc):
            ax, ay, avx, avy, acx, acy = _point_motion(q, qdot, la[k], base, r, tx, ty, th, n)
            bx, by, bvx, bvy, bcx, bcy = _point_motion(q, qdot, lb[k], base, r, tx, ty, th, n)
            dx, dy, dvx, dvy = ax - bx, ay - by, avx - bvx, avy - bvy
            gv[k] = 2.0 * (dvx * dvx + dvy * dvy + dx * (acx - bcx) + dy * (acy - bcy))
        sol = _solve1(gd, gv)
        for k in range(nc):
            acc[dep[k]] = -sol[k]

    # Generalized forces: gravity, springs, minus M g.
    gen = np.zeros(n, dtype=dt)
    for b in range(com.size):
        p = com[b]
        px, py, rx, ry = _point(q, p, base, r, tx, ty, th, n)
        _scatter(gen, p, 1.0, comw[b, 0], comw[b, 1], rx, ry, tx, ty, th, n)
    g = np.zeros(n, dtype=dt)
    for k in range(sa.size):
        length = _grad_length(q, sa[k], sb[k], base, r, tx, ty, th, n, g)
        tension = sk[k] * length - soff[k]
        for j in range(n):
            gen[j] -= tension * g[j]
    for j in range(n):
        gen[j] -= mass[j] * acc[j]

    nd = da.size
    nf = fp.size
    grad_r = np.zeros((nd, ni), dtype=dt)
    ldot = np.zeros(nd, dtype=dt)
    for k in range(nd):
        _grad_length(q, da[k], db[k], base, r, tx, ty, th, n, g)
        grad_r[k] = _vm(g, tm)
        ldot[k] = np.sum(grad_r[k] * vi)

    ncol = 1 + nf + nd
    rhs = np.zeros((ni, ncol), dtype=dt)
    rhs[:, 0] = _vm(gen, tm)
    for f in range(nf):
        p = fp[f]
        px, py, rx, ry = _point(q, p, base, r, tx, ty, th, n)
        g[:] = 0.0
        _scatter(g, p, 1.0, fdir[f, 0], fdir[f, 1], rx, ry, tx, ty, th, n)
        rhs[:, 1 + f] = _vm(g, tm)
    for k in range(nd):
        for i in range(ni):
            rhs[i, 1 + nf + k] = -grad_r[k, i] * ldot[k]
    mass_r = np.zeros((ni, ni), dtype=dt)
    for i in range(ni):
        for j in range(ni):
            s = 0.0 * q[0]
            for m in range(n):
                s += tm[m, i] * mass[m] * tm[m, j]
            mass_r[i, j] = s
    sol = _solve(mass_r, rhs)
    phi = np.zeros(2 * ni, dtype=dt)
    phi[:ni] = vi
    phi[ni:] = sol[:, 0]
    ypf = np.zeros((2 * ni, nf), dtype=dt)
    ypf[ni:, :] = sol[:, 1:1 + nf]
    theta = np.zeros((2 * ni, nd), dtype=dt)
    theta[ni:, :] = sol[:, 1 + nf:]
    return phi, theta, ypf, mass_r, grad_r, q, qdot, ok


@nb.njit(**_JIT)
def jacobian_one(x, u, force, qd, h, n, ind, dep, mass, base, r, tx, ty, th,
                 la, lb, llen, sa, sb, sk, soff, da, db, com, comw, fp, fdir):
    """Complex-step A = d(Phi + Theta u + y)/dx at x (nx, nx), from a converged ``qd``."""
    nx = x.size
    a = np.empty((nx, nx))
    xc = x.astype(np.complex128)
    qc = qd.astype(np.complex128)
    uc = u.astype(np.complex128)
    fc = force.astype(np.complex128)
    ni = ind.size
    for k in range(nx):
        xc[k] += 1j * h
        # a velocity perturbation leaves the (converged) dependent coordinates as they are
        phi, theta, ypf, _, _, _, _, _ = evaluate_one(
            xc, fc, qc, 2 if k < ni else -1, 0.0, n, ind, dep, mass, base, r, tx, ty, th,
            la, lb, llen, sa, sb, sk, soff, da, db, com, comw, fp, fdir)
        fx = _rhs(phi, theta, uc, ypf, fc)
        for i in range(nx):
            a[i, k] = fx[i].imag / h
        xc[k] -= 1j * h
    return a


@nb.njit(**_JIT)
def stroke_hessian_along(x, qd, h, n, ind, dep, mass, base, r, tx, ty, th,
                         la, lb, llen, sa, sb, sk, soff, da, db, com, comw, fp, fdir):
    """
    H_j = (d^2 l_j / dq_i^2) qdot_i for every damper j (nd, ni), by one complex step.

    G_r = dl/dq_i is the gradient of the damper lengths as functions of the independent
    coordinates, so its derivative along qdot_i is the Hessian times qdot_i: one complex
    evaluation at q_i + i h qdot_i gives it for all dampers.
    """
    ni = ind.size
    xc = x.astype(np.complex128)
    for i in range(ni):
        xc[i] += 1j * h * x[ni + i]
    _, _, _, _, grad_c, _, _, _ = evaluate_one(
        xc, np.zeros(fp.size, dtype=np.complex128), qd.astype(np.complex128), 2, 0.0,
        n, ind, dep, mass, base, r, tx, ty, th, la, lb, llen, sa, sb, sk, soff, da, db,
        com, comw, fp, fdir)
    return grad_c.imag / h


@nb.njit(**_JIT)
def ros2_step(x, u, f0, f1, ft, h, gamma, qd, tol, stiff, n, ind, dep, mass, base, r, tx, ty,
              th, la, lb, llen, sa, sb, sk, soff, da, db, com, comw, fp, fdir):
    """
    One ROS2 step (see ``simulation.integrator``); returns (x_new, qd_new, ok).

    W carries the stiff part of the Jacobian: the damping block d(qddot)/d(qdot) =
    -M_r^-1 G_r^T U G_r always, and, when gamma h u_j G_j M_r^-1 G_j^T exceeds ``stiff``
    for some damper, also the coupling -M_r^-1 G_r^T U H of the stroke velocity to the
    position (H from :func:`stroke_hessian_along`), which a nearly rigid damper makes stiff.
    """
    ni = ind.size
    nx = x.size
    phi, theta, ypf, mass_r, grad_r, q, _, ok1 = evaluate_one(
        x, f0, qd, 0, tol, n, ind, dep, mass, base, r, tx, ty, th,
        la, lb, llen, sa, sb, sk, soff, da, db, com, comw, fp, fdir)
    gh = gamma * h
    qd1 = np.empty(dep.size)
    for i in range(dep.size):
        qd1[i] = q[dep[i]]
    minv_g = _solve(mass_r, grad_r.T.copy())                   # M_r^-1 G_r^T (ni, nd)
    worst = 0.0
    for j in range(u.size):
        s = 0.0
        for i in range(ni):
            s += grad_r[j, i] * minv_g[i, j]
        worst = max(worst, gh * u[j] * s)
    jw = np.zeros((nx, nx))
    for i in range(ni):
        jw[i, ni + i] = 1.0
    for i in range(ni):
        for k in range(ni):
            acc = 0.0
            for j in range(u.size):
                acc += minv_g[i, j] * u[j] * grad_r[j, k]
            jw[ni + i, ni + k] = -acc
    if worst > stiff:
        hv = stroke_hessian_along(x, qd1, 1e-30, n, ind, dep, mass, base, r, tx, ty, th,
                                  la, lb, llen, sa, sb, sk, soff, da, db, com, comw, fp,
                                  fdir)
        for i in range(ni):
            for k in range(ni):
                acc = 0.0
                for j in range(u.size):
                    acc += minv_g[i, j] * u[j] * hv[j, k]
                jw[ni + i, k] = -acc
    w = np.eye(nx) - gh * jw
    yt = _mv(ypf, ft)
    k1 = _solve1(w, _rhs(phi, theta, u, ypf, f0) + gh * yt)
    phi2, theta2, ypf2, _, _, q2, _, ok2 = evaluate_one(
        x + h * k1, f1, qd1, 0, tol, n, ind, dep, mass, base, r, tx, ty, th,
        la, lb, llen, sa, sb, sk, soff, da, db, com, comw, fp, fdir)
    k2 = _solve1(w, _rhs(phi2, theta2, u, ypf2, f1) - 2.0 * k1 - gh * yt)
    for i in range(dep.size):
        qd1[i] = q2[dep[i]]
    return x + 1.5 * h * k1 + 0.5 * h * k2, qd1, ok1 and ok2


def mechanism_arrays(mech):
    """Return the mechanism's arrays in the order the kernel functions take them."""
    return (mech.n, mech.ind, mech.dep, mech.mass_diag, mech.p_base, mech.p_r,
            mech.p_tx, mech.p_ty, mech.p_th, mech.link_a, mech.link_b, mech.link_len,
            mech.spring_a, mech.spring_b, mech.spring_k, mech.spring_offset,
            mech.damper_a, mech.damper_b, mech.com_points, mech.com_weights.copy(),
            mech.force_points, mech.force_dirs.copy())


@nb.njit(**_JIT)
def ros2_run(x, u, forces, rates, h, gamma, qd, tol, stiff, q_lo, q_hi, n, ind, dep, mass,
             base, r, tx, ty, th, la, lb, llen, sa, sb, sk, soff, da, db, com, comw, fp,
             fdir):
    """
    ``forces.shape[0] - 1`` ROS2 steps with damping ``u`` held, in compiled code.

    ``forces`` (m + 1, nf) are the force magnitudes at the step times, ``rates`` (m, nf)
    their time derivatives, ``q_lo``, ``q_hi`` (n,) the physical range of the coordinates
    (leaving it ends the run); the other arguments are those of :func:`ros2_step`.

    Returns
    -------
    xs (m + 1, nx) states, qds (m + 1, n - ni) dependent coordinates (row 0: the start),
    failed: the index of the first step that could not close the links, or -1.

    """
    m = forces.shape[0] - 1
    xs = np.empty((m + 1, x.size))
    qds = np.empty((m + 1, dep.size))
    xs[0] = x
    qds[0] = qd
    for k in range(m):
        xn, qn, ok = ros2_step(xs[k], u, forces[k], forces[k + 1], rates[k], h, gamma,
                               qds[k], tol, stiff, n, ind, dep, mass, base, r, tx, ty, th,
                               la, lb, llen, sa, sb, sk, soff, da, db, com, comw, fp, fdir)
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


@nb.njit(**_JIT)
def linearize_one(x, u, force, qd, tol, h, n, ind, dep, mass, base, r, tx, ty, th,
                  la, lb, llen, sa, sb, sk, soff, da, db, com, comw, fp, fdir):
    """
    Evaluate (A.1) at x and linearize it at (x, u): what one controller step needs.

    Returns
    -------
    phi (nx,), theta (nx, nd) = B (A.10), ypf (nx, nf), grad_r (nd, ni), q (n,), qdot (n,),
    a (nx, nx) = A (A.9) by complex step, ok (bool: the links closed).

    """
    phi, theta, ypf, _, grad_r, q, qdot, ok = evaluate_one(
        x, force, qd, 0, tol, n, ind, dep, mass, base, r, tx, ty, th,
        la, lb, llen, sa, sb, sk, soff, da, db, com, comw, fp, fdir)
    qd1 = np.empty(dep.size)
    for i in range(dep.size):
        qd1[i] = q[dep[i]]
    if not ok:
        return phi, theta, ypf, grad_r, q, qdot, np.zeros((x.size, x.size)), False
    a = jacobian_one(x, u, force, qd1, h, n, ind, dep, mass, base, r, tx, ty, th,
                     la, lb, llen, sa, sb, sk, soff, da, db, com, comw, fp, fdir)
    return phi, theta, ypf, grad_r, q, qdot, a, True
