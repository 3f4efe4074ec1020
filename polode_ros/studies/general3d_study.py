# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
``study general3d``: the paper's general 3D method (§2.3) on its cases.

For each case of ``config/study_general3d.yaml`` (a 3D body model released with an initial
velocity, the dampers at nominal) it writes into ``OUT/CASE/``:

- ``trajectory.csv``: t, x_G, y_G, z_G, qw, qx, qy, qz (the body-to-world attitude, scalar
  first), vx_G, vy_G, vz_G, wx, wy, wz (body axes), then the link lengths s_<name>;
- ``axode.csv``: t, x_IC, y_IC, z_IC (the screw axis's point nearest G, eq. 1), the unit
  omega ex, ey, ez, the pitch (m/rad) and J about the axis (kg m^2);
- ``summary.json``: the model, the run, the energy balance, the natural frequencies and
  damping ratios of the linearization at the reference pose and nominal damping;
- ``axode.png``: the fixed axode's trace and the body's points in 3D.
"""

import csv
import json
import os

import numpy as np
from polode_ros.mechanics.spatial import attitude, spatial_dynamics as dyn
from polode_ros.mechanics.spatial.screw_axis import screw_axis
from polode_ros.models import load_body3d, read_config


def linear_modes(model, u=None, x=None, h=1e-7):
    """
    Return the oscillatory modes of the linearization at state x: (Hz, zeta) pairs.

    A central-difference Jacobian of (A.1) at x (the reference pose at rest by default)
    and damping u (nominal by default): at a moving state, the instantaneous natural
    frequencies and damping ratios.  The quaternion's norm direction and the rigid links'
    Baumgarte modes are not the body's and are left out.
    """
    x0 = dyn.initial_state(model) if x is None else np.asarray(x, float)
    u = model.u_nominal if u is None else np.asarray(u, float)
    jac = np.column_stack([(dyn.xdot(model, x0 + h * e, u) - dyn.xdot(model, x0 - h * e, u))
                           / (2 * h) for e in np.eye(x0.size)])
    lam = np.linalg.eigvals(jac)
    # the rigid links' Baumgarte stabilization adds a double root at -BAUMGARTE per link
    # (numerically a pair of tiny imaginary part): not the body's
    osc = sorted((v for v in lam if v.imag > 1e-6
                  and not (abs(abs(v) - dyn.BAUMGARTE) < 1e-2 * dyn.BAUMGARTE
                           and -v.real > 0.999 * abs(v))), key=lambda v: abs(v))
    return [(float(abs(v) / (2 * np.pi)), float(-v.real / abs(v))) for v in osc]


def _controlled(model, case, spec, step, source):
    """Return (t, X, U) of a case under a controller of the factory (None: the nominal)."""
    if spec is None:
        x0 = _start(model, case)
        return dyn.simulate(model, x0, float(case['duration']), float(step))
    from polode_ros.control.factory import build_controller
    from polode_ros.mechanics.spatial.spatial_mechanism import SpatialMechanism
    mech = SpatialMechanism(model)
    ctl = build_controller(mech, dict(spec), source)
    target = case.get('axis_reference')
    if target and spec.get('type') == 'lqr':
        # the paper's controller tracks the swing about the target axis (§3 in 3D)
        from polode_ros.mechanics.spatial.axis_reference import AxisReference
        ctl.reference = AxisReference(model.x_g0, target['point'], target['direction'],
                                      target['amplitude'], target['frequency_hz'], mech.nx)
    period = float(case.get('control_period', 0.005))
    held = {'t': -1.0, 'u': model.u_nominal}

    def policy(t, xf):
        if t - held['t'] >= period - 1e-12:
            held['t'] = t
            held['u'] = ctl.step(t, mech.minimal_state(xf), np.zeros(0)).u
        return held['u']
    return dyn.simulate(model, _start(model, case), float(case['duration']), float(step),
                        policy=policy)


def _start(model, case):
    x0 = dyn.initial_state(model)
    x0[7:10] = case.get('v_g', [0.0, 0.0, 0.0])
    x0[10:13] = case.get('omega', [0.0, 0.0, 0.0])
    return x0


def run_case(name, case, step, out, source='study_general3d'):
    """
    Run one case (under each of its controllers, if it lists any); write its files.

    A case with ``controllers`` writes each one's files into ``out/<controller>/`` and
    compares them in its summary; ``loads`` replace the model's (a harmonic force and
    torque, world axes).
    """
    model = load_body3d(case['model'])
    for key, load in (case.get('loads') or {}).items():
        model.loads[key] = (np.asarray(load['amplitude'], float),
                            float(load['frequency_hz']))
    controllers = case.get('controllers')
    if not controllers:
        t, xs, us = _controlled(model, case, None, step, source)
        return _write(name, model, t, xs, us, step, out)
    runs = {}
    for cname, spec in controllers.items():
        t, xs, us = _controlled(model, case, spec, step, source)
        runs[cname] = _write(f'{name}: {cname}', model, t, xs, us, step,
                             os.path.join(out, cname.replace(' ', '_')),
                             case.get('axis_reference'))
    summary = {'case': name, 'model': model.name, 'controllers': runs}
    with open(os.path.join(out, 'summary.json'), 'w', encoding='utf-8') as f:
        json.dump(summary, f, indent=1)
    return summary


def _write(name, model, t, xs, us, step, out, target=None):
    """Write a run's trajectory, axode, summary and plot into ``out``; return its summary."""
    os.makedirs(out, exist_ok=True)
    names = model.element_names + model.rigid_names
    ends = [(model.rho[e], model.anchor[e]) for e in range(model.n_elements)] + [
        (model.rigid_rho[r], model.rigid_anchor[r]) for r in range(model.rigid_length.size)]
    with open(os.path.join(out, 'trajectory.csv'), 'w', newline='', encoding='utf-8') as f:
        w = csv.writer(f)
        w.writerow(['t', 'x_G', 'y_G', 'z_G', 'qw', 'qx', 'qy', 'qz', 'vx_G', 'vy_G', 'vz_G',
                    'wx', 'wy', 'wz'] + [f's_{n}' for n in names]
                   + [f'u_{d}' for d in model.dampers])
        for tk, x, u in zip(t, xs, us):
            lengths = [dyn.link_rate(rho, a, x)[1] for rho, a in ends]
            w.writerow([f'{tk:.6f}'] + [f'{v:.12g}' for v in x[:13]]
                       + [f'{v:.12g}' for v in lengths] + [f'{v:.6g}' for v in u])
    axes = [screw_axis(x, model.mass, model.inertia) for x in xs]
    with open(os.path.join(out, 'axode.csv'), 'w', newline='', encoding='utf-8') as f:
        w = csv.writer(f)
        w.writerow(['t', 'x_IC', 'y_IC', 'z_IC', 'ex', 'ey', 'ez', 'pitch_m_rad',
                    'J_axis_kg_m2'])
        for tk, a in zip(t, axes):
            w.writerow([f'{tk:.6f}'] + [f'{v:.12g}' for v in (*a['x_ic'], *a['direction'],
                                                              a['pitch'], a['j_axis'])])
    energy = np.array([sum(dyn.energy(model, x)) for x in xs])
    modes = linear_modes(model)
    euler = np.array([attitude.euler(x[3:7]) for x in xs])
    ic = np.array([a['x_ic'] for a in axes])
    d_ic = np.linalg.norm(ic - xs[:, 0:3], axis=1)
    near = np.isfinite(d_ic) & (d_ic < 5.0)
    axis_error = None
    if target is not None:
        p, e = np.asarray(target['point'], float), np.asarray(target['direction'], float)
        e = e / np.linalg.norm(e)
        d = ic[near] - p
        off = np.linalg.norm(d - np.outer(d @ e, e), axis=1)
        tilt = np.degrees(np.arccos(np.clip(np.abs(np.array(
            [a['direction'] for a, k in zip(axes, near) if k]) @ e), 0.0, 1.0)))
        axis_error = {'distance_median_m': float(np.median(off)),
                      'tilt_median_deg': float(np.median(tilt))}
    summary = {'case': name, 'model': model.name, 'duration_s': float(t[-1]),
               'step_s': float(step), 'dampers': model.dampers,
               'u_mean': us.mean(0).tolist(),
               'energy_J': {'start': float(energy[0]), 'end': float(energy[-1])},
               'roll_rms_rad': float(np.sqrt(np.mean(euler[:, 0] ** 2))),
               'pitch_rms_rad': float(np.sqrt(np.mean(euler[:, 1] ** 2))),
               'axode': {'share_within_5m_of_G': float(near.mean()),
                         'distance_to_G_median_m': float(np.nanmedian(d_ic)),
                         'z_ic_median_m': float(np.nanmedian(ic[near, 2])) if near.any()
                         else None},
               'axis_target_error': axis_error,
               'instantaneous_modes': [
                   {'t': float(t[k]), 'modes': [{'hz': f, 'zeta': z} for f, z in
                                                linear_modes(model, us[k], xs[k])]}
                   for k in np.linspace(0, len(t) - 1, 5).astype(int)],
               'linear_modes': [{'hz': f, 'zeta': z} for f, z in modes],
               'static_stiffness_eigenvalues': np.linalg.eigvalsh(
                   dyn.potential_hessian(model)).tolist(),
               'j_axis_kg_m2': {'min': float(np.nanmin([a['j_axis'] for a in axes])),
                                'median': float(np.nanmedian([a['j_axis'] for a in axes])),
                                'max': float(np.nanmax([a['j_axis'] for a in axes]))}}
    with open(os.path.join(out, 'summary.json'), 'w', encoding='utf-8') as f:
        json.dump(summary, f, indent=1)
    _plot(model, xs, axes, os.path.join(out, 'axode.png'), name)
    return summary


