# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Which measured states the controller acts on: admission, staleness and restarts.

ROS-free, so every rule is tested directly; the ``controller`` node hands it each state's
stamp, the node's clock and the JointState's entries, and logs and counts what it decides.

A state is taken when, in this order:

1. it is stamped at most ``FUTURE_NS`` ahead of the node's clock and not older than
   ``state_timeout`` behind it (a clock at 0, before /clock, checks neither);
2. after a silence marked :meth:`StateGate.mark_stale`, it starts a new run (``restarted``:
   the node resets its controller);
3. its stamp is after the last state acted on;
4. its entries are the model's: one per coordinate and per internal state (named
   ``<element>.<state>``, carried in ``position``, ``velocity`` 0), finite, within the
   coordinates' limits and rates of at most ``MAX_RATE``; entries of the internal states of
   its dampers that the model does not have (a plant's actuator: ``u_L.c`` of a lag, an MR
   damper's ``u_L.z``) are allowed and ignored;
5. its coordinates did not jump further from the last well-formed state than their
   velocities allow (:func:`polode_ros.inputs.plausibility.jump`).
"""

from dataclasses import dataclass

import numpy as np

from polode_ros.inputs.plausibility import jump

FUTURE_NS = 250_000_000       # a state stamped further ahead of the node's clock is rejected
MAX_RATE = 100.0              # m/s or rad/s: a faster state is not a vehicle's


@dataclass
class Admission:
    """
    The verdict on one state.

    Attributes
    ----------
    verdict : str
        ``ok`` or the count it went to: ``rejected_future``, ``rejected_stale``,
        ``rejected_time``, ``rejected_names``, ``rejected_sizes``, ``rejected_nonfinite``,
        ``rejected_range``, ``rejected_jump``.
    x : ndarray or None
        The state (q_i, q_dot_i, z).
    q, qdot : ndarray or None
        The full coordinates and rates.
    restarted : bool
        It came after a silence: a new run begins with it.

    """

    verdict: str
    x: np.ndarray = None
    q: np.ndarray = None
    qdot: np.ndarray = None
    restarted: bool = False


class StateGate:
    """
    The controller's state rules (see the module docstring).

    Parameters
    ----------
    mech : Mechanism
        The model: its coordinates, limits and internal states.
    state_timeout : float
        s.
    extra : sequence of str, optional
        Further entry names a state may carry and the gate ignores (the known inputs a
        plant sends on its state: ``contract.INPUT_KEYS``).

    """

    def __init__(self, mech, state_timeout, extra=()):
        self.mech = mech
        self.state_timeout = float(state_timeout)
        self.names = list(mech.coordinates) + list(mech.state_labels)
        self.own = set(self.names)
        self.extra = set(extra)
        self.known_names, self.known_order = None, None     # the last names parsed
        self.dampers = set(mech.dampers)
        self.last_ns = None         # stamp of the last state acted on
        self.prev = None            # (ns, q, qdot) of the last well-formed state
        self.stale = False

    def mark_stale(self):
        """Mark the states stopped for ``state_timeout``: the next one starts a new run."""
        self.stale = True

    def release(self):
        """Forget the last well-formed state (its source was released)."""
        self.prev = None

    def reset(self):
        """Forget the run: the next valid state starts a new one (a node activated again)."""
        self.last_ns = self.prev = None
        self.stale = False

    def acted(self, ns):
        """Record that the controller acted on the state stamped ``ns``."""
        self.last_ns = ns
        self.stale = False

    def admit(self, ns, now_ns, names, position, velocity):
        """Return the :class:`Admission` of the state stamped ``ns`` (int, ns)."""
        if now_ns > 0 and ns > now_ns + FUTURE_NS:
            return Admission('rejected_future')
        if now_ns > 0 and ns < now_ns - self.state_timeout * 1e9:
            return Admission('rejected_stale')
        restarted = self.last_ns is not None and self.stale
        if restarted:
            self.last_ns = self.prev = None
            self.stale = False
        if self.last_ns is not None and ns <= self.last_ns:
            return Admission('rejected_time', restarted=restarted)
        res = self.parse(names, position, velocity)
        if isinstance(res, str):
            return Admission(res, restarted=restarted)
        x, q, qdot = res
        prev, self.prev = self.prev, (ns, q, qdot)
        if prev is not None and jump(prev[1], prev[2], q, qdot, (ns - prev[0]) / 1e9) is not None:
            # against the last well-formed state: a glitch costs the next state too, a new
            # trajectory (the plant started again) is followed from its second state
            return Admission('rejected_jump', restarted=restarted)
        return Admission('ok', x, q, qdot, restarted)

    def parse(self, names, position, velocity):
        """Return (x, q, qdot) from a JointState's entries, or the rejection's count."""
        mech = self.mech
        names = list(names)
        if names == self.known_names:       # the same names as the last state: same order
            order = self.known_order
        else:
            if (len(set(names)) != len(names) or not set(self.names) <= set(names)
                    or any(n not in self.own and n not in self.extra
                           and n.split('.', 1)[0] not in self.dampers for n in names)):
                return 'rejected_names'
            order = [names.index(c) for c in self.names]
            self.known_names, self.known_order = names, order
        k = len(names)
        if len(position) != k or len(velocity) != k:
            return 'rejected_sizes'
        pos = np.asarray(position, float)
        vel = np.asarray(velocity, float)
        if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(vel))):
            return 'rejected_nonfinite'
        n = mech.n
        q, qdot, z = pos[order[:n]], vel[order[:n]], pos[order[n:]]
        if (np.any(q < mech.q_lo) or np.any(q > mech.q_hi)
                or np.any(np.abs(qdot) > MAX_RATE)):
            return 'rejected_range'
        return mech.state_at(q[mech.ind], qdot[mech.ind], z), q, qdot


def joint_state_entries(mech, q, qdot, x):
    """
    Return (names, position, velocity) of the JointState that carries a state.

    The coordinates with their rates, then each internal state named ``<element>.<state>``
    in ``position`` with ``velocity`` 0: what :meth:`StateGate.parse` reads.
    """
    position = np.zeros(mech.n + len(mech.state_labels))
    velocity = np.zeros(position.size)
    write_joint_state(mech, q, qdot, x, position, velocity)
    return (list(mech.coordinates) + list(mech.state_labels), position.tolist(),
            velocity.tolist())


def write_joint_state(mech, q, qdot, x, position, velocity):
    """
    Write a state into a JointState's ``position`` and ``velocity`` in place.

    Both are arrays of the message's length (numpy views of its own ``array.array``
    fields: a publisher that reuses one message allocates nothing per state).  The layout is
    :func:`joint_state_entries`'s; entries after it (the inputs a state may carry) and
    ``velocity`` beyond the coordinates stay as they are (0).
    """
    n = mech.n
    z = x[2 * mech.ni:]
    position[:n] = q
    position[n:n + z.size] = z
    velocity[:n] = qdot
