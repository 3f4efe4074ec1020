# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
``study``: offline analysis and simulation of the paper's mechanisms (no ROS needed).

Usage::

    study analyze MODEL.yaml [--lock DAMPER ...] [--json]
    study run SCENARIO.yaml [--out DIR]
    study paper [--out DIR]
    study elemental [--out DIR]
    study polode --sliders 4|8 [--out DIR]
    study stability MODEL.yaml [--mount-B X Y] [--json]
    study road --class C --length L --dx DX [--seed S] [--coherence R] --out FILE.csv
    study estimator [--quick] [--scenarios NAME ...] [--controllers NAME ...] [--out DIR]
    study weighting Wk|We|Wd [--json]
    study track [--quick] [--out DIR] [--scheduler ADDRESS] [--workers N]
    study actuator [--quick] [--out DIR] [--scheduler ADDRESS] [--workers N]
    study general3d [--case NAME] [--out DIR]
    study sweep SPEC.yaml [--scheduler ADDRESS] [--workers N] [--batch N] [--quick]
                [--out DIR]

MODEL and SCENARIO are paths or names of files in the package's config folder
(``half_car_dass``, ``scenario_free``, ...).  Errors are reported as one line, exit code 2.
"""

import argparse
import json
import os
import sys
import time

import numpy as np

from polode_ros.errors import PolodeError

LOCKED_DAMPING = 1e8    # N s/m: a damper this stiff acts as a rigid link (paper §4.1.2)


def analyze(model, locked=()):
    """
    Degrees of freedom, kinematic instant centre, J33 about it and the modes at rest.

    Parameters
    ----------
    model : str
        Mechanism file path or config name.
    locked : sequence of str
        Dampers treated as rigid links (and set to ``LOCKED_DAMPING`` for the modes).

    Returns
    -------
    dict
        JSON-ready figures.

    """
    from polode_ros.mechanics import diagnostics as diag
    from polode_ros.models import load_model
    mech = load_model(model)
    for name in locked:
        if name not in mech.dampers:
            raise PolodeError(f'--lock {name}: unknown damper; {mech.name} has {mech.dampers}')
    kc = diag.kinematic_instant_centre(mech, mech.q0, locked)
    u = mech.u_nominal.copy()
    for name in locked:
        u[mech.dampers.index(name)] = LOCKED_DAMPING
    m = diag.rest_modes(mech, u)
    roll = m.roll()
    tire_forces = {}
    if mech.tires:          # the vertical force each tire's law gives at rest, N
        from polode_ros.mechanics.dynamics import report
        rest = report(mech, mech.q0[None], np.zeros((1, mech.n)), u,
                      mech.state_at(mech.q0[mech.ind]), np.zeros(mech.n_inputs))
        tire_forces = {t: float(-rest.tension[0, mech.elements.index(t)])
                       for t in mech.tires}
    return {
        'model': mech.name,
        'coordinates': mech.coordinates,
        'independent': mech.independent,
        'locked': list(locked),
        'dof': kc.dof,
        'kinematic_instant_centre': kc.point.tolist() if kc.valid else None,
        'J33_about_centre': kc.j33 if kc.valid else None,
        'spring_preload_N': dict(zip(mech.springs, mech.spring_preload.tolist())),
        'tire_forces': tire_forces,
        'weight_N': float(-sum(mech.com_weights[:, 1])),
        'damping': dict(zip(mech.dampers, u.tolist())),
        'modes': [
            {'eigenvalue': [float(lam.real), float(lam.imag)], 'damped_hz': float(f),
             'natural_hz': float(fn), 'damping_ratio': float(z), 'roll_participation': float(p)}
            for lam, f, fn, z, p in zip(m.eigenvalues, m.frequency_hz, m.natural_hz,
                                        m.damping_ratio, m.roll_participation)
            if abs(lam) < 1e4    # the locked directions' huge real eigenvalues are left out
        ],
        'roll_damped_hz': float(m.frequency_hz[roll]) if roll is not None else None,
        'roll_damping_ratio': float(m.damping_ratio[roll]) if roll is not None else None,
    }


def model_with_mount(model, mount_b=None):
    """
    Load a model; with ``mount_b`` = (x, y) its spring/damper top mounts moved there.

    B_L goes to (x, y) and B_R to (-x, y) (the half car stays symmetric); the spring
    preloads are then resolved again as the file says (``auto``: the values that hold the
    given geometry in static equilibrium with the new mounts).
    """
    from polode_ros import yaml_loader
    from polode_ros.mechanics.mechanism import Mechanism, resolve_preloads
    from polode_ros.mechanics.spec import parse_mechanism
    from polode_ros.models import config_dirs, load_model, resolve_config
    if mount_b is None:
        return load_model(model)
    path = resolve_config(model)
    with open(path, encoding='utf-8') as stream:
        data = yaml_loader.load(stream)
    points = data.get('points', {})
    if 'B_L' not in points or 'B_R' not in points:
        raise PolodeError(f'--mount-B: {path} has no points B_L and B_R')
    x, y = (float(v) for v in mount_b)
    points['B_L'] = dict(points['B_L'], at=[x, y])
    points['B_R'] = dict(points['B_R'], at=[-x, y])
    return resolve_preloads(Mechanism(parse_mechanism(data, path)), source=path,
                            search=config_dirs())


def stability(model, mount_b=None):
    """
    Compute the reduced potential Hessian at the static equilibrium and k* (``stability``).

    Parameters
    ----------
    model : str
        Mechanism file path or config name.
    mount_b : (float, float), optional
        B_L's position (B_R mirrored); the file's by default.

    Returns
    -------
    dict
        JSON-ready: see :func:`polode_ros.mechanics.stability.stability`.

    """
    from polode_ros.mechanics.stability import stability as figures
    from polode_ros.models import read_config
    _, data = read_config(model)
    if 'body' in data:                   # a 3D body model (mechanics/spatial)
        return _stability_3d(model, mount_b)
    mech = model_with_mount(model, mount_b)
    res = figures(mech)
    b_l = mech.spec.points.get('B_L')
    res['mount_B_L'] = None if b_l is None else [float(v) for v in b_l.at]
    res['spring_preload_N'] = dict(zip(mech.springs, mech.spring_preload.tolist()))
    return res


def _stability_3d(model, mount_b):
    """Return the potential Hessian's eigenvalues of a 3D body model at its pose."""
    from polode_ros.errors import ConfigError
    from polode_ros.mechanics.spatial import spatial_dynamics
    from polode_ros.models import load_body3d
    if mount_b is not None:
        raise ConfigError(model, '--mount-B', "moves a half car's top mounts; a 3D model "
                          'has none')
    body = load_body3d(model)
    lam = np.linalg.eigvalsh(spatial_dynamics.potential_hessian(body))
    return {'model': body.name, 'independent': ['x_G', 'y_G', 'z_G', 'rx', 'ry', 'rz'],
            'eigenvalues': lam.tolist(), 'stable': bool(lam.min() > 0.0),
            'spring_preload_N': {body.element_names[e]: float(
                body.params[e, 2] - body.params[e, 0] * body.params[e, 1])
                for e, k in enumerate(body.kinds) if getattr(k, 'PRELOADED', False)}}


