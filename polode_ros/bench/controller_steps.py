# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The controller's step times on the paper study's closed-loop states (``bench`` tables).

Every step of the successive LQR split into linearization, Riccati solve and the rest, the
Riccati paths it took and its deadline misses, with a plain scipy CARE on the same
linearizations timed in the same run.
"""

import time

import numpy as np

CONTROLLER_CASES = ('DASS', 'MDSS_2D', 'MDSS_4D')


def stats(values_s):
    """Return the median and p99 of times in s, in us."""
    us = np.asarray(values_s, float) * 1e6
    return float(np.median(us)), float(np.percentile(us, 99))


def time_controller_steps(repeat=1, period=None, modes=('care', 'care_warm'), budget=None):
    """
    Time controller steps (us) on the states of the study's closed loops, by Riccati mode.

    The states come from the closed-loop runs of ``study paper`` (MDSS_4D up to where it
    leaves its range), one every ``period`` s (the study's control period by default); each
    is fed to a fresh controller in order, so warm starts see what they would see on line.
    ``care_warm`` runs with the node's ``step_budget`` (``budget`` s overrides it).  Returns
    one row per case and mode, with the split into linearization, Riccati solve and the
    rest, the Riccati paths taken, the deadline misses, and a plain scipy CARE solve of the
    same size on the same linearizations, timed in the same run.
    """
    import scipy.linalg
    from polode_ros.control.factory import build_controller
    from polode_ros.mechanics.diagnostics import roll_frequency
    from polode_ros.models import load_model
    from polode_ros.params.settings import CONTROLLER, resolve
    from polode_ros.simulation.excitation import SineForce
    from polode_ros.studies.paper_study import load_study, run_case
    if budget is None:
        budget = resolve(CONTROLLER, {})['step_budget']     # the realtime node's
    source, study = load_study()
    period = study['control_period'] if period is None else period
    models = {'half_car_dass': load_model('half_car_dass')}
    freq, _ = roll_frequency(models['half_car_dass'])
    force = SineForce(1, 0, float(study['excitation']['amplitude']), freq)
    rows = []
    for case in study['scenarios']:
        if case['name'] not in CONTROLLER_CASES:
            continue
        run = run_case(case, study, force, source, models)
        states = [(t, x) for t, x in zip(run['traj'].t, run['traj'].x)
                  if study['window'][0] <= t and (run['traj'].failure is None
                                                  or t < run['traj'].t[-1] - 0.05)]
        states = states[::max(int(round(period / study['step'])), 1)]
        for mode in modes:
            spec = dict(case['controller'], riccati=mode,
                        step_budget=budget if mode == 'care_warm' else 0.0)
            ctl = build_controller(run['mech'], spec)
            total, lin, ric, plain, paths = [], [], [], [], {}
            for _ in range(repeat):
                ctl.reset()
                for t, x in states:
                    cmd = ctl.step(t, x, force(t))
                    if cmd.fallback:
                        continue
                    total.append(cmd.solve_time)
                    lin.append(cmd.info['t_linearize'])
                    ric.append(cmd.info['t_riccati'])
                    path = cmd.info['riccati_path']
                    paths[path] = paths.get(path, 0) + 1
                    if len(plain) < 300:
                        start = time.perf_counter()
                        scipy.linalg.solve_continuous_are(ctl.last_a, ctl.b_prev, ctl.q, ctl.r)
                        plain.append(time.perf_counter() - start)
            med, p99 = stats(total)
            row = {'case': case['name'], 'states': run['mech'].nx,
                   'dampers_controlled': int(ctl.ctrl.size), 'riccati': mode,
                   'period_ms': period * 1e3, 'step_budget_us': spec['step_budget'] * 1e6,
                   'steps': len(total), 'step_us_median': med, 'step_us_p99': p99,
                   'linearize_us_median': stats(lin)[0], 'linearize_us_p99': stats(lin)[1],
                   'riccati_us_median': stats(ric)[0], 'riccati_us_p99': stats(ric)[1],
                   'rest_us_median': stats(np.array(total) - np.array(lin)
                                           - np.array(ric))[0],
                   'paths': paths, 'deadline_misses': int(ctl.deadline_misses)}
            if plain:
                row['plain_scipy_care_us_median'], row['plain_scipy_care_us_p99'] = \
                    stats(plain)
            rows.append(row)
    return rows
