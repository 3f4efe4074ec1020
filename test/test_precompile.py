# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The kernels compiled once into the cache: by set-up and by the colcon install."""

import glob
import os

from polode_ros.tools import precompile


def test_compile_all_leaves_every_kernel_cached():
    done = precompile.compile_all()
    assert set(precompile.node_kernels()) <= set(done)
    assert precompile.cached()
    assert 'polode_ros.mechanics.kernel.evaluate_one' in precompile.node_kernels()


def test_the_colcon_install_carries_the_compiled_kernels(install_prefix):
    site = glob.glob(os.path.join(str(install_prefix), 'lib', 'python3*', 'site-packages'))[0]
    index = glob.glob(os.path.join(site, 'polode_ros', '**', '__pycache__', '*.nbi'),
                      recursive=True)
    names = {os.path.basename(p).split('-')[0] for p in index}
    assert {'kernel.ros2_run', 'dynamics.linearized_problem'} <= names, names


def test_the_parts_run_after_what_they_need_and_never_more_than_jobs_at_once(monkeypatch):
    """The scheduler of compile_parallel, with workers that only report and exit."""
    import subprocess
    import sys
    procs = {}

    def worker(part):
        # at each start: what it needs has exited, and at most one other is running
        assert all(procs[need].poll() is not None for need in precompile.AFTER[part]), part
        assert sum(p.poll() is None for p in procs.values()) <= 1, part
        code = 1 if part == 'solvers' else 0
        procs[part] = subprocess.Popen(
            [sys.executable, '-c', 'import sys, time; time.sleep(0.3); '
             f"print('precompile: {part}: working', file=sys.stderr); sys.exit({code})"],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        return procs[part]
    monkeypatch.setattr(precompile, '_worker', worker)
    said = []
    failed = precompile.compile_parallel(2, said.append)
    assert failed == ['solvers']           # reported; what comes after it still ran
    assert list(procs)[:2] == ['engine', 'solvers'] and set(procs) == set(precompile.PARTS)
    for part in precompile.PARTS:          # each worker's own line passed on, and its end
        assert f'{part}: working' in said
        assert any(s.startswith(f'{part}: done in ') or s.startswith(f'{part}: failed in ')
                   for s in said), part
