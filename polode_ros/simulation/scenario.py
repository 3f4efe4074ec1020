# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Scenario files: which model, how long, what damping and which excitation.

Example (``config/scenario_free.yaml``)::

    name: free
    model: half_car_dass.yaml      # a path (relative to this file) or a config name
    duration: 15.0                 # s
    step: 0.001                    # s, integrator step
    record_every: 1                # keep every k-th step
    damping: nominal               # or {u_L: 3593.0, u_R: 3593.0}; unnamed dampers: nominal
    excitation:
      force: F                     # one of the model's forces
      kind: sine
      amplitude: 2000.0            # N
      frequency: roll              # Hz, or `roll`: the model's damped roll frequency
                                   # at this scenario's damping, computed at load time
"""

from dataclasses import dataclass, field
import math
import os

import numpy as np
from polode_ros import yaml_loader
from polode_ros.errors import ConfigError
from polode_ros.mechanics.diagnostics import roll_frequency
from polode_ros.mechanics.mechanism import damping_values
from polode_ros.models import load_model, resolve_config
from polode_ros.simulation.excitation import SineForce
import yaml


@dataclass
class Scenario:
    """A validated scenario with its model loaded."""

    name: str
    source: str
    mech: object
    duration: float
    step: float
    record_every: int
    damping: np.ndarray
    force: object
    frequency_hz: float
    raw: dict = field(default_factory=dict)


def _num(d, key, source, default=None, positive=True, where=''):
    value = d.get(key, default)
    if value is None:
        raise ConfigError(source, where + key, 'missing')
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        hint = ' (YAML 1.1 writes 1e8 as 1.0e+8)' if isinstance(value, str) else ''
        raise ConfigError(source, where + key, f'expected a finite number, got {value!r}{hint}')
    if positive and value <= 0:
        raise ConfigError(source, where + key, f'must be positive, got {value!r}')
    return float(value)


KEYS = ('name', 'model', 'duration', 'step', 'record_every', 'damping', 'excitation')
EXCITATION_KEYS = ('force', 'kind', 'amplitude', 'frequency', 'phase')


def parse_scenario(data, source='<scenario>'):
    """Validate a scenario mapping and load its model; returns a :class:`Scenario`."""
    if not isinstance(data, dict):
        raise ConfigError(source, '<top>', 'expected a mapping of scenario keys')
    if 'model' not in data:
        raise ConfigError(source, 'model', 'missing')
    for key, allowed in (('', KEYS), ('excitation.', EXCITATION_KEYS)):
        part = data if not key else (data.get('excitation') or {})
        unknown = sorted(set(part) - set(allowed)) if isinstance(part, dict) else []
        if unknown:
            raise ConfigError(source, key + str(unknown[0]), 'not a scenario key (its keys: '
                              f"{', '.join(allowed)})")
    mech = load_model(resolve_config(data['model'], relative_to=source))
    duration = _num(data, 'duration', source)
    step = _num(data, 'step', source, 0.001)
    every = data.get('record_every', 1)
    if not isinstance(every, int) or isinstance(every, bool) or every < 1:
        raise ConfigError(source, 'record_every', f'expected a whole number >= 1, got {every!r}')
    u = damping_values(mech, data.get('damping', 'nominal'), source, 'damping')
    exc = data.get('excitation', {}) or {}
    if not isinstance(exc, dict):
        raise ConfigError(source, 'excitation', 'expected a mapping')
    fname = exc.get('force', mech.forces[0] if mech.forces else None)
    if fname not in mech.forces:
        raise ConfigError(source, 'excitation.force', f'unknown force {fname!r}')
    kind = exc.get('kind', 'sine')
    if kind != 'sine':
        raise ConfigError(source, 'excitation.kind', f'only sine is supported, got {kind!r}')
    amplitude = _num(exc, 'amplitude', source, 0.0, positive=False, where='excitation.')
    freq = exc.get('frequency', 'roll')
    if freq == 'roll':
        try:
            freq, _ = roll_frequency(mech, u)
        except ValueError as err:
            raise ConfigError(source, 'excitation.frequency', str(err)) from None
    else:
        freq = _num(exc, 'frequency', source, where='excitation.')
    force = SineForce(len(mech.forces), mech.forces.index(fname), amplitude, freq,
                      _num(exc, 'phase', source, 0.0, positive=False,
                           where='excitation.'))
    name = data.get('name', os.path.splitext(os.path.basename(source))[0])
    return Scenario(str(name), str(source), mech, duration, step, every, u, force, freq, data)


def load_scenario(name):
    """Read a scenario file by path or config name; see :func:`parse_scenario`."""
    path = resolve_config(name)
    try:
        with open(path, encoding='utf-8') as stream:
            data = yaml_loader.load(stream)
    except yaml.YAMLError as exc:
        raise ConfigError(path, '<yaml>', f'malformed YAML: {exc}') from None
    return parse_scenario(data, path)
