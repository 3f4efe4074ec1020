# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The state estimator node's diagnostics without ROS: each sensor's figures and the status.

The estimate itself is :class:`polode_ros.estimation.estimator.StateEstimator`'s; what
``state_estimator`` reports of it, as pure code (the node publishes them):

- :func:`sensor_values`: per sensor its NIS per channel, the time since it was last taken
  and its last innovation;
- :func:`estimator_status`: the level and message -- ERROR where a sensor is silent past
  ``sensor_timeout`` (no estimate is published then), WARN before the first estimate.
"""


def sensor_values(est):
    """Return the diagnostics' figures of each sensor of the estimator ``est`` (as text)."""
    values = {}
    now = est.line.t_ns
    for name, nis in est.nis_per_channel().items():
        values[f'nis_per_channel.{name}'] = f'{nis:.3f}'
        seen = est.last_seen[name]
        values[f'since_seen_s.{name}'] = 'never' if seen is None else f'{(now - seen) / 1e9:.3f}'
        y = est.last_innovation.get(name)
        if y is not None:
            values[f'innovation.{name}'] = ','.join(f'{v:.4g}' for v in y)
    return values


def estimator_status(missing, published):
    """
    Return the estimator's diagnostics level ('OK', 'WARN' or 'ERROR') and message.

    ``missing``: the sensors silent past ``sensor_timeout``; ``published``: the estimates
    published so far.
    """
    if missing:
        return 'ERROR', f"no estimate: {', '.join(missing)} silent past sensor_timeout"
    if not published:
        return 'WARN', 'no estimate yet'
    return 'OK', 'estimating'
