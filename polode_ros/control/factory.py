# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Build a controller from a plain description (a YAML mapping or ROS parameters).

``{type: lqr | passive | skyhook | clipped_lqr | groundhook | add | sh_add | mpc, ...}`` plus
shared keys::

    bounds:      {damper: [u_min, u_max]}   the model's bounds by default; u_min == u_max
                                            holds a damper (MDSS_2D's locked LTDs)
    fallback:    nominal | {damper: value}  safe damping when no decision can be made
    pre_damping: nominal | {damper: value}  damping outside the control window
    window:      [t_on, t_off]              s
    actuator:    {time_constant: tau, period: T, compensate: bool}
                                            a first-order lag the controller models and,
                                            with compensate (default true), inverts
                                            (:mod:`polode_ros.control.actuator`)

``lqr``: ``q_weights`` {state: weight}, ``r_weight``, ``riccati`` (care | care_warm |
finite), ``horizon``, ``reference_hold`` [coordinates], ``stroke_velocity_min``,
``step_budget`` (s; 0: none).  ``mpc``: ``q_weights``, ``r_weight``, ``r_delta`` (on the
change of the scaled command), ``horizon_steps`` (N periods), ``period`` (s),
``reference_hold``, ``stroke_velocity_min``, ``terminal`` (dare | stage)
(:mod:`polode_ros.control.mpc`).
``passive``: ``u`` (nominal | max | min | {damper: value}).  ``skyhook``: ``mode``
(on_off | continuous), ``c_sky``.  ``clipped_lqr``: ``q_weights``, ``r_force``,
``force_scale``.  ``groundhook``, ``add``: no keys.  ``sh_add``: ``alpha`` (rad/s).
"""

import numpy as np

from polode_ros.control.actuator import ActuatorLag
from polode_ros.control.baselines import ADD, ClippedLQR, Groundhook, Passive, Skyhook
from polode_ros.control.baselines import SkyhookADD
from polode_ros.control.mpc import ModelPredictiveControl
from polode_ros.control.slqr import HoldReference, SuccessiveLQR
from polode_ros.errors import ConfigError
from polode_ros.mechanics.mechanism import damping_values

TYPES = ('lqr', 'passive', 'skyhook', 'clipped_lqr', 'groundhook', 'add', 'sh_add', 'mpc')
SHARED_KEYS = ('type', 'bounds', 'fallback', 'pre_damping', 'window', 'actuator')
KEYS = {'lqr': ('q_weights', 'r_weight', 'riccati', 'horizon', 'reference_hold',
                'stroke_velocity_min', 'step_budget'),
        'passive': ('u',), 'skyhook': ('mode', 'c_sky'),
        'clipped_lqr': ('q_weights', 'r_force', 'force_scale'),
        'groundhook': (), 'add': (), 'sh_add': ('alpha',),
        'mpc': ('q_weights', 'r_weight', 'r_delta', 'horizon_steps', 'period', 'reference_hold',
                'stroke_velocity_min', 'terminal')}


def build_controller(mech, spec, source='controller'):
    """Return the controller that ``spec`` describes for mechanism ``mech``."""
    ctl = _build(mech, spec, source)
    lag = spec.get('actuator')
    if lag:
        if not isinstance(lag, dict) or set(lag) - {'time_constant', 'period', 'compensate'}:
            raise ConfigError(source, 'controller.actuator',
                              'expected {time_constant: s, period: s, compensate: bool}')
        for key in ('time_constant', 'period'):
            if not isinstance(lag.get(key), (int, float)) or isinstance(lag.get(key), bool):
                raise ConfigError(source, f'controller.actuator.{key}', 'expected seconds')
        ctl.actuator = ActuatorLag(float(lag['time_constant']), float(lag['period']),
                                   ctl.u_min, ctl.u_max, bool(lag.get('compensate', True)))
        ctl.reset()
    return ctl


def check_keys(spec, source='controller', where='controller'):
    """Refuse a description that is no mapping, of no known type, or with a key its type lacks."""
    if not isinstance(spec, dict):
        raise ConfigError(source, where, 'expected a mapping')
    kind = spec.get('type')
    if kind not in TYPES:
        raise ConfigError(source, f'{where}.type', f'expected one of {TYPES}, got {kind!r}')
    unknown = sorted(set(spec) - set(SHARED_KEYS) - set(KEYS[kind]))
    if unknown:
        raise ConfigError(source, f'{where}.{unknown[0]}',
                          f'not a key of a {kind} controller (its keys: '
                          f"{', '.join(KEYS[kind] + SHARED_KEYS)})")
    return kind


def _build(mech, spec, source):
    kind = check_keys(spec, source)
    lo, hi = mech.u_min.copy(), mech.u_max.copy()
    for name, pair in (spec.get('bounds') or {}).items():
        if name not in mech.dampers:
            raise ConfigError(source, f'controller.bounds.{name}', 'unknown damper')
        if (not isinstance(pair, (list, tuple)) or len(pair) != 2
                or not all(isinstance(v, (int, float)) and np.isfinite(v) for v in pair)):
            raise ConfigError(source, f'controller.bounds.{name}', 'expected [u_min, u_max]')
        if pair[0] < 0 or pair[0] > pair[1]:
            raise ConfigError(source, f'controller.bounds.{name}',
                              f'need 0 <= u_min <= u_max, got {list(pair)}')
        k = mech.dampers.index(name)
        lo[k], hi[k] = float(pair[0]), float(pair[1])
    held = np.clip(mech.u_nominal, lo, hi)
    fallback = damping_values(mech, spec.get('fallback'), source, 'controller.fallback', held)
    pre = damping_values(mech, spec.get('pre_damping', spec.get('fallback')), source,
                         'controller.pre_damping', fallback)
    window = spec.get('window')
    common = {'u_min': lo, 'u_max': hi, 'fallback': fallback, 'pre_damping': pre,
              'window': window}
    if kind == 'passive':
        if spec.get('u') in ('max', 'min'):
            u = (hi if spec['u'] == 'max' else lo).copy()
        else:
            u = damping_values(mech, spec.get('u', 'nominal'), source, 'controller.u')
        return Passive(mech, np.clip(u, lo, hi), **common)
    if kind == 'groundhook':
        return Groundhook(mech, **common)
    if kind == 'add':
        return ADD(mech, **common)
    if kind == 'sh_add':
        return SkyhookADD(mech, alpha=float(spec.get('alpha', 2.0 * np.pi * 2.0)), **common)
    if kind == 'skyhook':
        return Skyhook(mech, c_sky=float(spec.get('c_sky', 2.0e4)),
                       mode=spec.get('mode', 'on_off'), **common)
    if kind == 'mpc':
        return ModelPredictiveControl(
            mech, spec.get('q_weights', {}), r_weight=spec.get('r_weight', 1.0),
            r_delta=spec.get('r_delta', 0.0), horizon_steps=spec.get('horizon_steps', 20),
            period=float(spec.get('period', 0.005)),
            reference=HoldReference(mech, spec.get('reference_hold', [])),
            stroke_velocity_min=float(spec.get('stroke_velocity_min', 1e-4)),
            terminal=spec.get('terminal', 'dare'), **common)
    if kind == 'clipped_lqr':
        return ClippedLQR(mech, spec.get('q_weights', {}),
                          r_force=float(spec.get('r_force', 1.0)),
                          force_scale=spec.get('force_scale'), **common)
    return SuccessiveLQR(mech, spec.get('q_weights', {}),
                         r_weight=spec.get('r_weight', 1.0),
                         reference=HoldReference(mech, spec.get('reference_hold', [])),
                         riccati=spec.get('riccati', 'care_warm'),
                         horizon=float(spec.get('horizon', 1.0)),
                         stroke_velocity_min=float(spec.get('stroke_velocity_min', 1e-4)),
                         step_budget=float(spec.get('step_budget', 0.0)), **common)
