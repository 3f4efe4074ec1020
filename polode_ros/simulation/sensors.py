# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
What a car can measure: an IMU on the body, strut travel sensors, wheel accelerometers.

Two layers.  :class:`MeasurementModel` is h(x, u, F): what each channel reads at a state
exactly, from the same model file and engine as the plant and the controller.  The IMU at a
point P of a body reads the specific force in the body's axes and the body's angular rate::

    f_P = R(theta)^T (a_P + a_frame - g),     omega = theta_dot

with a_P = d/dt v_P the point's acceleration in the road frame (the frame's own
acceleration a_frame of a steering manoeuvre added: an accelerometer feels the inertial
acceleration) and g the model's gravity: at rest it reads +9.81 m/s^2 up.  a_P comes from
the full accelerations the engine's links give (every coordinate, dependent ones
included), compiled in :mod:`.sensor_kernel` with the measurement's Jacobian.  A strut
travel sensor reads the damper's length, a wheel accelerometer the specific force at its
point (in the wheel's axes).

:class:`SensorSuite` samples those channels on each sensor's own grid (its ``rate``) and
adds what a real sensor adds: white noise of a density (sigma = density sqrt(rate), the
discrete form of a continuous density, as IMU noise models such as Kalibr's take it), a
bias (a constant, a seeded draw and a random walk of a density per sqrt(s)), quantization,
saturation (clipped and flagged), dropouts (a seeded share of samples never delivered),
latency (a sample stamped at its time is delivered ``latency`` later) and a failure: from
``fails_at`` on (s after the first sample) a sensor still reports on its grid, but with no
data (a reading whose ``values`` is None), as a sensor that flags its own fault does.
Every sensor draws from its own seeded stream (a sensor added leaves the others' noise as
it was).  With every noise term at 0 a reading is h(x) exactly.

The defaults and their sources are in ``config/sensors.yaml``.
"""

from dataclasses import dataclass
import math

import numpy as np

from polode_ros.errors import ConfigError, ConstraintError
from polode_ros.mechanics import kernel
from polode_ros.simulation import sensor_kernel as SK

KINDS = ('imu', 'strut_travel', 'accelerometer')
CHANNEL_KEYS = ('noise_density', 'bias', 'bias_sigma', 'bias_walk', 'quantum', 'limit')
SENSOR_KEYS = ('kind', 'point', 'rate', 'latency', 'dropout', 'fails_at', 'accelerometer',
               'gyroscope', 'travel', 'dampers')
JACOBIAN_STEP = 1e-6         # the measurement Jacobian's central differences (relative)
# the links closed to 1e-14 m (the engine closes them to 1e-12 m): two evaluations of one
# state from different Newton starts then agree to rounding, not to 1e-12
MEASURE_TOL = 1e-14


@dataclass(frozen=True)
class Channel:
    """
    The noise model of one channel.

    Attributes
    ----------
    name : str
        ``<sensor>.<axis>``, e.g. ``imu.ax``, ``strut_travel.u_L``.
    noise_density : float
        White noise density [unit/sqrt(Hz)].
    bias : float
        Constant bias [unit].
    bias_sigma : float
        Standard deviation of a constant bias drawn once per run [unit].
    bias_walk : float
        Random-walk density of the bias [unit/sqrt(s)].
    quantum : float
        Resolution (one LSB) [unit]; 0: none.
    limit : float
        Saturation: the reading is clipped to +-limit [unit]; inf: none.

    """

    name: str
    noise_density: float = 0.0
    bias: float = 0.0
    bias_sigma: float = 0.0
    bias_walk: float = 0.0
    quantum: float = 0.0
    limit: float = math.inf

    def variance(self, rate):
        """Variance of one sample's noise at ``rate`` Hz: white noise and quantization."""
        return self.noise_density ** 2 * rate + self.quantum ** 2 / 12.0


@dataclass(frozen=True)
class Sensor:
    """
    One sensor: what it measures, where, and how often.

    Attributes
    ----------
    name : str
        ``imu``, ``strut_travel`` or an accelerometer's name.
    kind : {'imu', 'strut_travel', 'accelerometer'}
    point : str
        The model's point it sits at (imu, accelerometer).
    dampers : tuple of str
        The dampers whose lengths it reads (strut_travel).
    rate, latency, dropout : float
        Samples per second; delay of delivery [s]; share of samples lost.
    channels : tuple of Channel
        imu: ax, ay (specific force in the body's axes, m/s^2), wz (rad/s);
        accelerometer: ax, ay; strut_travel: one per damper (m).
    fails_at : float
        Time after the first sample [s] from which its readings carry no data (inf: never;
        a fault to inject, for the fail-safe's tests).

    """

    name: str
    kind: str
    point: str
    dampers: tuple
    rate: float
    latency: float
    dropout: float
    channels: tuple
    fails_at: float = math.inf

    @property
    def period_ns(self):
        """Return the sample period in integer nanoseconds."""
        return int(round(1e9 / self.rate))


@dataclass
class Reading:
    """
    A sample: its sensor, stamp (its own sample time), delivery time, values, flags.

    A failed sensor's reading has ``values`` and ``saturated`` None: it came, with no data.
    """

    sensor: str
    stamp_ns: int
    due_ns: int
    values: np.ndarray
    saturated: np.ndarray


def _number(value, key, source, low=0.0, high=math.inf, open_low=False):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ConfigError(source, key, f'expected a number, got {value!r}') from None
    if not math.isfinite(v) and not (v == math.inf and high == math.inf):
        raise ConfigError(source, key, f'expected a finite number, got {value!r}')
    if v < low or v > high or (open_low and v == low):
        raise ConfigError(source, key, f'{v:g} is outside {"(" if open_low else "["}'
                                       f'{low:g}, {high:g}]')
    return v


def _mapping(data, allowed, key, source, what):
    """Check that ``data`` is a mapping of ``allowed`` keys only."""
    if not isinstance(data, dict):
        raise ConfigError(source, key, f'expected a mapping of {what}')
    unknown = sorted(set(data) - set(allowed))
    if unknown:
        raise ConfigError(source, f'{key}.{unknown[0]}',
                          f'unknown key (expected {", ".join(allowed)})')


def _channels(data, axes, key, source):
    """Parse a channel block (one noise model for each of ``axes``) of a sensor."""
    _mapping(data, CHANNEL_KEYS, key, source, 'the noise terms')
    terms = {}
    for term in CHANNEL_KEYS:
        if term not in data:
            continue
        low = -math.inf if term == 'bias' else 0.0
        terms[term] = _number(data[term], f'{key}.{term}', source, low=low,
                              open_low=term == 'limit')
    return [Channel(name=axis, **terms) for axis in axes]


def parse_sensors(mech, data, source='<sensors>'):
    """
    Parse a sensors mapping (``config/sensors.yaml``) against a mechanism.

    Returns
    -------
    list of Sensor

    Raises
    ------
    ConfigError
        On an unknown key or kind, a point or damper the model lacks, a rate that is not
        positive, a share of dropouts outside [0, 1), a negative ``fails_at``.

    """
    if not isinstance(data, dict) or not isinstance(data.get('sensors'), dict):
        raise ConfigError(source, 'sensors', 'expected a mapping of sensor names')
    sensors = []
    for name, spec in data['sensors'].items():
        key = f'sensors.{name}'
        _mapping(spec, SENSOR_KEYS, key, source, 'its terms')
        kind = spec.get('kind', name)
        if kind not in KINDS:
            raise ConfigError(source, f'{key}.kind', f'{kind!r}: expected one of '
                              + ', '.join(KINDS))
        rate = _number(spec.get('rate', 200.0), f'{key}.rate', source, open_low=True)
        latency = _number(spec.get('latency', 0.0), f'{key}.latency', source)
        dropout = _number(spec.get('dropout', 0.0), f'{key}.dropout', source, high=0.999)
        fails_at = _number(spec.get('fails_at', math.inf), f'{key}.fails_at', source)
        point, dampers = '', ()
        if kind == 'strut_travel':
            dampers = tuple(spec.get('dampers') or mech.dampers)
            missing = [d for d in dampers if d not in mech.dampers]
            if missing:
                raise ConfigError(source, f'{key}.dampers', f'{missing[0]!r} is not a damper '
                                  f'of {mech.name} (it has {", ".join(mech.dampers)})')
            channels = [c for d in dampers for c in _channels(
                spec.get('travel', {}), [f'{name}.{d}'], f'{key}.travel', source)]
        else:
            point = spec.get('point', 'G' if 'G' in mech.point_index else '')
            if point not in mech.point_index or point.startswith('__'):
                raise ConfigError(source, f'{key}.point', f'{point!r} is not a point of '
                                  f'{mech.name}')
            if mech.p_th[mech.point_index[point]] == mech.n:
                raise ConfigError(source, f'{key}.point', f'{point!r} is on the ground: '
                                  'an inertial sensor sits on a body')
            channels = _channels(spec.get('accelerometer', {}),
                                 [f'{name}.ax', f'{name}.ay'], f'{key}.accelerometer', source)
            if kind == 'imu':
                channels += _channels(spec.get('gyroscope', {}), [f'{name}.wz'],
                                      f'{key}.gyroscope', source)
        sensors.append(Sensor(name=str(name), kind=kind, point=point, dampers=dampers,
                              rate=rate, latency=latency, dropout=dropout,
                              channels=tuple(channels), fails_at=fails_at))
    return sensors


def read_sensors(name='sensors', _seen=()):
    """
    Read a sensors file (a name in the config folders or a path) and its ``base`` files.

    A file with ``base: <name>`` takes the base's sensors and adds or replaces its own.
    Returns (path, mapping).
    """
    from polode_ros.models import read_config
    path, data = read_config(name, required=('sensors',))
    base = data.get('base')
    if base is None:
        return path, data
    if base in _seen:
        raise ConfigError(path, 'base', f'{base!r} includes itself')
    _, below = read_sensors(base, _seen + (base,))
    merged = dict(below['sensors'])
    merged.update(data['sensors'] or {})
    return path, {'sensors': merged}


def load_sensors(mech, name='sensors'):
    """Read and parse a sensors file against ``mech``; returns a list of :class:`Sensor`."""
    path, data = read_sensors(name)
    return parse_sensors(mech, data, path)


class MeasurementModel:
    """
    h(x, u, F): every sensor's channels at a state, exactly (no noise).

    The laws are compiled (:mod:`.sensor_kernel`); this class holds each sensor's
    description for them and the Newton start of the dependent coordinates (``dyn``'s
    ``qd_last``, the links closed to :data:`MEASURE_TOL`).

    Parameters
    ----------
    mech : Mechanism
    sensors : list of Sensor

    """

    def __init__(self, mech, sensors):
        self.mech = mech
        self.sensors = list(sensors)
        self.dyn = mech.dynamics()
        self.dyn.tol = MEASURE_TOL
        self.gravity = np.asarray(mech.spec.gravity, float)
        frame = [k for k, f in enumerate(mech.spec.forces) if f.frame]
        self.frame_index = np.array(frame, dtype=np.int64)
        self.frame_dirs = np.ascontiguousarray(mech.force_dirs[self.frame_index], float)
        self.specs = {s.name: self._spec(s) for s in self.sensors}

    def _spec(self, sensor):
        """Return the kernel's (kind, point, elements) of ``sensor``."""
        mech = self.mech
        kind = {'imu': SK.IMU, 'accelerometer': SK.ACCELEROMETER,
                'strut_travel': SK.STRUT_TRAVEL}[sensor.kind]
        point = mech.point_index[sensor.point] if sensor.kind != 'strut_travel' else 0
        elems = [mech.elements.index(d) for d in sensor.dampers]
        return np.int64(kind), np.int64(point), np.array(elems, dtype=np.int64)

    def kinematics(self, x, u, force):
        """
        Full coordinates, rates and x_dot at a state, and the engine's dependent coordinates.

        Returns
        -------
        q, qdot : ndarray (n,)
        xdot : ndarray (nx,)
            f(x, u, F) of (A.1).

        """
        ev = self.dyn.evaluate(x, force)
        return ev.q[0], ev.qdot[0], ev.f(np.asarray(u, float))[0]

    def read(self, sensor, x, u, force):
        """
        Return ``sensor``'s channels at the state ``x`` with damping ``u``, input ``force``.

        Raises
        ------
        ConstraintError
            If the rigid links cannot be closed at ``x``.

        """
        kind, point, elems = self.specs[sensor.name]
        out, q, ok = SK.read_one(self.mech.model, kernel.as_row(x), kernel.as_row(u),
                                 kernel.as_row(force), self.dyn.qd_last, kernel.ITERATE,
                                 MEASURE_TOL, kind, point, elems, self.frame_index,
                                 self.frame_dirs, self.gravity)
        if not ok:
            raise ConstraintError('the rigid links cannot be closed at this state')
        self.dyn.qd_last = q[self.mech.dep]
        return out

    def jacobian(self, sensor, x, u, force, inputs=()):
        """
        Return d channels / d(x, force[inputs]) (channels, nx + len(inputs)), differences.

        Taken at the dependent coordinates of the last :meth:`read` (call it at ``x``
        first).
        """
        kind, point, elems = self.specs[sensor.name]
        return SK.read_jacobian(self.mech.model, kernel.as_row(x), kernel.as_row(u),
                                kernel.as_row(force), kernel.as_row(self.dyn.qd_last),
                                JACOBIAN_STEP, MEASURE_TOL, kind, point, elems,
                                self.frame_index, self.frame_dirs, self.gravity,
                                np.asarray(inputs, dtype=np.int64))

    def acceleration_parts(self, sensor, x, u, force):
        """
        Return (H_x, G) of an IMU or accelerometer: H = H_x + G d q_ddot_i/dx, or None.

        None for a strut travel sensor (a length: :meth:`jacobian` is already cheap).  See
        :func:`.sensor_kernel.accelerometer_jacobian`; taken at the dependent coordinates of
        the last :meth:`read` (call it at ``x`` first).
        """
        kind, point, _ = self.specs[sensor.name]
        if kind == SK.STRUT_TRAVEL:
            return None
        return SK.accelerometer_jacobian(self.mech.model, kernel.as_row(x), kernel.as_row(u),
                                         kernel.as_row(force), kernel.as_row(self.dyn.qd_last),
                                         JACOBIAN_STEP, MEASURE_TOL, kind, point,
                                         self.frame_index, self.frame_dirs, self.gravity)

    def exact(self, x, u, force):
        """
        Return each sensor's channels at the state ``x`` with damping ``u``, input ``force``.

        Returns
        -------
        dict
            Sensor name -> ndarray of its channels (see :class:`Sensor`).

        """
        return {s.name: self.read(s, x, u, force) for s in self.sensors}

    def exact_one(self, x, u, force, sensor):
        """Return one :class:`Sensor`'s channels at ``x`` (as :meth:`exact`)."""
        return self.read(sensor, x, u, force)


class SensorSuite:
    """
    The sensors as the plant samples them: each on its grid, with its noise, in time.

    Parameters
    ----------
    mech : Mechanism
    sensors : list of Sensor
    seed : int
        Seed of every noise term (each sensor its own stream, spawned from it).
    t0_ns : int
        Time of the first sample of every sensor.

    """

    def __init__(self, mech, sensors, seed=0, t0_ns=0):
        self.model = MeasurementModel(mech, sensors)
        self.sensors = self.model.sensors
        self.t0_ns = int(t0_ns)
        streams = np.random.SeedSequence(seed).spawn(len(self.sensors))
        self.rngs = [np.random.default_rng(s) for s in streams]
        self.bias = []
        for sensor, rng in zip(self.sensors, self.rngs):
            self.bias.append(np.array([c.bias + c.bias_sigma * rng.standard_normal()
                                       for c in sensor.channels]))
        self.bias0 = [b.copy() for b in self.bias]     # the constants drawn, before any walk
        # each sensor's noise law as arrays, once (built at every sample they were half of
        # the plant node's sampling cost)
        self.laws = []
        for sensor in self.sensors:
            ch = sensor.channels
            quantum = np.array([c.quantum for c in ch])
            self.laws.append((np.array([c.noise_density for c in ch]) * math.sqrt(sensor.rate),
                              np.array([c.bias_walk for c in ch])
                              * math.sqrt(sensor.period_ns / 1e9),
                              quantum, quantum > 0, np.where(quantum > 0, quantum, 1.0),
                              np.array([c.limit for c in ch]),
                              int(round(sensor.latency * 1e9))))
        self.pending = []
        self.sampled = {s.name: 0 for s in self.sensors}
        self.dropped = {s.name: 0 for s in self.sensors}

    def due(self, t_ns):
        """Return the indices of the sensors that sample at ``t_ns`` (their grids from t0)."""
        return [k for k, s in enumerate(self.sensors)
                if (int(t_ns) - self.t0_ns) % s.period_ns == 0]

    def sample(self, t_ns, x, u, force):
        """
        Take the samples due at ``t_ns`` from the true state; queue them for delivery.

        Returns the readings taken (dropouts excluded), each also queued until its
        ``due_ns`` (its stamp plus the sensor's latency).  A failed sensor's reading has no
        data; its noise streams are drawn all the same (the others' draws stay as they were).
        """
        due = self.due(t_ns)
        if not due:
            return []
        taken = []
        for k in due:
            sensor = self.sensors[k]
            rng, nch = self.rngs[k], len(sensor.channels)
            sigma, walk, quantum, quantized, divisor, limit, latency_ns = self.laws[k]
            noise = rng.standard_normal(nch)
            step = rng.standard_normal(nch)
            lost = rng.random() < sensor.dropout      # drawn always: the same stream either way
            value = (self.model.read(sensor, x, u, force) + self.bias[k]
                     + sigma * noise)
            self.bias[k] = self.bias[k] + walk * step
            if quantized.any():
                value = np.where(quantized, np.round(value / divisor) * quantum, value)
            saturated = np.abs(value) >= limit
            value = np.clip(value, -limit, limit)
            self.sampled[sensor.name] += 1
            if lost:
                self.dropped[sensor.name] += 1
                continue
            if int(t_ns) - self.t0_ns >= sensor.fails_at * 1e9:
                value = saturated = None
            reading = Reading(sensor.name, int(t_ns), int(t_ns) + latency_ns, value, saturated)
            taken.append(reading)
            self.pending.append(reading)
        return taken

    def deliver(self, now_ns):
        """Return (and forget) the queued readings whose delivery time has come, in order."""
        ready = [r for r in self.pending if r.due_ns <= now_ns]
        self.pending = [r for r in self.pending if r.due_ns > now_ns]
        return sorted(ready, key=lambda r: (r.due_ns, r.stamp_ns))

    def variances(self, name):
        """Each channel's noise variance per sample of sensor ``name`` (message covariances)."""
        sensor = next(s for s in self.sensors if s.name == name)
        return np.array([c.variance(sensor.rate) for c in sensor.channels])
