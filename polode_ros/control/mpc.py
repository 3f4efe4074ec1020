# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
A successive-linearization model predictive controller of the damping (issue 30, item 1).

At every control instant it takes the same linear problem as the paper's successive LQR
(:meth:`.mechanics.dynamics.Dynamics.linearized_problem`, A.9, A.10, A.16): the error
e = x - x_r obeys e_dot = A e + B v + ybar, with v = u / u_max the scaled damping of the
controlled dampers and B = Theta(x) held over the horizon (the damping is bilinear in the
state: linearized about the measured state and the last applied damping, as the SLQR does).
Over one control period h with the damping held (zero-order hold, the plant's own law),
exactly::

    e_k+1 = A_d e_k + B_d v_k + c_d,   [A_d B_d c_d] from expm([[A, B, ybar], [0, 0, 0]] h)

Over N periods it minimizes, within the bounds v in [u_min / u_max, 1]::

    J = sum_k=1..N e_k^T Q e_k h + sum_k=0..N-1 (v_k^T R v_k + (v_k - v_k-1)^T R_d (v_k - v_k-1)) h

(Q and R those of the SLQR, R_d on the change of the scaled command, ``v_-1`` the damping
applied last), condensed to a QP in the N inputs and solved by OSQP, warm-started from the
last plan shifted one period.  The first move is applied.  A solve that fails (OSQP's status
not solved) raises the fallback, counted by the base class; its reason names the status.

Beyond the horizon (``terminal='dare'``, the default) e_N is weighed by the unconstrained
infinite horizon's cost-to-go e^T P e + 2 s^T e at this linearization (:func:`cost_to_go`).
Its linear part s, from the drift held, is what the steady-state SLQR's p (A.15) carries:
without it (``terminal='stage'``) the MPC over 0.1 s rolled as the SLQR's own 0.1 s receding
horizon does (6.54 against 6.55 mrad on the DASS under the paper's force, 6 s), twice the
steady-state SLQR's 3.38; with it 3.38 from N = 1 on.
"""

import numpy as np
from polode_ros.control.base import Controller, FallbackRequest
from polode_ros.control.slqr import controlled_dampers, HoldReference, linear_problem
from polode_ros.control.slqr import weight_matrix
from polode_ros.errors import ConfigError
import scipy.linalg
import scipy.sparse as sp

TERMINALS = ('dare', 'stage')   # e_N weighed by the DARE's cost-to-go, or as a stage
EPS = 1e-7              # OSQP's absolute and relative tolerances (scaled commands, O(1))
MAX_ITER = 4000
SOLVED = 1              # osqp.SolverStatus.OSQP_SOLVED


def discretize(a, b, c, h):
    """Return (A_d, B_d, c_d) of e_dot = A e + B v + c held over ``h`` (zero-order hold)."""
    nx, nu = b.shape
    m = np.zeros((nx + nu + 1, nx + nu + 1))
    m[:nx, :nx] = a
    m[:nx, nx:nx + nu] = b
    m[:nx, -1] = c
    e = scipy.linalg.expm(m * h)
    return e[:nx, :nx], e[:nx, nx:nx + nu], e[:nx, -1]


def condensed(ad, bd, cd, q, r, r_delta, horizon, e0, v_prev, terminal=None,
              terminal_linear=None):
    """
    Return (H, g) of J = V^T H V / 2 + g^T V + const for the stacked inputs V (N nu,).

    ``q``, ``r``, ``r_delta`` are the per-period weights (already times h); ``terminal``
    weighs e_N in place of ``q`` (the cost-to-go beyond the horizon; None: ``q``) and
    ``terminal_linear`` adds 2 s^T e_N (its part linear in e_N, from the drift c_d).
    """
    nx, nu = bd.shape
    n = horizon
    # e_k = (free response)_k + sum_j<k A^(k-1-j) B v_j, k = 1..N: a block-Toeplitz map
    blocks = np.empty((n, nx, nu))
    blocks[0] = bd
    free = np.empty((n, nx))
    free[0] = ad @ e0 + cd
    for m in range(1, n):
        blocks[m] = ad @ blocks[m - 1]
        free[m] = ad @ free[m - 1] + cd
    lag = np.arange(n)[:, None] - np.arange(n)[None, :]
    gam = np.where((lag >= 0)[:, :, None, None], blocks[np.maximum(lag, 0)], 0.0)
    gam = gam.transpose(0, 2, 1, 3).reshape(n, nx, n * nu)     # Gamma_k, k = 1..N
    weights = np.broadcast_to(q, (n, nx, nx)).copy()
    if terminal is not None:
        weights[-1] = terminal
    weighted = weights @ gam                                    # Q_k Gamma_k
    flat, weighted = gam.reshape(n * nx, -1), weighted.reshape(n * nx, -1)
    hess = flat.T @ weighted + np.kron(np.eye(n), r)
    grad = weighted.T @ free.reshape(-1)
    if terminal_linear is not None:
        grad = grad + gam[-1].T @ terminal_linear
    if np.any(r_delta):
        # sum_k (v_k - v_k-1)^T R_d (v_k - v_k-1): D V - [v_prev, 0, ...]
        diff = np.eye(n * nu) - np.eye(n * nu, k=-nu)
        rd = np.kron(np.eye(n), r_delta)
        hess = hess + diff.T @ rd @ diff
        first = np.zeros(n * nu)
        first[:nu] = v_prev
        grad = grad - diff.T @ rd @ first
    return 2.0 * hess, 2.0 * grad


def cost_to_go(ad, bd, cd, q, r):
    """
    Return (P, s): the unconstrained infinite horizon's cost-to-go e^T P e + 2 s^T e.

    P solves the DARE; with the drift c_d held, s = (I - A_cl^T)^-1 A_cl^T P c_d, A_cl =
    A_d - B_d K (the fixed point of the recursion s = A_cl^T (P c_d + s)).  (None, None)
    where the DARE has no stabilizing solution or the closed loop has an eigenvalue at 1.
    """
    try:
        p = scipy.linalg.solve_discrete_are(ad, bd, q, r)
        gain = np.linalg.solve(r + bd.T @ p @ bd, bd.T @ p @ ad)
        closed = ad - bd @ gain
        s = np.linalg.solve(np.eye(len(ad)) - closed.T, closed.T @ p @ cd)
    except (np.linalg.LinAlgError, ValueError):
        return None, None
    if not (np.all(np.isfinite(p)) and np.all(np.isfinite(s))):
        return None, None
    return p, s


class ModelPredictiveControl(Controller):
    """
    Successive-linearization MPC choosing damping coefficients (see the module).

    Parameters
    ----------
    mech : Mechanism
        The model of the plant.
    q_weights : dict
        Diagonal state weights by state name, as the SLQR's.
    r_weight : float or array_like
        Weight on the scaled damping u / u_max, per controlled damper.
    r_delta : float or array_like
        Weight on its change from one period to the next (0: none).
    horizon_steps : int
        N, control periods in the horizon.
    period : float
        The control period h, s (the plant's).
    reference : callable, optional
        ``reference(t, x) -> (x_r, xdot_r)``; :class:`.slqr.HoldReference` by default.
    stroke_velocity_min : float
        Below this largest stroke speed (m/s) the damping has no authority: fallback.
    terminal : {'dare', 'stage'}
        e_N weighed by the infinite horizon's cost-to-go (see the module), or as a stage.
    **kwargs
        Bounds, fallback, window and pre-control damping: see :class:`.base.Controller`.

    """

    name = 'mpc'

    def __init__(self, mech, q_weights, r_weight=1.0, r_delta=0.0, horizon_steps=20,
                 period=0.005, reference=None, stroke_velocity_min=1e-4, terminal='dare',
                 **kwargs):
        super().__init__(mech, **kwargs)
        self.q = weight_matrix(mech, q_weights)
        self.ctrl, self.fixed = controlled_dampers(self.u_min, self.u_max)
        nu = self.ctrl.size
        self.r = np.diag(_positive(r_weight, nu, 'r_weight', strict=True))
        self.r_delta = np.diag(_positive(r_delta, nu, 'r_delta', strict=False))
        if isinstance(horizon_steps, bool) or int(horizon_steps) != horizon_steps \
                or not 1 <= horizon_steps <= 500:
            raise ConfigError('controller', 'horizon_steps',
                              f'expected a whole number of periods in [1, 500], got '
                              f'{horizon_steps!r}')
        if not (np.isfinite(period) and period > 0):
            raise ConfigError('controller', 'period', f'must be positive, s; got {period!r}')
        if terminal not in TERMINALS:
            raise ConfigError('controller', 'terminal', f'expected one of {TERMINALS}, got '
                              f'{terminal!r}')
        self.terminal = terminal
        self.horizon_steps = int(horizon_steps)
        self.period = float(period)
        # the weights per period of the discrete cost (the continuous ones times h)
        self.weights = (self.q * self.period, self.r * self.period, self.r_delta * self.period)
        self.scale = self.u_max[self.ctrl]
        self.v_lo = self.u_min[self.ctrl] / self.scale
        self.reference = reference or HoldReference(mech)
        self.stroke_velocity_min = float(stroke_velocity_min)
        self.dyn = mech.dynamics()
        n = self.horizon_steps * nu
        self._rows, self._cols = np.triu_indices(n)
        order = np.lexsort((self._rows, self._cols))        # CSC: by column, then row
        self._rows, self._cols = self._rows[order], self._cols[order]
        self.solver_failures = 0
        self.reset()

    def reset(self):
        """Forget the last plan and the solver's warm start."""
        super().reset()
        self.u_last = self.pre_damping.copy()
        self.plan = None
        self.solver = None
        self.dyn.reset()

    def _solve(self, hess, grad):
        """Solve the QP by OSQP (set up once, then updated and warm-started)."""
        px = hess[self._rows, self._cols]
        if self.solver is None:
            import osqp         # here: the kernels' compile imports the controllers, not it
            n = grad.size
            pattern = sp.csc_matrix((px, (self._rows, self._cols)), shape=(n, n))
            self.solver = osqp.OSQP()
            self.solver.setup(P=pattern, q=grad, A=sp.identity(n, format='csc'),
                              l=np.tile(self.v_lo, self.horizon_steps), u=np.ones(n),
                              verbose=False, warm_starting=True, polishing=False,
                              eps_abs=EPS, eps_rel=EPS, max_iter=MAX_ITER)
        else:
            self.solver.update(Px=px, q=grad)
        if self.plan is not None:
            nu = self.ctrl.size
            self.solver.warm_start(x=np.concatenate([self.plan[nu:], self.plan[-nu:]]))
        res = self.solver.solve(raise_error=False)
        if res.info.status_val != SOLVED or not np.all(
                np.isfinite(res.x)):
            self.solver_failures += 1
            self.solver = None              # set up afresh next time
            self.plan = None
            raise FallbackRequest(f'MPC: the QP was not solved (OSQP: {res.info.status})')
        return res.x, res.info.iter

    def decide(self, t, x, force):
        """One successive-linearization MPC step; see the module docstring."""
        *_, a, b, ybar, _, x_err = linear_problem(self, t, x, force, self.u_lin())
        ad, bd, cd = discretize(a, b, ybar, self.period)
        v_prev = self.u_last[self.ctrl] / self.scale
        q, r, r_delta = self.weights
        terminal, linear = (cost_to_go(ad, bd, cd, q, r) if self.terminal == 'dare'
                            else (None, None))
        hess, grad = condensed(ad, bd, cd, q, r, r_delta, self.horizon_steps, x_err, v_prev,
                               terminal, linear)
        plan, iterations = self._solve(hess, grad)
        self.plan = plan
        u = self.u_last.copy()
        u[self.ctrl] = plan[:self.ctrl.size] * self.scale
        u[self.fixed] = self.u_min[self.fixed]
        return u, {'qp_iterations': int(iterations)}


def _positive(value, size, key, strict):
    w = np.broadcast_to(np.asarray(value, float), (size,)).copy()
    if not np.all(np.isfinite(w)) or np.any(w <= 0 if strict else w < 0):
        raise ConfigError('controller', key, 'must be finite and ' +
                          ('positive' if strict else '>= 0'))
    return w