def _plot(model, xs, axes, path, title):
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig = plt.figure(figsize=(6.5, 5.5))
    ax = fig.add_subplot(projection='3d')
    ic = np.array([a['x_ic'] for a in axes])
    near = np.linalg.norm(ic - xs[:, 0:3], axis=1) < 5.0     # where the axis is near
    ax.plot(*ic[near].T, lw=0.8, label='fixed axode trace x_IC (within 5 m of G)')
    ax.plot(*xs[:, 0:3].T, lw=1.2, label='G')
    for k in np.linspace(0, len(xs) - 1, 4).astype(int):
        r = attitude.matrix(xs[k, 3:7])
        pts = xs[k, 0:3] + np.vstack([model.rho, model.rigid_rho]) @ r.T
        ax.scatter(*pts.T, s=6)
    ax.scatter(*np.vstack([model.anchor, model.rigid_anchor]).T, marker='^', s=12,
               color='k', label='anchors')
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    ax.set_zlabel('z [m]')
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def describe(summary):
    """Return the lines the command prints for a case's summary."""
    if 'controllers' in summary:
        return '\n'.join(f"{summary['case']}: {c}: " + describe(r).split(': ', 2)[-1]
                         for c, r in summary['controllers'].items())
    modes = ', '.join(f"{m['hz']:.3f} Hz (zeta {m['zeta']:.3f})"
                      for m in summary['linear_modes'])
    ax = summary['axode']
    roll, pitch = summary['roll_rms_rad'] * 1e3, summary['pitch_rms_rad'] * 1e3
    return (f"{summary['case']}: {summary['model']}: {summary['duration_s']:g} s; "
            f'roll RMS {roll:.3f} mrad, pitch RMS {pitch:.3f} mrad; axis point '
            f"{ax['distance_to_G_median_m']:.3f} m from G (median); modes at rest, nominal "
            f'damping {modes}')


def run_general3d(out, case=None, name='study_general3d'):
    """Run the study's cases (or one); return their summaries."""
    path, study = read_config(name, ('cases',), optional=('step',))
    cases = study['cases']
    if case is not None:
        if case not in cases:
            from polode_ros.errors import ConfigError
            raise ConfigError(path, 'cases', f'no case {case!r}; it has {", ".join(cases)}')
        cases = {case: cases[case]}
    return [run_case(n, c, study.get('step', 0.001), os.path.join(out, n))
            for n, c in cases.items()]
