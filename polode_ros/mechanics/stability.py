# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Static stability of a mechanism at its static equilibrium: the reduced potential Hessian.

The potential V(q_i) = springs + gravity, with the dependent coordinates closed by the rigid
links (:meth:`Mechanism.solve_dependent`), is a function of the independent coordinates
only.  At the static equilibrium (the model's given geometry, which its spring preloads
hold) its Hessian K decides static stability: an eigenvalue below zero is a saddle, and no
damping -- passive or semi-active -- holds a saddle, since dampers add no stiffness.

A spring of stiffness k in parallel with each tunable damper, free at its static length,
leaves the equilibrium where it is and adds k G, with G = sum_j g_j g_j^T and g_j the
gradient of damper j's length in the independent coordinates (the spring's second
derivative term vanishes at zero stretch).  k* is the smallest k that makes every
eigenvalue of K + k G positive; the smallest eigenvalue grows with k (G is positive
semi-definite), so it is found by bisection.
"""

import numpy as np

from polode_ros.mechanics.dynamics import report

STEP = 1e-4       # finite-difference step in the independent coordinates (m or rad)


def _full(mech, qi):
    return mech.solve_dependent(np.atleast_2d(qi), mech.q0[mech.dep][None])


def potential(mech, qi):
    """Reduced potential V(q_i) = springs + gravity, J (the links closed at ``qi``)."""
    q = _full(mech, qi)
    rep = report(mech, q, np.zeros_like(q), mech.u_nominal,
                 np.concatenate([q[0, mech.ind], np.zeros(mech.ni), mech.z0]),
                 np.zeros(len(mech.forces)))
    return float(rep.energy[0].sum() + rep.gravity[0])


def potential_gradient(mech, h=STEP):
    """dV/dq_i at the given geometry, by central differences (zero at static equilibrium)."""
    q0 = mech.q0[mech.ind]
    eye = np.eye(q0.size) * h
    return np.array([(potential(mech, q0 + e) - potential(mech, q0 - e)) / (2 * h)
                     for e in eye])


def potential_hessian(mech, h=STEP):
    """
    Reduced potential Hessian K = d2V/dq_i2 at the given geometry, by central differences.

    Parameters
    ----------
    mech : Mechanism
        The model; its given geometry is the static equilibrium (preloads resolved so).
    h : float
        Difference step.

    Returns
    -------
    ndarray, shape (ni, ni)
        Symmetric, N/m, N or N m/rad by coordinate.

    """
    q0 = mech.q0[mech.ind]
    ni = q0.size
    eye = np.eye(ni) * h
    k = np.empty((ni, ni))
    for i in range(ni):
        for j in range(i, ni):
            ei, ej = eye[i], eye[j]
            k[i, j] = k[j, i] = (potential(mech, q0 + ei + ej) - potential(mech, q0 + ei - ej)
                                 - potential(mech, q0 - ei + ej)
                                 + potential(mech, q0 - ei - ej)) / (4 * h * h)
    return k


def damper_length_gradients(mech, h=1e-6):
    """Gradients g_j of every damper length in the independent coordinates, (nd, ni)."""
    q0 = mech.q0[mech.ind]
    rows = []
    for e in np.eye(q0.size) * h:
        plus = mech.lengths(_full(mech, q0 + e), mech.damper_a, mech.damper_b)[0]
        minus = mech.lengths(_full(mech, q0 - e), mech.damper_a, mech.damper_b)[0]
        rows.append((plus - minus) / (2 * h))
    return np.array(rows).T


def parallel_stiffness(mech, dampers=None):
    """G = sum_j g_j g_j^T over ``dampers`` (the tunable ones by default): K's growth per N/m."""
    g = damper_length_gradients(mech)
    sel = [mech.dampers.index(d) for d in (dampers or tunable_dampers(mech))]
    return g[sel].T @ g[sel]


def tunable_dampers(mech):
    """Return the dampers whose bounds leave room (u_min < u_max)."""
    return [d for k, d in enumerate(mech.dampers) if mech.u_max[k] > mech.u_min[k]]


def smallest_eigenvalue(k_mat):
    """Smallest eigenvalue of a symmetric matrix."""
    return float(np.linalg.eigvalsh(0.5 * (k_mat + k_mat.T))[0])


def k_star(hessian, g_mat, rel_tol=1e-9):
    """
    Smallest parallel stiffness k [N/m] with every eigenvalue of K + k G positive.

    Returns 0 where K is already positive definite, inf where no k helps (G does not reach
    the unstable direction).
    """
    if smallest_eigenvalue(hessian) > 0:
        return 0.0
    hi = 1.0
    while smallest_eigenvalue(hessian + hi * g_mat) <= 0:
        hi *= 2.0
        if hi > 1e15:
            return float('inf')
    lo = 0.0
    while hi - lo > rel_tol * hi:
        mid = 0.5 * (lo + hi)
        if smallest_eigenvalue(hessian + mid * g_mat) > 0:
            hi = mid
        else:
            lo = mid
    return hi


def stability(mech):
    """
    Compute the static-stability figures of a mechanism at its static equilibrium.

    Returns
    -------
    dict
        ``eigenvalues`` of K, ascending; ``eigenvectors`` (columns, in ``independent``
        order); ``gradient`` (the equilibrium residual dV/dq_i); ``stable``; and, for a model
        with tunable dampers, ``k_star`` [N/m] with the ``dampers`` it is added to.

    """
    k_mat = potential_hessian(mech)
    lam, vec = np.linalg.eigh(0.5 * (k_mat + k_mat.T))
    out = {'model': mech.name, 'independent': list(mech.independent),
           'eigenvalues': lam.tolist(), 'eigenvectors': vec.tolist(),
           'hessian': k_mat.tolist(), 'gradient': potential_gradient(mech).tolist(),
           'stable': bool(lam[0] > 0)}
    tunable = tunable_dampers(mech)
    if tunable:
        g_mat = parallel_stiffness(mech, tunable)
        ks = k_star(k_mat, g_mat)
        out['dampers'] = tunable
        out['k_star'] = ks
        if np.isfinite(ks) and ks > 0:
            out['eigenvalues_at_1.5_k_star'] = np.linalg.eigvalsh(
                k_mat + 1.5 * ks * g_mat).tolist()
    return out
