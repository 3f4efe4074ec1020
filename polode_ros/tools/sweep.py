# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
``study sweep``: many cases of the test track on Dask, local by default, any cluster by address.

A sweep spec (YAML, ``config/sweep_*.yaml``) lists the axes -- controllers, scenarios (a
track scenario by name, or a road of a class, speed and seed), model parameters (car-body
mass scale, top-mount position B, damper bounds, actuator lag tau) -- and a plan: the full
product, or a sample of it (``random`` or Latin hypercube ``lhs``, with a seed).  Every case
is a plain mapping of its inputs with a stable hash (sha256 of its canonical JSON).

The cases run on the package's runner (:mod:`polode_ros.tools.runner`: a ``LocalCluster``,
one process per core, unless given a scheduler address; batches of cases per task), and
each finished batch is written as one part of a Parquet dataset
(``results.parquet/part-*.parquet``: one table, one row per case with its inputs, hash,
every track metric, run time and worker).  A rerun reads the hashes already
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
    """Run one case (a runner task's case); return its row: inputs, hash, metrics, worker."""
    import socket
    from polode_ros.control.actuated import driven_policy
    from polode_ros.control.factory import build_controller
    from polode_ros.models import load_model, load_variant
    from polode_ros.simulation.track import run_scenario
    start = time.perf_counter()
    model = settings['model']
    ideal = load_model(model)
    tau = float(case.get('actuator_tau', 0.0) or 0.0)
    plant = ideal
    if case.get('mass_scale', 1.0) != 1.0 or case.get('mount_b') is not None or tau > 0.0:
        fields = {'type': 'lagged_damper', 'time_constant': tau} if tau > 0.0 else None
        plant = load_variant(model, fields, f"sweep_{case['hash']}",
                             float(case.get('mass_scale', 1.0)), case.get('mount_b'))
    spec = dict(case['controller_spec'])
    if case.get('damper_bounds') is not None:
        lo, hi = (float(v) for v in case['damper_bounds'])
        spec['bounds'] = {d: [lo, hi] for d in ideal.dampers}
    # the controller models the car it is tuned for: the ideal, nominal model
    ctl = build_controller(ideal, spec, settings['path'])
    policy = driven_policy(ctl, plant, float(settings['control_period']))
    _, _, metrics = run_scenario(plant, policy, case['scenario'], settings['track_path'],
                                 settings['step'], settings['control_period'],
                                 settings['settle'], settings['quick'])
    mount, bounds = case.get('mount_b'), case.get('damper_bounds')
    row = {'hash': case['hash'], 'controller': case['controller'],
           'scenario': case['scenario_name'],
           'mass_scale': float(case.get('mass_scale', 1.0)),
           'mount_b_x': float(mount[0]) if mount else np.nan,
           'mount_b_y': float(mount[1]) if mount else np.nan,
           'damper_u_min': float(bounds[0]) if bounds else np.nan,
           'damper_u_max': float(bounds[1]) if bounds else np.nan,
           'actuator_tau_s': tau}
    row.update({k: (v if isinstance(v, str) else float(v)) for k, v in metrics.items()
                if k != 'failure'})
    row['failure'] = metrics['failure'] or ''
    row['run_s'] = time.perf_counter() - start
    row['worker'] = f'{socket.gethostname()}:{os.getpid()}'
    return row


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
    Run a sweep spec on the runner; return a summary (cases, skipped, written, wall, ...).

    ``scheduler``: a running cluster's address (``tcp://HOST:8786``); none starts a
    LocalCluster of ``workers`` processes (the core count by default), one thread each.
    """
    from polode_ros.simulation.track import load_track
    from polode_ros.tools import runner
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
    summary = {'cases': len(todo), 'skipped': len(todo) - len(pending), 'written': 0}

    def landed(_, rows):
        summary['written'] += write_part(table, rows, written)

    if pending:
        _, info = runner.run(run_case, pending, settings, scheduler, workers, batch,
                             on_batch=landed, progress=progress,
                             describe=lambda c: f"{c['controller']}, {c['scenario_name']}")
        summary.update(info)
    os.makedirs(out, exist_ok=True)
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