def _print_stability(res):
    lam = ', '.join(f'{v:.6g}' for v in res['eigenvalues'])
    verdict = 'statically stable' if res['stable'] else 'a saddle: no damping holds it'
    print(f"model {res['model']} (independent {', '.join(res['independent'])}): potential "
          f'Hessian eigenvalues {lam} -> {verdict}')
    if 'k_star' in res:
        print(f"k* = {res['k_star']:.6g} N/m per spring in parallel with each of "
              f"{', '.join(res['dampers'])}")


def _print_analysis(res):
    print(f"model {res['model']}: {res['dof']} degree(s) of freedom"
          + (f" with {', '.join(res['locked'])} locked" if res['locked'] else ''))
    if res['kinematic_instant_centre'] is not None:
        x, y = res['kinematic_instant_centre']
        print(f'kinematic instant centre: ({x:.4f}, {y:.4f}) m; '
              f"J33 about it: {res['J33_about_centre']:.1f} kg m^2")
    else:
        print('kinematic instant centre: undefined (the links leave more than one freedom)')
    for name, p in res['spring_preload_N'].items():
        print(f'spring {name}: preload {p:.1f} N (compression)')
    for name, f in res['tire_forces'].items():
        print(f'tire {name}: static vertical force {f:.1f} N')
    if res['tire_forces']:
        print(f"sum of tire forces {sum(res['tire_forces'].values()):.1f} N; weight "
              f"{res['weight_N']:.1f} N")
    for mode in res['modes']:
        print(f"mode: damped {mode['damped_hz']:.4f} Hz, natural {mode['natural_hz']:.4f} Hz, "
              f"damping ratio {mode['damping_ratio']:.4f}, roll share "
              f"{mode['roll_participation']:.2f}")
    if res['roll_damped_hz'] is not None:
        print(f"damped roll frequency: {res['roll_damped_hz']:.4f} Hz "
              f"(damping ratio {res['roll_damping_ratio']:.4f})")


