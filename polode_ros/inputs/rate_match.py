# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The damper rates a command is driven with: those of the state it answers, matched by stamp.

A damping command carries the stamp of the state it answers (its label).  An MR driver
needs the damper elongation rates of that state to find the coil current: it keeps the
rates of the last ``kept`` states by stamp.  A command stamped ahead of every state kept
waits for its state (it comes on another topic, maybe later); a newer command drops the
waiting one (``commands_superseded``); the next state releases it, matched or not (not:
``commands_ahead``, driven with the newest rates).  An unstamped command, or one whose
state is gone, takes the newest rates (``matched_stamp`` counts those that found theirs).
"""

from collections import OrderedDict

import numpy as np


class RateMatch:
    """
    Rates of recent states by stamp, and the one command waiting for its state.

    Parameters
    ----------
    n : int
        Number of dampers.
    kept : int
        States kept.
    wait : bool
        Whether a command ahead of the states waits for its own (rates from the state
        topic); with rates on their own topic, the newest is taken at once.

    """

    def __init__(self, n, kept=64, wait=True):
        self.n, self.kept, self.wait = n, kept, wait
        self.rates = OrderedDict()          # stamp (ns, or None) -> elongation rates
        self.pending = None                 # (stamp, command) whose state has not come yet
        self.counts = {'matched_stamp': 0, 'no_rates': 0, 'commands_superseded': 0,
                       'commands_ahead': 0}

    def keep(self, stamp, rates):
        """Keep a state's rates; return the waiting ``(stamp, command)`` it releases, or None."""
        self.rates[stamp] = np.asarray(rates, float)
        self.rates.move_to_end(stamp)
        while len(self.rates) > self.kept:
            self.rates.popitem(last=False)
        pending, self.pending = self.pending, None
        return pending

    def offer(self, stamp, command, released=False):
        """
        Return the rates to drive ``command`` (stamped ``stamp``) with, or None: it waits.

        ``released``: the command waited, and :meth:`keep` handed it back.  No rates yet
        gives NaN rates (the driver's fail-safe current), counted ``no_rates``.
        """
        if self.pending is not None and not released:
            self.pending = None             # a newer command: the waiting one is dropped
            self.counts['commands_superseded'] += 1
        if stamp is not None and stamp in self.rates:
            self.counts['matched_stamp'] += 1
            return self.rates[stamp]
        newest = next(reversed(self.rates), None) if self.rates else None
        if released:
            self.counts['commands_ahead'] += 1      # the next state was not its own
        elif stamp is not None and self.wait and (newest is None or stamp > newest):
            self.pending = (stamp, command)
            return None
        if self.rates:
            return next(reversed(self.rates.values()))
        self.counts['no_rates'] += 1
        return np.full(self.n, np.nan)
