# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Files of one simulated run: CSV time series, PNG figures and summary.json."""

import csv
import json
import os

import numpy as np

from polode_ros.mechanics.diagnostics import kinematic_instant_centre
from polode_ros.simulation.analysis import series, summary_figures
from polode_ros.studies import plots

ENERGY_COLUMNS = ('kinetic', 'spring', 'gravity', 'p_ext', 'p_diss')


def write_csv(path, traj, s):
    """
    One row per sample: time, state, full coordinates, damping, force, diagnostics.

    The dynamic instant centre columns are empty where it is undefined (|omega| small).
    """
    mech = traj.mech
    head = (['t'] + mech.coordinates + [c + '_dot' for c in mech.coordinates]
            + mech.dampers + mech.forces
            + ['ic_x', 'ic_y', 'ic_valid', 'J33_eq'] + list(ENERGY_COLUMNS))
    with open(path, 'w', newline='', encoding='utf-8') as stream:
        w = csv.writer(stream)
        w.writerow(head)
        for k in range(traj.t.size):
            valid = bool(s['ic_valid'][k])
            ic = [f'{v:.9g}' for v in s['ic'][k]] if valid else ['', '']
            row = ([f'{traj.t[k]:.6f}'] + [f'{v:.12g}' for v in s['q'][k]]
                   + [f'{v:.12g}' for v in s['qdot'][k]] + [f'{v:.9g}' for v in traj.u[k]]
                   + [f'{v:.9g}' for v in traj.force[k]] + ic + [int(valid)]
                   + ([f"{s['j33_eq'][k]:.9g}"] if valid else [''])
                   + [f'{s[n][k]:.12g}' for n in ENERGY_COLUMNS])
            w.writerow(row)
    return path


def write_run(sc, traj, out, wall_s):
    """Write the run's CSV, PNGs and summary.json into ``out``; return the summary."""
    plots.ensure_dir(out)
    mech = traj.mech
    s = series(traj)
    summary = {'scenario': sc.name, 'model': mech.name, 'duration_s': sc.duration,
               'step_s': sc.step, 'excitation_hz': sc.frequency_hz,
               'excitation_amplitude_N': sc.force.amplitude,
               'damping': dict(zip(mech.dampers, sc.damping.tolist())),
               'wall_time_s': wall_s, 'real_time_factor': sc.duration / wall_s}
    summary.update(summary_figures(traj, s))
    kc = kinematic_instant_centre(mech, mech.q0, [])
    kin = {}
    if kc.valid:
        kin['RC (kinematic)'] = kc.point
        summary['kinematic_instant_centre'] = kc.point.tolist()
        summary['J33_kinematic'] = kc.j33
    k = mech.coordinates.index('phi')
    t = traj.t
    write_csv(os.path.join(out, 'timeseries.csv'), traj, s)
    plots.time_plot(os.path.join(out, 'roll_angle.png'), t, {'phi': s['q'][:, k]},
                    'roll angle [rad]', f'{sc.name}: roll angle')
    plots.time_plot(os.path.join(out, 'roll_rate.png'), t, {'phi_dot': s['qdot'][:, k]},
                    'roll rate [rad/s]', f'{sc.name}: roll rate')
    ic = np.where(s['ic_valid'][:, None], s['ic'], np.nan)
    plots.centre_path(os.path.join(out, 'instant_centre.png'), {'RC_D (eq. 1)': ic}, kin,
                      f'{sc.name}: dynamic instant centre',
                      plots.robust_limits(ic, kc.point if kc.valid else [0, 0]))
    curves = {'J33_eq (eq. 2)': s['j33_eq']}
    if kc.valid:
        curves['J33 about kinematic RC'] = np.full(t.size, kc.j33)
    plots.time_plot(os.path.join(out, 'J33_eq.png'), t, curves, 'J33_eq [kg m^2]',
                    f'{sc.name}: equivalent roll inertia')
    with open(os.path.join(out, 'summary.json'), 'w', encoding='utf-8') as stream:
        json.dump(summary, stream, indent=2)
    return summary
