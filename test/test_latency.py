# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The latency histogram: percentiles to one bin of numpy's, in fixed memory."""

import numpy as np
from polode_ros.inputs.latency import LatencyHistogram


def test_percentiles_agree_with_numpy_to_one_bin():
    g = np.random.default_rng(3)
    lat = g.lognormal(np.log(4e5), 0.6, 20000)          # ns, about 0.4 ms
    h = LatencyHistogram(bin_ns=5000)
    size = h.bins.nbytes
    for v in lat:
        h.add(v)
    assert h.bins.nbytes == size and h.count == lat.size
    for q in (50, 99, 99.9):
        exact = np.percentile(lat, q, method='inverted_cdf') / 1e6
        assert abs(h.percentile(q) - exact) <= 5000 / 1e6 + 1e-12
    assert abs(h.fraction_within(1e6) - np.mean(lat < 1e6)) < 2e-3


def test_overflow_empty_and_summary():
    h = LatencyHistogram(bin_ns=1000, max_ns=10_000)
    assert np.isnan(h.percentile(50)) and np.isnan(h.fraction_within(1))
    for v in (500, 1500, 2500, 5e7):
        h.add(v)
    assert h.over == 1 and h.percentile(100) == 50.0       # the overflow: its largest value
    s = h.summary()
    assert s['latency_count'] == 4 and s['latency_ms_median'] == 0.002
    h.add(-3)
    assert h.bins[0] == 2
