# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""``study actuator`` on a small subset: files, figures, and the share of the gain kept."""

import json

import numpy as np
from polode_ros.studies.actuator_study import run_actuator


def test_a_small_actuator_study_writes_its_files_and_consistent_figures(tmp_path):
    rows, table = run_actuator(str(tmp_path), quick=True, scenarios=('road C 100',),
                               controllers=('passive max', 'SH-ADD'), taus_ms=(20,),
                               progress=False)
    for name in ('actuator.json', 'table.md', 'roll_vs_tau.png', 'mr_loops.png'):
        assert (tmp_path / name).stat().st_size > 0, name
    data = json.loads((tmp_path / 'actuator.json').read_text())
    cases = {(r['controller'], r['actuator'], r['tau_ms'], r['compensated'])
             for r in data['rows']}
    assert len(data['rows']) == len(cases) == 2 * 5      # ideal, lag x2, MR x2
    by = {(r['controller'], r['actuator'], r['tau_ms'], r['compensated']): r for r in rows}
    ref = by[('passive max', 'ideal', 0.0, False)]
    # a constant command: the lag changes (almost) nothing
    lagged = by[('passive max', 'lag', 20.0, False)]
    assert abs(lagged['roll_rms_rad'] / ref['roll_rms_rad'] - 1.0) < 0.01
    # the share kept is the ratio of the two reductions over passive max
    ideal, lag = by[('SH-ADD', 'ideal', 0.0, False)], by[('SH-ADD', 'lag', 20.0, True)]
    base = 1.0 - ideal['roll_rms_rad'] / ref['roll_rms_rad']
    red = 1.0 - lag['roll_rms_rad'] / by[('passive max', 'lag', 20.0, True)]['roll_rms_rad']
    if base > 0.01 and lag['completed']:
        assert np.isclose(lag['reduction_kept'], red / base)
    assert '### road C 100' in table and 'lag 20 ms, comp.' in table and 'MR' in table
    mr = [r for r in rows if r['actuator'] == 'mr']
    assert all(r['plant'] == 'half_car_dass_tires_mr' and 'driver_fail_safe' in r for r in mr)