def run(scenario, out=None, progress=True):
    """
    Simulate a scenario; write CSV, PNG plots and summary.json to ``out``.

    Returns
    -------
    dict
        The summary figures.

    """
    from polode_ros.studies.run_report import write_run
    from polode_ros.simulation.scenario import load_scenario
    from polode_ros.simulation.simulate import ConstantDamping, simulate
    sc = load_scenario(scenario)
    start = time.perf_counter()
    traj = simulate(sc.mech, sc.duration, sc.step, sc.force, ConstantDamping(sc.damping),
                    record_every=sc.record_every, progress=progress)
    wall = time.perf_counter() - start
    out = out or os.path.join('results', sc.name)
    return write_run(sc, traj, out, wall)


def element_types():
    """Every force-element type the engine has: its section, keys, states and law."""
    from polode_ros.mechanics import elements
    out = []
    for name, module in elements.TYPES.items():
        doc = (module.__doc__ or '').strip().split('\n\n')[0].replace('\n', ' ')
        out.append({'type': name, 'section': module.SECTION, 'keys': list(module.KEYS),
                    'controlled': bool(module.CONTROLLED), 'states': list(module.STATES),
                    'law': doc})
    return out


def _runner_args(parser):
    """Add the options of a study that runs on the runner (Dask): where its cases go."""
    parser.add_argument('--scheduler', default=None,
                        help='a running Dask cluster, tcp://HOST:8786 (default: a local one)')
    parser.add_argument('--workers', type=int, default=None,
                        help='local worker processes (default: one per core; 0: in this '
                        'process)')


