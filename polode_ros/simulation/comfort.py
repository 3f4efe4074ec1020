# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
ISO 2631-1 whole-body vibration frequency weightings and weighted RMS values.

Each weighting is built from the standard's filter definition (ISO 2631-1:1997, Annex A;
the same parameters in ISO 8041): a band limitation (second-order Butterworth high pass at
f1 and low pass at f2), an acceleration-velocity transition (f3, f4, Q4) and an upward
step (f5, Q5, f6, Q6)::

    H_h(s) = s^2 / (s^2 + w1 s / Q1 + w1^2)                 Q1 = Q2 = 1 / sqrt(2)
    H_l(s) = w2^2 / (s^2 + w2 s / Q2 + w2^2)
    H_t(s) = (1 + s / w3) / (1 + s / (Q4 w4) + s^2 / w4^2)
    H_s(s) = (s^2 + s w5 / Q5 + w5^2) / (s^2 + s w6 / Q6 + w6^2)

``W_k`` weights vertical acceleration at the seat (m/s^2), ``W_e`` rotational acceleration
(rad/s^2), ``W_d`` horizontal acceleration.  A signal is weighted by the bilinear
(Tustin) discretization of the product, applied with scipy's ``sosfilt``.
"""

import math

import numpy as np
import scipy.signal

Q_BUTTERWORTH = 1.0 / math.sqrt(2.0)

# f1, f2, f3, f4, Q4, f5, Q5, f6, Q6 (Hz; inf: that stage absent), ISO 2631-1 Table A.2
PARAMETERS = {
    'Wk': (0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),
    'Wd': (0.4, 100.0, 2.0, 2.0, 0.63, math.inf, 1.0, math.inf, 1.0),
    'We': (0.4, 100.0, 1.0, 1.0, 0.63, math.inf, 1.0, math.inf, 1.0),
}


def _check(name):
    if name not in PARAMETERS:
        raise ValueError(f'unknown weighting {name!r}: expected one of {sorted(PARAMETERS)}')
    return PARAMETERS[name]


def analog(name):
    """
    Return the weighting ``name`` as an analog transfer function (numerator, denominator).

    Coefficients of s in descending powers, for ``scipy.signal.freqs``.
    """
    f1, f2, f3, f4, q4, f5, q5, f6, q6 = _check(name)
    w1, w2, w3, w4 = (2.0 * math.pi * f for f in (f1, f2, f3, f4))
    num = np.polymul([1.0, 0.0, 0.0], [w2 * w2])
    den = np.polymul([1.0, w1 / Q_BUTTERWORTH, w1 * w1], [1.0, w2 / Q_BUTTERWORTH, w2 * w2])
    # transition: (1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2)
    num = np.polymul(num, [1.0 / w3, 1.0])
    den = np.polymul(den, [1.0 / (w4 * w4), 1.0 / (q4 * w4), 1.0])
    if math.isfinite(f5):
        w5, w6 = 2.0 * math.pi * f5, 2.0 * math.pi * f6
        num = np.polymul(num, [1.0, w5 / q5, w5 * w5])
        den = np.polymul(den, [1.0, w6 / q6, w6 * w6])
    return num, den


def magnitude(name, f):
    """Return |W(j 2 pi f)| of the weighting ``name`` at frequencies ``f`` (Hz)."""
    num, den = analog(name)
    _, h = scipy.signal.freqs(num, den, worN=2.0 * math.pi * np.asarray(f, float))
    return np.abs(h)


def digital(name, fs):
    """Return the weighting ``name`` discretized at ``fs`` Hz (bilinear), as sos sections."""
    num, den = analog(name)
    z, p, k = scipy.signal.tf2zpk(num, den)
    zd, pd, kd = scipy.signal.bilinear_zpk(z, p, k, fs)
    return scipy.signal.zpk2sos(zd, pd, kd)


def weighted(name, signal, fs):
    """Return ``signal`` (sampled at ``fs`` Hz) weighted by ``name``, from rest."""
    return scipy.signal.sosfilt(digital(name, fs), np.asarray(signal, float))


def weighted_rms(name, signal, fs, settle=0.0):
    """
    Frequency-weighted RMS of ``signal`` (ISO 2631-1 eq. 1), after ``settle`` seconds.

    ``settle`` drops the start of the weighted signal, where the filter is still settling
    from rest (its slowest pole is the 0.4 Hz high pass: about 2 s).
    """
    aw = weighted(name, signal, fs)[int(round(settle * fs)):]
    return float(np.sqrt(np.mean(aw * aw))) if aw.size else float('nan')
