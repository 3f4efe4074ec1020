# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
``study estimator``: the controllers on the true state, on the EKF's and on the UKF's estimate.

For each scenario of the test track (``config/study_track.yaml``; ``--quick``: its quick
list, runs of at most 4 s) and each controller (passive max, the reference, SH-ADD and the
paper's polode LQR by default), three runs on the runner: the controller on the plant's
true state (as ``study track`` runs it), and on the estimate of the EKF and of the UKF that
``state_estimator`` runs, from the car's sensors (``config/sensors.yaml``: the IMU at G at
500 Hz, the struts at 200 Hz), in the lockstep chain plant -> estimator -> controller
(:func:`polode_ros.estimation.offline.lockstep_chain`, what the three ROS processes compute).
The estimator knows the applied damping and the known inputs (the force, the frame
acceleration), not the road: on a road scenario it models the road's rate as ISO 8608's
class of that road at its speed (:func:`.augmented.road_model`), elsewhere as class B at
the scenario's speed (60 km/h without one).

Per run: every track figure, the estimation error RMS of each state after the settle time,
the time-averaged NEES per state and NIS per channel against the two-sided 95 % chi-square
bounds of a consistent filter with independent samples (both are correlated in time, so
the bounds are a yardstick, not a test), and for each controller the share of its gain in
roll RMS over passive max that survives estimation: (passive max - on the estimate) /
(passive max - on the truth).  A sensitivity set varies, on one scenario with the paper's
controller and the EKF, the noise densities, the IMU biases, the IMU rate and the
sensors' latencies.  Writes ``estimator.json``, ``table.md`` and ``estimate_*.png`` (the
estimate of roll and roll rate against the truth, with its 2 sigma band) into ``--out``.
"""

import copy
import json
import os

import numpy as np
from polode_ros.errors import ConfigError

CONTROLLERS = ('passive max', 'SH-ADD', 'polode LQR')
MODES = ('truth', 'ekf', 'ukf')
REFERENCE = 'passive max'
SENSITIVITY = (('noise x0.5', 'noise', 0.5), ('noise x2', 'noise', 2.0),
               ('noise x4', 'noise', 4.0), ('IMU bias x0', 'bias', 0.0),
               ('IMU bias x3', 'bias', 3.0), ('IMU at 250 Hz', 'rate', 250.0),
               ('IMU at 1000 Hz', 'rate', 1000.0), ('latency +5 ms', 'latency', 0.005),
               ('latency +20 ms', 'latency', 0.020))


def varied_sensors(spec, kind=None, value=None):
    """
    Return a copy of a sensors spec (the mapping of ``read_sensors``) with one change.

    ``noise``: every noise density times ``value``; ``bias``: the IMU's bias spreads and
    walks times ``value``; ``rate``: the IMU's rate, Hz; ``latency``: every sensor's
    latency plus ``value`` s.  None: unchanged.
    """
    out = copy.deepcopy(spec)
    for name, sensor in out['sensors'].items():
        imu = sensor.get('kind') == 'imu'
        if kind == 'rate' and imu:
            sensor['rate'] = float(value)
        if kind == 'latency':
            sensor['latency'] = float(sensor.get('latency', 0.0)) + float(value)
        for channel in sensor.values():
            if not isinstance(channel, dict):
                continue
            if kind == 'noise' and 'noise_density' in channel:
                channel['noise_density'] = float(channel['noise_density']) * float(value)
            if kind == 'bias' and imu:
                for key in ('bias_sigma', 'bias_walk'):
                    if key in channel:
                        channel[key] = float(channel[key]) * float(value)
    return out


def _road(scenario):
    """Return (class, speed m/s) of the road model the estimator takes for a scenario."""
    if 'road' in scenario:
        return scenario['road']['class'], float(scenario['road']['speed_kmh']) / 3.6
    return 'B', float(scenario.get('speed_kmh', 60.0)) / 3.6


def run_case(case, settings):
    """
    One run: the case's controller on the truth or on an estimate, through its scenario.

    Returns its row: the track figures, and for an estimate the error RMS per state, the
    mean NEES and NIS, the estimator's counts; with ``keep`` the estimate's series.
    """
    from polode_ros.control.factory import build_controller
    from polode_ros.estimation.augmented import road_model
    from polode_ros.estimation.estimator import StateEstimator
    from polode_ros.estimation.offline import lockstep_chain
    from polode_ros.mechanics.dynamics import report
    from polode_ros.simulation import sensors as S
    from polode_ros.simulation.analysis import series
    from polode_ros.simulation.metrics import track_metrics
    from polode_ros.simulation.simulate import Plant
    from polode_ros.simulation.track import build_inputs, run_scenario
    from polode_ros.studies.track_study import model_once
    mech = model_once(settings['model'])
    scenario = case['scenario']
    ctl = build_controller(mech, dict(settings['controllers'][case['controller']]),
                           settings['path'])
    row = {'scenario': scenario['name'], 'controller': case['controller'],
           'mode': case['mode'], 'variant': case.get('variant', '')}
    step, period, settle = settings['step'], settings['control_period'], settings['settle']
    if case['mode'] == 'truth':
        _, _, metrics = run_scenario(mech, ctl.policy(), scenario, settings['path'], step,
                                     period, settle, settings['quick'])
        row.update(metrics)
        return row
    spec = varied_sensors(settings['sensors'], *case.get('change', (None, None)))
    sensors = S.parse_sensors(mech, spec, settings['sensors_source'])
    inputs, duration = build_inputs(mech, scenario, settings['path'], settings['quick'])
    plant = Plant(mech, duration, step, inputs, period)  # the same duration as on the truth
    suite = S.SensorSuite(mech, sensors, seed=settings['seed'])
    est = StateEstimator(mech, sensors, case['mode'], step,
                         road=road_model(*_road(scenario)) if mech.roads else None,
                         t0_ns=plant.t_ns, x0=plant.x)
    run = lockstep_chain(plant, suite, est, ctl.policy(), fallback=ctl.fallback)
    traj = plant.trajectory()
    s = series(traj)
    rep = report(mech, s['q'], s['qdot'], traj.u, traj.x, traj.force)
    row.update({'simulated_s': float(traj.t[-1]), 'failure': traj.failure})
    row.update(track_metrics(traj, s, rep, settle=float(settle)))
    times, truth, estimate, sigma, nees, _ = run.arrays()
    after = times >= settle if np.any(times >= settle) else np.ones(times.size, bool)
    err = (estimate - truth)[after]
    names = state_names(mech)
    row['error_rms'] = dict(zip(names, np.sqrt(np.nanmean(err ** 2, axis=0)).tolist()))
    row['nees_mean'] = float(np.nanmean(nees[after]))
    row['nees_samples'] = int(np.sum(np.isfinite(nees[after])))
    row['nis'] = {n: [float(v), int(c)] for n, (v, c) in est.nis_sum.items()}
    row['estimator_counts'] = {k: int(v) for k, v in est.counts.items() if v}
    if case.get('keep'):
        phi = mech.independent.index('phi')
        cols = [phi, mech.ni + phi]
        row['series'] = {'t': times.tolist(), 'truth': truth[:, cols].tolist(),
                         'estimate': estimate[:, cols].tolist(),
                         'sigma': sigma[:, cols].tolist()}
    return row


def state_names(mech):
    """Return the names of the mechanism's states: coordinates, their rates, the rest."""
    ind = list(mech.independent)
    rest = [f'state_{k}' for k in range(2 * len(ind), mech.nx)]
    return ind + [f'{n}_dot' for n in ind] + rest


