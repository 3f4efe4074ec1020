# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
``study sweep``: many cases of the test track on Dask, local by default, any cluster by address.

A sweep spec (YAML, ``config/sweep_*.yaml``) lists the axes -- controllers, scenarios (a
track scenario by name, or a road of a class, speed and seed), model parameters (car-body
mass scale, top-mount position B, damper bounds, actuator lag tau) -- and a plan: the full
product, or a sample of it (``random`` or Latin hypercube ``lhs``, with a seed).  Every case
is a plain mapping of its inputs with a stable hash (sha256 of its canonical JSON).

The cases run on the package's runner (:mod:`polode_ros.studies.runner`: a ``LocalCluster``,
one process per core, unless given a scheduler address; batches of cases per task), and
each finished batch is written as one part of a Parquet dataset
(``results.parquet/part-*.parquet``: one table, one row per case with its inputs, hash,
every track metric, its start time, run time and worker).  A rerun reads the hashes already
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
REQUIRED = ('model', 'controllers', 'scenarios')
OPTIONAL = ('track', 'step', 'control_period', 'settle', 'parameters', 'plan', 'paper',
            'reference')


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
    from polode_ros.control.factory import check_keys
    from polode_ros.mechanics.elements.schema import number
    path, spec = read_config(name, REQUIRED, OPTIONAL)
    for key in ('step', 'control_period', 'settle'):
        if key in spec:
            number(spec[key], key, path, positive=key != 'settle', nonneg=True)
    for key, values in (spec.get('parameters') or {}).items():
        if key not in AXES:
            raise ConfigError(path, f'parameters.{key}', f'expected one of {AXES[2:]}')
        if not isinstance(values, list) or not values:
            raise ConfigError(path, f'parameters.{key}', 'expected a list of values')
    plan = spec.get('plan') or {'kind': 'product'}
    if plan.get('kind', 'product') not in ('product', 'random', 'lhs'):
        raise ConfigError(path, 'plan.kind', 'expected product, random or lhs')
    if plan.get('kind', 'product') != 'product' and not (isinstance(plan.get('n'), int)
                                                         and plan['n'] > 0):
        raise ConfigError(path, 'plan.n', 'expected the number of draws, a positive integer')
    if not isinstance(spec['controllers'], dict) or not spec['controllers']:
        raise ConfigError(path, 'controllers', 'expected a mapping of names to controllers')
    for key, controller in spec['controllers'].items():
        check_keys(controller, path, f'controllers.{key}')
    for key in ('paper', 'reference'):
        if key in spec and spec[key] not in spec['controllers']:
            raise ConfigError(path, key, f'{spec[key]!r} is not one of the controllers')
    if not _scenarios(spec, path):
        raise ConfigError(path, 'scenarios', 'empty: expected track scenario names or roads')
    return path, spec


def _scenarios(spec, path):
    """Return the scenario entries of a spec: track names, and roads by class/speed/seed."""
    from polode_ros.mechanics.elements.schema import number
    from polode_ros.simulation import road
    from polode_ros.simulation.track import load_track
    if not isinstance(spec['scenarios'], list):
        raise ConfigError(path, 'scenarios', 'expected a list of track scenario names or roads')
    out = []
    track = None
    for index, entry in enumerate(spec['scenarios']):
        if isinstance(entry, str):
            if track is None:
                _, track = load_track(spec.get('track', 'study_track'))
            found = next((s for s in track['scenarios'] if s['name'] == entry), None)
            if found is None:
                raise ConfigError(path, 'scenarios', f'no track scenario {entry!r}')
            out.append(found)
        elif isinstance(entry, dict) and 'roads' in entry:
            where = f'scenarios[{index}]'
            if set(entry) - {'roads', 'duration'}:
                raise ConfigError(path, f'{where}.{sorted(set(entry) - {"roads", "duration"})[0]}',
                                  'not a key of a road scenario (its keys: roads, duration)')
            r = entry['roads']
            if (not isinstance(r, dict) or set(r) != {'class', 'speed_kmh', 'seed'}
                    or not all(isinstance(v, list) and v for v in r.values())):
                raise ConfigError(path, f'{where}.roads', 'expected {class: [..], speed_kmh: '
                                  '[..], seed: [..]}, each a non-empty list')
            duration = number(entry.get('duration', 10.0), f'{where}.duration', path,
                              positive=True)
            for cls, speed, seed in itertools.product(r['class'], r['speed_kmh'], r['seed']):
                if cls not in road.CLASSES:
                    raise ConfigError(path, f'{where}.roads.class', f'{cls!r}: expected A-H')
                speed = number(speed, f'{where}.roads.speed_kmh', path, positive=True)
                if isinstance(seed, bool) or not isinstance(seed, int):
                    raise ConfigError(path, f'{where}.roads.seed', f'{seed!r}: expected an '
                                      'integer')
                out.append({'name': f'road {cls} {speed:g} #{seed}',
                            'road': {'class': cls, 'speed_kmh': speed, 'seed': seed},
                            'duration': duration})
        else:
            raise ConfigError(path, 'scenarios', 'expected a track scenario name or '
                              '{roads: {class: [..], speed_kmh: [..], seed: [..]}}')
    return out


