# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Validation helpers shared by the element modules' ``parse`` functions."""

import math

from polode_ros.errors import ConfigError


def number(value, key, source, positive=False, nonneg=False):
    """Return ``value`` as a finite float, or raise a ConfigError naming ``key``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(source, key, f'expected a number, got {value!r}')
    value = float(value)
    if not math.isfinite(value):
        raise ConfigError(source, key, f'must be finite, got {value!r}')
    if positive and value <= 0.0:
        raise ConfigError(source, key, f'must be positive, got {value!r}')
    if nonneg and value < 0.0:
        raise ConfigError(source, key, f'must not be negative, got {value!r}')
    return value


def need(entry, name, key, source):
    """Return ``entry[name]`` or raise a ConfigError: missing."""
    if name not in entry:
        raise ConfigError(source, f'{key}.{name}', 'missing')
    return entry[name]


def damping_command(entry, key, source):
    """Validate ``nominal`` and ``bounds`` [u_min, u_max] of a controlled element (N s/m)."""
    bounds = need(entry, 'bounds', key, source)
    if not isinstance(bounds, (list, tuple)) or len(bounds) != 2:
        raise ConfigError(source, key + '.bounds', f'expected a list of 2 numbers, got '
                          f'{bounds!r}')
    lo, hi = (number(v, f'{key}.bounds[{i}]', source) for i, v in enumerate(bounds))
    if lo < 0.0:
        raise ConfigError(source, key + '.bounds', f'u_min must be >= 0, got {lo}')
    if lo > hi:
        raise ConfigError(source, key + '.bounds', f'u_min {lo} is greater than u_max {hi}')
    nominal = number(need(entry, 'nominal', key, source), key + '.nominal', source,
                     nonneg=True)
    return {'nominal': nominal, 'bounds': (lo, hi)}