def chi2_band(dof, p=0.95):
    """Two-sided chi-square bounds of a mean of ``dof`` unit-variance squares."""
    from scipy.stats import chi2
    if dof <= 0:
        return float('nan'), float('nan')
    lo, hi = chi2.ppf([(1 - p) / 2, (1 + p) / 2], dof) / dof
    return float(lo), float(hi)


def cases(study, quick=False, controllers=CONTROLLERS, scenarios=None, sensitivity=True):
    """Return the study's cases: scenarios x controllers x modes, then the sensitivity set."""
    pool = study['scenarios']
    if scenarios:
        unknown = sorted(set(scenarios) - {s['name'] for s in pool})
        if unknown:
            raise ConfigError('study estimator', 'scenario', f'no track scenario {unknown[0]!r}')
        pool = [s for s in pool if s['name'] in scenarios]
    elif quick:
        pool = [s for s in pool if s['name'] in study.get('quick', [])]
    for c in controllers:
        if c not in study['controllers']:
            raise ConfigError('study estimator', 'controller', f'{c!r} is not a controller of '
                              f"the track (it has {', '.join(study['controllers'])})")
    out = [{'scenario': s, 'controller': c, 'mode': m, 'keep': m != 'truth' and k == 0
            and c == controllers[-1]}
           for k, s in enumerate(pool) for c in controllers for m in MODES]
    if sensitivity and pool:
        paper = controllers[-1]
        out += [{'scenario': pool[0], 'controller': paper, 'mode': 'ekf', 'variant': label,
                 'change': (kind, value)} for label, kind, value in SENSITIVITY]
    return out


