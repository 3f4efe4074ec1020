# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
``study sweep``: many cases of the test track on Dask, local by default, any cluster by address.

A sweep spec (YAML, ``config/sweep_*.yaml``) lists the axes -- controllers, scenarios (a
track scenario by name, or a road of a class, speed and seed), model parameters (car-body
mass scale, top-mount position B, damper bounds, actuator lag tau) -- and a plan: the full
product, or a sample of it (``random`` or Latin hypercube ``lhs``, with a seed).  Every case
is a plain mapping of its inputs with a stable hash (sha256 of its canonical JSON).

The runner starts a ``LocalCluster`` (one process per core, one thread each, BLAS on one
thread) unless given a scheduler address, submits the cases in batches (tasks large enough
that the scheduler is not the bottleneck) and writes each finished batch as one part of a
Parquet dataset (``results.parquet/part-*.parquet``: one table, one row per case with its
inputs, hash, every track metric, run time and worker).  A rerun reads the hashes already
there and skips them; a task whose worker dies is retried by the scheduler, and the writer
drops a hash it has already written, so the table holds every case exactly once.
"""

import hashlib
import itertools
import json
import os
import time

import numpy as np
from polode_ros.errors import ConfigError

AXES = ('controller', 'scenario', 'mass_scale', 'mount_b', 'damper_bounds', 'actuator_tau')


def _canonical(value):
    """Return ``value`` with every number a float (1 and 1.0 are the same input)."""
    if isinstance(value, dict):
        return {str(k): _canonical(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_canonical(v) for v in value]
    if isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool):
        return float(value)
    return value


def case_hash(case):
    """Return the stable hash of a case's inputs (sha256 of its canonical JSON), 16 hex."""
    text = json.dumps(_canonical(case), sort_keys=True, separators=(',', ':'))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def load_spec(name):
    """Read and check a sweep spec (a config name or a path); return (path, mapping)."""
    from polode_ros.models import read_config
    path, spec = read_config(name, ('model', 'controllers', 'scenarios'))
    for key in spec.get('parameters') or {}:
        if key not in AXES:
            raise ConfigError(path, f'parameters.{key}', f'expected one of {AXES[2:]}')
    plan = spec.get('plan') or {'kind': 'product'}
    if plan.get('kind', 'product') not in ('product', 'random', 'lhs'):
        raise ConfigError(path, 'plan.kind', 'expected product, random or lhs')
    return path, spec


def _scenarios(spec, path):
    """Return the scenario entries of a spec: track names, and roads by class/speed/seed."""
    from polode_ros.simulation.track import load_track
    out = []
    track = None
    for entry in spec['scenarios']:
        if isinstance(entry, str):
            if track is None:
                _, track = load_track(spec.get('track', 'study_track'))
            found = next((s for s in track['scenarios'] if s['name'] == entry), None)
            if found is None:
                raise ConfigError(path, 'scenarios', f'no track scenario {entry!r}')
            out.append(found)
        elif isinstance(entry, dict) and 'roads' in entry:
            r = entry['roads']
            for cls, speed, seed in itertools.product(r['class'], r['speed_kmh'], r['seed']):
                out.append({'name': f'road {cls} {speed:g} #{seed}',
                            'road': {'class': cls, 'speed_kmh': float(speed), 'seed': int(seed)},
                            'duration': float(entry.get('duration', 10.0))})
        else:
            raise ConfigError(path, 'scenarios', 'expected a track scenario name or '
                              '{roads: {class: [..], speed_kmh: [..], seed: [..]}}')
    return out


