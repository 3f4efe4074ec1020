# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
``study actuator``: what of each controller's gain survives a real actuator.

The controllers of ``config/study_track.yaml`` keep the ideal model (the DASS on tires) and
drive a plant whose dampers are

- ``ideal``: the commanded coefficient acts at once;
- ``lag``: behind a first-order lag, tau = 5, 10, 20, 40 ms (the ``lagged_damper`` law);
- ``mr``: MR dampers (``half_car_dass_tires_mr``: modified Bouc-Wen, 10 ms coil lag) behind
  the driver (:class:`polode_ros.control.mr_driver.MRDriver`), the plant at a 0.5 ms step
  (the Bouc-Wen state is stiff: at 1 ms a banging command drives the step out of range).

Each lag and MR case runs without and with compensation: for the lag, the controller
models it (:class:`polode_ros.control.actuator.ActuatorLag`), linearizes about the damping
it estimates to act and commands what lands it on its decision at the period's end; for
MR, the driver commands the current that lands the coil there, and the controller
linearizes about the damping the driver expects.  On the paper's case, road C at 100 km/h
and the lane change at 80 km/h.  Writes ``actuator.json`` (every track metric per case),
``table.md`` (roll RMS, and the share of each controller's roll reduction over passive max
that survives), ``roll_vs_tau.png`` and ``mr_loops.png`` (force-velocity loops at three
currents, the scaled damper beside the source's).
"""

import json
import os

import numpy as np
from polode_ros.control.actuated import driven_policy
from polode_ros.control.factory import build_controller
from polode_ros.mechanics.elements.mr_damper import STEP as MR_STEP
from polode_ros.models import load_model, load_variant
from polode_ros.simulation.track import load_track, run_scenario
from polode_ros.studies import runner
from polode_ros.studies.track_study import track_settings

SCENARIOS = ('paper', 'road C 100', 'lane change 80')
CONTROLLERS = ('passive max', 'skyhook', 'SH-ADD', 'clipped LQR', 'polode LQR')
TAUS_MS = (5, 10, 20, 40)
REFERENCE = 'passive max'
MR_MODEL = 'half_car_dass_tires_mr'


def cases(taus_ms=TAUS_MS, mr=True):
    """Return the actuator cases: (actuator, tau_ms, compensated)."""
    out = [('ideal', 0.0, False)]
    out += [('lag', float(t), c) for t in taus_ms for c in (False, True)]
    if mr:
        out += [('mr', None, c) for c in (False, True)]
    return out


def plant_for(base, actuator, tau_ms, mr_model=MR_MODEL):
    """Return the plant's model of an actuator case."""
    if actuator == 'ideal':
        return base
    if actuator == 'lag':
        return load_variant(base.name, {'type': 'lagged_damper',
                                        'time_constant': tau_ms / 1e3}, f'lag{tau_ms:g}ms')
    return load_model(mr_model)


_PLANTS = {}


def _plant(model, actuator, tau_ms):
    """Return the (ideal model, plant) of an actuator case, built once per worker process."""
    if model not in _PLANTS:
        _PLANTS[model] = load_model(model)
    ideal = _PLANTS[model]
    key = (model, actuator, tau_ms)
    if key not in _PLANTS:
        _PLANTS[key] = plant_for(ideal, actuator, tau_ms)
    return ideal, _PLANTS[key]


def run_case(case, settings):
    """
    One actuator case (a runner task's case); return its row of track metrics.

    ``case``: scenario, controller, actuator, tau_ms and compensated; ``settings``: the
    track's path, controllers, step, control period and settle time, and ``quick``.
    """
    ideal, plant = _plant(settings['model'], case['actuator'], case['tau_ms'])
    actuator, tau_ms, compensated = case['actuator'], case['tau_ms'], case['compensated']
    period = float(settings['control_period'])
    spec = dict(settings['controllers'][case['controller']])
    if actuator == 'lag' and compensated:
        spec['actuator'] = {'time_constant': tau_ms / 1e3, 'period': period}
    elif actuator == 'mr' and compensated:
        # linearize about the damping the driver expects (its compensation is in current)
        tau = float(plant.model.eparam[plant.elements.index(plant.dampers[0])][10])
        spec['actuator'] = {'time_constant': tau, 'period': period, 'compensate': False}
    ctl = build_controller(ideal, spec, settings['path'])
    policy = driven_policy(ctl, plant, period, compensate=compensated)
    step = MR_STEP if actuator == 'mr' else float(settings['step'])
    _, _, metrics = run_scenario(plant, policy, case['scenario'], settings['path'], step,
                                 period, settings['settle'], settings['quick'])
    row = {'scenario': case['scenario']['name'], 'controller': case['controller'],
           'actuator': actuator, 'tau_ms': tau_ms, 'compensated': compensated,
           'plant': plant.name}
    row.update(metrics)
    if policy.driver is not None:
        row['coil_tau_ms'] = float(policy.driver.tau[0]) * 1e3
        row['driver_saturated_periods'] = policy.driver.counts['saturated']
        row['driver_fail_safe'] = policy.driver.counts['fail_safe']
    return row


def run_actuator(out, quick=False, scenarios=SCENARIOS, controllers=CONTROLLERS,
                 taus_ms=TAUS_MS, mr=True, name='study_track', progress=True, scheduler=None,
                 workers=None):
    """
    Run the study on the runner; write its files into ``out``; return (rows, table text).

    ``scheduler``, ``workers``: where the runs go (:func:`polode_ros.studies.runner.run`).
    """
    path, study = load_track(name)
    scen = [next(s for s in study['scenarios'] if s['name'] == n) for n in scenarios]
    todo = [{'scenario': s, 'actuator': a, 'tau_ms': tau, 'compensated': comp,
             'controller': c}
            for a, tau, comp in cases(taus_ms, mr) for s in scen for c in controllers]
    os.makedirs(out, exist_ok=True)
    settings = track_settings(path, study, quick)
    rows, _ = runner.run(run_case, todo, settings, scheduler, workers, progress=progress,
                         label='run', describe=lambda c: f"{c['scenario']['name']}: "
                         f"{c['controller']}, {c['actuator']} {c['tau_ms'] or ''}")
    survival(rows)
    table = write_table(rows, os.path.join(out, 'table.md'))
    ideal = load_model(study['model'])
    peaks = write_plots(rows, out, plant_for(ideal, 'mr', None) if mr else None)
    with open(os.path.join(out, 'actuator.json'), 'w', encoding='utf-8') as stream:
        json.dump({'model': ideal.name, 'quick': quick, 'rows': rows, 'mr_loops': peaks},
                  stream, indent=1)
    return rows, table


def survival(rows):
    """
    Add to each row its roll reduction over passive max, and the share of the ideal's kept.

    reduction = 1 - roll RMS / roll RMS of passive max on the same plant and scenario;
    ``reduction_kept`` = that reduction / the same controller's with the ideal actuator.
    """
    def find(scen, actuator, tau, comp, ctl):
        return next((r for r in rows if r['scenario'] == scen and r['actuator'] == actuator
                     and r['tau_ms'] == tau and r['compensated'] == comp
                     and r['controller'] == ctl), None)
    for r in rows:
        ref = (find(r['scenario'], r['actuator'], r['tau_ms'], r['compensated'], REFERENCE)
               or find(r['scenario'], r['actuator'], r['tau_ms'], False, REFERENCE))
        ideal = find(r['scenario'], 'ideal', 0.0, False, r['controller'])
        ideal_ref = find(r['scenario'], 'ideal', 0.0, False, REFERENCE)
        r['roll_reduction'] = r['reduction_kept'] = float('nan')
        if ref is None or not (ref['completed'] and r['completed']):
            continue
        r['roll_reduction'] = 1.0 - r['roll_rms_rad'] / ref['roll_rms_rad']
        if ideal is not None and ideal_ref is not None and ideal['completed']:
            base = 1.0 - ideal['roll_rms_rad'] / ideal_ref['roll_rms_rad']
            if base > 0.01:        # no reduction (or under 1 %) in the ideal: no share to keep
                r['reduction_kept'] = r['roll_reduction'] / base


def _case_name(r):
    if r['actuator'] == 'ideal':
        return 'ideal'
    name = 'MR' if r['actuator'] == 'mr' else f"lag {r['tau_ms']:g} ms"
    return name + (', comp.' if r['compensated'] else '')


def write_table(rows, path):
    """Write ``table.md``: per scenario, roll RMS and the reduction kept, by case."""
    lines = ['Roll RMS (mrad) per controller and actuator; in brackets the share of the '
             "controller's roll reduction over passive max (ideal actuator) that survives "
             '(1.00 = all of it; none where the ideal actuator does not reduce it by 1 % or '
             'more; † where a run left its range, with the time it held).  comp. = lag '
             'compensation.', '']
    for scen in dict.fromkeys(r['scenario'] for r in rows):
        group = [r for r in rows if r['scenario'] == scen]
        names = list(dict.fromkeys(_case_name(r) for r in group))
        ctls = list(dict.fromkeys(r['controller'] for r in group))
        lines += [f'### {scen}', '', '| controller | ' + ' | '.join(names) + ' |',
                  '|---' * (len(names) + 1) + '|']
        for c in ctls:
            cells = []
            for n in names:
                r = next((x for x in group if x['controller'] == c and _case_name(x) == n),
                         None)
                if r is None:
                    cells.append('')
                    continue
                if not r['completed']:
                    cells.append(f"† {r['simulated_s']:.2f} s")
                    continue
                kept = r['reduction_kept']
                extra = f' ({kept:.2f})' if np.isfinite(kept) and c != REFERENCE else ''
                cells.append(f"{r['roll_rms_rad'] * 1e3:.2f}{extra}")
            lines.append(f'| {c} | ' + ' | '.join(cells) + ' |')
        lines.append('')
    text = '\n'.join(lines)
    with open(path, 'w', encoding='utf-8') as stream:
        stream.write(text)
    return text


def write_plots(rows, out, mr_plant=None):
    """Roll RMS against tau per controller and scenario; the MR damper's F-v loops."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    scenarios = list(dict.fromkeys(r['scenario'] for r in rows))
    controllers = list(dict.fromkeys(r['controller'] for r in rows))
    fig, axes = plt.subplots(1, len(scenarios), figsize=(4.2 * len(scenarios), 3.6),
                             squeeze=False)
    colors = plt.rcParams['axes.prop_cycle'].by_key()['color']
    for ax, scen in zip(axes[0], scenarios):
        for j, c in enumerate(controllers):
            for comp, style in ((False, '-'), (True, '--')):
                pts = sorted((r['tau_ms'], r['roll_rms_rad']) for r in rows
                             if r['scenario'] == scen and r['controller'] == c
                             and r['completed'] and (r['actuator'] == 'ideal' or (
                                 r['actuator'] == 'lag' and r['compensated'] == comp)))
                if pts:
                    t, v = zip(*pts)
                    ax.plot(t, np.array(v) * 1e3, style, marker='o', ms=3,
                            color=colors[j % len(colors)],
                            label=c + (' (comp.)' if comp else ''))
            for r in rows:          # MR: a cross at its coil's lag (+ compensated)
                if (r['scenario'] == scen and r['controller'] == c and r['actuator'] == 'mr'
                        and r['completed']):
                    ax.plot(r['coil_tau_ms'], r['roll_rms_rad'] * 1e3,
                            '+' if r['compensated'] else 'x', ms=8,
                            color=colors[j % len(colors)])
        ax.set_xlabel('lag tau [ms]  (x, +: MR without, with comp.)', fontsize=8)
        ax.set_ylabel('roll RMS [mrad]')
        ax.set_title(scen, fontsize=9)
    labels = {}
    for ax in axes[0]:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            labels.setdefault(label, handle)
    fig.legend(list(labels.values()), list(labels), fontsize=6, loc='upper center',
               ncol=min(len(labels), 5))
    fig.tight_layout(rect=(0, 0, 1, 0.88))
    fig.savefig(os.path.join(out, 'roll_vs_tau.png'), dpi=110)
    plt.close(fig)
    if mr_plant is not None:
        return loops(mr_plant, os.path.join(out, 'mr_loops.png'))
    return None


def loops(plant, path, amplitude=0.02, frequency=1.5):
    """
    Draw force-velocity loops at 0, i_max/2 and i_max: the scaled damper and the source's.

    Returns the loops' peak forces (N) by model and current, and the equivalent damping
    (N s/m: the cycle's energy over pi omega X^2).
    """
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    from polode_ros.mechanics.elements import mr_damper
    from polode_ros.models import resolve_config
    from polode_ros.simulation.mr_scaling import cycle
    e = plant.elements.index(plant.dampers[0])
    p = np.array(plant.model.eparam[e], float)
    i_max = float(plant.u_max[0])
    values = mr_damper.load_set('spencer_1997', resolve_config(mr_damper.TABLE), 'study')
    fields = next(e.fields for e in plant.spec.elements if e.name == plant.dampers[0])
    source = mr_damper.row(mr_damper.scaled(values, (1.0, 1.0), fields['volts_per_ampere']),
                           p[10])
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6))
    peaks = {}
    for ax, row, title, key in ((axes[0], p, f'{plant.name} (scaled)', 'scaled'),
                                (axes[1], source, 'Spencer et al. 1997 (source set)',
                                 'source')):
        for frac in (0.0, 0.5, 1.0):
            x, v, force = cycle(row, frac * i_max, amplitude, frequency)
            c_eq = float(np.trapezoid(force * v, np.linspace(0.0, 1.0 / frequency, x.size))
                         / (np.pi * 2 * np.pi * frequency * amplitude ** 2))
            peaks[f'{key} {frac * i_max:g} A'] = {'peak_N': float(np.max(np.abs(force))),
                                                  'c_eq_Ns_m': c_eq}
            ax.plot(v, force / 1e3, lw=1, label=f'{frac * i_max:.1f} A')
        ax.set_xlabel('elongation rate [m/s]')
        ax.set_ylabel('force [kN]')
        ax.set_title(f'{title}: {amplitude * 100:g} cm, {frequency:g} Hz', fontsize=8)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return peaks
