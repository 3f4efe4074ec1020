# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The sweep runner on Dask: a small sweep, a rerun that skips, a killed worker."""

import os
import signal
import threading
import time

from polode_ros.tools.sweep import case_hash, cases, done_hashes, load_spec, read_table
from polode_ros.tools.sweep import run_sweep
import pytest

pytest.importorskip('distributed')


def test_cases_have_stable_distinct_hashes_and_samples_are_seeded():
    path, spec = load_spec('sweep_test')
    all_cases = cases(spec, path)
    assert len(all_cases) == 2 * 3 * 2
    assert len({c['hash'] for c in all_cases}) == len(all_cases)
    assert [c['hash'] for c in cases(spec, path)] == [c['hash'] for c in all_cases]
    assert case_hash({'a': 1, 'b': [1.0, 2]}) == case_hash({'b': [1, 2.0], 'a': 1.0})
    lhs = dict(spec, plan={'kind': 'lhs', 'n': 6, 'seed': 3})
    assert [c['hash'] for c in cases(lhs, path)] == [c['hash'] for c in cases(lhs, path)]


def test_a_sweep_on_a_local_cluster_then_a_rerun_skips_every_case(tmp_path):
    first = run_sweep('sweep_test', str(tmp_path), workers=2, progress=False)
    df = read_table(str(tmp_path))
    assert first['written'] == len(df) == 12 and df['hash'].is_unique
    assert df['worker'].nunique() >= 1 and (df['roll_rms_rad'] > 0).all()
    again = run_sweep('sweep_test', str(tmp_path), workers=1, progress=False)
    assert again['skipped'] == 12 and again['written'] == 0
    assert len(read_table(str(tmp_path))) == 12


def test_a_worker_killed_mid_sweep_loses_no_case_and_runs_none_twice(tmp_path):
    from dask.distributed import LocalCluster
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                           dashboard_address=':0')
    try:
        result = {}
        thread = threading.Thread(target=lambda: result.update(run_sweep(
            'sweep_test', str(tmp_path), scheduler=cluster.scheduler_address, batch=1,
            progress=False)))
        thread.start()
        table = tmp_path / 'results.parquet'
        end = time.monotonic() + 300
        while time.monotonic() < end and not (table.exists() and any(table.iterdir())):
            time.sleep(0.05)
        nanny = next(iter(cluster.workers.values()))
        os.kill(nanny.process.pid, signal.SIGKILL)          # a worker dies mid-sweep
        thread.join(timeout=600)
        assert not thread.is_alive()
        df = read_table(str(tmp_path))
        assert len(df) == 12 and df['hash'].is_unique
        path, spec = load_spec('sweep_test')
        assert done_hashes(str(table)) == {c['hash'] for c in cases(spec, path)}
    finally:
        cluster.close()
