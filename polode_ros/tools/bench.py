# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
``bench``: how many times faster than real time the offline scenarios run (one core).

Usage::

    bench [--repeat N] [--out DIR]

Pins the process to one CPU and BLAS to one thread, runs each 15 s scenario N times after a
warm-up (numba's compiled kernels are loaded from cache, not timed), and writes
``bench.json`` and ``bench.md`` (median and p99 of the wall time per run, real-time factor,
machine and versions) into DIR (``results/bench``).
"""

import argparse
import json
import os
import platform
import sys
import time

import numpy as np

THREAD_VARS = ('OPENBLAS_NUM_THREADS', 'OMP_NUM_THREADS', 'MKL_NUM_THREADS')

SCENARIOS = ['scenario_free', 'scenario_mdss_locked']


def pin_one_thread(argv):
    """Re-run this command with BLAS on one thread if it is not (set before numpy loads)."""
    if all(os.environ.get(v) == '1' for v in THREAD_VARS):
        return
    env = dict(os.environ, **dict.fromkeys(THREAD_VARS, '1'))
    os.execve(sys.executable, [sys.executable, '-m', 'polode_ros.tools.bench'] + argv, env)


def machine_info():
    """Machine and library versions, printed with every benchmark table."""
    import numba
    import scipy
    return {'python': platform.python_version(), 'machine': platform.machine(),
            'processor': platform.processor() or platform.machine(),
            'cpus': os.cpu_count(), 'numpy': np.__version__, 'scipy': scipy.__version__,
            'numba': numba.__version__,
            'affinity': sorted(os.sched_getaffinity(0)) if hasattr(os, 'sched_getaffinity')
            else None}


def time_scenario(name, repeat):
    """Wall times (s) of ``repeat`` runs of a scenario's plant, after one warm-up run."""
    from polode_ros.simulation.scenario import load_scenario
    from polode_ros.simulation.simulate import ConstantDamping, simulate
    sc = load_scenario(name)
    policy = ConstantDamping(sc.damping)
    simulate(sc.mech, 0.5, sc.step, sc.force, policy)
    walls = []
    for _ in range(repeat):
        start = time.perf_counter()
        simulate(sc.mech, sc.duration, sc.step, sc.force, policy)
        walls.append(time.perf_counter() - start)
    return sc, np.array(walls)


def main(argv=None):
    """Entry point of the ``bench`` executable."""
    parser = argparse.ArgumentParser(prog='bench', description=__doc__.split('\n')[0])
    parser.add_argument('--repeat', type=int, default=5)
    parser.add_argument('--out', default=os.path.join('results', 'bench'))
    args = parser.parse_args(argv)
    pin_one_thread(sys.argv[1:] if argv is None else list(argv))
    if hasattr(os, 'sched_setaffinity'):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    rows = []
    for name in SCENARIOS:
        sc, walls = time_scenario(name, args.repeat)
        med, p99 = float(np.median(walls)), float(np.percentile(walls, 99))
        rows.append({'scenario': sc.name, 'model': sc.mech.name, 'duration_s': sc.duration,
                     'step_s': sc.step, 'runs': args.repeat, 'wall_median_s': med,
                     'wall_p99_s': p99, 'real_time_factor_median': sc.duration / med,
                     'step_us_median': med / (sc.duration / sc.step) * 1e6})
    info = machine_info()
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, 'bench.json'), 'w', encoding='utf-8') as stream:
        json.dump({'machine': info, 'offline': rows}, stream, indent=2)
    lines = ['| scenario | model | step | wall median [s] | wall p99 [s] | x real time | '
             'us/step |', '|---|---|---|---|---|---|---|']
    for r in rows:
        lines.append(f"| {r['scenario']} | {r['model']} | {r['step_s'] * 1e3:g} ms | "
                     f"{r['wall_median_s']:.3f} | {r['wall_p99_s']:.3f} | "
                     f"{r['real_time_factor_median']:.1f} | {r['step_us_median']:.1f} |")
    lines.append('')
    lines.append('machine: ' + ', '.join(f'{k} {v}' for k, v in info.items()))
    text = '\n'.join(lines) + '\n'
    with open(os.path.join(args.out, 'bench.md'), 'w', encoding='utf-8') as stream:
        stream.write(text)
    print(text)
    return 0


if __name__ == '__main__':
    sys.exit(main())
