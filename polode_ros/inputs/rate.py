# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The rate of events over a sliding window, so a diagnostics rate shows what happens now."""

from collections import deque


class WindowedRate:
    """
    Events per second over the last ``window_s`` seconds.

    Parameters
    ----------
    window_s : float
        Width of the window, s.
    max_events : int, optional
        Events kept at most (memory stays bounded at any rate).

    """

    def __init__(self, window_s=2.0, max_events=20000):
        self.window_s = float(window_s)
        self.times = deque(maxlen=max_events)
        self.last = None

    def add(self, t_s):
        """Record one event at ``t_s``."""
        self.times.append(t_s)
        self.last = t_s

    def rate(self, now_s):
        """Events per second in ``(now_s - window_s, now_s]``; 0 with fewer than two."""
        while self.times and self.times[0] <= now_s - self.window_s:
            self.times.popleft()
        if len(self.times) < 2:
            return 0.0
        span = self.times[-1] - self.times[0]
        return (len(self.times) - 1) / span if span > 0 else 0.0

    def longest_gap(self, now_s):
        """Longest interval between events in the window (or since the last one), s."""
        self.rate(now_s)
        if self.last is None:
            return 0.0
        gaps = [b - a for a, b in zip(self.times, list(self.times)[1:])]
        return max(gaps + [now_s - self.last])
