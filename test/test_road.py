# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""ISO 8608 road profiles: the generated PSD against the standard's line, events, the CLI."""

import subprocess
import sys

import numpy as np
from polode_ros.simulation import road
import pytest
import scipy.signal


@pytest.mark.parametrize('road_class,seed', [('B', 1), ('C', 2), ('D', 3)])
def test_generated_psd_follows_the_standards_line(road_class, seed):
    dx = 0.05
    _, left, right = road.profile(road_class, 4000.0, dx, seed=seed)
    for track in (left, right):
        n, g = road.measured_psd(track, dx)
        band = (n >= 0.05) & (n <= 2.0)
        ratio = g[band] / road.psd(road_class, n[band])
        # Welch averages ~30 segments: the mean ratio within 10 %, the slope -2 within 0.1
        assert np.mean(ratio) == pytest.approx(1.0, abs=0.1)
        slope = np.polyfit(np.log(n[band]), np.log(g[band]), 1)[0]
        assert slope == pytest.approx(-2.0, abs=0.1)


def test_class_values_are_the_standards_geometric_means():
    assert road.CLASSES['A'] == pytest.approx(16e-6)
    assert road.CLASSES['C'] == pytest.approx(256e-6)
    assert road.CLASSES['H'] == pytest.approx(262144e-6)
    assert road.psd('C', [road.N0])[0] == pytest.approx(256e-6)
    with pytest.raises(ValueError, match='road class'):
        road.psd('Z', [0.1])


def test_variance_is_the_integral_of_the_psd_over_the_band():
    length, dx = 1000.0, 0.1
    _, left, _ = road.profile('C', length, dx, seed=5)
    n = np.arange(1, int(length / dx) // 2) / length
    kept = n[(n >= road.BAND[0]) & (n <= road.BAND[1])]
    assert np.mean(left ** 2) == pytest.approx(np.sum(road.psd('C', kept)) / length, rel=1e-9)


def test_seed_makes_the_road():
    a = road.profile('C', 200.0, 0.1, seed=7)[1]
    assert np.array_equal(a, road.profile('C', 200.0, 0.1, seed=7)[1])
    assert not np.allclose(a, road.profile('C', 200.0, 0.1, seed=8)[1])


def test_tracks_are_independent_by_default_and_coherent_on_request():
    dx = 0.05
    _, left, right = road.profile('C', 4000.0, dx, seed=4)
    f, coh = scipy.signal.coherence(left, right, fs=1.0 / dx, nperseg=2048)
    band = (f > 0.05) & (f < 2.0)
    assert np.mean(coh[band]) < 0.1
    _, left, right = road.profile('C', 4000.0, dx, seed=4, coherence=1.0, track_width=1.5)
    f, coh = scipy.signal.coherence(left, right, fs=1.0 / dx, nperseg=2048)
    for nk in (0.05, 0.3):
        k = np.argmin(abs(f - nk))
        assert coh[k - 2:k + 3].mean() == pytest.approx(np.exp(-1.5 * nk) ** 2, abs=0.15)
    n, g = road.measured_psd(right, dx)
    sel = (n >= 0.05) & (n <= 2.0)
    assert np.mean(g[sel] / road.psd('C', n[sel])) == pytest.approx(1.0, abs=0.1)


def test_bump_pothole_and_ramp():
    x = np.linspace(0.0, 10.0, 10001)
    b = road.bump(x, 2.0, 0.5, 0.05)
    assert b.max() == pytest.approx(0.05) and x[np.argmax(b)] == pytest.approx(2.25)
    assert np.all(b[(x < 2.0) | (x > 2.5)] == 0.0) and np.all(b >= 0.0)
    hole = road.bump(x, 2.0, 0.5, -0.04)
    assert hole.min() == pytest.approx(-0.04)
    r = road.ramp(x, 1.0, 2.0, 0.1)
    assert r[x <= 1.0].max() == 0.0 and np.all(r[x >= 3.0] == pytest.approx(0.1))
    assert np.all(np.diff(r) >= 0.0) and np.max(np.abs(np.diff(r, 2))) < 1e-6


def test_study_road_writes_the_csv(tmp_path):
    out = tmp_path / 'road.csv'
    subprocess.run([sys.executable, '-m', 'polode_ros.study', 'road', '--class', 'C',
                    '--length', '100', '--dx', '0.1', '--seed', '3', '--out', str(out)],
                   check=True, capture_output=True)
    with open(out, encoding='utf-8') as stream:
        assert stream.readline().strip() == 'x,left,right'
    data = np.loadtxt(out, delimiter=',', skiprows=1)
    x, left, _ = road.profile('C', 100.0, 0.1, seed=3)
    assert data.shape == (1000, 3) and np.allclose(data[:, 1], left, atol=1e-9)
    bad = subprocess.run([sys.executable, '-m', 'polode_ros.study', 'road', '--class', 'C',
                          '--length', '-1', '--dx', '0.1', '--out', str(out)],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and bad.stderr.strip().startswith('study: error:')
    assert 'Traceback' not in bad.stderr
