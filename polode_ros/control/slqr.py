# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The paper's successive-linearization LQR (§2.4, Appendix), with DESIGN §6's signs.

At every control instant t_i, with the measured state x and the last applied damping:

1. A = d(Phi + Theta u + y)/dx at (x, u_last) (A.9), B = Theta(x) (A.10), for the
   controlled dampers; behind an actuator lag, u_last is the applied damping
   (:meth:`Controller.u_lin`) (those whose bounds leave room: u_min < u_max; the others are held).
2. Reference x_r and u_r = -Theta(x_r)^+ [Phi(x_r) + y - xdot_r] (A.4).
3. ybar = Phi(x) + A (x_r - x) + B u_r + y - xdot_r (A.16), x~ = x - x_r.
4. S and p from the Riccati and complementary equations (A.14, A.15): steady state (CARE,
   scipy or warm-started Newton-Kleinman) or a receding horizon T_h.
5. u = u_r - R^-1 B^T (S x~ + p), clipped to [u_min, u_max] (the admissible set U).

Damping is scaled by u_max inside (u = u_max * v), so the weights are O(1).  The paper
writes u = +R^-1 B^T (S x~ + p) (A.17) and flips the sign of S ybar between (38) and (A.14);
the Hamiltonian H = L + lambda^T f with lambda = S x~ + p gives the signs used here.
"""

import time

import numpy as np

from polode_ros.control.base import Controller, FallbackRequest
from polode_ros.control.riccati import care, care_warm, feedback, finite_horizon, warm_only
from polode_ros.errors import ConfigError
from scipy.optimize import lsq_linear

RICCATI_MODES = ('care', 'care_warm', 'finite')
REFERENCE_CONTROLS = ('pinv', 'bounded')
REFERENCE_AT = ('target', 'measured')
MISSES_BEFORE_REPAIR = 3      # deadline misses in a row before a full (slow) solve

# the fallback's reason where the law has nothing to act on: a decision, not a fault
NO_AUTHORITY = 'no authority: the controlled dampers barely move (B ~ 0)'


def weight_matrix(mech, weights, source='controller', key='q_weights'):
    """Diagonal Q from ``{state name: weight}``; unnamed states weigh 0."""
    names = mech.state_names()
    q = np.zeros(len(names))
    for name, value in (weights or {}).items():
        if name not in names:
            raise ConfigError(source, f'{key}.{name}', f'unknown state; the states are {names}')
        if not np.isfinite(value) or value < 0:
            raise ConfigError(source, f'{key}.{name}', f'must be finite and >= 0, got {value}')
        q[names.index(name)] = float(value)
    return np.diag(q)


def controlled_dampers(u_min, u_max):
    """Return (controlled, held) damper indices: those whose bounds leave room, and not."""
    ctrl = np.flatnonzero(u_max > u_min)
    if not ctrl.size:
        raise ConfigError('controller', 'bounds', 'no damper is controllable '
                          '(u_min == u_max for all)')
    return ctrl, np.flatnonzero(u_max <= u_min)


def linear_problem(ctl, t, x, force, u_lin):
    """
    Return the linear problem a successive-linearization controller takes at ``x``.

    (x_r, xdot_r, A, B scaled, ybar without B u_r, drift, x~) of ``ctl``'s reference and
    dynamics about ``u_lin`` (A.9, A.10, A.16); raises the fallback where the model's links
    cannot be closed, or where the controlled dampers barely move (no authority: checked
    before u_r, whose work would be thrown away).
    """
    x_r, xdot_r = ctl.reference(t, x)
    a, b, ybar, drift, x_err, speed, ok = ctl.dyn.linearized_problem(
        x, u_lin, force, ctl.ctrl, ctl.fixed, ctl.scale, x_r, xdot_r)
    if not ok:
        raise FallbackRequest('the model links cannot be closed at the measured state')
    if speed < ctl.stroke_velocity_min:
        raise FallbackRequest(NO_AUTHORITY)
    return x_r, xdot_r, a, b, ybar, drift, x_err


class HoldReference:
    """
    Regulation reference: named coordinates held at their measured values.

    x_r has the held coordinates equal to the measurement, the other coordinates at the
    model's given geometry (phi = 0 for the half car), all rates zero and the internal
    states at their measured values (the controller does not regulate an actuator's own
    state), held constant over the horizon (xdot_r = 0).  DASS: hold nothing, x_r = [0, 0]
    (eq. 84); MDSS: hold x_G,
    y_G, x_r = [x_G, y_G, 0, 0, 0, 0] (eq. 88).
    """

    moving = False      # x_r has zero rates: Theta(x_r) = 0 and u_r = 0

    def __init__(self, mech, hold=()):
        for name in hold:
            if name not in mech.independent:
                raise ConfigError('controller', 'reference.hold',
                                  f'{name!r} is not an independent coordinate '
                                  f'{mech.independent}')
        self.base = mech.state_at(mech.q0[mech.ind])
        self.held = np.concatenate([
            np.array([mech.independent.index(n) for n in hold], int),
            np.arange(2 * mech.ni, mech.nx)]).astype(int)

    def __call__(self, t, x):
        """Return (x_r, xdot_r) for measured ``x`` at ``t``."""
        x_r = self.base.copy()
        x_r[self.held] = x[self.held]
        return x_r, np.zeros_like(x_r)


def yardstick_reference(mech):
    """
    Return the reference of the study's common LQR yardstick (the §4.2 table's cost).

    The body centre held where it is when it is free (x_G, y_G independent: the MDSS),
    nothing held otherwise.
    """
    hold = [c for c in ('x_G', 'y_G') if c in mech.independent and mech.ni > 1]
    return HoldReference(mech, hold)


class SuccessiveLQR(Controller):
    """
    Successive-linearization LQR choosing damping coefficients (DESIGN §6).

    Parameters
    ----------
    mech : Mechanism
        The model of the plant.
    q_weights : dict
        Diagonal state weights by state name (``phi``, ``phi_dot``, ``x_G_dot``, ...).
    r_weight : float or array_like
        Weight on the scaled damping u / u_max, per controlled damper.
    reference : callable, optional
        ``reference(t, x) -> (x_r, xdot_r)``; :class:`HoldReference` with nothing held by
        default.
    riccati : {'care', 'care_warm', 'finite'}
        Steady state by scipy, steady state by warm-started Newton-Kleinman, or the receding
        horizon ``horizon`` with zero terminal conditions (A.15).
    horizon : float
        T_h for ``riccati='finite'``, s.
    stroke_velocity_min : float
        Below this largest stroke speed of the controlled dampers (m/s) the damping has no
        authority (B ~ 0): the fallback damping is commanded.
    step_budget : float
        ``care_warm``: the time a step may take, s (0: none).  Where the linearization
        leaves less than a warm Newton-Kleinman solve takes (its running median), or the warm
        solve does not converge, the step does not solve: it applies the last good S to this
        linearization (the last good gain's command, ``riccati_path`` ``last_gain``) and
        counts a deadline miss.  The sign function and scipy's CARE, each slower than the
        budget, run only after ``MISSES_BEFORE_REPAIR`` misses in a row.
    **kwargs
        Bounds, fallback, window and pre-control damping: see :class:`Controller`.

    """

    name = 'lqr'

    def __init__(self, mech, q_weights, r_weight=1.0, reference=None, riccati='care_warm',
                 horizon=1.0, stroke_velocity_min=1e-4, reference_control='pinv',
                 reference_at='target', step_budget=0.0, **kwargs):
        super().__init__(mech, **kwargs)
        if riccati not in RICCATI_MODES:
            raise ConfigError('controller', 'riccati', f'expected one of {RICCATI_MODES}')
        if not horizon > 0:
            raise ConfigError('controller', 'horizon', 'must be positive')
        self.q = weight_matrix(mech, q_weights)
        self.ctrl, self.fixed = controlled_dampers(self.u_min, self.u_max)
        r = np.broadcast_to(np.asarray(r_weight, float), (self.ctrl.size,))
        if not np.all(np.isfinite(r)) or np.any(r <= 0):
            raise ConfigError('controller', 'r_weight', 'must be finite and positive')
        self.r = np.diag(r)
        self.r_inv = np.diag(1.0 / r)
        self.scale = self.u_max[self.ctrl]
        self.reference = reference or HoldReference(mech)
        self.riccati = riccati
        self.horizon = float(horizon)
        self.stroke_velocity_min = float(stroke_velocity_min)
        if reference_control not in REFERENCE_CONTROLS:
            raise ConfigError('controller', 'reference_control',
                              f'expected one of {REFERENCE_CONTROLS}')
        if reference_at not in REFERENCE_AT:
            raise ConfigError('controller', 'reference_at', f'expected one of {REFERENCE_AT}')
        self.reference_control = reference_control
        self.reference_at = reference_at
        self.dyn = mech.dynamics()
        self._zero_v = np.zeros(self.ctrl.size)
        if not step_budget >= 0:
            raise ConfigError('controller', 'step_budget', 'must be >= 0')
        self.step_budget = float(step_budget)
        self.nk_time = 0.0              # running median estimate of a warm solve, s
        self.deadline_misses = 0
        self.reset()

    def reset(self):
        """Forget the warm start and the last command (linearize at the fallback next)."""
        super().reset()
        self.u_last = self.pre_damping.copy()
        self.s_prev = None
        self.b_prev = None
        self.misses_in_row = 0
        self.dyn.reset()

    def carry_over(self, old):
        """
        Keep ``old``'s warm start where the controlled dampers are the same.

        S from the last Riccati solve stays a good first guess when only the weights or the
        bounds change (``care_warm`` checks it stabilizes before it uses it); so do the
        dependent coordinates of the last state.
        """
        super().carry_over(old)
        if (type(old) is type(self) and old.mech is self.mech
                and np.array_equal(old.ctrl, self.ctrl)):
            self.s_prev = old.s_prev
            # B is kept scaled by u_max: the last B in this controller's scale
            self.b_prev = None if old.b_prev is None else old.b_prev / old.scale * self.scale
            self.dyn.carry_from(old.dyn)
            self.deadline_misses, self.nk_time = old.deadline_misses, old.nk_time

    def decide(self, t, x, force):
        """One successive-linearization step; see the module docstring."""
        ctrl, fixed = self.ctrl, self.fixed
        t0 = time.perf_counter()
        u_lin = self.u_lin()
        x_r, xdot_r, a_mat, b_mat, ybar, drift, x_err = linear_problem(self, t, x, force, u_lin)
        if self.reference.moving or np.any(xdot_r):
            if self.reference_at == 'measured':        # Theta, Phi of this linearization
                v_r = self._reference_control(b_mat, drift, xdot_r)
            else:
                ev_r = self.dyn.evaluate(x_r, force)
                theta_r = ev_r.theta[0]
                v_r = self._reference_control(
                    theta_r[:, ctrl] * self.scale,
                    ev_r.phi[0] + theta_r[:, fixed] @ u_lin[fixed] + ev_r.y[0], xdot_r)
            ybar = ybar + b_mat @ v_r                                          # (A.16)
        else:
            v_r = self._zero_v      # x_r at rest: Theta(x_r) = 0 and u_r = 0
        t1 = time.perf_counter()
        self.last_a = a_mat
        if self.riccati == 'finite':
            s, p = finite_horizon(a_mat, b_mat, self.q, self.r_inv, ybar, self.horizon)
            v = v_r - self.r_inv @ (b_mat.T @ (s @ x_err + p))               # (A.17)
            path = 'finite'
        else:
            if self.riccati == 'care_warm':
                s, path = self._warm_within_budget(a_mat, b_mat,
                                                   t1 - getattr(self, 't_step_start', t0))
            else:
                s, path = care(a_mat, b_mat, self.q, self.r), 'scipy'
            v, p = feedback(a_mat, b_mat, self.r_inv, s, ybar, x_err, v_r)  # (A.17)
            if path != 'last_gain':
                self.s_prev, self.b_prev = s, b_mat
        t2 = time.perf_counter()
        u = self.u_last.copy()
        u[ctrl] = v * self.scale
        u[fixed] = self.u_min[fixed]
        return u, {'riccati_path': path, 't_linearize': t1 - t0, 't_riccati': t2 - t1}

    def _warm_within_budget(self, a_mat, b_mat, elapsed):
        """
        S by the warm path, or the last good S where the budget has no room (a miss).

        ``elapsed``: the step's time so far, s.  See ``step_budget``.
        """
        budget, prev = self.step_budget, self.s_prev
        if not budget or prev is None or self.misses_in_row >= MISSES_BEFORE_REPAIR:
            s, path = care_warm(a_mat, b_mat, self.q, self.r, prev, b_prev=self.b_prev,
                                r_inv=self.r_inv)
            self.misses_in_row = 0
            return s, path
        if elapsed + self.nk_time <= budget:
            start = time.perf_counter()
            s, ok = warm_only(a_mat, b_mat, self.q, self.r_inv, prev, self.b_prev)
            took = time.perf_counter() - start
            # a running median: a step up or down by 1/16 of the estimate
            self.nk_time += (1 if took > self.nk_time else -1) * max(self.nk_time, 1e-6) / 16
            if ok:
                self.misses_in_row = 0
                return s, 'warm'
        self.deadline_misses += 1
        self.misses_in_row += 1
        return prev, 'last_gain'

    def _reference_control(self, b_r, drift_r, xdot_r):
        """
        u_r / u_max (A.4) from the scaled Theta and the drift Phi + y at the chosen state.

        ``reference_control='pinv'`` is the paper's pseudo-inverse; ``'bounded'`` the
        admissible u_r (inside [u_min, u_max]) that best reproduces xdot_r, by bounded least
        squares (scipy.optimize.lsq_linear).
        """
        if self.reference_control == 'bounded':
            lo = self.u_min[self.ctrl] / self.scale
            return lsq_linear(b_r, xdot_r - drift_r, bounds=(lo, np.ones_like(lo)),
                              method='bvls').x
        return -np.linalg.pinv(b_r, rcond=1e-10) @ (drift_r - xdot_r)
