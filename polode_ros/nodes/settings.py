# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The nodes' parameters: declarations with descriptors, validation, and translation.

Each parameter is declared here once, with its type, range, description and whether it is
read-only; the same table validates changes at run time (a set-parameters callback refuses
a bad value with a reason and the node keeps the old one) and turns the values into the
library's plant and controller descriptions.  ``read_params_file`` gives the same values
from a ``--params-file`` YAML without ROS, which the tests use for the offline reference.

"""

from dataclasses import dataclass
import math

import numpy as np
from polode_ros import yaml_loader
from polode_ros.errors import ConfigError
import yaml


@dataclass(frozen=True)
class Param:
    """One declared parameter."""

    name: str
    default: object
    description: str
    read_only: bool = False
    low: float = None
    high: float = None
    choices: tuple = None


PLANT = (
    Param('model', 'half_car_mdss', 'mechanism file (config name or path)', True),
    Param('damper_names', [''], 'damper order of the command topic; must equal the '
          "model's dampers (empty: the model's)", True),
    Param('timing_mode', 'lockstep', 'lockstep (simulated time, /clock) or realtime (wall '
          'clock)', True, choices=('lockstep', 'realtime')),
    Param('step', 0.001, 'integrator step, s', True, 1e-5, 0.1),
    Param('control_period', 0.005, 'state publication and command period, s', True,
          1e-4, 1.0),
    Param('duration', 15.0, 'simulated time to run, s', True, 1e-3, 1e5),
    Param('excitation_amplitude', 2000.0, 'amplitude of F = A sin(2 pi f t) at the force '
          'point, N', False, -1e6, 1e6),
    Param('excitation_frequency', 0.0, 'f, Hz; 0: the damped roll frequency of '
          'frequency_model at nominal damping', True, 0.0, 1e3),
    Param('frequency_model', 'half_car_dass', 'model whose roll frequency excites when '
          'excitation_frequency is 0', True),
    Param('u_min', [-1.0], 'lowest damping the plant accepts per damper, N s/m (-1: the '
          "model's bounds)"),
    Param('u_max', [-1.0], 'highest damping the plant accepts per damper, N s/m (-1: the '
          "model's bounds)"),
    Param('passive_damping', [-1.0], 'damping applied when no command has come within '
          "command_timeout, N s/m (-1: the model's nominal)"),
    Param('hold_damping', [0.0], 'per damper: a value > 0 locks it at that damping until '
          'hold_until (the paper locks LTDs at 1e7-1e8 N s/m)', True),
    Param('hold_until', 0.0, 'end of the hold, s of plant time', True, 0.0, 1e5),
    Param('command_timeout', 0.5, 'lockstep: wall time to wait for a command; realtime: '
          'age after which the passive damping is applied, s', False, 1e-4, 60.0),
    Param('start_subscribers', 1, 'lockstep: subscribers the state topic must have before '
          'the run starts', True, 0, 100),
    Param('start_timeout', 60.0, 'wall time to wait for them, s', True, 0.0, 3600.0),
    Param('exit_when_done', True, 'shut the node down at the end of the run', True),
    Param('diagnostics_rate', 2.0, 'diagnostics per second of wall time', False, 0.0, 100.0),
)

CONTROLLER = (
    Param('model', 'half_car_mdss', 'mechanism file the controller models the plant with',
          True),
    Param('damper_names', [''], "damper order of the command; must equal the model's "
          "dampers (empty: the model's)", True),
    Param('controller_type', 'lqr', 'lqr (successive-linearization LQR), passive, skyhook '
          'or clipped_lqr', True, choices=('lqr', 'passive', 'skyhook', 'clipped_lqr')),
    Param('q_state_names', ['phi', 'phi_dot'], 'state names weighted by q_weights'),
    Param('q_weights', [1.0e4, 400.0], 'diagonal state weights Q, same order'),
    Param('r_weight', 1.0, 'weight R on damping / u_max', False, 1e-12, 1e12),
    Param('u_min', [-1.0], "lower bound per damper, N s/m (-1: the model's)"),
    Param('u_max', [-1.0], "upper bound per damper, N s/m (-1: the model's); u_min = u_max "
          'holds a damper'),
    Param('fallback_damping', [-1.0], 'safe damping per damper, N s/m (-1: nominal within '
          'the bounds)'),
    Param('window', [0.0, 1.0e9], 'control window [t_on, t_off], s; outside it the '
          'fallback damping is commanded'),
    Param('riccati', 'care_warm', 'care, care_warm or finite', False,
          choices=('care', 'care_warm', 'finite')),
    Param('horizon', 1.0, 'receding horizon T_h for riccati = finite, s', False, 1e-3, 100.0),
    Param('reference_hold', [''], 'coordinates held at their measured values in x_r (MDSS: '
          'x_G, y_G, eq. 88)'),
    Param('stroke_velocity_min', 1e-4, 'below this stroke speed the dampers have no '
          'authority (B ~ 0): fallback, m/s', False, 0.0, 10.0),
    Param('passive_u', 'nominal', 'controller_type passive: nominal, max or min', False,
          choices=('nominal', 'max', 'min')),
    Param('skyhook_mode', 'on_off', 'controller_type skyhook: on_off or continuous', False,
          choices=('on_off', 'continuous')),
    Param('c_sky', 2.0e4, 'skyhook roll damping, N m s/rad', False, 0.0, 1e9),
    Param('state_timeout', 0.5, 'wall time without a valid state after which the fallback '
          'is published and diagnostics report ERROR, s', False, 1e-3, 60.0),
    Param('start_subscribers', 0, 'commands begin once the command topic has this many '
          'subscribers (the plant or damper driver, plus any recorder); a state before that is '
          'counted unanswered', True, 0, 100),
    Param('step_deadline', 0.0, 'wall time from a state to its command beyond which the '
          'command is counted late (late_steps), s; 0: one state period, measured from the '
          'stamps', False, 0.0, 10.0),
    Param('diagnostics_rate', 2.0, 'diagnostics per second of wall time', False, 0.0, 100.0),
)


def _check_number(p, value):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return f'{p.name}: expected a number, got {value!r}'
    if not math.isfinite(value):
        return f'{p.name}: must be finite, got {value!r}'
    if p.low is not None and value < p.low:
        return f'{p.name}: {value} is below {p.low}'
    if p.high is not None and value > p.high:
        return f'{p.name}: {value} is above {p.high}'
    return None


def check_value(p, value):
    """Reason why ``value`` is not acceptable for parameter ``p``, or None."""
    if isinstance(p.default, bool):
        return None if isinstance(value, bool) else f'{p.name}: expected true or false'
    if isinstance(p.default, int) and not isinstance(value, int):
        return f'{p.name}: expected an integer, got {value!r}'
    if isinstance(p.default, (int, float)):
        return _check_number(p, value)
    if isinstance(p.default, str):
        if not isinstance(value, str):
            return f'{p.name}: expected a string'
        if p.choices and value not in p.choices:
            return f'{p.name}: expected one of {list(p.choices)}, got {value!r}'
        return None
    if isinstance(p.default, list):
        if not isinstance(value, (list, tuple)):
            return f'{p.name}: expected a list'
        for v in value:
            if isinstance(p.default[0], str):
                if not isinstance(v, str):
                    return f'{p.name}: expected strings'
            elif isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                return f'{p.name}: expected finite numbers, got {v!r}'
    return None


def _per_damper(values, mech, name, default):
    values = [float(v) for v in values]
    if values == [-1.0]:
        return np.array(default, float)
    if len(values) != len(mech.dampers):
        raise ConfigError('parameters', name, f'expected {len(mech.dampers)} values, one per '
                          f'damper {mech.dampers}, got {len(values)}')
    arr = np.array(values)
    if np.any(arr < 0):
        raise ConfigError('parameters', name, 'damping must not be negative')
    return arr


def check_dampers(mech, names):
    """Refuse a damper_names list that does not equal the model's dampers."""
    names = [n for n in names if n]
    if names and names != mech.dampers:
        unknown = [n for n in names if n not in mech.dampers]
        why = f'unknown damper(s) {unknown}' if unknown else 'wrong order or count'
        raise ConfigError('parameters', 'damper_names',
                          f'{why}: the model {mech.name} has {mech.dampers}')