def run_estimator_study(out, quick=False, controllers=CONTROLLERS, scenarios=None,
                        sensors='sensors', seed=1, sensitivity=True, scheduler=None,
                        workers=None, progress=True):
    """Run the study on the runner; write its files into ``out``; return (rows, table)."""
    from polode_ros.simulation import sensors as S
    from polode_ros.simulation.track import load_track
    from polode_ros.studies import runner
    path, study = load_track('study_track')
    source, spec = S.read_sensors(sensors)
    todo = cases(study, quick, tuple(controllers), scenarios, sensitivity)
    from polode_ros.studies.track_study import track_settings
    settings = dict(track_settings(path, study, quick), sensors=spec, sensors_source=source,
                    seed=int(seed))
    if quick:
        settings['settle'] = min(settings['settle'], 1.0)
    rows, _ = runner.run(run_case, todo, settings, scheduler, workers, progress=progress,
                         label='run', describe=lambda c: f"{c['scenario']['name']}: "
                         f"{c['controller']} on {c['mode']} {c.get('variant', '')}".strip())
    os.makedirs(out, exist_ok=True)
    series = [r.pop('series') for r in rows if 'series' in r]
    with open(os.path.join(out, 'estimator.json'), 'w', encoding='utf-8') as stream:
        json.dump({'model': study['model'], 'sensors': source, 'quick': quick,
                   'rows': rows}, stream, indent=1)
    table = write_table(rows, os.path.join(out, 'table.md'))
    for r, s in zip([r for r in rows if r.get('mode') != 'truth' and not r['variant']
                     and r['controller'] == controllers[-1]], series):
        _plot(s, f"{r['scenario']}: {r['controller']} on the {r['mode'].upper()}",
              os.path.join(out, f"estimate_{r['mode']}.png"))
    return rows, table


def gain_kept(rows):
    """Return {(scenario, controller, mode): share of the gain in roll RMS kept}."""
    by = {(r['scenario'], r['controller'], r['mode']): r for r in rows if not r['variant']}
    out = {}
    for (scen, ctl, mode), r in by.items():
        ref, truth = by.get((scen, REFERENCE, 'truth')), by.get((scen, ctl, 'truth'))
        if ctl == REFERENCE or mode == 'truth' or ref is None or truth is None:
            continue
        gain = ref['roll_rms_rad'] - truth['roll_rms_rad']
        # no gain on the truth (the controller rolls as much as passive max, or more): no
        # share of it to keep
        out[(scen, ctl, mode)] = ((ref['roll_rms_rad'] - r['roll_rms_rad']) / gain
                                  if gain > 1e-9 else float('nan'))
    return out