def run_settings(spec, quick=False):
    """Return what every case of a spec shares: model, step, control period, settle, quick."""
    return {'model': spec['model'], 'step': float(spec.get('step', 0.001)),
            'control_period': float(spec.get('control_period', 0.005)),
            'settle': float(spec.get('settle', 2.0)), 'quick': bool(quick)}


def cases(spec, path='<sweep>', quick=False):
    """
    Return every case of the spec's plan (a list of mappings, each with its ``hash``).

    The plan draws the scenario and the model parameters: every combination (``product``)
    or ``n`` draws (``random``, or ``lhs``: a Latin hypercube over the axes' indices, with
    ``seed``); every controller runs each draw, so that controllers are compared on the
    same roads and cars (``draw`` numbers them).  The hash covers the case's inputs and
    what it shares with the others (:func:`run_settings`): a case whose run would differ
    has another hash.
    """
    axes = {'scenario': _scenarios(spec, path)}
    for key, values in (spec.get('parameters') or {}).items():
        axes[key] = list(values)
    names = list(axes)
    plan = spec.get('plan') or {'kind': 'product'}
    kind = plan.get('kind', 'product')
    if kind == 'product':
        picks = list(itertools.product(*(range(len(axes[k])) for k in names)))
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
        picks = list(dict.fromkeys(picks))   # a sample may draw a combination twice: once
    shared = run_settings(spec, quick)
    out = []
    for draw, pick in enumerate(picks):
        for controller, controller_spec in spec['controllers'].items():
            case = {'controller': controller, 'controller_spec': controller_spec}
            case.update({k: axes[k][i] for k, i in zip(names, pick)})
            case['hash'] = case_hash(dict(case, run=shared))
            case['scenario_name'] = case['scenario']['name']
            case['draw'] = draw
            out.append(case)
    return out


def run_case(case, settings):
    """Run one case (a runner task's case); return its row: inputs, hash, metrics, worker."""
    import socket
    from polode_ros.control.actuated import driven_policy
    from polode_ros.control.factory import build_controller
    from polode_ros.models import load_model, load_variant
    from polode_ros.simulation.track import run_scenario
    started, start = time.time(), time.perf_counter()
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
    row = {'hash': case['hash'], 'draw': case['draw'], 'controller': case['controller'],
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
    row['started_unix_s'] = started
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
    from polode_ros.studies import runner
    path, spec = load_spec(name)
    track_path, _ = load_track(spec.get('track', 'study_track'))
    settings = dict(run_settings(spec, quick), path=path, track_path=track_path)
    todo = cases(spec, path, quick)
    table = os.path.join(out, 'results.parquet')
    written = done_hashes(table)
    pending = [c for c in todo if c['hash'] not in written]
    paper, ref = roles(spec)
    summary = {'cases': len(todo), 'skipped': len(todo) - len(pending), 'written': 0,
               'controllers': list(spec['controllers']), 'paper': paper, 'reference': ref}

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
         ('mount_b_x', 'mount B x, m'), ('mount_b_y', 'mount B y, m'),
         ('damper_u_min', 'damper u_min, N s/m'), ('damper_u_max', 'damper u_max, N s/m'))
