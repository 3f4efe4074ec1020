# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Shared fixtures: the paper's models and one free-case run, built once per session."""

import os

import numpy as np
import pytest

os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')
os.environ.setdefault('ROS_PYTHON_CHECK_FIELDS', '1')
os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CONFIG = os.path.join(ROOT, 'config')


@pytest.fixture(scope='session')
def dass():
    from polode_ros.models import load_model
    return load_model('half_car_dass')


@pytest.fixture(scope='session')
def mdss():
    from polode_ros.models import load_model
    return load_model('half_car_mdss')


@pytest.fixture(scope='session')
def free_run():
    """Run the paper's free scenario (DASS at c0, F at the damped roll frequency, 15 s)."""
    from polode_ros.simulation.analysis import series, summary_figures
    from polode_ros.simulation.scenario import load_scenario
    from polode_ros.simulation.simulate import ConstantDamping, simulate
    sc = load_scenario('scenario_free')
    traj = simulate(sc.mech, sc.duration, sc.step, sc.force, ConstantDamping(sc.damping))
    s = series(traj)
    return sc, traj, s, summary_figures(traj, s)


def rng(seed=0):
    """Return a seeded generator, so every random test is reproducible."""
    return np.random.default_rng(seed)
