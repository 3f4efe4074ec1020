# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""ISO 2631-1 weightings: the filter definition against the standard's tabulated values."""

import json
import subprocess
import sys

import numpy as np
from polode_ros.simulation import comfort
import pytest

# one-third-octave band centres and the weighting factors of ISO 2631-1:1997 Table 3
# (factor x 1000), the standard's own rounding to three digits
BANDS = [0.1, 0.125, 0.16, 0.2, 0.25, 0.315, 0.4, 0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5,
         3.15, 4.0, 5.0, 6.3, 8.0, 10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0]
TABLE = {
    'Wk': [31.2, 48.6, 79.0, 121, 182, 263, 352, 418, 459, 477, 482, 484, 494, 531, 631,
           804, 967, 1039, 1054, 1036, 988, 902, 768, 636, 513, 405, 314, 246, 186, 132],
    'We': [62.5, 97.5, 159, 245, 368, 536, 723, 862, 939, 941, 880, 772, 632, 512, 409, 323,
           253, 202, 160, 125, 100, 80.1, 62.5, 50.0, 39.9, 31.6, 24.7, 19.4, 14.8, 10.5],
}


@pytest.mark.parametrize('name', sorted(TABLE))
def test_weighting_matches_the_standards_table(name):
    # at the nominal band centres (the table's own frequencies): within 0.05 dB, the
    # table's three-digit rounding is 0.03 dB at worst
    mag = comfort.magnitude(name, BANDS)
    ratio_db = 20.0 * np.log10(mag / (np.array(TABLE[name]) / 1000.0))
    assert np.max(np.abs(ratio_db)) < 0.05, ratio_db


def test_reference_values_of_iso_8041():
    # the weighting factors at the reference frequency 100 rad/s (15.915 Hz)
    f_ref = 100.0 / (2.0 * np.pi)
    assert comfort.magnitude('Wd', [f_ref])[0] == pytest.approx(0.1261, rel=2e-3)
    assert comfort.magnitude('We', [f_ref])[0] == pytest.approx(0.06287, rel=2e-3)


@pytest.mark.parametrize('f', [0.5, 1.0, 4.0, 8.0, 20.0])
def test_discrete_filter_weights_a_sine_by_the_analog_magnitude(f):
    fs = 1000.0
    t = np.arange(0.0, 30.0, 1.0 / fs)
    sig = np.sin(2.0 * np.pi * f * t)
    rms = comfort.weighted_rms('Wk', sig, fs, settle=10.0)
    assert rms == pytest.approx(comfort.magnitude('Wk', [f])[0] / np.sqrt(2.0), rel=0.01)


def test_unknown_weighting_is_a_clear_error():
    with pytest.raises(ValueError, match='unknown weighting'):
        comfort.magnitude('Wz', [1.0])


def test_study_weighting_prints_the_curve():
    out = subprocess.run([sys.executable, '-m', 'polode_ros.study', 'weighting', 'We',
                          '--json'], capture_output=True, text=True, check=True)
    res = json.loads(out.stdout)
    f, mag = np.array(res['f']), np.array(res['magnitude'])
    assert f[0] == pytest.approx(0.1) and f[-1] == pytest.approx(100.0)
    assert np.allclose(mag, comfort.magnitude('We', f))
