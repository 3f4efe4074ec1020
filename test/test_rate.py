# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The windowed rate of an input."""

from polode_ros.inputs.rate import WindowedRate


def test_the_rate_is_that_of_the_window_not_of_the_run():
    r = WindowedRate(window_s=2.0)
    for k in range(2000):                     # 200 Hz for 10 s
        r.add(k * 0.005)
    assert abs(r.rate(10.0) - 200.0) < 1.0
    for k in range(100):                      # then 50 Hz for 2 s
        r.add(10.0 + k * 0.02)
    assert abs(r.rate(12.0) - 50.0) < 2.0
    assert abs(r.longest_gap(12.0) - 0.02) < 1e-9
    assert r.rate(20.0) == 0.0 and abs(r.longest_gap(20.0) - 8.02) < 1e-9
