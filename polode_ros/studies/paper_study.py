# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
``study paper``: the paper's §4.2 comparison (free, DASS, MDSS_2D, MDSS_4D) and baselines.

Runs every scenario of ``config/study_paper.yaml`` offline and writes a report folder:
figures analogous to the paper's Fig. 19-27, ``table.md`` and ``summary.json`` with the
figures of merit over the control window and the weights used.
"""

import json
import os
import time

import numpy as np
from polode_ros.control.factory import build_controller
from polode_ros.control.slqr import yardstick_reference
from polode_ros.mechanics.diagnostics import kinematic_instant_centre, roll_frequency
from polode_ros.models import load_model, read_config
from polode_ros.simulation.analysis import series
from polode_ros.simulation.excitation import SineForce
from polode_ros.simulation.metrics import window_metrics
from polode_ros.simulation.simulate import simulate
from polode_ros.studies import plots
import yaml

PAPER = ('free', 'DASS', 'MDSS_2D', 'MDSS_4D')


def load_study(name='study_paper'):
    """Read and check the study file; returns (path, mapping)."""
    return read_config(name, ('duration', 'step', 'control_period', 'window', 'excitation',
                              'scenarios', 'cost'))


class WindowedPolicy:
    """Policy: scenario pre-damping before the window, then the controller."""

    wants_force = True

    def __init__(self, controller, pre, t_on, log):
        self.controller, self.pre, self.t_on, self.log = controller, pre, t_on, log

    def __call__(self, t, x, force):
        if self.pre is not None and t < self.t_on:
            return self.pre
        cmd = self.controller.step(t, x, force)
        self.log.append((t, cmd))
        return cmd.u


def run_case(case, study, force, source, models):
    """Simulate one scenario; returns a dict with the trajectory, series, log, metrics."""
    name = case['name']
    model = case['model']
    if model not in models:
        models[model] = load_model(model)
    mech = models[model]
    spec = dict(case['controller'])
    spec['window'] = study['window']
    ctl = build_controller(mech, spec, f'{source}: {name}')
    pre = None
    if 'pre_damping' in case:
        pre = mech.u_nominal.copy()
        for d, v in case['pre_damping'].items():
            pre[mech.dampers.index(d)] = float(v)
    log = []
    start = time.perf_counter()
    traj = simulate(mech, study['duration'], study['step'], force,
                    WindowedPolicy(ctl, pre, study['window'][0], log),
                    control_period=study['control_period'], stop_on_failure=True)
    wall = time.perf_counter() - start
    s = series(traj)
    controllable = ctl.u_max > ctl.u_min
    m = window_metrics(traj, s, log, study['window'], study['cost']['q_weights'],
                       float(study['cost']['r_weight']), controllable,
                       (ctl.u_min, ctl.u_max), yardstick_reference(ctl.mech))
    m['wall_s'] = wall
    m['controller'] = dict(case['controller'])
    return {'name': name, 'mech': mech, 'traj': traj, 's': s, 'log': log, 'metrics': m,
            'controllable': controllable}


def _roll_centres(mech):
    cen = {}
    if mech.dof(mech.q0) == 1:
        cen['RC (kinematic)'] = kinematic_instant_centre(mech, mech.q0).point
    else:
        for label, locked in (('RC_1', ['u_L1', 'u_R1']), ('RC_2', ['u_L2', 'u_R2'])):
            if all(d in mech.dampers for d in locked):
                cen[label] = kinematic_instant_centre(mech, mech.q0, locked).point
    return cen


def figures(results, out):
    """Draw the analogues of the paper's Fig. 19-27 from its four cases."""
    paper = [r for r in results if r['name'] in PAPER]
    files = []
    if len(paper) < len(PAPER):     # another study (study_paper_stiff): its table only
        return files
    for r in paper[1:]:
        mech, traj = r['mech'], r['traj']
        curves = {d: traj.u[:, k] / 1e3 for k, d in enumerate(mech.dampers)
                  if r['controllable'][k]}
        files.append(plots.time_plot(os.path.join(out, f"damping_{r['name']}.png"), traj.t,
                                     curves, 'damping [kN s/m]',
                                     f"{r['name']}: damping laws (cf. Fig. 19-21)"))
    for key, label, fname in (('phi', 'roll angle [rad]', 'roll_angle.png'),
                              ('phi_rate', 'roll rate [rad/s]', 'roll_rate.png')):
        curves = {}
        for r in paper:
            k = r['mech'].coordinates.index('phi')
            data = r['s']['q'][:, k] if key == 'phi' else r['s']['qdot'][:, k]
            curves[r['name']] = np.interp(paper[0]['traj'].t, r['traj'].t, data,
                                          right=np.nan)
        files.append(plots.time_plot(os.path.join(out, fname), paper[0]['traj'].t, curves,
                                     label, f'{label.split(" [")[0]} (cf. Fig. 22)'))
    for coord in ('chi', 'psi'):
        curves = {}
        for r in paper:
            k = r['mech'].coordinates.index(coord)
            curves[r['name']] = np.interp(paper[0]['traj'].t, r['traj'].t, r['s']['q'][:, k],
                                          right=np.nan)
        files.append(plots.time_plot(os.path.join(out, f'wheel_{coord}.png'),
                                     paper[0]['traj'].t, curves, f'{coord} [rad]',
                                     f'wheel angle {coord} (cf. Fig. 23)'))
    groups = (('rc_dass.png', ['free', 'DASS'], 'Fig. 24'), ('rc_mdss_2d.png', ['MDSS_2D'],
              'Fig. 25'), ('rc_mdss_4d.png', ['MDSS_4D'], 'Fig. 26'))
    for fname, names, fig in groups:
        sel = [r for r in paper if r['name'] in names]
        if not sel:
            continue
        paths = {}
        for r in sel:
            w = r['traj'].t >= 5.0
            ic = np.where(r['s']['ic_valid'][:, None], r['s']['ic'], np.nan)[w]
            paths[f"RC_D {r['name']}"] = ic
        marks = _roll_centres(sel[0]['mech'])
        allpts = np.vstack(list(paths.values()))
        files.append(plots.centre_path(os.path.join(out, fname), paths, marks,
                                       f'dynamic roll centre RC_D (cf. {fig})',
                                       plots.robust_limits(allpts, [0, 0])))
    curves = {}
    for r in paper:
        curves[r['name']] = np.interp(paper[0]['traj'].t, r['traj'].t, r['s']['j33_eq'],
                                      right=np.nan)
    kc = kinematic_instant_centre(paper[0]['mech'], paper[0]['mech'].q0)
    curves['kinematic RC'] = np.full(paper[0]['traj'].t.size, kc.j33)
    fig = plots.time_plot(os.path.join(out, 'J33_eq.png'), paper[0]['traj'].t, curves,
                          'J33_eq [kg m^2]', 'equivalent roll inertia (cf. Fig. 27)')
    files.append(fig)
    return files