def plant_settings(mech, v):
    """Bounds, passive and hold damping of the plant from parameter values ``v``."""
    check_dampers(mech, v['damper_names'])
    u_min = _per_damper(v['u_min'], mech, 'u_min', mech.u_min)
    u_max = _per_damper(v['u_max'], mech, 'u_max', mech.u_max)
    if np.any(u_min > u_max):
        raise ConfigError('parameters', 'u_min', f'{u_min.tolist()} exceeds u_max '
                          f'{u_max.tolist()}')
    passive = np.clip(_per_damper(v['passive_damping'], mech, 'passive_damping',
                                  mech.u_nominal), u_min, u_max)
    hold = [float(x) for x in v['hold_damping']]
    hold = np.zeros(len(mech.dampers)) if hold == [0.0] else _per_damper(
        hold, mech, 'hold_damping', None)
    return {'u_min': u_min, 'u_max': u_max, 'passive': passive, 'hold': hold,
            'hold_until': float(v['hold_until'])}


def controller_spec(mech, v):
    """Translate values into a :func:`polode_ros.control.factory.build_controller` spec."""
    check_dampers(mech, v['damper_names'])
    names, weights = list(v['q_state_names']), [float(w) for w in v['q_weights']]
    if len(names) != len(weights):
        raise ConfigError('parameters', 'q_weights', f'{len(weights)} weights for '
                          f'{len(names)} q_state_names')
    lo = _per_damper(v['u_min'], mech, 'u_min', mech.u_min)
    hi = _per_damper(v['u_max'], mech, 'u_max', mech.u_max)
    if np.any(lo > hi):
        raise ConfigError('parameters', 'u_min', f'{lo.tolist()} exceeds u_max {hi.tolist()}')
    window = [float(w) for w in v['window']]
    if len(window) != 2 or window[0] > window[1]:
        raise ConfigError('parameters', 'window', f'expected [t_on, t_off] with t_on <= t_off, '
                          f'got {window}')
    spec = {'type': v['controller_type'], 'window': window,
            'bounds': {d: [float(lo[k]), float(hi[k])] for k, d in enumerate(mech.dampers)},
            'q_weights': dict(zip(names, weights)), 'r_weight': float(v['r_weight']),
            'riccati': v['riccati'], 'horizon': float(v['horizon']),
            'reference_hold': [c for c in v['reference_hold'] if c],
            'stroke_velocity_min': float(v['stroke_velocity_min']),
            'u': v['passive_u'], 'mode': v['skyhook_mode'], 'c_sky': float(v['c_sky'])}
    fb = [float(x) for x in v['fallback_damping']]
    if fb != [-1.0]:
        spec['fallback'] = dict(zip(mech.dampers, _per_damper(fb, mech, 'fallback_damping',
                                                              None).tolist()))
    return spec