def cases(spec, path='<sweep>'):
    """Return every case of the spec's plan (a list of mappings, each with its ``hash``)."""
    axes = {'controller': list(spec['controllers']), 'scenario': _scenarios(spec, path)}
    for key, values in (spec.get('parameters') or {}).items():
        axes[key] = list(values)
    names = list(axes)
    plan = spec.get('plan') or {'kind': 'product'}
    kind = plan.get('kind', 'product')
    if kind == 'product':
        picks = itertools.product(*(range(len(axes[k])) for k in names))
    else:
        n, seed = int(plan['n']), int(plan.get('seed', 0))
        sizes = np.array([len(axes[k]) for k in names])
        if kind == 'random':
            u = np.random.default_rng(seed).random((n, len(names)))
        else:
            from scipy.stats import qmc
            u = qmc.LatinHypercube(d=len(names), seed=seed).random(n)
        picks = [tuple(int(v) for v in row) for row in np.minimum((u * sizes).astype(int),
                                                                  sizes - 1)]
    out, seen = [], set()
    for pick in picks:
        case = {k: axes[k][i] for k, i in zip(names, pick)}
        case['controller_spec'] = spec['controllers'][case['controller']]
        case['scenario_name'] = case['scenario']['name']
        case['hash'] = case_hash({k: v for k, v in case.items() if k != 'scenario_name'})
        if case['hash'] not in seen:          # a sample may draw a case twice: run it once
            seen.add(case['hash'])
            out.append(case)
    return out


def run_case(case, settings):
    """Run one case; return its row: the inputs, the hash, every track metric, time, worker."""
    import socket
    from polode_ros.control.factory import build_controller
    from polode_ros.mechanics.dynamics import report
    from polode_ros.models import load_model, load_variant
    from polode_ros.simulation.analysis import series
    from polode_ros.simulation.metrics import track_metrics
    from polode_ros.simulation.simulate import simulate
    from polode_ros.simulation.track import build_inputs
    start = time.perf_counter()
    model = settings['model']
    ideal = load_model(model)
    tau = float(case.get('actuator_tau', 0.0) or 0.0)
    changed = (case.get('mass_scale', 1.0) != 1.0 or case.get('mount_b') is not None
               or tau > 0.0)
    plant = ideal
    if changed:
        fields = {'type': 'lagged_damper', 'time_constant': tau} if tau > 0.0 else None
        plant = load_variant(model, fields, f"sweep_{case['hash']}",
                             float(case.get('mass_scale', 1.0)), case.get('mount_b'))
    spec = dict(case['controller_spec'])
    if case.get('damper_bounds') is not None:
        lo, hi = (float(v) for v in case['damper_bounds'])
        spec['bounds'] = {d: [lo, hi] for d in ideal.dampers}
    if plant is not ideal:
        # the controller models the car it is tuned for: the ideal, nominal model
        from polode_ros.control.actuated import driven_policy
        ctl = build_controller(ideal, spec, settings['path'])
        policy = driven_policy(ctl, plant, float(settings['control_period']))
    else:
        ctl = build_controller(ideal, spec, settings['path'])
        policy = ctl.policy()
    inputs, duration = build_inputs(plant, case['scenario'], settings['track_path'],
                                    settings.get('quick', False))
    traj = simulate(plant, duration, float(settings['step']), inputs, policy,
                    control_period=float(settings['control_period']), stop_on_failure=True)
    s = series(traj)
    rep = report(plant, s['q'], s['qdot'], traj.u, traj.x, traj.force)
    row = {'hash': case['hash'], 'controller': case['controller'],
           'scenario': case['scenario_name'],
           'mass_scale': float(case.get('mass_scale', 1.0)),
           'mount_b_x': float(case['mount_b'][0]) if case.get('mount_b') else np.nan,
           'mount_b_y': float(case['mount_b'][1]) if case.get('mount_b') else np.nan,
           'damper_u_min': float(case['damper_bounds'][0]) if case.get('damper_bounds')
           else np.nan,
           'damper_u_max': float(case['damper_bounds'][1]) if case.get('damper_bounds')
           else np.nan,
           'actuator_tau_s': tau, 'failure': traj.failure or '',
           'simulated_s': float(traj.t[-1])}
    row.update({k: float(v) for k, v in track_metrics(
        traj, s, rep, settle=float(settings.get('settle', 2.0))).items()})
    row['run_s'] = time.perf_counter() - start
    row['worker'] = f'{socket.gethostname()}:{os.getpid()}'
    return row