def table(results):
    """Return the comparison table in Markdown."""
    head = ('| case | completed | roll RMS [mrad] | roll peak [mrad] | lat. acc. RMS [m/s²] '
            '| dissipated [kJ] | LQR cost | J33_eq mean [kg m²] | at a bound | step median [µs] '
            '| step p99 [µs] | fallbacks |')
    rows = [head, '|' + '---|' * 12]

    def fmt(v, scale=1.0, digits=2):
        return '—' if v is None else f'{v * scale:.{digits}f}'
    for r in results:
        m = r['metrics']
        done = m.get('verdict_text') or (
            'yes' if m['completed'] else f"no: failed at {m['end_time_s']:.2f} s")
        rows.append(
            f"| {r['name']} | {done} | {fmt(m.get('roll_rms_rad'), 1e3)} | "
            f"{fmt(m.get('roll_peak_rad'), 1e3)} | {fmt(m.get('lateral_acc_rms_m_s2'))} | "
            f"{fmt(m.get('dissipated_J'), 1e-3)} | {fmt(m.get('lqr_cost'), 1, 1)} | "
            f"{fmt(m.get('J33_eq_mean'), 1, 0)} | "
            f"{fmt(m.get('fraction_at_bound'), 100, 0)}{'%' if 'fraction_at_bound' in m else ''}"
            f" | {fmt(m.get('step_us_median'), 1, 0)} | {fmt(m.get('step_us_p99'), 1, 0)} | "
            f"{m.get('fallbacks', '—')} |")
    return '\n'.join(rows) + '\n'


def verdicts(results):
    """Plain statements of who wins on each figure, whatever they show."""
    done = [r for r in results if r['metrics']['completed']]
    lines = []
    for key, label in (('roll_rms_rad', 'lowest roll RMS'), ('roll_peak_rad',
                                                             'lowest roll peak'),
                       ('lateral_acc_rms_m_s2', 'lowest lateral acceleration RMS'),
                       ('lqr_cost', 'lowest LQR cost')):
        cand = [r for r in done if key in r['metrics']]
        if cand:
            best = min(cand, key=lambda r: r['metrics'][key])
            lines.append(f"- {label}: **{best['name']}** ({best['metrics'][key]:.4g})")
    failed = [r['name'] for r in results if not r['metrics']['completed']]
    if failed:
        lines.append(f"- did not complete (the mechanism left its range): {', '.join(failed)}")
    by = {r['name']: r['metrics'] for r in results}
    if 'free' in by and 'DASS' in by and by['DASS'].get('roll_rms_rad') is not None:
        lines.append('- controlled DASS against free: roll RMS '
                     f"{by['DASS']['roll_rms_rad'] / by['free']['roll_rms_rad']:.2f} x free")
    return '\n'.join(lines) + '\n'


def run_study(out='results/paper', name='study_paper'):
    """Run the study and write its report; returns the summary dict."""
    source, study = load_study(name)
    models = {}
    ref_model = study['excitation'].get('frequency_from', 'half_car_dass')
    models[ref_model] = load_model(ref_model)
    freq = study['excitation'].get('frequency')
    if freq is None:
        freq, _ = roll_frequency(models[ref_model])
    force = SineForce(1, 0, float(study['excitation']['amplitude']), float(freq))
    results = [run_case(case, study, force, source, models) for case in study['scenarios']]
    plots.ensure_dir(out)
    figs = figures(results, out)
    text = table(results)
    summary = {'study': source, 'excitation_hz': freq,
               'excitation_amplitude_N': force.amplitude, 'window_s': study['window'],
               'control_period_s': study['control_period'], 'step_s': study['step'],
               'cost': study['cost'],
               'cases': {r['name']: r['metrics'] for r in results},
               'figures': [os.path.basename(f) for f in figs]}
    with open(os.path.join(out, 'summary.json'), 'w', encoding='utf-8') as stream:
        json.dump(summary, stream, indent=2, default=float)
    with open(os.path.join(out, 'table.md'), 'w', encoding='utf-8') as stream:
        stream.write(f'# §4.2 comparison, F = {force.amplitude / 1e3:g} kN at {freq:.4f} Hz, '
                     f'window {study["window"]} s\n\n')
        stream.write(text)
        stream.write('\n## Who wins\n\n' + verdicts(results))
        stream.write('\n## Weights and controllers\n\n```yaml\n'
                     + yaml.safe_dump({'cost': study['cost'],
                                       'scenarios': study['scenarios']}, sort_keys=False)
                     + '```\n')
    return summary
