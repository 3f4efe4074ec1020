# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Round-trip latencies of a whole run in fixed memory: a histogram of fixed-width bins.

A loop at 1 kHz makes 3.6 million round trips an hour; keeping them to take percentiles
would grow without end, and sorting a window of them on the loop's thread costs a period.
Adding one is an index and an increment (no allocation); a percentile is a cumulative sum
over the bins, exact to one bin width (5 us by default), from the first round trip on.
"""

import numpy as np


class LatencyHistogram:
    """
    Latencies in bins of ``bin_ns`` up to ``max_ns`` (beyond: the last bin, counted).

    Parameters
    ----------
    bin_ns : int
        Bin width, ns.
    max_ns : int
        Upper end of the last regular bin, ns; longer latencies are counted in ``over``.

    """

    def __init__(self, bin_ns=5000, max_ns=200_000_000):
        self.bin_ns = int(bin_ns)
        self.bins = np.zeros(int(max_ns) // self.bin_ns + 1, np.int64)
        self.count = 0
        self.over = 0
        self.max_ns = 0

    def add(self, ns):
        """Count one latency of ``ns`` nanoseconds (negative ones as 0)."""
        k = max(int(ns), 0) // self.bin_ns
        last = self.bins.size - 1
        if k >= last:
            k = last
            self.over += 1
        self.bins[k] += 1
        self.count += 1
        if ns > self.max_ns:
            self.max_ns = int(ns)

    def percentile(self, q):
        """Return a percentile ``q`` (0-100) in ms: the upper edge of its bin (NaN: none)."""
        if not self.count:
            return float('nan')
        rank = max(int(np.ceil(q / 100.0 * self.count)), 1)
        k = int(np.searchsorted(np.cumsum(self.bins), rank))
        if k == self.bins.size - 1:
            return self.max_ns / 1e6
        return (k + 1) * self.bin_ns / 1e6

    def fraction_within(self, ns):
        """Fraction of the latencies at or below ``ns`` (to one bin), NaN when empty."""
        if not self.count:
            return float('nan')
        k = min(int(ns) // self.bin_ns, self.bins.size - 1)
        return float(self.bins[:k].sum()) / self.count

    def summary(self):
        """Median, p99, p99.9 and max (ms) and the count, for diagnostics and benches."""
        return {'latency_ms_median': self.percentile(50), 'latency_ms_p99': self.percentile(99),
                'latency_ms_p999': self.percentile(99.9), 'latency_ms_max': self.max_ns / 1e6,
                'latency_count': self.count}
