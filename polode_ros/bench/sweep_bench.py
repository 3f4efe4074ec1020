# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
``bench --sweep``: what the studies' runner costs and how far it scales.

Usage::

    bench --sweep [--spec sweep_example] [--tasks 1000] [--external] [--out DIR]

Measures, on this machine, with BLAS on one thread:

- the scheduler's overhead per task: ``--tasks`` empty tasks (one no-op case each) through
  a LocalCluster of two workers, wall time over the task count;
- the cost of one case of each scenario kind (a road, an event, a manoeuvre, the paper's
  force) for each controller of the spec, in this process after a warm-up case;
- the cost of writing one Parquet part of a batch's rows;
- the speedup of the spec's sweep on 2 local workers against 1, and beside it the machine's
  own: the same cases split over plain processes without Dask;
- with ``--external``, the same sweep submitted by address to a cluster of separate
  processes (``dask scheduler``, then ``dask worker --nworkers 2 --nthreads 1``);

and from those figures how long a 10,000-case Monte Carlo takes on 1, 2 and 64 workers, and
what bounds it there (the cases, the scheduler's task rate, the writing of results).
Writes ``bench_sweep.json`` and ``bench_sweep.md`` into DIR (``results/bench``).
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np
from polode_ros.studies import runner, sweep

KINDS = {'road': 'road C 100', 'event': 'bump', 'manoeuvre': 'lane change 80',
         'force': 'paper'}
MONTE_CARLO = 10000


def noop(case, settings):
    """Return the case as it came (an empty task's one case)."""
    return case


def task_overhead(n_tasks=1000, workers=2):
    """Return the wall seconds per empty task through a LocalCluster of ``workers``."""
    runner.run(noop, list(range(4 * workers)), None, workers=workers, batch=1,
               progress=False)                    # the cluster's start is not timed below
    start = time.perf_counter()
    _, info = runner.run(noop, list(range(n_tasks)), None, workers=workers, batch=1,
                         progress=False)
    total = time.perf_counter() - start
    # the cluster's start and stop, timed with no task, are not the scheduler's per task
    # (0 where the start varied by more than the tasks cost: a loaded machine)
    start = time.perf_counter()
    runner.run(noop, [0], None, workers=workers, batch=1, progress=False)
    fixed = time.perf_counter() - start
    return {'tasks': n_tasks, 'workers': workers, 'wall_s': total,
            'cluster_start_stop_s': fixed,
            'per_task_ms': 1e3 * max(total - fixed, 0.0) / n_tasks}


def case_costs(spec_name='sweep_example'):
    """Return the seconds of one case of each scenario kind for each controller."""
    from polode_ros.simulation.track import load_track
    path, spec = sweep.load_spec(spec_name)
    track_path, track = load_track(spec.get('track', 'study_track'))
    settings = dict(sweep.run_settings(spec), path=path, track_path=track_path)
    rows = []
    for kind, name in KINDS.items():
        scenario = next(s for s in track['scenarios'] if s['name'] == name)
        for controller, cspec in spec['controllers'].items():
            case = {'controller': controller, 'controller_spec': cspec, 'scenario': scenario,
                    'scenario_name': name, 'draw': 0}
            case['hash'] = sweep.case_hash(case)
            if not rows:
                sweep.run_case(case, settings)            # loads the kernels: not timed
            row = sweep.run_case(case, settings)
            rows.append({'kind': kind, 'scenario': name, 'controller': controller,
                         'simulated_s': row['simulated_s'], 'case_s': row['run_s'],
                         'per_simulated_s': row['run_s'] / max(row['simulated_s'], 1e-9)})
    return rows


def write_cost(rows, repeat=20):
    """Return the seconds to write one Parquet part of ``rows`` (median of ``repeat``)."""
    folder = tempfile.mkdtemp(prefix='polode_write_')
    try:
        walls = []
        for k in range(repeat):
            fresh = [dict(r, hash=f'{r["hash"]}-{k}') for r in rows]
            start = time.perf_counter()
            sweep.write_part(folder, fresh, set())
            walls.append(time.perf_counter() - start)
        return float(np.median(walls))
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def speedup(spec_name='sweep_example', worker_counts=(1, 2), scheduler=None):
    """Return the wall time of the spec's sweep for each worker count (fresh tables)."""
    out = []
    for workers in worker_counts:
        folder = tempfile.mkdtemp(prefix='polode_sweep_')
        try:
            res = sweep.run_sweep(spec_name, folder, scheduler=scheduler, workers=workers,
                                  progress=False)
            df = sweep.read_table(folder)
            out.append({'workers': res.get('workers', workers), 'cases': res['cases'],
                        'tasks': res.get('tasks'), 'batch_size': res.get('batch_size'),
                        'wall_s': res['wall_s'], 'run_s_sum': float(df['run_s'].sum()),
                        'scheduler': 'external' if scheduler else 'LocalCluster',
                        'rows': int(len(df)), 'parts': len(os.listdir(os.path.join(
                            folder, 'results.parquet'))), 'sample_row': df.iloc[0].to_dict()})
        finally:
            shutil.rmtree(folder, ignore_errors=True)
    return out


def plain_cases(spec_name, part, parts):
    """Run every ``parts``-th case of a spec from ``part`` on, in this process; print the s."""
    from polode_ros.simulation.track import load_track
    start = time.perf_counter()
    path, spec = sweep.load_spec(spec_name)
    track_path, _ = load_track(spec.get('track', 'study_track'))
    settings = dict(sweep.run_settings(spec), path=path, track_path=track_path)
    for case in sweep.cases(spec, path)[part::parts]:
        sweep.run_case(case, settings)
    print(f'{time.perf_counter() - start:.6f}')


def plain_parallel(spec_name='sweep_example', worker_counts=(1, 2)):
    """
    Return the machine's own speedup: the spec's cases split over plain processes, no Dask.

    Each process imports the package, loads the kernels and runs its share in turn (what a
    Dask worker does, without the scheduler, the nanny or the transfers), so the ratio of
    one to two is the most any runner can give here.
    """
    out = []
    env = dict(os.environ, **runner.BLAS_ENV)
    code = 'import sys; from polode_ros.bench.sweep_bench import plain_cases; ' \
           'plain_cases(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]))'
    for n in worker_counts:
        start = time.perf_counter()
        procs = [subprocess.Popen([sys.executable, '-c', code, spec_name, str(k), str(n)],
                                  env=env, stdout=subprocess.PIPE, text=True)
                 for k in range(n)]
        inner = [float(p.communicate()[0].strip().splitlines()[-1]) for p in procs]
        out.append({'workers': n, 'wall_s': time.perf_counter() - start,
                    'process_s': inner})
    return out


def external_cluster(spec_name='sweep_example', nworkers=2):
    """Start ``dask scheduler`` and ``dask worker`` as processes; sweep by address."""
    dask = os.path.join(os.path.dirname(sys.executable), 'dask')
    folder = tempfile.mkdtemp(prefix='polode_cluster_')
    file = os.path.join(folder, 'scheduler.json')
    env = dict(os.environ, **runner.WORKER_ENV)
    procs = []
    try:
        procs.append(subprocess.Popen([dask, 'scheduler', '--port', '0', '--dashboard-address',
                                       ':0', '--scheduler-file', file], env=env,
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        end = time.monotonic() + 60.0
        while not os.path.exists(file) and time.monotonic() < end:
            time.sleep(0.1)
        procs.append(subprocess.Popen([dask, 'worker', '--scheduler-file', file, '--nworkers',
                                       str(nworkers), '--nthreads', '1'], env=env,
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        with open(file, encoding='utf-8') as stream:
            address = json.load(stream)['address']
        from dask.distributed import Client
        with Client(address) as probe:
            probe.wait_for_workers(nworkers, timeout=120)
        row = speedup(spec_name, (nworkers,), scheduler=address)[0]
        row['address'] = address
        return row
    finally:
        for proc in reversed(procs):
            proc.terminate()
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()
        shutil.rmtree(folder, ignore_errors=True)


def estimate(case_s, per_task_s, write_s, efficiency=1.0, n=MONTE_CARLO,
             worker_counts=(1, 2, 64), batch=runner.MAX_BATCH):
    """
    Return the estimated wall time of ``n`` cases on each worker count, and its bound.

    The cases take n * case_s / workers, over ``efficiency`` (the measured speedup on two
    workers over two) when there is more than one; the scheduler hands out tasks one at a time
    (n / batch * per_task_s), and this process writes each task's part in turn
    (n / batch * write_s); the largest of the three bounds the sweep.
    """
    rows = []
    for w in worker_counts:
        bounds = {'cases': n * case_s / (w * (efficiency if w > 1 else 1.0)),
                  'scheduler': n / batch * per_task_s, 'writing': n / batch * write_s}
        limit = max(bounds, key=bounds.get)
        rows.append({'workers': w, 'cases': n, 'batch': batch, 'wall_s': bounds[limit],
                     'bound_by': limit, **{f'{k}_s': v for k, v in bounds.items()}})
    return rows


def markdown(res):
    """Return the benchmark's tables (markdown)."""
    o = res['overhead']
    lines = [f"scheduler overhead: {o['per_task_ms']:.2f} ms per task ({o['tasks']} empty "
             f"tasks on {o['workers']} local workers, {o['wall_s']:.2f} s; the cluster's "
             f"start and stop {o['cluster_start_stop_s']:.2f} s not counted); one Parquet "
             f"part of {res['write_rows']} rows {1e3 * res['write_s']:.1f} ms", '',
             '| scenario kind | scenario | controller | simulated [s] | case [s] | '
             's per simulated s |', '|---|---|---|---|---|---|']
    for r in res['cases']:
        lines.append(f"| {r['kind']} | {r['scenario']} | {r['controller']} | "
                     f"{r['simulated_s']:.1f} | {r['case_s']:.3f} | {r['per_simulated_s']:.3f} |")
    lines += ['', '| sweep | scheduler | workers | cases | tasks x batch | wall [s] | '
              'sum of case times [s] | speedup |', '|---|---|---|---|---|---|---|---|']
    base = res['speedup'][0]['wall_s']
    for r in res['speedup'] + ([res['external']] if res.get('external') else []):
        lines.append(f"| {res['spec']} | {r['scheduler']} | {r['workers']} | {r['cases']} | "
                     f"{r['tasks']} x {r['batch_size']} | {r['wall_s']:.1f} | "
                     f"{r['run_s_sum']:.1f} | {base / r['wall_s']:.2f} |")
    plain = res['plain']
    lines += ['', f"the machine's own speedup (the same cases split over {plain[-1]['workers']} "
              f"plain processes, no Dask): {plain[0]['wall_s']:.1f} s on one, "
              f"{plain[-1]['wall_s']:.1f} s on {plain[-1]['workers']}: "
              f"{plain[0]['wall_s'] / plain[-1]['wall_s']:.2f}x"]
    lines += ['', f"{MONTE_CARLO} cases at {res['mean_case_s']:.3f} s each (the sweep's mean "
              f"on one worker), {100 * res['efficiency_2']:.0f} % parallel efficiency (two "
              "workers' speedup over two) on more than one:",
              '', '| workers | estimate [s] | bound by | cases / scheduler / writing [s] |',
              '|---|---|---|---|']
    for r in res['estimate']:
        lines.append(f"| {r['workers']} | {r['wall_s']:.0f} | {r['bound_by']} | "
                     f"{r['cases_s']:.0f} / {r['scheduler_s']:.1f} / {r['writing_s']:.1f} |")
    return '\n'.join(lines) + '\n'


def main(argv=None):
    """Entry point of ``bench --sweep``."""
    parser = argparse.ArgumentParser(prog='bench --sweep', description=__doc__.split('\n')[1])
    parser.add_argument('--spec', default='sweep_example', help='sweep file of the speedup')
    parser.add_argument('--tasks', type=int, default=1000, help='empty tasks of the overhead')
    parser.add_argument('--external', action='store_true',
                        help='also a cluster of separate processes (dask scheduler/worker)')
    parser.add_argument('--out', default=os.path.join('results', 'bench'))
    args = parser.parse_args(argv)
    for var, value in runner.BLAS_ENV.items():
        os.environ[var] = value
    res = {'spec': args.spec, 'overhead': task_overhead(args.tasks),
           'cases': case_costs(args.spec), 'plain': plain_parallel(args.spec),
           'speedup': speedup(args.spec)}
    row = res['speedup'][0]['sample_row']
    res['write_rows'] = runner.MAX_BATCH
    res['write_s'] = write_cost([row] * runner.MAX_BATCH)
    if args.external:
        res['external'] = external_cluster(args.spec)
    one = res['speedup'][0]
    res['mean_case_s'] = one['run_s_sum'] / one['cases']
    res['efficiency_2'] = one['wall_s'] / res['speedup'][1]['wall_s'] / 2.0
    res['estimate'] = estimate(res['mean_case_s'], res['overhead']['per_task_ms'] / 1e3,
                               res['write_s'], res['efficiency_2'])
    for r in res['speedup'] + ([res['external']] if args.external else []):
        r.pop('sample_row', None)
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, 'bench_sweep.json'), 'w', encoding='utf-8') as stream:
        json.dump(res, stream, indent=1, default=str)
    text = markdown(res)
    with open(os.path.join(args.out, 'bench_sweep.md'), 'w', encoding='utf-8') as stream:
        stream.write(text)
    print(text)
    return 0


if __name__ == '__main__':
    sys.exit(main())
