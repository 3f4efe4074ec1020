# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Road profiles: ISO 8608 random roads, one track per wheel, and deterministic events.

ISO 8608:2016 classifies a road by its displacement PSD::

    G_d(n) = G_d(n0) (n / n0)^-2,    n0 = 0.1 cycle/m

with G_d(n0) the class's geometric mean (:data:`CLASSES`: A 16e-6 m^3 ... H 262144e-6 m^3,
a factor 4 per class).  A profile is the harmonic superposition the standard describes
(its Annex on generation)::

    h(x) = sum_k sqrt(2 G_d(n_k) dn) cos(2 pi n_k x + phi_k)

over the spatial frequencies n_k = k dn (dn = 1 / length) in the band, with independent
uniform phases, evaluated by an inverse FFT.  Left and right tracks are independent by
default; with ``coherence`` the right track shares the left one's phases to the degree
gamma(n) = exp(-coherence n B) (B the track width), a decay in n B as measured by Bogsjö
(Vehicle System Dynamics 46, 2008), keeping the same PSD on both.
"""

import math

import numpy as np

N0 = 0.1                       # cycle/m, the standard's reference spatial frequency
# geometric mean of G_d(n0) per class, m^3 (ISO 8608 Table)
CLASSES = {c: 16e-6 * 4.0 ** k for k, c in enumerate('ABCDEFGH')}
BAND = (0.011, 2.83)           # cycle/m: the standard's range of spatial frequencies
MAX_SAMPLES = 10_000_000       # a profile's points at most: 100 km at 1 cm, 240 MB in all


def psd(road_class, n):
    """Return the standard's displacement PSD G_d(n) (m^3) of ``road_class`` at n (cycle/m)."""
    if road_class not in CLASSES:
        raise ValueError(f'unknown road class {road_class!r}: expected one of A-H')
    n = np.asarray(n, float)
    return CLASSES[road_class] * (n / N0) ** -2.0


def profile(road_class, length, dx, seed=0, coherence=None, track_width=1.5, band=BAND):
    """
    Return an ISO 8608 random profile: x (N,), left (N,), right (N,), metres.

    Parameters
    ----------
    road_class : str
        'A' ... 'H'.
    length, dx : float
        Length of the profile and its spacing, m (N = round(length / dx)).
    seed : int
        Seed of the phases (numpy's default generator): the same seed, the same road.
    coherence : float, optional
        Decay rate of the left/right coherence, gamma(n) = exp(-coherence n B); None:
        independent tracks.
    track_width : float
        B, m (only with ``coherence``).
    band : (float, float)
        Spatial frequencies kept, cycle/m (clipped to what length and dx resolve).

    """
    length, dx, width = float(length), float(dx), float(track_width)
    if not (math.isfinite(length) and math.isfinite(dx) and length > 0 and dx > 0
            and length / dx >= 4):
        raise ValueError(f'a road needs a finite length > 0 and dx > 0, at least 4 samples '
                         f'(length {length:g} m, dx {dx:g} m)')
    if length / dx > MAX_SAMPLES:
        raise ValueError(f'a road of {length:g} m at dx {dx:g} m has {length / dx:.3g} '
                         f'samples, more than {MAX_SAMPLES:.0e}: make it shorter or dx larger')
    if coherence is not None and not (math.isfinite(float(coherence)) and coherence >= 0):
        raise ValueError(f'the coherence decay rate must be finite and >= 0 (got {coherence})')
    if not (math.isfinite(width) and width > 0):
        raise ValueError(f'the track width must be finite and > 0, m (got {track_width})')
    count = int(round(length / dx))
    dn = 1.0 / (count * dx)
    n = np.arange(count // 2 + 1) * dn
    keep = (n >= band[0]) & (n <= band[1]) & (n > 0) & (n < 0.5 / dx)
    amp = np.zeros_like(n)
    amp[keep] = np.sqrt(2.0 * psd(road_class, n[keep]) * dn)
    rng = np.random.default_rng(seed)
    phase_l = rng.uniform(0.0, 2.0 * math.pi, n.size)
    phase_r = rng.uniform(0.0, 2.0 * math.pi, n.size)
    spec_l = amp * np.exp(1j * phase_l)
    spec_r = amp * np.exp(1j * phase_r)
    if coherence is not None:
        gamma = np.exp(-float(coherence) * n * width)
        spec_r = gamma * spec_l + np.sqrt(1.0 - gamma * gamma) * spec_r
    # irfft(X)[j] = (1/N)(X_0 + 2 Re sum X_k e^{2 pi i k j / N}): X_k = N A_k e^{i phi} / 2
    left = np.fft.irfft(spec_l * count / 2.0, count)
    right = np.fft.irfft(spec_r * count / 2.0, count)
    return np.arange(count) * dx, left, right


def bump(x, start, length, height):
    """Return a (1 - cos) bump of ``height`` m over ``length`` m from ``start`` (< 0: a hole)."""
    x = np.asarray(x, float)
    s = (x - start) / length
    inside = (s >= 0.0) & (s <= 1.0)
    return np.where(inside, 0.5 * height * (1.0 - np.cos(2.0 * math.pi * s)), 0.0)


def ramp(x, start, length, height):
    """Return a smooth ramp up by ``height`` m over ``length`` m from ``start``, then level."""
    x = np.asarray(x, float)
    s = np.clip((x - start) / length, 0.0, 1.0)
    return height * (s - np.sin(2.0 * math.pi * s) / (2.0 * math.pi))


def fade_in(x, length):
    """Return a smooth 0 -> 1 taper over the first ``length`` m (a road eased in)."""
    s = np.clip((np.asarray(x, float) - x[0]) / length, 0.0, 1.0)
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)


