# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The controller node's bookkeeping without ROS: the state period, gaps, step times, status.

What ``controller`` keeps between a state and its command, as pure code (no rclpy; the
node keeps the topics, the admission's wiring and the timers):

- :class:`StatePeriod`: the states' period, estimated from their stamps, and the states
  missing before each one.  The period is a low percentile of the recent stamp intervals:
  realtime stamps are the plant's clock at publication, so an interval may be short after
  a late tick (one period late, the next one early) and long where states were lost;
- :class:`StepTimes`: the time from a state's arrival to its command and the solve times,
  in fixed memory, and the steps later than ``step_deadline`` periods;
- :func:`controller_status`: the diagnostics' level and message;
  :func:`motion_values`: the roll centre RC_D (eq. 1), J33_eq (eq. 2) and the roll
  frequency and damping ratio of the last linearization, as the diagnostics give them;
- :func:`warm_up`: decisions on a moving state, so compiled code is loaded before the loop.
"""

from collections import deque

import numpy as np
from polode_ros.mechanics import diagnostics as diag

PERIOD_WINDOW = 64             # stamp intervals the state period is estimated from
TIMES_KEPT = 2000              # step and solve times kept (fixed memory in a long run)


class StatePeriod:
    """
    The states' period from their stamps and the states missing before each (module).

    Parameters
    ----------
    counts : dict
        The node's counts, written in place (``state_gaps``, ``states_missed``).

    """

    def __init__(self, counts):
        self.counts = counts
        self.period_ns = None
        self.intervals = deque(maxlen=PERIOD_WINDOW)
        self.n_intervals = 0        # intervals seen in this run (the window holds the last)
        self.skipped = 0            # states superseded in the reader's queue since the last

    def reset(self):
        """Start a new run: no period known."""
        self.period_ns = None
        self.intervals.clear()
        self.n_intervals = 0

    def add(self, last_ns, ns, state_timeout):
        """
        Take the state stamped ``ns`` after the one stamped ``last_ns``; count what is missing.

        At most what fits into ``state_timeout`` (s) counts as missing (a longer silence is
        a stale state), less the states superseded in the queue (:attr:`skipped`): they
        came, and are counted as such.
        """
        if last_ns is None:
            return
        delta = ns - last_ns
        self.intervals.append(delta)
        self.n_intervals += 1
        if self.n_intervals < 8:    # the first intervals: the shortest one
            self.period_ns = min(self.intervals)
        elif self.n_intervals < 32 or self.n_intervals % 32 == 0:
            # then the low percentile, at each state until the window has 32, then every 32:
            # held from the 8th to the 32nd, a short first interval (a late tick, then an
            # early one: 7 ms and 3 ms of a 5 ms grid) counted each 5 ms one after it as a
            # gap of one state, 29 in all
            self.period_ns = float(np.percentile(self.intervals, 20))
        skipped, self.skipped = self.skipped, 0
        if delta > 1.5 * self.period_ns:
            most = max(int(state_timeout * 1e9 / self.period_ns), 1)
            missed = min(int(round(delta / self.period_ns)) - 1, most) - skipped
            if missed > 0:
                self.counts['state_gaps'] += 1
                self.counts['states_missed'] += missed


class StepTimes:
    """The state-to-command and solve times (us), in fixed memory, and the late steps."""

    def __init__(self):
        self.step_us = deque(maxlen=TIMES_KEPT)
        self.solve_us = deque(maxlen=TIMES_KEPT)
        self.step_us_max = 0.0

    def step(self, us, period_ns, deadline):
        """Take a step of ``us``; return whether it is later than ``deadline`` periods."""
        self.step_us.append(us)
        self.step_us_max = max(self.step_us_max, us)
        return bool(period_ns) and us > deadline * period_ns / 1e3

    def values(self):
        """Return the diagnostics' solve and step time figures (us, as text)."""
        out = {}
        if self.solve_us:
            sol = np.array(self.solve_us)
            out['solve_time_us_median'] = f'{np.median(sol):.1f}'
            out['solve_time_us_p99'] = f'{np.percentile(sol, 99):.1f}'
        if self.step_us:
            out['step_time_us_p99'] = f'{np.percentile(np.array(self.step_us), 99):.1f}'
            out['step_time_us_max'] = f'{self.step_us_max:.1f}'
        return out


def controller_status(since, publishers, last_cmd, stale, unavailable):
    """
    Return the controller's diagnostics level ('OK', 'WARN' or 'ERROR') and message.

    Parameters
    ----------
    since : dict
        The counts' rise since the last report.
    publishers : int
        The state publishers seen now.
    last_cmd : Command or None
        The last decision (None: no state yet).
    stale : bool
        The fail-safe holds: the state is stale, or its source has none (``unavailable``).
    unavailable : bool
        The source said it has no state.

    """
    warnings = []
    if publishers > 1 or since['states_other_publisher']:
        warnings.append(f'{max(publishers, 2)} state publishers: '
                        f"{since['states_other_publisher']} states of another dropped")
    bad = sum(since[k] for k in since if k.startswith('rejected_')) + since['states_oversize']
    if bad:
        warnings.append(f'{bad} states rejected')
    level, message = 'OK', 'controlling'
    if last_cmd is not None and last_cmd.fallback:
        warnings.insert(0, f'fallback: {last_cmd.fallback}')
    elif last_cmd is None:
        warnings.insert(0, 'no state yet')
    if warnings:
        level, message = 'WARN', '; '.join(warnings)
    if stale:
        level, message = 'ERROR', ('state source has no state: fallback damping'
                                   if unavailable else 'state stale: fallback damping')
    return level, message


def motion_values(mech, q, qdot, a_mat=None):
    """
    Return the diagnostics' figures of the body's motion at (q, q_dot).

    The dynamic roll centre RC_D (eq. 1) where it is defined, J33_eq about it (eq. 2), and
    from the linearization ``a_mat`` (the controller's last A) the roll mode's frequency
    and damping ratio.
    """
    out = {}
    x_g, v_g, angle, omega = diag.body_motion(mech, q, qdot)
    point, valid = diag.dynamic_instant_centre(x_g, v_g, omega)
    body, _ = mech.bodies[mech.diagnostics_body]
    out['roll_centre_valid'] = bool(valid)
    if valid:
        out['roll_centre_x_m'] = f'{point[0]:.6f}'
        out['roll_centre_y_m'] = f'{point[1]:.6f}'
        j = diag.equivalent_inertia(body.mass, diag.body_inertia_tensor(body), angle, point,
                                    x_g)
        out['J33_eq_kg_m2'] = f'{j[2, 2]:.3f}'
    if a_mat is not None and 'phi' in mech.independent:
        m = diag.modes(a_mat, mech.independent.index('phi'))
        k = m.roll()
        if k is not None:
            out['roll_frequency_hz'] = f'{m.frequency_hz[k]:.4f}'
            out['roll_damping_ratio'] = f'{m.damping_ratio[k]:.4f}'
    return out


def command_values(mech, cmd):
    """Return the diagnostics' figures of the last decision ``cmd``."""
    return {'fallback': cmd.fallback or 'none',
            'saturated': ','.join(d for d, s in zip(mech.dampers, cmd.saturated) if s),
            'active': bool(cmd.active)}


def warm_up(ctl):
    """
    Run decisions on a moving state so compiled code is loaded before the loop.

    Three: the first solves from nothing, the next ones warm (within a step budget, the
    budget's own path): each path's kernels load here, not in the loop's first periods.
    """
    mech = ctl.mech
    x = np.concatenate([mech.q0[mech.ind], np.full(mech.ni, 0.05)])
    window = ctl.window
    ctl.window = (-np.inf, np.inf)
    budget = getattr(ctl, 'step_budget', None)
    if budget:
        ctl.step_budget = 1.0       # room for the budget's warm solve, whatever a cold load takes
    try:
        for k in range(3):
            ctl.step(0.001 * k, x * (1.0 + 0.01 * k), np.zeros(len(mech.forces)))
    finally:
        ctl.window = window
        ctl.reset()
        ctl.commands = ctl.fallback_count = 0
        if budget:
            ctl.step_budget, ctl.nk_time, ctl.deadline_misses = budget, 0.0, 0
