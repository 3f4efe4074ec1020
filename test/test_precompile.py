# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The kernels compiled once into the cache: by set-up and by the colcon install."""

import glob
import os

from polode_ros import precompile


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
    assert list(procs)[:2] == ['engine', 'engine_complex']    # first what everything needs
    assert set(procs) == set(precompile.PARTS)
    for part in precompile.PARTS:          # each worker's own line passed on, and its end
        assert f'{part}: working' in said
        assert any(s.startswith(f'{part}: done in ') or s.startswith(f'{part}: failed in ')
                   for s in said), part


def test_deferred_parts_are_left_out_and_what_they_need_counts_as_there(monkeypatch):
    import subprocess
    import sys
    started = []

    def worker(part):
        started.append(part)
        return subprocess.Popen([sys.executable, '-c', 'pass'], stdout=subprocess.DEVNULL,
                                stderr=subprocess.PIPE, text=True)
    monkeypatch.setattr(precompile, '_worker', worker)
    assert precompile.compile_parallel(2, lambda text: None, ('controllers', 'mr')) == []
    assert started == ['controllers', 'mr']     # their engine and solvers: not asked for


def test_an_unknown_part_to_defer_is_one_line(capsys):
    import pytest
    with pytest.raises(SystemExit) as stop:
        precompile.main(['--defer', 'sensors,bogus'])
    assert stop.value.code == 2
    assert "--defer: no part 'bogus'" in capsys.readouterr().err


def test_the_python_entry_points_reuse_the_precompiled_kernels():
    """Read-only and broadcast rows (a report's, a bag's) need no version precompile lacks."""
    import subprocess
    import sys
    code = """
import numpy as np
from polode_ros import precompile
precompile.compile_all()                 # loads, or compiles where the cache is cold
made = {name: set(d.signatures) for name, d in precompile.dispatchers().items()}
from polode_ros.mechanics import dynamics
from polode_ros.models import load_model
mech = load_model('half_car_dass')
x = np.broadcast_to(mech.state_at(mech.q0[mech.ind], np.full(mech.ni, 0.05)), (3, mech.nx))
force = np.zeros(len(mech.forces))
force.setflags(write=False)              # as np.frombuffer gives a message's arrays
qd = np.broadcast_to(mech.q0[mech.dep], (3, mech.dep.size))
dynamics.evaluate(mech, x, force, qd)
q = mech.solve_dependent(x[:, :mech.ni], qd)
dynamics.report(mech, q, np.zeros_like(q), mech.u_nominal, x, force)
new = {name: [str(s) for s in set(d.signatures) - made[name]]
       for name, d in precompile.dispatchers().items() if set(d.signatures) - made[name]}
print(new)
"""
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         check=True).stdout.strip().splitlines()[-1]
    assert out == '{}', out


def test_every_kernel_a_module_calls_is_run_by_compile_all_in_a_fresh_process():
    # a kernel precompile never calls stays out of the cache, and a node's first start
    # then says it compiles (a fresh clone's start-up errors got that second line once:
    # the chain-rule H's kernel); in a process of its own (the other tests here compile
    # kernels of their own), every kernel compile_all leaves without a signature must be
    # a callee of another kernel, compiled inside it
    import ast
    import inspect
    import subprocess
    import sys
    code = ('from polode_ros import precompile\n'
            'precompile.compile_all()\n'
            'print([n for n, f in precompile.dispatchers().items() if not f.signatures])\n')
    run = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         timeout=600, env=dict(os.environ, OPENBLAS_NUM_THREADS='1'))
    assert run.returncode == 0, run.stderr
    unrun = ast.literal_eval(run.stdout.strip().splitlines()[-1])
    sources = {n: inspect.getsource(f.py_func) for n, f in precompile.dispatchers().items()}
    alone = [n for n in unrun
             if not any(n.rsplit('.', 1)[1] + '(' in src for m, src in sources.items()
                        if m != n)]
    assert alone == []
