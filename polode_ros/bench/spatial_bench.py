# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
``bench --spatial``: the 3D engine's speed (issue: 50x real time, SLQR step p99 <= 1 ms).

Usage::

    bench --spatial [--repeat N] [--out DIR]

- the ``hexapod`` plant alone, 10 s at a 1 ms step (the compiled RK4 loop), N runs after
  a warm-up: wall time and real-time factor;
- the successive LQR's step on the models it drives (12 states), over a 4 s closed loop at
  200 Hz from a combined roll-and-pitch start: median and p99 of the step, with one plain
  scipy CARE of the same A, B, Q, R timed beside it (median and p99) in the same run.

Writes ``bench_spatial.json`` and ``bench_spatial.md`` into DIR (``results/bench``).
"""

import argparse
import json
import os
import sys
import time

import numpy as np

SLQR = {'type': 'lqr', 'q_weights': {'phi': 1e4, 'theta': 1e4, 'phi_dot': 400.0,
                                     'theta_dot': 400.0}, 'r_weight': 1.0,
        'riccati': 'care_warm'}


def plant_speed(repeat=3, seconds=10.0):
    """Return the hexapod plant's wall times (s) of ``seconds`` at 1 ms, after a warm-up."""
    from polode_ros.mechanics.spatial import spatial_dynamics as dyn
    from polode_ros.models import load_body3d
    m = load_body3d('spatial_hexapod')
    x0 = dyn.initial_state(m)
    x0[7:13] = [0.05, 0.02, 0.0, 0.3, -0.2, 0.1]
    dyn.simulate(m, x0, 0.01, 1e-3)
    walls = []
    for _ in range(repeat):
        start = time.perf_counter()
        dyn.simulate(m, x0, seconds, 1e-3)
        walls.append(time.perf_counter() - start)
    return {'model': m.name, 'simulated_s': seconds, 'step_s': 1e-3, 'walls_s': walls,
            'real_time_factor_median': seconds / float(np.median(walls))}


def slqr_steps(name, seconds=4.0, period=0.005):
    """Return the SLQR step's and a plain CARE's times (us) over a closed loop on ``name``."""
    from polode_ros.control.factory import build_controller
    from polode_ros.mechanics.spatial import spatial_dynamics as dyn
    from polode_ros.mechanics.spatial.spatial_mechanism import SpatialMechanism
    from polode_ros.models import load_body3d
    from scipy.linalg import solve_continuous_are
    m = load_body3d(name)
    mech = SpatialMechanism(m)
    ctl = build_controller(mech, SLQR)
    x0 = dyn.initial_state(m)
    x0[10:13] = [0.3, 0.15, 0.0]
    steps, cares = [], []
    held = {'t': -1.0, 'u': m.u_nominal}
    ctl.step(0.0, mech.minimal_state(x0), np.zeros(0))       # compiles: not timed
    ctl.reset()

    def policy(t, xf):
        if t - held['t'] >= period - 1e-12:
            held['t'] = t
            xm = mech.minimal_state(xf)
            start = time.perf_counter()
            held['u'] = ctl.step(t, xm, np.zeros(0)).u
            steps.append(time.perf_counter() - start)
            a, b, *_ = mech.dynamics().linearized_problem(
                xm, held['u'], None, ctl.ctrl, ctl.fixed, ctl.scale, xm, np.zeros_like(xm))
            start = time.perf_counter()
            solve_continuous_are(a, b, ctl.q, ctl.r)
            cares.append(time.perf_counter() - start)
        return held['u']
    dyn.simulate(m, x0, seconds, 1e-3, policy=policy)
    us = 1e6
    return {'model': name, 'states': mech.nx, 'dampers': len(m.dampers), 'steps': len(steps),
            'step_us_median': float(np.median(steps)) * us,
            'step_us_p99': float(np.percentile(steps, 99)) * us,
            'care_us_median': float(np.median(cares)) * us,
            'care_us_p99': float(np.percentile(cares, 99)) * us}


def main(argv=None):
    """Entry point of ``bench --spatial``."""
    parser = argparse.ArgumentParser(prog='bench --spatial', description=__doc__.split('\n')[1])
    parser.add_argument('--repeat', type=int, default=3)
    parser.add_argument('--out', default=os.path.join('results', 'bench'))
    args = parser.parse_args(argv)
    plant = plant_speed(args.repeat)
    steps = [slqr_steps(n) for n in ('spatial_car_body_8', 'spatial_hexapod')]
    walls = ', '.join(f'{w:.3f}' for w in plant['walls_s'])
    lines = [f"plant {plant['model']}, {plant['simulated_s']:g} s at 1 ms: "
             f"{plant['real_time_factor_median']:.1f}x real time (median of "
             f"{len(plant['walls_s'])}; walls {walls} s)",
             '', '| SLQR step | states | dampers | steps | median [us] | p99 [us] | '
             'plain scipy CARE median / p99 [us] |', '|---|---|---|---|---|---|---|']
    for r in steps:
        lines.append(f"| {r['model']} | {r['states']} | {r['dampers']} | {r['steps']} | "
                     f"{r['step_us_median']:.0f} | {r['step_us_p99']:.0f} | "
                     f"{r['care_us_median']:.0f} / {r['care_us_p99']:.0f} |")
    text = '\n'.join(lines) + '\n'
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, 'bench_spatial.json'), 'w', encoding='utf-8') as f:
        json.dump({'plant': plant, 'slqr': steps}, f, indent=1)
    with open(os.path.join(args.out, 'bench_spatial.md'), 'w', encoding='utf-8') as f:
        f.write(text)
    print(text)
    return 0


if __name__ == '__main__':
    sys.exit(main())
