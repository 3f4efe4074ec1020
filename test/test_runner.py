# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The studies' runner on Dask: batches, order, what the caller sees as tasks land."""

import os
import subprocess
import sys

from conftest import ROOT
from hypothesis import given, strategies as st
from polode_ros.studies import runner
import pytest

pytest.importorskip('distributed')


def square_plus(case, settings):
    """Return the case squared plus the shared offset (a case function)."""
    return case * case + settings['offset']


@given(st.integers(0, 200), st.integers(1, 16))
def test_batches_cover_every_case_once_in_order(n, workers):
    size = runner.default_batch(n, workers)
    assert 1 <= size <= runner.MAX_BATCH
    parts = runner.batches(list(range(n)), size)
    assert [i for p in parts for i in p] == list(range(n))
    assert all(len(p) == size for p in parts[:-1])


def test_results_come_back_in_case_order_and_each_batch_is_seen_once():
    seen = []
    cases = list(range(11))
    results, info = runner.run(square_plus, cases, {'offset': 1}, workers=0, batch=3,
                               on_batch=lambda c, r: seen.append((c, r)), progress=False)
    assert results == [c * c + 1 for c in cases]
    assert info['tasks'] == 4 and info['batch_size'] == 3 and info['workers'] == 1
    assert sorted(c for part, _ in seen for c in part) == cases
    assert all([c * c + 1 for c in part] == r for part, r in seen)
    assert info['dashboard'].startswith('http')


def test_a_negative_worker_count_is_refused():
    with pytest.raises(ValueError, match='workers'):
        runner.run(square_plus, [1], {'offset': 0}, workers=-1, progress=False)


def test_an_unreachable_scheduler_gives_one_line():
    env = dict(os.environ, PYTHONPATH=ROOT, DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT='2s')
    proc = subprocess.run([sys.executable, '-m', 'polode_ros.study', 'sweep', 'sweep_test',
                           '--scheduler', 'tcp://127.0.0.1:9', '--out', os.devnull],
                          capture_output=True, text=True, env=env, timeout=120, cwd=ROOT)
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert 'Traceback' not in proc.stderr
    last = proc.stderr.strip().splitlines()[-1]
    assert last.startswith('study: error:') and '127.0.0.1:9' in last, proc.stderr


def fails_on_three(case, settings):
    """Return the case, or fail as a bug would on case 3."""
    if case == 3:
        raise KeyError('no such thing')
    return case


def test_a_failing_task_is_one_line_and_a_package_error_comes_as_it_was():
    from polode_ros.errors import ConfigError, TaskError
    with pytest.raises(TaskError) as err:
        runner.run(fails_on_three, list(range(6)), None, workers=0, batch=2, progress=False)
    assert str(err.value) == "a task of 2 cases failed: KeyError: 'no such thing'"
    with pytest.raises(ConfigError):
        runner.run(refuses, [1], None, workers=0, progress=False)


def refuses(case, settings):
    """Refuse the case as a bad configuration would."""
    from polode_ros.errors import ConfigError
    raise ConfigError('spec.yaml', 'scenarios', 'no such scenario')
