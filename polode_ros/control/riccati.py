# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Riccati and complementary equations of the successive-linearization LQR (A.14, A.15).

With the signs of DESIGN §6 (H = L + lambda^T f, lambda = S x~ + p)::

    -S' = A^T S + S A - S B R^-1 B^T S + Q,      S(T_h) = 0
    -p' = (A - B R^-1 B^T S)^T p + S ybar,        p(T_h) = 0

Three ways to get S and p at the current instant:

- :func:`care` -- the steady state: scipy's ``solve_continuous_are`` (the reference);
- :func:`care_warm` -- the same steady state by Newton-Kleinman iterations started from the
  previous control instant's S (or from the matrix sign function where that S no longer
  stabilizes), each a Lyapunov solve; tens of microseconds where a scipy CARE solve of six
  states costs about 0.7 ms.  It falls back to :func:`care` when neither converges to the
  stabilizing (positive definite) solution.  These are hand-written (compiled) because
  scipy's per-call overhead alone exceeds the controller's time budget;
- :func:`finite_horizon` -- the receding horizon T_h with the paper's zero terminal
  conditions (A.15), by the Hamiltonian matrix exponential over short segments.

The steady costate is p = -(A - B K)^-T S ybar (:func:`steady_costate`).
"""

import math

import numba as nb
import numpy as np
from polode_ros.mechanics.jit import follow_laws, JIT
import scipy.linalg


class RiccatiError(ArithmeticError):
    """The Riccati equation has no usable solution at this linearization."""


def care(a, b, q, r):
    """
    Stabilizing solution S of the CARE by scipy (raises :class:`RiccatiError`).

    Parameters
    ----------
    a : ndarray, shape (nx, nx)
        State matrix.
    b : ndarray, shape (nx, nu)
        Input matrix.
    q : ndarray, shape (nx, nx)
        State weight.
    r : ndarray, shape (nu, nu)
        Input weight.

    Returns
    -------
    ndarray, shape (nx, nx)

    """
    try:
        s = scipy.linalg.solve_continuous_are(a, b, q, r)
    except (np.linalg.LinAlgError, ValueError) as err:
        raise RiccatiError(f'CARE: {err}') from None
    if not np.all(np.isfinite(s)):
        raise RiccatiError('CARE: non-finite solution')
    return s


@follow_laws
@nb.njit(**JIT)
def _lyapunov(ac, c):
    """
    Solve ac^T X + X ac + c = 0 for the symmetric X (c symmetric).

    The Kronecker form on the n (n + 1) / 2 unknowns of the upper triangle, solved by LAPACK
    (getrf/getrs through numba): a 21 x 21 system for the 6 states of the MDSS instead of
    the full form's 36 x 36 (``bench``: 5 us against 10 us; 10 us against 27 us at n = 8;
    scipy's Bartels-Stewart solver costs 40-50 us a call here, most of it Python).
    """
    n = ac.shape[0]
    m = n * (n + 1) // 2
    idx = np.empty((n, n), np.int64)
    row = 0
    for i in range(n):
        for j in range(i, n):
            idx[i, j] = row
            idx[j, i] = row
            row += 1
    big = np.zeros((m, m))
    rhs = np.empty((m, 1))
    for i in range(n):
        for j in range(i, n):
            row = idx[i, j]
            for k in range(n):
                big[row, idx[k, j]] += ac[k, i]
                big[row, idx[i, k]] += ac[k, j]
            rhs[row, 0] = -0.5 * (c[i, j] + c[j, i])
    sol = np.linalg.solve(big, rhs)
    x = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            x[i, j] = sol[idx[i, j], 0]
    return x


@follow_laws
@nb.njit(**JIT)
def _positive_definite(s):
    """Cholesky test of a symmetric matrix."""
    n = s.shape[0]
    lo = np.zeros((n, n))
    for j in range(n):
        d = s[j, j]
        for k in range(j):
            d -= lo[j, k] * lo[j, k]
        if not d > 0.0:
            return False
        lo[j, j] = math.sqrt(d)
        for i in range(j + 1, n):
            v = s[i, j]
            for k in range(j):
                v -= lo[i, k] * lo[j, k]
            lo[i, j] = v / lo[j, j]
    return True


@follow_laws
@nb.njit(**JIT)
def newton_kleinman(a, b, q, r_inv, s0, tol, max_iter):
    """
    Newton-Kleinman iterations for the CARE from ``s0``; returns (S, converged, iters).

    Each iteration: K = R^-1 B^T S, then the Lyapunov equation
    (A - B K)^T S + S (A - B K) + Q + K^T R K = 0.  Converged means the relative change
    fell below ``tol`` and S is positive definite (the stabilizing solution).  A first
    iterate that is not positive definite shows that the start does not stabilize A: the
    iteration stops there.
    """
    s = s0.copy()
    r = np.linalg.inv(r_inv)
    for it in range(max_iter):
        k = r_inv @ (b.T @ s)
        ac = a - b @ k
        s_new = _lyapunov(ac, q + k.T @ r @ k)
        diff = 0.0
        scale = 1e-300
        for i in range(s.shape[0]):
            for j in range(s.shape[1]):
                diff = max(diff, abs(s_new[i, j] - s[i, j]))
                scale = max(scale, abs(s_new[i, j]))
        s = s_new
        if not np.isfinite(diff):
            return s, False, it + 1
        if it == 0 and not _positive_definite(s):
            return s, False, 1      # the start does not stabilize: NK would go astray
        if diff <= tol * scale:
            return s, _positive_definite(s), it + 1
    return s, False, max_iter


@follow_laws
@nb.njit(**JIT)
def sign_function_care(a, b, q, r_inv, tol, max_iter):
    """
    Stabilizing CARE solution by the matrix sign function of the Hamiltonian.

    sign(H) of H = [[A, -G], [-Q, -A^T]] (G = B R^-1 B^T) by the scaled Newton iteration
    Z <- (c Z + (c Z)^-1) / 2, c = sqrt(|Z^-1| / |Z|) (Roberts 1971; Byers 1987); then S
    solves [W12; W22 + I] S = -[W11 + I; W21] in the least-squares sense, by QR (not the
    normal equations, which would square the condition number; 3.7 us against LAPACK
    gelsd's SVD 10 us on the MDSS's 12 x 6).  It needs no
    stabilizing start, which is what Newton-Kleinman lacks when the last S no longer
    stabilizes the new linearization.  Returns (S, converged).
    """
    n = a.shape[0]
    m = 2 * n
    g = b @ r_inv @ b.T
    z = np.empty((m, m))
    z[:n, :n] = a
    z[:n, n:] = -g
    z[n:, :n] = -q
    z[n:, n:] = -a.T
    done = False
    for _ in range(max_iter):
        zi = np.linalg.inv(z)
        nz = np.sqrt(np.sum(z * z))
        ni = np.sqrt(np.sum(zi * zi))
        if not (np.isfinite(nz) and np.isfinite(ni)) or nz == 0.0:
            return np.zeros((n, n)), False
        c = np.sqrt(ni / nz)
        z_new = 0.5 * (c * z + zi / c)
        change = np.sum(np.abs(z_new - z))
        z = z_new
        if change <= tol * np.sum(np.abs(z)):
            done = True
            break
    if not done:
        return np.zeros((n, n)), False
    lhs = np.empty((m, n))
    rhs = np.empty((m, n))
    lhs[:n] = z[:n, n:]
    lhs[n:] = z[n:, n:] + np.eye(n)
    rhs[:n] = -(z[:n, :n] + np.eye(n))
    rhs[n:] = -z[n:, :n]
    qm, rm = np.linalg.qr(lhs)                  # least squares by QR (LAPACK geqrf)
    sol = np.linalg.solve(rm, np.ascontiguousarray(qm.T) @ rhs)
    return 0.5 * (sol + sol.T), True


@follow_laws
@nb.njit(**JIT)
def warm_solve(a, b, q, r_inv, s_prev, shrink, tol, max_iter, sign):
    """
    Run the compiled path of :func:`care_warm`; return (S, path).

    Path 0: warm Newton-Kleinman; 1: sign function + Newton-Kleinman; 2: neither converged
    (use scipy), or the warm start did not and ``sign`` is false (:func:`warm_only`).

    ``s_prev`` with a non-finite first entry means "no previous solution".
    """
    if np.isfinite(s_prev[0, 0]):
        s, ok, _ = newton_kleinman(a, b, q, r_inv, s_prev * max(shrink, 1.0), tol, max_iter)
        if ok:
            return s, 0
        if not sign:
            return s, 2
    start, ok = sign_function_care(a, b, q, r_inv, 1e-10, 60)
    if ok:
        s, ok, _ = newton_kleinman(a, b, q, r_inv, start, tol, max_iter)
        if ok:
            return s, 1
    return start, 2


def feedback(a, b, r_inv, s, ybar, x_err, v_r):
    """
    Return (v, p): v = v_r - R^-1 B^T (S x~ + p), p the steady costate (A.14, A.17).

    Raises
    ------
    RiccatiError
        If the closed loop A - B K is singular (S does not stabilize).

    """
    try:
        return _feedback(a, b, r_inv, s, ybar, x_err, v_r)
    except np.linalg.LinAlgError:
        raise RiccatiError('the closed loop A - B K is singular') from None


@follow_laws
@nb.njit(**JIT)
def _feedback(a, b, r_inv, s, ybar, x_err, v_r):
    """Compiled :func:`feedback`."""
    k = r_inv @ (b.T @ s)
    ac = a - b @ k
    p = np.linalg.solve(ac.T.copy(), -(s @ ybar))
    return v_r - r_inv @ (b.T @ (s @ x_err + p)), p


def care_warm(a, b, q, r, s_prev, tol=1e-11, max_iter=15, b_prev=None, r_inv=None):
    """
    Steady-state S by Newton-Kleinman from ``s_prev``, scipy's CARE where that fails.

    Newton-Kleinman converges to the stabilizing solution when its start makes
    A - B R^-1 B^T S stable.  The closed loop depends on B B^T S, so when B has shrunk since
    the last instant (the strokes slowing down) the start is scaled by |B_prev|^2 / |B|^2,
    which keeps the feedback of the last instant.  Where the last S does not stabilize, the
    matrix sign function gives a stabilizing start (:func:`sign_function_care`), polished by
    Newton-Kleinman; scipy is the last resort.

    Parameters
    ----------
    a, b, q, r : ndarray
        As for :func:`care`.
    s_prev : ndarray or None
        The previous solution; None (or a non-finite first entry): no warm start.
    tol : float
        Relative change at which the iteration stops.
    max_iter : int
        Iteration limit before falling back.
    b_prev : ndarray, optional
        The B of the previous solution.
    r_inv : ndarray, optional
        R^-1, if the caller has it.

    Returns
    -------
    s : ndarray
    path : str
        ``warm``, ``sign`` or ``scipy``: which way S was found.

    """
    r_inv = np.linalg.inv(r) if r_inv is None else r_inv
    shrink = 1.0
    if s_prev is not None and b_prev is not None:
        bp, bn = b_prev.ravel(), b.ravel()
        shrink = float(bp @ bp) / max(float(bn @ bn), 1e-300)
    prev = np.full_like(a, np.nan) if s_prev is None else np.asarray(s_prev, float)
    try:
        s, code = warm_solve(a, b, q, r_inv, prev, shrink, tol, max_iter, True)
    except np.linalg.LinAlgError:       # a singular Lyapunov or sign-function step
        code = 2
    if code < 2:
        return s, ('warm', 'sign')[code]
    return care(a, b, q, r), 'scipy'


def warm_only(a, b, q, r_inv, s_prev, b_prev=None, tol=1e-11, max_iter=8):
    """
    Run the warm Newton-Kleinman path of :func:`care_warm` alone; return (S, converged).

    No sign function, no scipy: what a step within its time budget can afford (each
    iteration one Lyapunov solve; ``max_iter`` bounds the step).  Compiled as
    :func:`warm_solve` is, so its first call in a node loads, not compiles.
    """
    shrink = 1.0
    if b_prev is not None:
        bp, bn = b_prev.ravel(), b.ravel()
        shrink = float(bp @ bp) / max(float(bn @ bn), 1e-300)
    try:
        s, code = warm_solve(a, b, q, r_inv, np.asarray(s_prev, float), shrink, tol,
                             max_iter, False)
    except np.linalg.LinAlgError:
        return s_prev, False
    return s, code == 0


def steady_costate(a, b, r_inv, s, ybar):
    """Steady complementary term p = -(A - B R^-1 B^T S)^-T S ybar (A.14 with p' = 0)."""
    zero = np.zeros(a.shape[0])
    return feedback(a, b, r_inv, s, np.asarray(ybar, float), zero, np.zeros(b.shape[1]))[1]


def finite_horizon(a, b, q, r_inv, ybar, horizon, max_segment_norm=1.0, max_segments=2000):
    """
    S and p at the start of a horizon T_h with S(T_h) = 0, p(T_h) = 0 (A.14, A.15).

    The affine term is carried by the augmented state z = (x~, 1): A_z = [[A, ybar], [0, 0]],
    whose Riccati matrix [[S, p], [p^T, .]] solves one Riccati equation.  Backward in time it
    is integrated exactly over segments of the Hamiltonian H = [[-A_z, G], [Q_z, A_z^T]]
    (G = B R^-1 B^T), each short enough that expm(H dtau) stays well conditioned.

    Returns
    -------
    s : ndarray (nx, nx)
    p : ndarray (nx,)

    """
    nx = a.shape[0]
    nz = nx + 1
    az = np.zeros((nz, nz))
    az[:nx, :nx] = a
    az[:nx, nx] = ybar
    gz = np.zeros((nz, nz))
    gz[:nx, :nx] = b @ r_inv @ b.T
    qz = np.zeros((nz, nz))
    qz[:nx, :nx] = q
    ham = np.block([[-az, gz], [qz, az.T]])
    norm = np.linalg.norm(ham, 1)
    if not np.isfinite(norm):
        raise RiccatiError('finite-horizon Riccati: non-finite linearization')
    segments = max(1, int(math.ceil(horizon * norm / max_segment_norm)))
    if segments > max_segments:
        raise RiccatiError(f'finite-horizon Riccati: |H| T_h = {horizon * norm:.3g} needs '
                           f'more than {max_segments} segments (linearization too stiff)')
    phi = scipy.linalg.expm(ham * (horizon / segments))
    p11, p12 = phi[:nz, :nz], phi[:nz, nz:]
    p21, p22 = phi[nz:, :nz], phi[nz:, nz:]
    sz = np.zeros((nz, nz))
    for _ in range(segments):
        sz = np.linalg.solve((p11 + p12 @ sz).T, (p21 + p22 @ sz).T).T
        sz = 0.5 * (sz + sz.T)
    if not np.all(np.isfinite(sz)):
        raise RiccatiError('finite-horizon Riccati: non-finite solution')
    return sz[:nx, :nx], sz[:nx, nx]
