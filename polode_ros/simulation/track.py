# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Test-track scenarios as data: roads, events, manoeuvres and the paper's force.

One entry of a track file (``config/study_track.yaml``) names what drives the car; this
module turns it into the inputs of a mechanism with road tracks and a frame acceleration
(``config/half_car_dass_tires.yaml``)::

    {name: road C 50, road: {class: C, speed_kmh: 50, seed: 1}, duration: 10}
    {name: bump, event: {kind: bump, track: left, height: 0.05, length: 0.5, at: 12.0},
     speed_kmh: 40, duration: 5}
    {name: lane change, manoeuvre: {kind: double_lane_change, speed_kmh: 60}}
    {name: paper, force: {amplitude: 2000.0, frequency_hz: 0.71}, duration: 15}

``road``: ISO 8608 profiles of the class, one independent track per wheel, eased in over
the first 5 m (:mod:`.road`); ``event``: a bump, a pothole (negative height) or a ramp
under one track, the other flat; ``manoeuvre``: a steering manoeuvre's a_y(t) (:mod:`.manoeuvre`);
``force``: a harmonic force on the model's force ``F``.  A manoeuvre's duration is its own
unless the entry gives one.
"""

import math
import time

import numpy as np
from polode_ros.errors import ConfigError
from polode_ros.mechanics.dynamics import report
from polode_ros.models import read_config
from polode_ros.simulation import manoeuvre as mv
from polode_ros.simulation import road
from polode_ros.simulation.analysis import series
from polode_ros.simulation.excitation import SineForce
from polode_ros.simulation.metrics import track_metrics
from polode_ros.simulation.simulate import simulate

KINDS = ('road', 'event', 'manoeuvre', 'force')
TRACK_KEYS = ('model', 'step', 'control_period', 'controllers', 'scenarios', 'reference')
OPTIONAL_KEYS = ('settle', 'quick')


def load_track(name='study_track'):
    """Read and check a track file (config name or path); returns (path, mapping)."""
    path, data = read_config(name, TRACK_KEYS, OPTIONAL_KEYS)
    if data['reference'] not in data['controllers']:
        raise ConfigError(path, 'reference', 'not one of the controllers')
    return path, data


def scenario_entry(name, track='study_track'):
    """Return (entry, path) of the scenario called ``name`` in a track file."""
    path, data = load_track(track)
    for entry in data['scenarios']:
        if entry.get('name') == name:
            return entry, path
    names = ', '.join(repr(e.get('name')) for e in data['scenarios'])
    raise ConfigError(path, 'scenarios', f'no scenario {name!r}; it has {names}')


def _number(d, key, source, default=None):
    value = d.get(key, default)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(source, key, f'expected a finite number, got {value!r}')
    return float(value)


def build_inputs(mech, entry, source='track', quick=False):
    """
    Return (inputs, duration) of a track entry for ``mech``.

    ``inputs`` has ``sample``/``__call__``/``rate`` over the mechanism's whole input vector
    (:attr:`Mechanism.n_inputs`).  ``quick`` shortens the run to at most 4 s.
    """
    name = entry.get('name', '?')
    where = f'{source}: {name}'
    kinds = [k for k in KINDS if k in entry]
    if len(kinds) != 1:
        raise ConfigError(where, 'scenario', f'expected exactly one of {KINDS}')
    kind = kinds[0]
    spec = entry[kind]
    n = mech.n_inputs
    if kind in ('road', 'event') and not mech.roads:
        raise ConfigError(where, kind, f'{mech.name} has no road tracks (a model on tires '
                          'has: half_car_dass_tires)')
    if kind == 'road':
        speed = _number(spec, 'speed_kmh', where) / 3.6
        duration = _number(entry, 'duration', where, 10.0)
        length = speed * (duration + 1.0) + 10.0
        x, left, right = road.profile(spec['class'], length, 0.02,
                                      seed=int(spec.get('seed', 0)),
                                      coherence=spec.get('coherence'))
        ease = road.fade_in(x, 5.0)         # the car rolls onto the rough road over 5 m
        inputs = road.RoadInput(mech, x, {'left': left * ease, 'right': right * ease}, speed)
    elif kind == 'event':
        speed = _number(entry, 'speed_kmh', where, 40.0) / 3.6
        duration = _number(entry, 'duration', where, 5.0)
        at = _number(spec, 'at', where, 10.0)
        x = np.arange(0.0, speed * (duration + 1.0) + at + 10.0, 0.005)
        shape = {'bump': road.bump, 'pothole': road.bump, 'ramp': road.ramp}
        if spec.get('kind') not in shape:
            raise ConfigError(where, 'event.kind', f'expected one of {sorted(shape)}')
        height = _number(spec, 'height', where)
        if spec['kind'] == 'pothole':
            height = -abs(height)
        h = shape[spec['kind']](x, at, _number(spec, 'length', where), height)
        inputs = road.RoadInput(mech, x, {spec.get('track', 'left'): h}, speed)
    elif kind == 'manoeuvre':
        params = {k: v for k, v in spec.items() if k != 'kind'}
        if 'a_y' not in mech.forces:
            raise ConfigError(where, 'manoeuvre', f'{mech.name} has no frame_acceleration '
                              'force a_y')
        prof = mv.manoeuvre(spec.get('kind'), n_forces=n, index=mech.forces.index('a_y'),
                            **params)
        duration = _number(entry, 'duration', where, prof.duration)
        inputs = prof
    else:
        if 'F' not in mech.forces:
            raise ConfigError(where, 'force', f'{mech.name} has no force F')
        duration = _number(entry, 'duration', where, 15.0)
        inputs = SineForce(n, mech.forces.index('F'), _number(spec, 'amplitude', where),
                           _number(spec, 'frequency_hz', where))
    if quick:
        duration = min(duration, 4.0)
    return inputs, duration


def run_scenario(plant, policy, entry, source, step, control_period, settle=2.0,
                 quick=False):
    """
    Drive ``plant`` by ``policy`` through one track entry; return (traj, series, row).

    ``row`` has every figure of :func:`polode_ros.simulation.metrics.track_metrics` (after
    ``settle`` s), with ``simulated_s`` (less than the duration when the run left its
    range: ``failure`` says why), and ``wall_s`` of the simulation.  Every study of the
    track measures a run this way (``study track``, ``study actuator``, ``study sweep``).
    """
    inputs, duration = build_inputs(plant, entry, source, quick)
    start = time.perf_counter()
    traj = simulate(plant, duration, float(step), inputs, policy,
                    control_period=float(control_period), stop_on_failure=True)
    wall = time.perf_counter() - start
    s = series(traj)
    rep = report(plant, s['q'], s['qdot'], traj.u, traj.x, traj.force)
    row = {'wall_s': wall, 'simulated_s': float(traj.t[-1]), 'failure': traj.failure}
    row.update(track_metrics(traj, s, rep, settle=float(settle)))
    return traj, s, row
