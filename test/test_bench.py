# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The bench's pieces: the integrator timing and the solve comparison it reports."""

from polode_ros.bench import bench


def test_integrator_rows_and_the_solve_comparison():
    rows = bench.time_integrator_paths(n=5)
    steps = [r for r in rows if 'step_us_median' in r]
    assert [r['model'] for r in steps] == ['half_car_dass', 'half_car_mdss']
    assert all(0 < r['step_us_median'] <= r['step_us_p99'] for r in steps)
    solve = rows[-1]
    assert solve['lapack_us'] > 0 and solve['kernel_us'] > 0
    assert set(bench.machine_info()) >= {'python', 'numpy', 'numba', 'cpus'}