def run_batch(batch, settings):
    """Run a batch of cases in one task (BLAS on one thread); return their rows."""
    for var in ('OPENBLAS_NUM_THREADS', 'OMP_NUM_THREADS', 'MKL_NUM_THREADS'):
        os.environ.setdefault(var, '1')
    return [run_case(case, settings) for case in batch]


def done_hashes(table):
    """Return the hashes already in the Parquet dataset folder ``table`` (empty if none)."""
    import pyarrow.dataset as ds
    if not os.path.isdir(table) or not any(f.endswith('.parquet') for f in os.listdir(table)):
        return set()
    return set(ds.dataset(table, format='parquet').to_table(columns=['hash'])
               .column('hash').to_pylist())


def write_part(table, rows, written):
    """Write the rows not yet in the table as one new part file; return how many."""
    import pyarrow as pa
    import pyarrow.parquet as pq
    fresh = [r for r in rows if r['hash'] not in written]
    if not fresh:
        return 0
    os.makedirs(table, exist_ok=True)
    keys = sorted({k for r in fresh for k in r})
    cols = {k: [r.get(k, np.nan if k not in ('failure', 'worker') else '') for r in fresh]
            for k in keys}
    name = os.path.join(table, f'part-{time.time_ns()}-{os.getpid()}.parquet')
    pq.write_table(pa.table(cols), name + '.tmp', compression='zstd')
    os.replace(name + '.tmp', name)           # a part is there whole or not at all
    written.update(r['hash'] for r in fresh)
    return len(fresh)


