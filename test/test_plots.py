# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Figures are written as files, with robust limits around outliers."""

import numpy as np
from polode_ros.studies import plots


def test_time_plot_writes_a_png(tmp_path):
    path = tmp_path / plots.ensure_dir(str(tmp_path / 'sub')) / 'roll.png'
    t = np.linspace(0.0, 1.0, 50)
    plots.time_plot(str(path), t, {'phi': np.sin(t)}, 'rad', 'roll')
    assert path.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_robust_limits_ignore_a_far_outlier():
    g = np.random.default_rng(0)
    points = np.vstack([g.normal(size=(200, 2)) * 0.1, [[1e6, 1e6]]])
    (x_lo, x_hi), (y_lo, y_hi) = plots.robust_limits(points, np.zeros(2))
    assert x_lo < 0.0 < x_hi < 10.0 and y_lo < 0.0 < y_hi < 10.0