def write_table(rows, path):
    """Write the study's Markdown tables; return the text."""
    kept = gain_kept(rows)
    lines = ['# The controllers on the estimate', '',
             '| scenario | controller | on | roll RMS mrad | seat a_z W_k | gain kept | '
             'NEES / state [95 %] | NIS / channel [95 %] | left range |',
             '|---|---|---|---|---|---|---|---|---|']
    for r in rows:
        if r['variant']:
            continue
        seat = r.get('seat_vertical_acc_wk_rms_m_s2', float('nan'))
        line = (f"| {r['scenario']} | {r['controller']} | {r['mode']} | "
                f"{r['roll_rms_rad'] * 1e3:.3f} | {seat:.3f} | ")
        k = kept.get((r['scenario'], r['controller'], r['mode']))
        if k is None:
            line += '| '
        else:
            line += f'{k:.2f} | ' if np.isfinite(k) else 'no gain on the truth | '
        line += _consistency(r) + f" | {'yes' if r.get('failure') else ''} |"
        lines.append(line)
    est = [r for r in rows if r['mode'] != 'truth' and not r['variant']]
    if est:
        names = list(est[0]['error_rms'])
        lines += ['', '## Estimation error RMS after the settle time', '',
                  '| scenario | controller | on | ' + ' | '.join(names) + ' |',
                  '|---|---|---|' + '---|' * len(names)]
        lines += [f"| {r['scenario']} | {r['controller']} | {r['mode']} | "
                  + ' | '.join(f"{r['error_rms'][n]:.3g}" for n in names) + ' |' for r in est]
    sens = [r for r in rows if r['variant']]
    if sens:
        lines += ['', f"## Sensitivity ({sens[0]['scenario']}, {sens[0]['controller']}, EKF)",
                  '', '| change | roll RMS mrad | phi error RMS | phi_dot error RMS | '
                  'NEES / state | NIS / channel |', '|---|---|---|---|---|---|']
        base = next((r for r in est if r['scenario'] == sens[0]['scenario']
                     and r['controller'] == sens[0]['controller'] and r['mode'] == 'ekf'),
                    None)
        for r in ([dict(base, variant='as configured')] if base else []) + sens:
            cons = _consistency(r).split(' | ')
            lines.append(f"| {r['variant']} | {r['roll_rms_rad'] * 1e3:.3f} | "
                         f"{r['error_rms']['phi']:.3g} | {r['error_rms']['phi_dot']:.3g} | "
                         f'{cons[0]} | {cons[1]} |')
    lines += ['', 'roll RMS and seat a_z (ISO 2631-1 W_k, m/s2) after the settle time; gain '
              'kept: (passive max - this run) / (passive max - the controller on the truth) '
              'in roll RMS; NEES per state and NIS per channel averaged over the run, with '
              "the two-sided 95 % chi-square bounds of a consistent filter's independent "
              'samples (they are correlated in time: a yardstick, not a test)', '']
    text = '\n'.join(lines)
    with open(path, 'w', encoding='utf-8') as stream:
        stream.write(text)
    return text


def _consistency(r):
    if r['mode'] == 'truth':
        return ' | '
    nx = len(r['error_rms'])
    lo, hi = chi2_band(r['nees_samples'] * nx)
    nis_sum = sum(v for v, _ in r['nis'].values())
    dof = sum(c for _, c in r['nis'].values())
    nlo, nhi = chi2_band(dof)
    return (f"{r['nees_mean'] / nx:.2f} [{lo:.2f}, {hi:.2f}] | "
            + f'{nis_sum / max(dof, 1):.2f} [{nlo:.2f}, {nhi:.2f}]')


def _plot(s, title, path):
    import matplotlib.pyplot as plt
    from polode_ros.studies.plots import save
    t = np.array(s['t'])
    truth, est, sig = (np.array(s[k]) for k in ('truth', 'estimate', 'sigma'))
    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(8, 5))
    for k, (ax, label) in enumerate(zip(axes, ('roll phi [rad]', 'roll rate [rad/s]'))):
        ax.fill_between(t, est[:, k] - 2 * sig[:, k], est[:, k] + 2 * sig[:, k], alpha=0.3,
                        lw=0, label='estimate +- 2 sigma')
        ax.plot(t, truth[:, k], 'k', lw=0.8, label='truth')
        ax.plot(t, est[:, k], lw=0.8, label='estimate')
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[0].set_title(title)
    axes[0].legend(loc='best', fontsize=8)
    axes[-1].set_xlabel('t [s]')
    return save(fig, path)
