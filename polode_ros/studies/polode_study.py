# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The paper's §3: the LQR makes a body on 4 or 8 tunable sliders emulate a pendulum about P.

``study polode --sliders 4|8 [--out DIR]`` reads ``config/study_polode.yaml``, solves the
reference pendulum (eq. 40), runs the successive-linearization LQR in tracking mode
(eq. 41 / A.17, xdot_r from the reference) over T-bar, and writes figures analogous to the
paper's Fig. 8-14 and a table of tracking errors.  A passive emulation (the two sliders
through P locked, the others free) is run alongside as a baseline.
"""

import json
import os
import time

import numpy as np

from polode_ros.control.slqr import SuccessiveLQR
from polode_ros.errors import ConfigError
from polode_ros.mechanics import diagnostics as diag
from polode_ros.mechanics.dynamics import damper_powers
from polode_ros.models import load_model, read_config
from polode_ros.models.pendulum import PendulumParams, PendulumReference
from polode_ros.simulation.analysis import series
from polode_ros.simulation.excitation import ConstantForce
from polode_ros.simulation.simulate import ConstantDamping, simulate
from polode_ros.studies import plots

COMMON = 4      # the 4-slider system's dampers are the first four of the 8-slider one


def load_study(name='study_polode'):
    """Read the study file; return (dict, path)."""
    path, data = read_config(name, ('models', 'duration', 'step', 'control_period',
                                    'pendulum', 'controller'), optional=())
    return data, path


def reference_for(mech, study, source):
    """Build the study's pendulum reference for the body of ``mech`` (checks the load)."""
    body, _ = mech.bodies[mech.diagnostics_body]
    pend = study['pendulum']
    pull = -mech.spring_preload[mech.springs.index('pull')] if 'pull' in mech.springs else 0.0
    if not np.isclose(pull, float(pend['force'])):
        raise ConfigError(source, 'pendulum.force',
                          f'{pend["force"]} N, but {mech.name}\'s pull spring pulls {pull} N')
    params = PendulumParams(mass=body.mass, inertia=body.inertia,
                            length=float(pend['length']), pivot=tuple(pend['pivot']),
                            force=float(pend['force']), theta0=float(pend['theta0']),
                            omega0=float(pend['omega0']))
    return PendulumReference(params, float(study['duration']))


def reference_series(ref, mech, t):
    """Target state, instant centre (P) and equivalent inertia (eq. 2) at times ``t``."""
    x_r, _ = ref.states(t)
    body, _ = mech.bodies[mech.diagnostics_body]
    centre = np.broadcast_to(ref.instant_centre, (t.size, 2))
    j_eq = diag.equivalent_inertia(body.mass, diag.body_inertia_tensor(body), x_r[:, 2],
                                   centre, x_r[:, :2])
    return {'x_r': x_r, 'ic': centre, 'j_eq': j_eq}


def metrics(traj, s, target, ref, u_bounds):
    """Tracking errors, chattering and the safety checks of one run."""
    t = traj.t
    x, x_r = traj.x, target['x_r']
    e_g = np.hypot(x[:, 0] - x_r[:, 0], x[:, 1] - x_r[:, 1])
    radius = np.hypot(x[:, 0] - ref.instant_centre[0], x[:, 1] - ref.instant_centre[1])
    valid = s['ic_valid']
    e_ic = np.hypot(*(s['ic'][valid] - target['ic'][valid]).T)
    rms = lambda v: float(np.sqrt(np.mean(np.square(v)))) if np.size(v) else float('nan')  # noqa
    jerr = s['j_eq'] - target['j_eq']
    tv = np.sum(np.abs(np.diff(traj.u, axis=0)), axis=0) / (t[-1] - t[0])
    # each damper's power as the dynamics applies its force (Theta u), not -c ldot^2
    power = damper_powers(traj.mech, traj.x, traj.u, traj.force, traj.qd_guess)
    lo, hi = u_bounds
    energy = s['kinetic'] + s['spring'] + s['gravity']      # the pull is the zero-k spring
    return {
        'rms_G': rms(e_g), 'max_G': float(e_g.max()),
        'band': float(np.max(np.abs(radius - ref.params.length))),
        'rms_phi': rms(x[:, 2] - x_r[:, 2]), 'rms_phi_dot': rms(x[:, 5] - x_r[:, 5]),
        'rms_ic': rms(e_ic), 'ic_defined': float(np.mean(valid)),
        'rms_J11': rms(jerr[valid, 0, 0]), 'rms_J12': rms(jerr[valid, 0, 1]),
        'rms_J22': rms(jerr[valid, 1, 1]), 'rms_J33': rms(jerr[valid, 2, 2]),
        'tv_per_s_common': float(np.mean(tv[:COMMON])), 'tv_per_s_all': float(np.mean(tv)),
        'dissipated_J': float(energy[0] - energy[-1]),
        'energy_rise_J': float(np.max(np.maximum.accumulate(energy) - energy[0])),
        'energy_ref_J': float(ref.energy(0.0)),
        'out_of_bounds': int(np.sum((traj.u < lo) | (traj.u > hi))),
        'non_finite': int(np.sum(~np.isfinite(traj.u))),
        'max_damper_power_W': float(np.max(power)),
    }