def measured_psd(h, dx, segment=None):
    """Welch estimate of a profile's one-sided PSD: (n cycle/m, G_d m^3)."""
    import scipy.signal
    nper = segment or min(h.size, 4096)
    return scipy.signal.welch(h, fs=1.0 / dx, nperseg=nper, detrend='linear')


def write_csv(path, x, left, right):
    """Write a profile as CSV with columns ``x,left,right`` (metres)."""
    data = np.column_stack([x, left, right])
    np.savetxt(path, data, delimiter=',', header='x,left,right', comments='', fmt='%.9g')


class RoadInput:
    """
    Road heights under a mechanism's tracks, driven at a constant speed: kernel inputs.

    The input vector of a mechanism with road tracks is (force magnitudes, the tracks'
    heights, their rates) (:attr:`Mechanism.n_inputs`); this fills the last two parts with
    h(v t) and v h'(v t), linear between the profile's samples, and zeros elsewhere, so it
    adds to a force excitation (:class:`~polode_ros.simulation.excitation.Combined`).
    Between the profile's samples the heights follow a cubic spline (scipy), so the height,
    its rate and the rate's rate agree and are continuous.

    Parameters
    ----------
    mech : Mechanism
        The mechanism (its ``forces`` and ``roads``).
    x : ndarray (N,)
        Positions along the road, m, increasing.
    tracks : dict
        Track name -> heights (N,), m; tracks the mechanism does not have are an error,
        tracks it has and the dict lacks stay flat.
    speed : float
        m/s.
    start : float
        Road position at t = 0, m.

    """

    def __init__(self, mech, x, tracks, speed, start=0.0):
        self.x = np.asarray(x, float)
        if self.x.size < 2 or np.any(np.diff(self.x) <= 0.0):
            raise ValueError('road positions must increase')
        if not speed > 0.0:
            raise ValueError('the speed must be positive')
        unknown = set(tracks) - set(mech.roads)
        if unknown:
            raise ValueError(f'{mech.name} has no road track {sorted(unknown)} '
                             f'(its tracks: {mech.roads})')
        self.n = mech.n_inputs
        self.nf = len(mech.forces)
        self.nw = len(mech.roads)
        self.speed = float(speed)
        self.start = float(start)
        from scipy.interpolate import CubicSpline
        self.splines = {k: CubicSpline(self.x, np.asarray(v, float), extrapolate=False)
                        for k, v in tracks.items()}
        self.index = {k: mech.roads.index(k) for k in tracks}

    def sample(self, times):
        """Return inputs and their rates at many times: two arrays (N, n_inputs)."""
        times = np.asarray(times, float)
        pos = self.start + self.speed * times
        out = np.zeros((times.size, self.n))
        rates = np.zeros((times.size, self.n))
        v = self.speed
        # beyond the profile's ends the road stays at its end heights, level
        pos = np.clip(pos, self.x[0], self.x[-1])
        inside = (self.start + self.speed * times >= self.x[0]) & (
            self.start + self.speed * times <= self.x[-1])
        for name, k in self.index.items():
            spline = self.splines[name]
            dh = np.where(inside, v * spline(pos, 1), 0.0)
            out[:, self.nf + k] = spline(pos)
            out[:, self.nf + self.nw + k] = dh
            rates[:, self.nf + k] = dh
            rates[:, self.nf + self.nw + k] = np.where(inside, v * v * spline(pos, 2), 0.0)
        return out, rates

    def __call__(self, t):
        """Return the inputs at time ``t`` (n_inputs,)."""
        return self.sample(np.array([t]))[0][0]

    def rate(self, t):
        """Time derivative of :meth:`__call__`."""
        return self.sample(np.array([t]))[1][0]