def defaults(table):
    """Return the default values of a parameter table."""
    return {p.name: p.default for p in table}


def read_params_file(path, node):
    """Parameter values of ``node`` from a ``--params-file`` YAML, defaults filled in."""
    table = {'plant_sim': PLANT, 'controller': CONTROLLER}[node]
    try:
        with open(path, encoding='utf-8') as stream:
            data = yaml_loader.load(stream)
    except (OSError, yaml.YAMLError) as exc:
        raise ConfigError(path, '<file>', str(exc).splitlines()[0]) from None
    values = defaults(table)
    section = (data or {}).get(node, {}) or {}
    values.update(section.get('ros__parameters', {}) or {})
    for p in table:
        reason = check_value(p, values[p.name])
        if reason:
            raise ConfigError(path, f'{node}.ros__parameters.{p.name}', reason)
    return values


def markdown_table(table):
    """
    Write the README's table of a node's parameters (type, default, range, read-only, text).

    Parameters
    ----------
    table : tuple of Param
        ``PLANT`` or ``CONTROLLER``.

    Returns
    -------
    str
        Markdown lines, header included.

    """
    def kind(v):
        if isinstance(v, bool):
            return 'bool'
        if isinstance(v, int):
            return 'integer'
        if isinstance(v, float):
            return 'double'
        if isinstance(v, list):
            return ('double' if isinstance(v[0], float) else 'string') + '[]'
        return 'string'

    def default(v):
        if isinstance(v, list):
            return '[]' if v == [''] else '[' + ', '.join(str(x) for x in v) + ']'
        return str(v)

    lines = ['| parameter | type | default | range / choices | read-only | description |',
             '|---|---|---|---|---|---|']
    for p in table:
        rng = ', '.join(p.choices) if p.choices else (
            f'[{p.low:g}, {p.high:g}]' if p.low is not None else '')
        ro = 'yes' if p.read_only else ''
        lines.append(f'| `{p.name}` | {kind(p.default)} | {default(p.default)} | {rng} | '
                     f'{ro} | {p.description} |')
    return '\n'.join(lines) + '\n'
