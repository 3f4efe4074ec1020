# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
``study track``: every controller on every test-track scenario (``config/study_track.yaml``).

Writes to the output folder ``track.json`` (one row per controller and scenario, every
figure of :func:`polode_ros.simulation.metrics.track_metrics`), ``table.md`` (the figures
relative to the reference controller, the best per scenario in bold) and plots: roll time
histories, PSDs of roll and of the seat's vertical acceleration on the roads, and a heat
map of controllers x scenarios.
"""

import json
import os

import numpy as np
from polode_ros.control.factory import build_controller
from polode_ros.models import load_model
from polode_ros.simulation.metrics import point_acceleration
from polode_ros.simulation.track import load_track, run_scenario
from polode_ros.studies import runner

# the table's columns: (label, figure, how rows combine per-tire / per-strut figures)
COLUMNS = (
    ('roll RMS', 'roll_rms_rad', None),
    ('roll rate RMS', 'roll_rate_rms_rad_s', None),
    ('seat a_z W_k', 'seat_vertical_acc_wk_rms_m_s2', None),
    ('roll acc. W_e', 'roll_acc_we_rms_rad_s2', None),
    ('tire load ratio', 'dynamic_load_ratio', 'mean'),
    ('lift-off [s]', 'lift_off_s', 'sum'),
    ('travel peak', 'travel_peak_m', 'max'),
    ('damper energy', 'dissipated_J', 'sum'),
    ('command TV', 'total_variation_Ns_m', 'sum'),
    ('at a bound', 'at_bound_share', 'mean'),
)


def column_value(row, figure, combine):
    """One table entry of a row: the figure itself, or its per-element values combined."""
    if combine is None:
        return row.get(figure, float('nan'))
    values = [v for k, v in row.items() if k.endswith('.' + figure)]
    if not values:
        return float('nan')
    return float({'mean': np.mean, 'sum': np.sum, 'max': np.max}[combine](values))


_MODELS = {}


def model_once(name):
    """Return the model ``name``, loaded once per worker process."""
    if name not in _MODELS:
        _MODELS[name] = load_model(name)
    return _MODELS[name]


def track_settings(path, study, quick=False):
    """Return what every run of a track file shares (the runner's ``settings``)."""
    return {'model': study['model'], 'path': path, 'controllers': study['controllers'],
            'step': float(study['step']), 'control_period': float(study['control_period']),
            'settle': float(study.get('settle', 2.0)), 'quick': quick}


def run_case(case, settings):
    """
    One run of the track (a runner task's case): ``case`` has the scenario and controller.

    Returns (row, history): the row of every track figure, and (t, roll, seat vertical
    acceleration or None) for the plots.
    """
    mech = model_once(settings['model'])
    scenario, cname = case['scenario'], case['controller']
    ctl = build_controller(mech, dict(settings['controllers'][cname]), settings['path'])
    traj, s, metrics = run_scenario(mech, ctl.policy(), scenario, settings['path'],
                                    settings['step'], settings['control_period'],
                                    settings['settle'], settings['quick'])
    row = {'controller': cname, 'scenario': scenario['name']}
    row.update(metrics)
    seat = None
    if 'seat' in mech.point_index:
        seat = point_acceleration(mech, s, traj.t, 'seat')[:, 1]
    return row, (traj.t, s['q'][:, mech.coordinates.index('phi')], seat)


def run_track(out, quick=False, name='study_track', progress=True, scheduler=None,
              workers=None):
    """
    Run the track on the runner; write its files into ``out``; return (rows, table).

    ``scheduler``, ``workers``: where the runs go (:func:`polode_ros.studies.runner.run`).
    """
    path, study = load_track(name)
    scenarios = study['scenarios']
    if quick:
        scenarios = [s for s in scenarios if s['name'] in study.get('quick', [])]
    os.makedirs(out, exist_ok=True)
    cases = [{'scenario': s, 'controller': c} for s in scenarios for c in study['controllers']]
    settings = track_settings(path, study, quick)
    results, _ = runner.run(run_case, cases, settings, scheduler, workers, progress=progress,
                            label='run', describe=lambda c: f"{c['scenario']['name']}: "
                            f"{c['controller']}")
    rows = [row for row, _ in results]
    histories = {(r['scenario'], r['controller']): h for r, h in results}
    with open(os.path.join(out, 'track.json'), 'w', encoding='utf-8') as stream:
        json.dump({'model': model_once(study['model']).name, 'quick': quick, 'rows': rows},
                  stream, indent=1)
    table = write_table(rows, study, os.path.join(out, 'table.md'))
    write_plots(rows, histories, study, out)
    return rows, table


def write_table(rows, study, path):
    """Write ``table.md``: each figure relative to the reference, the best in bold."""
    ref = study['reference']
    lines = [f'Figures relative to **{ref}** (1.00 = the same; lower is better for every '
             'column; the lowest per scenario among the runs that held to the end in bold; '
             'a run that left its range has its figures up to then; absolute values, and '
             'zeros of the reference, in track.json).', '']
    for scen in dict.fromkeys(r['scenario'] for r in rows):
        group = [r for r in rows if r['scenario'] == scen]
        base = next((r for r in group if r['controller'] == ref), None)
        lines += [f'### {scen}', '',
                  '| controller | ' + ' | '.join(c[0] for c in COLUMNS) + ' |',
                  '|---' * (len(COLUMNS) + 1) + '|']
        values = np.array([[column_value(r, f, c) for _, f, c in COLUMNS] for r in group])
        ref_values = np.array([column_value(base, f, c) for _, f, c in COLUMNS]) \
            if base else np.full(len(COLUMNS), np.nan)
        # the best among the runs that held to the end (a shorter run's figures are not
        # comparable)
        whole = np.array([bool(r['completed']) for r in group])
        best = np.full(len(COLUMNS), np.nan)
        if np.any(whole & np.all(np.isfinite(values), axis=1)):
            best = np.nanmin(np.where(whole[:, None], values, np.nan), axis=0)
        for r, vals in zip(group, values):
            cells = []
            for j, v in enumerate(vals):
                if not np.isfinite(v):
                    cells.append('–')
                    continue
                if ref_values[j] > 0:
                    text = f'{v / ref_values[j]:.2f}'
                else:
                    text = f'{v:.3g}'
                cells.append(f'**{text}**' if v == best[j] else text)
            name = r['controller'] + ('' if r['completed'] else
                                      f" (left its range at {r['simulated_s']:.2f} s)")
            lines.append(f'| {name} | ' + ' | '.join(cells) + ' |')
        lines.append('')
    text = '\n'.join(lines)
    with open(path, 'w', encoding='utf-8') as stream:
        stream.write(text)
    return text


def write_plots(rows, histories, study, out):
    """Roll time histories, PSDs on the roads, and the heat map of the W_k comfort."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    import scipy.signal
    scenarios = list(dict.fromkeys(r['scenario'] for r in rows))
    controllers = list(dict.fromkeys(r['controller'] for r in rows))
    for scen in scenarios:
        fig, ax = plt.subplots(figsize=(8, 3.5))
        for c in controllers:
            t, phi, _ = histories[(scen, c)]
            ax.plot(t, phi * 1e3, lw=0.8, label=c)
        ax.set_xlabel('t [s]')
        ax.set_ylabel('roll [mrad]')
        ax.set_title(scen)
        ax.legend(fontsize=6, ncol=4)
        fig.tight_layout()
        fig.savefig(os.path.join(out, f"roll_{scen.replace(' ', '_')}.png"), dpi=110)
        plt.close(fig)
        if not scen.startswith('road'):
            continue
        fig, axes = plt.subplots(1, 2, figsize=(9, 3.5))
        for c in controllers:
            t, phi, seat = histories[(scen, c)]
            fs = 1.0 / float(np.median(np.diff(t)))
            keep = t >= t[0] + float(study.get('settle', 2.0))
            for ax, sig in zip(axes, (phi, seat)):
                if sig is None:
                    continue
                f, p = scipy.signal.welch(sig[keep], fs=fs, nperseg=min(2048, keep.sum()))
                ax.loglog(f[1:], p[1:], lw=0.8, label=c)
        axes[0].set_title(f'{scen}: roll PSD [rad²/Hz]')
        axes[1].set_title('seat vertical acceleration PSD [(m/s²)²/Hz]')
        for ax in axes:
            ax.set_xlabel('f [Hz]')
            ax.set_xlim(0.1, 50.0)
        axes[1].legend(fontsize=6)
        fig.tight_layout()
        fig.savefig(os.path.join(out, f"psd_{scen.replace(' ', '_')}.png"), dpi=110)
        plt.close(fig)
    ref = study['reference']
    grid = np.full((len(controllers), len(scenarios)), np.nan)
    for r in rows:
        base = next(b for b in rows if b['scenario'] == r['scenario']
                    and b['controller'] == ref)
        v = r.get('seat_vertical_acc_wk_rms_m_s2', np.nan)
        b = base.get('seat_vertical_acc_wk_rms_m_s2', np.nan)
        grid[controllers.index(r['controller']), scenarios.index(r['scenario'])] = v / b
    fig, ax = plt.subplots(figsize=(1.0 + 0.8 * len(scenarios), 1.0 + 0.45 * len(controllers)))
    im = ax.imshow(grid, cmap='RdYlGn_r', vmin=0.5, vmax=1.5, aspect='auto')
    ax.set_xticks(range(len(scenarios)), scenarios, rotation=45, ha='right', fontsize=7)
    ax.set_yticks(range(len(controllers)), controllers, fontsize=7)
    for i in range(len(controllers)):
        for j in range(len(scenarios)):
            if np.isfinite(grid[i, j]):
                ax.text(j, i, f'{grid[i, j]:.2f}', ha='center', va='center', fontsize=6)
    ax.set_title(f'seat W_k acceleration RMS relative to {ref}', fontsize=8)
    fig.colorbar(im, ax=ax)
    fig.tight_layout()
    fig.savefig(os.path.join(out, 'heatmap_comfort.png'), dpi=110)
    plt.close(fig)
