# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
estimator_bench: the state estimator's cost per reading, as the node takes them.

Usage::

    python -m polode_ros.bench.estimator_bench [--seconds S] [--model M] [--sensors F ...]
        [--filters ekf ukf] [--holds 0 0.005] [--out DIR]

The plant (``--model``, the DASS with tires by default) drives over ISO 8608's class C road
at 60 km/h under a lateral force (the paper's 2000 N; 1000 N on tires) with nominal
damping; its sensors (``config/sensors.yaml``: the IMU at 500 Hz, the struts at 200 Hz)
are sampled and delivered after their latencies, and a
:class:`.estimation.estimator.StateEstimator` takes each reading as ``state_estimator``
does (checks, timeline, predict and update) and gives an estimate once a 5 ms period.
Each call is timed with ``time.perf_counter_ns``; the table gives per configuration the
readings a second, the p50, p99 and largest cost of a reading, of an estimate, the share
of one core the rates need, and the EKF's linearizations.  Writes ``estimator_bench.json``
in ``--out`` (results/bench).  A benchmark, not a test: the figures are this machine's.
"""

import argparse
import json
import os
import time

import numpy as np
from polode_ros.errors import PolodeError

PERIOD_NS = 5_000_000


def _run(mech, sensors, kind, hold, seconds, seed=1, scheduled=False):
    """Time one configuration; return its row."""
    from polode_ros.estimation.augmented import road_model
    from polode_ros.estimation.estimator import StateEstimator
    from polode_ros.simulation.excitation import Combined, SineForce
    from polode_ros.simulation.road import profile, RoadInput
    from polode_ros.simulation.sensors import SensorSuite
    from polode_ros.simulation.simulate import Plant
    nf = len(mech.forces)
    # the paper's 2000 N; 1000 N on tires, which the car holds with nominal damping (at
    # 2000 N the DASS on tires reached its wheel-angle limit, chi = -0.6, at 0.81 s)
    force = SineForce(mech.n_inputs, 0, 1000.0 if mech.roads else 2000.0, 0.7)
    if mech.roads:
        speed = 60.0 / 3.6
        x, left, right = profile('C', speed * seconds + 20.0, 0.05, seed=seed)
        tracks = dict(zip(mech.roads, (left, right)))
        force = Combined(force, RoadInput(mech, x, tracks, speed))
    plant = Plant(mech, seconds, 0.001, force, PERIOD_NS * 1e-9)
    suite = SensorSuite(mech, sensors, seed=seed)
    est = StateEstimator(mech, sensors, kind, 0.001,
                         road=road_model('C', 60.0 / 3.6) if mech.roads else None,
                         t0_ns=plant.t_ns, x0=plant.x, hold=hold, scheduled=scheduled)
    reading_ns, estimate_ns, linearize_ns = [], [], []
    u = mech.u_nominal.copy()
    while not plant.done:
        k0 = plant.k
        est.set_damping(plant.t_ns, u)
        est.set_force(plant.t_ns, plant.forces[k0, :nf])
        if not plant.advance(u):
            raise PolodeError(f'the plant failed: {plant.failure}')
        for k in range(k0 + 1, plant.k + 1):
            suite.sample(plant.t0_ns + k * plant.step_ns, plant.xs[k], plant.us[k],
                         plant.forces[k])
        for r in suite.deliver(plant.t_ns):
            t = time.perf_counter_ns()
            est.reading(r.sensor, r.stamp_ns, r.values)
            reading_ns.append(time.perf_counter_ns() - t)
        t = time.perf_counter_ns()
        est.estimate(plant.t_ns)
        estimate_ns.append(time.perf_counter_ns() - t)
        if scheduled:               # as the node does on the force's tick, after publishing
            t = time.perf_counter_ns()
            est.relinearize()
            linearize_ns.append(time.perf_counter_ns() - t)
    r_us, e_us = np.array(reading_ns) / 1e3, np.array(estimate_ns) / 1e3
    l_us = np.array(linearize_ns or [0]) / 1e3
    rate = sum(s.rate for s in sensors)
    return {'model': mech.name, 'sensors': '+'.join(f'{s.name}@{s.rate:g}' for s in sensors),
            'filter': kind, 'hold_s': hold, 'scheduled': scheduled,
            'readings': int(r_us.size),
            'readings_per_s': rate,
            'reading_us_p50': float(np.percentile(r_us, 50)),
            'reading_us_p99': float(np.percentile(r_us, 99)),
            'reading_us_max': float(r_us.max()),
            'estimate_us_p50': float(np.percentile(e_us, 50)),
            'estimate_us_p99': float(np.percentile(e_us, 99)),
            'relinearize_us_p50': float(np.percentile(l_us, 50)),
            'relinearize_us_p99': float(np.percentile(l_us, 99)),
            'core_share': float(rate * r_us.mean() * 1e-6
                                + (e_us.mean() + l_us.mean()) * 1e-6 / 0.005),
            'accepted': int(est.counts['accepted']),
            'linearizations': int(getattr(est.filt, 'linearized', -1))}


def run(seconds=2.0, model='half_car_dass_tires', sensor_files=('sensors',),
        filters=('ekf', 'ukf'), holds=(0.0, 0.005)):
    """
    Return the bench's rows: every sensors file, filter and hold (the UKF holds none).

    Each positive hold twice: linearized on the readings' path, and scheduled
    (``relinearize`` once a period after the estimate, as ``state_estimator`` does with
    ``publish_on: external_force``).
    """
    from polode_ros.models import load_model
    from polode_ros.simulation.sensors import load_sensors
    mech = load_model(model)
    rows = []
    for name in sensor_files:
        sensors = load_sensors(mech, name)
        _run(mech, sensors, 'ekf', 0.0, 0.02)               # the kernels loaded, not timed
        for kind in filters:
            for hold in (holds if kind == 'ekf' else (0.0,)):
                for scheduled in ((False, True) if kind == 'ekf' and hold > 0 else (False,)):
                    rows.append(dict(_run(mech, sensors, kind, hold, seconds,
                                          scheduled=scheduled), file=name))
    return rows


def table(rows):
    """Return the rows as a Markdown table."""
    head = ('| sensors | filter | hold (ms) | readings/s | reading p50 / p99 / max (us) '
            '| estimate p50 / p99 (us) | relinearize p50 / p99 (us) | core share '
            '| linearizations |\n|---|---|---|---|---|---|---|---|---|\n')
    lines = []
    for r in rows:
        relin = (f"{r['relinearize_us_p50']:.0f} / {r['relinearize_us_p99']:.0f}"
                 if r['scheduled'] else '-')
        lines.append(
            f"| {r['sensors']} | {r['filter']} | {r['hold_s'] * 1e3:g}"
            f"{' scheduled' if r['scheduled'] else ''} | {r['readings_per_s']:g} "
            f"| {r['reading_us_p50']:.0f} / {r['reading_us_p99']:.0f} / "
            f"{r['reading_us_max']:.0f} | {r['estimate_us_p50']:.0f} / "
            f"{r['estimate_us_p99']:.0f} | {relin} | {100 * r['core_share']:.0f} % "
            f"| {r['linearizations']} |\n")
    return head + ''.join(lines)


def main(argv=None):
    """Entry point of ``estimator_bench``."""
    parser = argparse.ArgumentParser(prog='estimator_bench',
                                     description=__doc__.strip().split('\n')[0])
    parser.add_argument('--seconds', type=float, default=2.0)
    parser.add_argument('--model', default='half_car_dass_tires')
    parser.add_argument('--sensors', nargs='+', default=['sensors'])
    parser.add_argument('--filters', nargs='+', choices=('ekf', 'ukf'), default=['ekf', 'ukf'])
    parser.add_argument('--holds', nargs='+', type=float, default=[0.0, 0.005])
    parser.add_argument('--out', default=os.path.join('results', 'bench'))
    args = parser.parse_args(argv)
    if args.seconds <= 0 or any(h < 0 for h in args.holds):
        parser.error('--seconds must be positive and --holds at least 0')
    try:
        rows = run(args.seconds, args.model, args.sensors, args.filters, args.holds)
    except PolodeError as err:
        parser.exit(2, f'estimator_bench: error: {err}\n')
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, 'estimator_bench.json'), 'w', encoding='utf-8') as f:
        json.dump(rows, f, indent=1)
    print(table(rows), end='')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