def run_case(n_sliders, study, source, policy_kind='lqr'):
    """Run one case ('lqr' or 'passive'); return a dict with the trajectory and metrics."""
    models = {int(k): v for k, v in study['models'].items()}
    if n_sliders not in models:
        raise ConfigError(source, 'models', f'no model for {n_sliders} sliders')
    mech = load_model(models[n_sliders])
    ref = reference_for(mech, study, source)
    x0, _ = ref.states(0.0)
    if policy_kind == 'lqr':
        spec = dict(study['controller'])
        ctl = SuccessiveLQR(mech, spec.pop('q_weights'), **spec, reference=ref)

        def policy(t, x, force):
            return ctl.step(t, x, force).u
        policy.wants_force = True
    else:
        ctl = None
        u = mech.u_min.copy()
        u[:2] = mech.u_max[:2]          # the two sliders through P locked
        policy = ConstantDamping(u)
    start = time.perf_counter()
    traj = simulate(mech, float(study['duration']), float(study['step']),
                    ConstantForce(np.zeros(len(mech.forces))), policy,
                    control_period=float(study['control_period']), x0=x0,
                    stop_on_failure=True)
    wall = time.perf_counter() - start
    s = series(traj)
    target = reference_series(ref, mech, traj.t)
    m = metrics(traj, s, target, ref, (mech.u_min, mech.u_max))
    m['wall_s'] = wall
    m['failure'] = traj.failure
    m['fallbacks'] = ctl.fallback_count if ctl else 0
    return {'name': f'{n_sliders}D {policy_kind}', 'mech': mech, 'traj': traj, 's': s,
            'target': target, 'ref': ref, 'metrics': m}