def main(argv=None):
    """Entry point of the ``study`` executable."""
    parser = argparse.ArgumentParser(prog='study', description=__doc__.split('\n')[0])
    sub = parser.add_subparsers(dest='command', required=True)
    pa = sub.add_parser('analyze', help='kinematics and modes of a mechanism at rest')
    pa.add_argument('model')
    pa.add_argument('--lock', nargs='+', default=[], metavar='DAMPER',
                    help='dampers treated as rigid links')
    pa.add_argument('--json', action='store_true', help='print JSON')
    pr = sub.add_parser('run', help='simulate a scenario and write its report')
    pr.add_argument('scenario')
    pr.add_argument('--out', default=None, help='output folder (results/<name>)')
    pp = sub.add_parser('paper', help="the paper's §4.2 comparison and the baselines")
    pp.add_argument('--out', default=os.path.join('results', 'paper'))
    pp.add_argument('--study', default='study_paper', help='study file (config name)')
    pe = sub.add_parser('elemental', help="the paper's §2.2 example: eq. 5, eq. 7, the sweep")
    pe.add_argument('--out', default=os.path.join('results', 'elemental'))
    pl = sub.add_parser('polode', help="the paper's §3: polode tracking with 4 or 8 sliders")
    pl.add_argument('--sliders', type=int, choices=(4, 8), required=True)
    pl.add_argument('--out', default=None, help='output folder (results/polode_<N>)')
    ps = sub.add_parser('stability', help='potential Hessian at the static equilibrium, '
                        'and k* (the parallel spring that makes it stable)')
    ps.add_argument('model')
    ps.add_argument('--mount-B', nargs=2, type=float, metavar=('X', 'Y'), default=None,
                    help='move the top mounts: B_L to (X, Y), B_R to (-X, Y)')
    ps.add_argument('--json', action='store_true', help='print JSON')
    prd = sub.add_parser('road', help='an ISO 8608 random road profile (CSV x,left,right)')
    prd.add_argument('--class', dest='road_class', required=True, choices=list('ABCDEFGH'))
    prd.add_argument('--length', type=float, required=True, help='m')
    prd.add_argument('--dx', type=float, required=True, help='spacing, m')
    prd.add_argument('--seed', type=int, default=0)
    prd.add_argument('--coherence', type=float, default=None, metavar='R',
                     help='left/right coherence exp(-R n B) (default: independent tracks)')
    prd.add_argument('--track-width', type=float, default=1.5, help='B, m')
    prd.add_argument('--out', required=True, help='CSV file')
    ptr = sub.add_parser('track', help='every controller on every test-track scenario')
    ptr.add_argument('--quick', action='store_true', help='four short scenarios (CI)')
    ptr.add_argument('--out', default=os.path.join('results', 'track'))
    ptr.add_argument('--study', default='study_track', help='track file (config name)')
    _runner_args(ptr)
    pac = sub.add_parser('actuator', help='the controllers behind lagged and MR dampers')
    pac.add_argument('--quick', action='store_true',
                     help='short runs: road C 100 and the paper case, tau 10 and 20 ms (CI)')
    pac.add_argument('--out', default=os.path.join('results', 'actuator'))
    _runner_args(pac)
    pg3 = sub.add_parser('general3d', help='the general 3D method of the paper on its cases')
    pg3.add_argument('--case', default=None, help='one case of config/study_general3d.yaml')
    pg3.add_argument('--out', default=os.path.join('results', 'general3d'))
    pes = sub.add_parser('estimator', help='the controllers on the true state and on the '
                         "EKF's and UKF's estimate from the car's sensors")
    pes.add_argument('--quick', action='store_true',
                     help="the track's quick scenarios, runs of at most 4 s (CI)")
    pes.add_argument('--scenarios', nargs='+', default=None, metavar='NAME',
                     help='track scenarios by name (default: all, or the quick ones)')
    pes.add_argument('--controllers', nargs='+', default=None, metavar='NAME',
                     help="track controllers, the reference first and the paper's last "
                     '(default: passive max, SH-ADD, polode LQR)')
    pes.add_argument('--sensors', default='sensors', help='sensors file (config name or path)')
    pes.add_argument('--no-sensitivity', action='store_true',
                     help='leave out the noise, bias, rate and latency variants')
    pes.add_argument('--out', default=os.path.join('results', 'estimator'))
    _runner_args(pes)
    psw = sub.add_parser('sweep', help='many track cases on Dask (local, or a cluster)')
    psw.add_argument('spec', help='sweep file (config name or path)')
    _runner_args(psw)
    psw.add_argument('--batch', type=int, default=None, help='cases per task')
    psw.add_argument('--quick', action='store_true', help='short runs')
    psw.add_argument('--out', default=os.path.join('results', 'sweep'))
    pw = sub.add_parser('weighting', help='an ISO 2631-1 frequency weighting, 0.1-100 Hz')
    pw.add_argument('name', choices=['Wk', 'We', 'Wd'])
    pw.add_argument('--json', action='store_true', help='print JSON')
    pt = sub.add_parser('elements', help='the force-element types a model file can use')
    pt.add_argument('--json', action='store_true', help='print JSON')
    args = parser.parse_args(argv)
    try:
        if args.command == 'road':
            from polode_ros.simulation import road
            x, left, right = road.profile(args.road_class, args.length, args.dx, args.seed,
                                          args.coherence, args.track_width)
            road.write_csv(args.out, x, left, right)
            print(f'{args.out}: class {args.road_class}, {x.size} points, RMS left '
                  f'{left.std() * 1e3:.2f} mm, right {right.std() * 1e3:.2f} mm')
        elif args.command == 'track':
            from polode_ros.studies.track_study import run_track
            _, table = run_track(args.out, args.quick, args.study, scheduler=args.scheduler,
                                 workers=args.workers)
            print(table)
        elif args.command == 'actuator':
            from polode_ros.studies import actuator_study as ast
            kw = {'scenarios': ('paper', 'road C 100'), 'taus_ms': (10, 20)} if args.quick \
                else {}
            _, table = ast.run_actuator(args.out, args.quick, scheduler=args.scheduler,
                                        workers=args.workers, **kw)
            print(table)
        elif args.command == 'general3d':
            from polode_ros.studies.general3d_study import run_general3d
            from polode_ros.studies.general3d_study import describe
            for res in run_general3d(args.out, args.case):
                print(describe(res))
        elif args.command == 'estimator':
            from polode_ros.studies import estimator_study as es
            _, table = es.run_estimator_study(
                args.out, args.quick, tuple(args.controllers or es.CONTROLLERS),
                args.scenarios, args.sensors, sensitivity=not args.no_sensitivity,
                scheduler=args.scheduler, workers=args.workers)
            print(table)
        elif args.command == 'sweep':
            from polode_ros.studies import sweep
            res = sweep.run_sweep(args.spec, args.out, args.scheduler, args.workers,
                                  args.batch, args.quick)
            print(json.dumps(res, indent=1))
            print(sweep.summarize(args.out))
        elif args.command == 'weighting':
            from polode_ros.simulation import comfort
            f = np.logspace(-1.0, 2.0, 91)
            mag = comfort.magnitude(args.name, f)
            if args.json:
                print(json.dumps({'name': args.name, 'f': f.tolist(),
                                  'magnitude': mag.tolist()}))
            for fk, mk in [] if args.json else zip(f[::3], mag[::3]):
                print(f'{fk:8.3f} Hz  {mk:.4f}  {20 * np.log10(mk):7.2f} dB')
        elif args.command == 'elements':
            res = element_types()
            if args.json:
                print(json.dumps(res, indent=2))
            for e in [] if args.json else res:
                default = f"section {e['section']}"
                extra = ' (takes a damping command)' if e['controlled'] else ''
                states = f"; internal states {e['states']}" if e['states'] else ''
                print(f"{e['type']}: {default}, keys {e['keys']}{extra}{states}\n  "
                      f"{e['law']}")
        elif args.command == 'stability':
            res = stability(args.model, args.mount_B)
            if args.json:
                print(json.dumps(res, indent=2))
            else:
                _print_stability(res)
        elif args.command == 'analyze':
            res = analyze(args.model, args.lock)
            if args.json:
                print(json.dumps(res, indent=2))
            else:
                _print_analysis(res)
        elif args.command == 'run':
            summary = run(args.scenario, args.out)
            print(json.dumps(summary, indent=2))
        elif args.command == 'paper':
            from polode_ros.studies.paper_study import run_study
            run_study(args.out, args.study)
            with open(os.path.join(args.out, 'table.md'), encoding='utf-8') as stream:
                print(stream.read())
        elif args.command == 'elemental':
            from polode_ros.studies.elemental_study import run_elemental
            run_elemental(args.out)
            with open(os.path.join(args.out, 'table.md'), encoding='utf-8') as stream:
                print(stream.read())
        elif args.command == 'polode':
            from polode_ros.studies.polode_study import run_polode
            out = args.out or os.path.join('results', f'polode_{args.sliders}')
            run_polode(args.sliders, out)
            with open(os.path.join(out, 'table.md'), encoding='utf-8') as stream:
                print(stream.read())
    except (PolodeError, FloatingPointError, ValueError, OSError) as err:
        if isinstance(err, BrokenPipeError):        # `study ... | head`: not an error
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            return 0
        print(f'study: error: {err}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    return 0


if __name__ == '__main__':
    np.seterr(all='ignore')
    sys.exit(main())