def run_sweep(name, out, scheduler=None, workers=None, batch=None, quick=False,
              progress=True):
    """
    Run a sweep spec on Dask; return a summary (cases, skipped, written, wall, address).

    ``scheduler``: a running cluster's address (``tcp://HOST:8786``); none starts a
    LocalCluster of ``workers`` processes (the core count by default), one thread each.
    """
    from dask.distributed import as_completed, Client, LocalCluster
    from polode_ros.simulation.track import load_track
    path, spec = load_spec(name)
    track_path, _ = load_track(spec.get('track', 'study_track'))
    settings = {'model': spec['model'], 'path': path, 'track_path': track_path,
                'step': spec.get('step', 0.001), 'control_period':
                spec.get('control_period', 0.005), 'settle': spec.get('settle', 2.0),
                'quick': quick}
    todo = cases(spec, path)
    table = os.path.join(out, 'results.parquet')
    written = done_hashes(table)
    pending = [c for c in todo if c['hash'] not in written]
    size = batch or max(1, min(8, len(pending) // (4 * (workers or os.cpu_count() or 1)) or 1))
    batches = [pending[k:k + size] for k in range(0, len(pending), size)]
    start = time.perf_counter()
    cluster = None
    if scheduler is None:
        cluster = LocalCluster(n_workers=workers or os.cpu_count(), threads_per_worker=1,
                               processes=True, dashboard_address=':0',
                               env={'OPENBLAS_NUM_THREADS': '1', 'OMP_NUM_THREADS': '1',
                                    'MKL_NUM_THREADS': '1'})
    client = Client(cluster if cluster is not None else scheduler)
    summary = {'cases': len(todo), 'skipped': len(todo) - len(pending), 'written': 0,
               'batches': len(batches), 'batch_size': size,
               'dashboard': client.dashboard_link, 'scheduler': client.scheduler.address}
    if progress:
        print(f'sweep: {len(pending)} of {len(todo)} cases to run in {len(batches)} tasks; '
              f'dashboard {client.dashboard_link}', flush=True)
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=len(pending), unit='case', disable=None)
    try:
        futures = client.map(run_batch, batches, settings=settings, pure=False, retries=2)
        for future in as_completed(futures):
            rows = future.result()
            summary['written'] += write_part(table, rows, written)
            if bar is not None:
                bar.update(len(rows))
    finally:
        if bar is not None:
            bar.close()
        client.close()
        if cluster is not None:
            cluster.close()
    summary['wall_s'] = time.perf_counter() - start
    with open(os.path.join(out, 'sweep.json'), 'w', encoding='utf-8') as stream:
        json.dump(summary, stream, indent=1)
    return summary


def read_table(out):
    """Return the sweep's rows (a pandas DataFrame) from ``out/results.parquet``."""
    import pyarrow.dataset as ds
    return ds.dataset(os.path.join(out, 'results.parquet'), format='parquet').to_table() \
        .to_pandas()


SWEPT = (('mass_scale', 'car-body mass scale'), ('actuator_tau_s', 'actuator lag tau, s'),
         ('mount_b_x', 'mount B x, m'), ('damper_u_max', 'damper u_max, N s/m'))


def summarize(out, metrics=('roll_rms_rad', 'seat_vertical_acc_wk_rms_m_s2')):
    """
    Write ``table.md``, box plots of each metric per controller, and a tornado chart.

    The tornado: per controller and swept parameter, the change of the metric's median from
    the parameter's lowest to its highest value (the other axes pooled).
    """
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    df = read_table(out)
    ok = df[df['failure'] == '']
    ctls = sorted(df['controller'].unique())
    lines = [f'{len(df)} cases ({len(df) - len(ok)} left their range), '
             f'{df["run_s"].sum():.0f} s of run time on {df["worker"].nunique()} workers.', '',
             '| controller | cases | ' + ' | '.join(f'{m} median [p10, p90]' for m in metrics)
             + ' |', '|---' * (len(metrics) + 2) + '|']
    for c in ctls:
        sub = ok[ok['controller'] == c]
        cells = [f'{sub[m].median():.4g} [{sub[m].quantile(0.1):.4g}, '
                 f'{sub[m].quantile(0.9):.4g}]' for m in metrics]
        lines.append(f'| {c} | {len(sub)} | ' + ' | '.join(cells) + ' |')
    swept = [(k, label) for k, label in SWEPT if k in ok and ok[k].nunique() > 1]
    tornado = {}
    for c in ctls:
        sub = ok[ok['controller'] == c]
        for m in metrics:
            for k, label in swept:
                lo, hi = sub[k].min(), sub[k].max()
                tornado[(c, m, label)] = (sub[sub[k] == hi][m].median()
                                          - sub[sub[k] == lo][m].median())
    if tornado:
        lines += ['', '| controller | metric | parameter | median change, low -> high |',
                  '|---|---|---|---|']
        lines += [f'| {c} | {m} | {label} | {v:+.4g} |' for (c, m, label), v in tornado.items()]
    with open(os.path.join(out, 'table.md'), 'w', encoding='utf-8') as stream:
        stream.write('\n'.join(lines) + '\n')
    for m in metrics:
        fig, ax = plt.subplots(figsize=(1.5 + 1.2 * len(ctls), 3.5))
        ax.boxplot([ok[ok['controller'] == c][m].to_numpy() for c in ctls])
        ax.set_xticks(range(1, len(ctls) + 1), ctls, fontsize=7)
        ax.set_ylabel(m)
        fig.tight_layout()
        fig.savefig(os.path.join(out, f'box_{m}.png'), dpi=110)
        plt.close(fig)
    if tornado:
        fig, axes = plt.subplots(1, len(metrics), figsize=(5 * len(metrics), 3.5),
                                 squeeze=False)
        for ax, m in zip(axes[0], metrics):
            items = [(f'{c}: {label}', v) for (c, mm, label), v in tornado.items() if mm == m]
            ax.barh([i for i, _ in items], [v for _, v in items])
            ax.set_title(f'{m}: median change, low -> high', fontsize=8)
            ax.tick_params(labelsize=6)
        fig.tight_layout()
        fig.savefig(os.path.join(out, 'tornado.png'), dpi=110)
        plt.close(fig)
    return '\n'.join(lines)