def figures(run, out, tag):
    """Figures analogous to Fig. 8-14 for one run; return their paths."""
    import matplotlib.pyplot as plt
    traj, s, target = run['traj'], run['s'], run['target']
    t, x, x_r = traj.t, traj.x, target['x_r']
    p = run['ref'].instant_centre
    paths = []
    fig, ax = plt.subplots(figsize=(6, 5))
    ax.plot(x_r[:, 0], x_r[:, 1], 'k--', lw=1, label='target (pendulum)')
    ax.plot(x[:, 0], x[:, 1], lw=1, label=run['name'])
    ax.plot(*p, 'kx', ms=8, label='P')
    ax.set_aspect('equal')
    ax.set_xlabel('x_G [m]')
    ax.set_ylabel('y_G [m]')
    ax.set_title('Trajectory of G (Fig. 8, 12)')
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    paths.append(plots.save(fig, os.path.join(out, f'{tag}_trajectory.png')))

    nd = traj.u.shape[1]
    fig, axes = plt.subplots(nd, 1, figsize=(8, 1.2 * nd + 0.8), sharex=True)
    for j, ax in enumerate(np.atleast_1d(axes)):
        ax.semilogy(t, traj.u[:, j], lw=0.5)
        ax.set_ylabel(run['mech'].dampers[j], fontsize=8)
        ax.grid(True, alpha=0.3)
    np.atleast_1d(axes)[-1].set_xlabel('t [s]')
    fig.suptitle('Damping coefficients [N s/m] (Fig. 9, 10)')
    paths.append(plots.save(fig, os.path.join(out, f'{tag}_damping.png')))

    names = ['x_G', 'y_G', 'phi', 'x_G_dot', 'y_G_dot', 'phi_dot']
    fig, axes = plt.subplots(3, 2, figsize=(9, 6.5), sharex=True)
    for k, ax in enumerate(axes.T.ravel()):
        ax.plot(t, x_r[:, k], 'k--', lw=1, label='target')
        ax.plot(t, x[:, k], lw=1, label=run['name'])
        ax.set_ylabel(names[k], fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    fig.suptitle('State against target (Fig. 11)')
    paths.append(plots.save(fig, os.path.join(out, f'{tag}_state.png')))

    ic = np.where(s['ic_valid'][:, None], s['ic'], np.nan)
    paths.append(plots.time_plot(os.path.join(out, f'{tag}_instant_centre.png'), t,
                                 {'x_IC': ic[:, 0], 'y_IC': ic[:, 1],
                                  'x_P': np.full(t.size, p[0]), 'y_P': np.full(t.size, p[1])},
                                 'IC [m]', 'Instant centre against P (Fig. 13)'))

    fig, axes = plt.subplots(2, 2, figsize=(9, 5.5), sharex=True)
    for ax, (i, j) in zip(axes.ravel(), ((0, 0), (0, 1), (1, 1), (2, 2))):
        valid = s['ic_valid']
        ax.plot(t, target['j_eq'][:, i, j], 'k--', lw=1, label='target')
        ax.plot(t, np.where(valid, s['j_eq'][:, i, j], np.nan), lw=0.8, label=run['name'])
        ax.set_ylabel(f'J{i + 1}{j + 1}_eq [kg m^2]', fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    fig.suptitle('Equivalent inertia tensor (eq. 2, Fig. 14)')
    paths.append(plots.save(fig, os.path.join(out, f'{tag}_inertia.png')))
    return paths


ROWS = (('rms_G', 'RMS error of G [m]', '.4f'), ('band', 'max | |G - P| - l | [m]', '.4f'),
        ('rms_phi', 'RMS error of phi [rad]', '.4f'),
        ('rms_phi_dot', 'RMS error of phi_dot [rad/s]', '.4f'),
        ('rms_ic', 'RMS IC error [m] (where defined)', '.4f'),
        ('ic_defined', 'share of instants with IC defined', '.3f'),
        ('rms_J11', 'RMS error J11_eq [kg m^2]', '.4f'),
        ('rms_J12', 'RMS error J12_eq [kg m^2]', '.4f'),
        ('rms_J22', 'RMS error J22_eq [kg m^2]', '.4f'),
        ('rms_J33', 'RMS error J33_eq [kg m^2]', '.4f'),
        ('tv_per_s_common', 'total variation of u_1..u_4 [N s/m per s]', '.4g'),
        ('tv_per_s_all', 'total variation, all dampers [N s/m per s]', '.4g'),
        ('dissipated_J', 'mechanical energy lost, E(0) - E(T-bar) [J]', '.4f'),
        ('energy_rise_J', 'largest rise of E above E(0) (must be ~0) [J]', '.2g'),
        ('energy_ref_J', 'energy of the reference (kinetic + F|x_G|) [J]', '.4f'),
        ('out_of_bounds', 'commands outside the bounds', 'd'),
        ('non_finite', 'non-finite commands', 'd'),
        ('max_damper_power_W', 'largest damper power (must be <= 0) [W]', '.3g'),
        ('fallbacks', 'fallback commands', 'd'), ('wall_s', 'wall time [s]', '.2f'))


def table(runs):
    """Markdown table, one column per run."""
    lines = ['| quantity | ' + ' | '.join(r['name'] for r in runs) + ' |',
             '|---|' + '---|' * len(runs)]
    for key, label, fmt in ROWS:
        cell = label.replace('|', '\\|')          # a norm's bars are no column's
        lines.append(f'| {cell} | ' + ' | '.join(format(r['metrics'][key], fmt)
                                                 for r in runs) + ' |')
    return '\n'.join(lines) + '\n'


def run_polode(n_sliders, out=None, study_name='study_polode'):
    """Run the §3 study for ``n_sliders`` (4 or 8); write figures and table; return runs."""
    study, source = load_study(study_name)
    out = plots.ensure_dir(out or os.path.join('results', f'polode_{n_sliders}'))
    runs = [run_case(n_sliders, study, source, 'lqr'),
            run_case(n_sliders, study, source, 'passive')]
    figures(runs[0], out, f'{n_sliders}d_lqr')
    with open(os.path.join(out, 'table.md'), 'w', encoding='utf-8') as stream:
        stream.write(f'# §3 polode tracking, {n_sliders} sliders, T-bar = '
                     f'{study["duration"]} s\n\n')
        stream.write('LQR: the successive-linearization LQR tracking the pendulum; passive: '
                     'u_1 = u_2 = u_max (the sliders through P locked), the others u_min.\n\n')
        stream.write(table(runs))
    with open(os.path.join(out, 'metrics.json'), 'w', encoding='utf-8') as stream:
        json.dump({r['name']: r['metrics'] for r in runs}, stream, indent=1)
    return runs
