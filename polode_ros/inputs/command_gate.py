# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Which damping a plant applies each period: command admission, staleness and lockstep.

ROS-free, so every rule is tested directly; ``plant_sim`` only hands it the messages'
contents and the clock, and publishes what it decides.

- A command must have one finite value per damper; values outside the bounds are clipped
  (and counted).
- A stamped command (its label carries the stamp of the state it answers) must answer a
  state this plant published: one stamped ahead of the newest state is foreign.  Once a
  stamped controller has been applied, an unstamped command is foreign too, until the
  source is released (``release``): a silence alone does not hand the dampers over.
- Realtime: the newest answer stands; a second answer to a state already answered is a
  duplicate, an older one stale.  A period without a command for ``timeout`` s applies
  the passive damping; an answer that missed its period lets the last command go on,
  counted late.
- Lockstep: one answer per published state, to that state; the period advances when it
  arrives, or with the passive damping after ``timeout`` s.
- The fallback label carries the bound controller's fail-safe command: applied as it is.
"""

from dataclasses import dataclass

import numpy as np

COUNTS = ('commands_received', 'commands_rejected', 'commands_foreign', 'commands_after_end',
          'commands_clamped', 'commands_stale', 'commands_duplicate', 'commands_applied',
          'commands_fallback', 'timeouts', 'commands_late')


@dataclass
class Decision:
    """
    What to do with one command.

    Attributes
    ----------
    verdict : str
        ``apply`` (realtime: from the next period), ``step`` (lockstep: advance with it
        now), or the count it went to: ``commands_rejected``, ``commands_foreign``,
        ``commands_after_end``, ``commands_stale``, ``commands_duplicate``.
    u : ndarray or None
        The damping to apply, clipped to the bounds.
    stamp : int or None
        The stamp of the state it answers (ns), None for an unstamped command.
    binds : bool
        Whether its source is now the bound one (an applied command binds it).

    """

    verdict: str
    u: np.ndarray = None
    stamp: int = None
    binds: bool = False


class CommandGate:
    """
    The plant's command rules (see the module docstring).

    Parameters
    ----------
    u_min, u_max, passive : array_like
        Bounds and the passive damping per damper, N s/m.
    timeout : float
        A command older than this (s) is stale: the passive damping applies.
    lockstep : bool
        One answer per state, the period advancing on it.
    counts : dict, optional
        Where to count (the node's counters); a new dict by default.

    """

    def __init__(self, u_min, u_max, passive, timeout, lockstep=False, counts=None):
        self.configure(u_min, u_max, passive, timeout)
        self.lockstep = bool(lockstep)
        self.counts = {} if counts is None else counts
        for key in COUNTS:
            self.counts.setdefault(key, 0)
        self.u_cmd = self.passive.copy()
        self.cmd_stamp = None       # stamp of the command in force (realtime)
        self.t_cmd = None           # when it came
        self.t_stamped = None       # when a stamped command was last applied
        self.published_ns = None    # stamp of the newest state published
        self.awaiting = False       # lockstep: an answer to published_ns is due
        self.t_wait = 0.0
        self.finished = False

    def configure(self, u_min, u_max, passive, timeout):
        """Set the bounds, the passive damping and the timeout (a parameter change)."""
        self.u_min = np.asarray(u_min, float).copy()
        self.u_max = np.asarray(u_max, float).copy()
        self.passive = np.asarray(passive, float).copy()
        self.timeout = float(timeout)

    # ------------------------------------------------------------------ the plant's side
    def published(self, ns, now):
        """Record the state stamped ``ns`` published at ``now`` (lockstep: await it)."""
        self.published_ns = ns
        if self.lockstep and not self.finished:
            self.awaiting = True
            self.t_wait = now

    def stepped(self):
        """Record that the lockstep period advanced (its answer is no longer due)."""
        self.awaiting = False

    def finish(self):
        """End the run: later commands are counted, not applied."""
        self.finished = True
        self.awaiting = False

    def hold(self, u, now):
        """Apply ``u`` from now as if commanded (the passive damping after a divergence)."""
        self.u_cmd = np.asarray(u, float).copy()
        self.t_cmd = now

    def release(self):
        """Forget the stamped controller (its source was released): unstamped may bind."""
        self.t_stamped = None

    def realtime_damping(self, now):
        """Return the damping for the period starting ``now`` (realtime), counting why."""
        if self.t_cmd is None or now - self.t_cmd > self.timeout:
            self.counts['timeouts'] += 1
            return self.passive
        if self.cmd_stamp is not None and self.cmd_stamp != self.published_ns:
            # the answer to the last state missed its period: the previous command goes on
            self.counts['commands_late'] += 1
        return self.u_cmd

    def lockstep_timed_out(self, now):
        """Whether the awaited answer is overdue (lockstep): then step with the passive."""
        if self.awaiting and now - self.t_wait > self.timeout:
            self.counts['timeouts'] += 1
            return True
        return False

    # ---------------------------------------------------------------- the commands' side
    def offer(self, values, stamp, fallback, from_bound, now):
        """
        Judge one command.

        Parameters
        ----------
        values : array_like
            Its damping values, N s/m.
        stamp : int or None
            The stamp its label carries (None: unstamped).
        fallback : bool
            Whether it carries the fallback label.
        from_bound : bool
            Whether it comes from the bound source, or may bind (nothing bound yet, or the
            source unidentified).
        now : float
            Monotonic time, s.

        Returns
        -------
        Decision

        """
        self.counts['commands_received'] += 1
        u = np.asarray(values, float)
        if u.shape != self.u_min.shape or not np.all(np.isfinite(u)):
            return self._count('commands_rejected')
        clipped = np.clip(u, self.u_min, self.u_max)
        if fallback:
            if not from_bound:
                return self._count('commands_foreign')
            self.counts['commands_fallback'] += 1
            if self.finished:
                return Decision('commands_after_end')
            if self.lockstep:
                return Decision('step', clipped) if self.awaiting else Decision('ignored')
            self.hold(clipped, now)
            return Decision('apply', clipped)
        if self._foreign(stamp):
            return self._count('commands_foreign')
        if self.finished:
            return self._count('commands_after_end')
        if np.any(clipped != u):
            self.counts['commands_clamped'] += 1
        if self.lockstep:
            if not self.awaiting or (stamp is not None and stamp != self.published_ns):
                return self._count('commands_stale')
            self._applied(stamp, now)
            return Decision('step', clipped, stamp, True)
        if stamp is not None and self.cmd_stamp is not None and stamp <= self.cmd_stamp:
            # a second answer to a state already answered (a replay), or an older one
            # overtaken: the first, newest command stands
            return self._count('commands_duplicate' if stamp == self.cmd_stamp
                               else 'commands_stale')
        self._applied(stamp, now)
        self.u_cmd = clipped
        self.cmd_stamp = stamp
        self.t_cmd = now
        return Decision('apply', clipped, stamp, True)

    def _count(self, key):
        self.counts[key] += 1
        return Decision(key)

    def _applied(self, stamp, now):
        self.counts['commands_applied'] += 1
        if stamp is not None:
            self.t_stamped = now

    def _foreign(self, stamp):
        """Whether a command cannot come from this loop's controller (module docstring)."""
        if stamp is not None:
            return self.published_ns is None or stamp > self.published_ns
        return self.t_stamped is not None