# the headline figures of the summary: (label, track figure, how per-element figures combine)
HEADLINE = (('roll RMS', 'roll_rms_rad', None),
            ('roll rate RMS', 'roll_rate_rms_rad_s', None),
            ('seat a_z W_k', 'seat_vertical_acc_wk_rms_m_s2', None),
            ('roll acc. W_e', 'roll_acc_we_rms_rad_s2', None),
            ('tire load ratio', 'dynamic_load_ratio', 'mean'),
            ('travel peak', 'travel_peak_m', 'max'))
TORNADO = ('roll RMS', 'seat a_z W_k')


def roles(spec):
    """
    Return (paper, reference) controller names of a sweep spec.

    ``paper``: the spec's ``paper`` entry, else its first successive-linearization LQR;
    ``reference``: its ``reference`` entry, else its first passive controller (or none).
    """
    ctls = spec['controllers']
    paper = spec.get('paper') or next((k for k, v in ctls.items() if v.get('type') == 'lqr'),
                                      None)
    ref = spec.get('reference') or next((k for k, v in ctls.items()
                                         if v.get('type') == 'passive'), None)
    return paper, ref


def headline(df):
    """Return the headline figures of each row (a DataFrame, one column per label)."""
    import pandas as pd
    from polode_ros.studies.track_study import column_value
    records = df.to_dict('records')
    return pd.DataFrame({label: [column_value(r, fig, comb) for r in records]
                         for label, fig, comb in HEADLINE}, index=df.index)


def sensitivity(sub, label, swept):
    """
    Return each swept parameter's effect on ``label`` for one controller's rows.

    A least-squares fit of log(figure) on the scenario (one level each) and the swept
    parameters scaled to [0, 1]: exp(beta) - 1 is the relative change from the parameter's
    lowest to its highest value with the road and the other parameters held.  Returns
    {parameter label: change} and the fit's R^2.
    """
    y = np.log(sub[label].to_numpy(float))
    cols = [(sub['scenario'] == name).to_numpy(float) for name in sorted(sub['scenario']
                                                                         .unique())]
    names = []
    for key, plabel in swept:
        v = sub[key].to_numpy(float)
        lo, hi = np.nanmin(v), np.nanmax(v)
        if hi > lo:
            cols.append((v - lo) / (hi - lo))
            names.append(plabel)
    design = np.column_stack(cols)
    beta, *_ = np.linalg.lstsq(design, y, rcond=None)
    resid = y - design @ beta
    r2 = 1.0 - float(resid @ resid) / max(float(((y - y.mean()) ** 2).sum()), 1e-300)
    effects = {n: float(np.expm1(b)) for n, b in zip(names, beta[len(cols) - len(names):])}
    return effects, r2


