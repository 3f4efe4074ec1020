# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""bench --ros-loop: its table's columns, its CPU figure and its parameters of each QoS."""

import numpy as np
from polode_ros.bench import ros_loop_bench as rlb
from polode_ros.params.settings import CONTROLLER, PLANT, resolve


def _row(**kw):
    row = {'rate_hz': 1000, 'executor': 'events', 'qos': 'sensor_data', 'states': 1000,
           'in_period_fraction': 0.9, 'latency_ms_median': 0.5, 'latency_ms_p99': 2.0,
           'latency_ms_p999': 3.0, 'late_commands': 100, 'late_fraction': 0.1,
           'plant_cpu_percent': 50.0, 'controller_cpu_percent': 60.0,
           'controller_step_us_p99': 150.0, 'p99_over_floor': 2.0,
           'floor': {'in_period_fraction': 0.99, 'latency_ms_median': 0.4,
                     'latency_ms_p99': 1.0, 'latency_ms_p999': 2.0, 'cpu_percent': 30.0,
                     'echo_cpu_percent': 20.0}}
    row.update(kw)
    return row


def test_table_has_every_column_the_issue_asks_for():
    steps = [{'case': 'DASS', 'states': 2, 'period_ms': 1.0, 'steps': 10,
              'step_us_median': 70.0, 'step_us_p99': 150.0, 'linearize_us_p99': 100.0,
              'riccati_us_p99': 30.0, 'plain_scipy_care_us_median': 500.0,
              'plain_scipy_care_us_p99': 700.0, 'paths': {'warm': 9, 'last_gain': 1},
              'deadline_misses': 1}]
    text = rlb.table({'matrix': [_row(), _row(executor='single', floor={})],
                      'variants': [dict(_row(), variant='one CPU each')],
                      'controller_step': steps})
    head = text.splitlines()[0]
    for col in ('answered in period', 'p99.9', 'late commands', 'CPU plant / controller',
                'floor median / p99 / p99.9', 'loop p99 / floor p99'):
        assert col in head
    assert '| 1000 Hz | events | sensor_data | 1000 | 90.00 % | 0.500 / 2.000 / 3.000 |' in text
    assert 'n/a' in text                      # a row without its floor says so
    assert '| DASS | 2 | 1 ms | 10 | 70 / 150 | 100 | 30 | 500 / 700 | last_gain 1, warm 9 | 1 |' \
        in text
    assert 'one CPU each' in text


def test_cpu_percent_is_the_slope_over_the_steady_part():
    t = np.arange(0.0, 20.0)
    cpu = np.where(t < 5, 3.0 * t, 15.0 + 0.4 * (t - 5))      # start-up, then 40 %
    samples = [(a, 1000, b) for a, b in zip(t, cpu)]
    assert abs(rlb.cpu_percent(samples, 10.0) - 40.0) < 1e-9
    assert np.isnan(rlb.cpu_percent(samples[:2], 10.0))


def test_every_qos_choice_is_valid_for_both_nodes():
    for qos, params in rlb.QOS_PARAMS.items():
        for table in (PLANT, CONTROLLER):
            given = {k: v for k, v in params.items() if any(p.name == k for p in table)}
            values = resolve(table, dict(given, executor='single'))
            assert values['command_qos'] == params['command_qos']
    for _, plant, ctl in rlb.VARIANTS:
        resolve(PLANT, plant)
        resolve(CONTROLLER, ctl)
    assert rlb.ros_args({'a': 1, 'b': 'x'}) == ['-p', 'a:=1', '-p', 'b:=x']
