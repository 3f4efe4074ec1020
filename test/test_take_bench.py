# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""``bench --take``: every executor and take timed, the table written (no timing asserted)."""

import json
import os
import subprocess
import sys

from conftest import ROOT, ros_domain


def test_the_take_bench_times_each_executor_and_take(tmp_path):
    env = dict(os.environ, ROS_DOMAIN_ID=str(ros_domain(170)), PYTHONPATH=ROOT,
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    proc = subprocess.run([sys.executable, '-m', 'polode_ros.bench.bench', '--take',
                           '--rounds', '50', '--out', str(tmp_path)], capture_output=True,
                          text=True, env=env, timeout=300, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr[-2000:]
    rows = json.loads((tmp_path / 'bench.json').read_text())['rows']
    assert [(r['executor'], r['take']) for r in rows] == [
        ('events', 'subscription'), ('events', 'bound input'),
        ('single', 'subscription'), ('single', 'bound input')]
    assert all(r['rounds'] == 50 and r['wall_us'] > 0 and r['cpu_us'] > 0 for r in rows)
    assert (tmp_path / 'bench.md').read_text().count('\n| ') == 4     # a row each