def summarize(out):
    """
    Write ``table.md``, ``box.png`` (each headline figure per controller) and ``tornado.png``.

    The table: each headline figure's median [p10, p90] per controller over every road,
    seed and car of the sweep; each controller's roll RMS relative to the reference's on
    the same draw; the paper's controller against the best baseline draw by draw; and the
    sensitivity (:func:`sensitivity`) of roll RMS and comfort to each swept parameter for
    the paper's controller and the best baseline (the tornado chart).
    """
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    df = read_table(out)
    with open(os.path.join(out, 'sweep.json'), encoding='utf-8') as stream:
        meta = json.load(stream)
    paper, ref = meta.get('paper'), meta.get('reference')
    ok = df[df['failure'] == '']
    figs = headline(ok)
    ok = ok.join(figs)
    ctls = list(dict.fromkeys(meta.get('controllers') or sorted(df['controller'].unique())))
    ctls = [c for c in ctls if c in set(df['controller'])]
    left = df[df['failure'] != '']
    gone = ', '.join(sorted(left['controller'].unique())) or 'none'
    lines = [f'{len(df)} cases on {df["draw"].nunique()} draws (roads, seeds, cars), '
             f'{len(left)} left their range ({gone}); {df["run_s"].sum():.0f} s of '
             f'run time on {df["worker"].nunique()} workers.', '',
             '| controller | cases | '
             + ' | '.join(f'{m} median [p10, p90]' for m, _, _ in HEADLINE) + ' |',
             '|---' * (len(HEADLINE) + 2) + '|']
    for c in ctls:
        sub = ok[ok['controller'] == c]
        cells = [f'{sub[m].median():.4g} [{sub[m].quantile(0.1):.4g}, '
                 f'{sub[m].quantile(0.9):.4g}]' for m, _, _ in HEADLINE]
        lines.append(f'| {c} | {len(sub)} | ' + ' | '.join(cells) + ' |')
    wide = ok.pivot_table(index='draw', columns='controller', values='roll RMS')
    best = None
    if ref in wide:
        lines += ['', f'Roll RMS relative to {ref} on the same draw:', '',
                  '| controller | draws | median [p10, p90] | better on |', '|---|---|---|---|']
        for c in ctls:
            if c in wide and c != ref:
                r = (wide[c] / wide[ref]).dropna()
                lines.append(f'| {c} | {len(r)} | {r.median():.3f} [{r.quantile(0.1):.3f}, '
                             f'{r.quantile(0.9):.3f}] | {100 * (r < 1).mean():.0f} % |')
    others = [c for c in ctls if c != paper and c in wide]
    if others:
        best = min(others, key=lambda c: wide[c].median())
    if paper in wide and best is not None:
        r = (wide[paper] / wide[best]).dropna()
        lines += ['', f"{paper} (the paper's) against the best baseline, {best}, draw by "
                  f'draw: roll RMS ratio median {r.median():.3f} [p10 {r.quantile(0.1):.3f}, '
                  f'p90 {r.quantile(0.9):.3f}], lower on {100 * (r < 1).mean():.0f} % of '
                  f'{len(r)} draws.']
    swept = [(k, label) for k, label in SWEPT if k in ok and ok[k].nunique() > 1]
    tornado = {}
    for c in [x for x in (paper, best) if x is not None]:
        for m in TORNADO:
            effects, r2 = sensitivity(ok[ok['controller'] == c], m, swept)
            for plabel, v in effects.items():
                tornado[(c, m, plabel)] = (v, r2)
    if tornado:
        lines += ['', "Sensitivity: the change of the figure from the parameter's lowest to "
                  'its highest value, road and other parameters held (a least-squares fit of '
                  'its log on the scenario and the scaled parameters):', '',
                  '| controller | figure | parameter | change | fit R^2 |',
                  '|---|---|---|---|---|']
        lines += [f'| {c} | {m} | {p} | {100 * v:+.1f} % | {r2:.2f} |'
                  for (c, m, p), (v, r2) in tornado.items()]
    with open(os.path.join(out, 'table.md'), 'w', encoding='utf-8') as stream:
        stream.write('\n'.join(lines) + '\n')
    ncol = (len(HEADLINE) + 1) // 2
    fig, axes = plt.subplots(2, ncol, figsize=(4 * ncol, 7))
    for ax, (m, fig_name, _) in zip(axes.flat, HEADLINE):
        ax.boxplot([ok[ok['controller'] == c][m].dropna().to_numpy() for c in ctls])
        ax.set_xticks(range(1, len(ctls) + 1), ctls, fontsize=7, rotation=20)
        ax.set_title(f'{m} ({fig_name})', fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, 'box.png'), dpi=110)
    plt.close(fig)
    if tornado:
        fig, axes = plt.subplots(1, len(TORNADO), figsize=(5.5 * len(TORNADO), 3.5),
                                 squeeze=False)
        for ax, m in zip(axes[0], TORNADO):
            items = sorted(((f'{c}: {p}', 100 * v) for (c, mm, p), (v, _) in tornado.items()
                            if mm == m), key=lambda item: abs(item[1]))
            ax.barh([i for i, _ in items], [v for _, v in items],
                    color=['tab:red' if v > 0 else 'tab:green' for _, v in items])
            ax.axvline(0.0, color='k', lw=0.8)
            ax.set_xlabel(f'{m}: change low -> high, %', fontsize=8)
            ax.tick_params(labelsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(out, 'tornado.png'), dpi=110)
        plt.close(fig)
    return '\n'.join(lines)
