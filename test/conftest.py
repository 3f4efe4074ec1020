# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Shared fixtures: the paper's models and one free-case run, built once per session."""

import os
import shutil
import subprocess
import sys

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


@pytest.fixture(scope='session')
def workspace(tmp_path_factory):
    """Build the package with colcon in a temporary workspace, as ros2 run needs it."""
    ws = tmp_path_factory.mktemp('ws')
    src = ws / 'src' / 'polode_ros'
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns(
        '.venv', '.git', 'results', 'build', 'install', 'log', '__pycache__',
        '.pytest_cache', '.hypothesis'))
    colcon = os.path.join(os.path.dirname(sys.executable), 'colcon')
    res = subprocess.run([colcon, 'build', '--base-paths', 'src'], cwd=ws,
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stdout + res.stderr
    return ws


@pytest.fixture(scope='session')
def install_prefix(workspace):
    """Return the install prefix, its site-packages on PYTHONPATH for child processes."""
    prefix = workspace / 'install' / 'polode_ros'
    site = next((prefix / 'lib').glob('python3*/site-packages'))
    os.environ['PYTHONPATH'] = str(site) + os.pathsep + os.environ.get('PYTHONPATH', '')
    os.environ['AMENT_PREFIX_PATH'] = str(prefix) + os.pathsep + os.environ.get(
        'AMENT_PREFIX_PATH', '')
    return prefix


def ros_domain(offset=0):
    """Return a ROS_DOMAIN_ID of this test run (1-200), so parallel runs never meet."""
    return 1 + (os.getpid() * 7 + offset) % 200


def rng(seed=0):
    """Return a seeded generator, so every random test is reproducible."""
    return np.random.default_rng(seed)


def pytest_addoption(parser):
    """``--soak-seconds``: length of the 1 kHz soak run (default 60 s)."""
    parser.addoption('--soak-seconds', type=float, default=60.0,
                     help='length of the 1 kHz real-time soak run in test_fault_runs, s')
