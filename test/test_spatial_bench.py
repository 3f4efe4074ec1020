# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""``bench --spatial``: its measurements are made (the figures are the bench's, not a test's)."""

from polode_ros.bench import spatial_bench


def test_the_plant_and_the_slqr_step_are_timed():
    plant = spatial_bench.plant_speed(repeat=1, seconds=0.2)
    assert len(plant['walls_s']) == 1 and plant['real_time_factor_median'] > 0.0
    r = spatial_bench.slqr_steps('spatial_car_body_8', seconds=0.1)
    assert r['states'] == 12 and r['dampers'] == 8 and r['steps'] == 20
    assert 0.0 < r['step_us_median'] <= r['step_us_p99']
    assert 0.0 < r['care_us_median'] <= r['care_us_p99']
