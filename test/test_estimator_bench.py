# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The estimator's bench: its rows count what the node's estimator did, its bad input is a line."""

import subprocess
import sys

from polode_ros.bench import estimator_bench


def test_a_short_bench_times_every_configuration(tmp_path):
    rows = estimator_bench.run(seconds=0.2, filters=('ekf',), holds=(0.0, 0.005))
    expected = [(0.0, False), (0.005, False), (0.005, True)]
    assert [(r['hold_s'], r['scheduled']) for r in rows] == expected
    for r in rows:
        # 0.2 s of the IMU at 500 Hz and the struts at 200 Hz, less the last latency's
        assert 130 <= r['readings'] <= 140 and r['accepted'] > 0.9 * r['readings']
        assert 0 < r['reading_us_p50'] <= r['reading_us_p99'] <= r['reading_us_max']
    # holding A and H over a 5 ms period linearizes less than at every use
    assert rows[1]['linearizations'] < rows[0]['linearizations'] / 2
    # scheduled: relinearized once a period (A and the two sensors' H), timed apart
    assert rows[2]['relinearize_us_p50'] > 0 and rows[1]['relinearize_us_p50'] == 0
    text = estimator_bench.table(rows)
    assert '| imu@500+strut_travel@200 | ekf | 5 |' in text and '| ekf | 5 scheduled |' in text


def test_bad_arguments_are_one_line(tmp_path):
    run = subprocess.run([sys.executable, '-m', 'polode_ros.bench.estimator_bench',
                          '--seconds', '0', '--out', str(tmp_path)],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 2 and 'must be positive' in run.stderr
    assert 'Traceback' not in run.stderr and not list(tmp_path.iterdir())
