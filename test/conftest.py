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


_BUILD = {}


def _start_build(ws):
    """Copy the package into ``ws``/src and start ``colcon build`` there (in the background)."""
    src = ws / 'src' / 'polode_ros'
    # the source tree's compiled kernels come along (not its .pyc): the install step
    # reuses them where the sources are the same (setup.py, reuse_source_cache)
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns(
        '.venv', '.git', 'results', 'build', 'install', 'log', '*.pyc',
        '.pytest_cache', '.hypothesis'))
    colcon = os.path.join(os.path.dirname(sys.executable), 'colcon')
    log = open(ws / 'colcon_build.log', 'w+', encoding='utf-8')
    _BUILD['ws'], _BUILD['log'] = ws, log
    _BUILD['proc'] = subprocess.Popen([colcon, 'build', '--base-paths', 'src'], cwd=ws,
                                      stdout=log, stderr=subprocess.STDOUT, text=True)


def pytest_collection_finish(session):
    """
    Start the colcon build at once when some test needs it.

    Its install step compiles the install space's kernels on the second core while the
    in-process tests run on the first.
    """
    if any({'workspace', 'install_prefix'} & set(getattr(item, 'fixturenames', ()))
           for item in session.items):
        factory = session.config._tmp_path_factory       # pytest's own tmp_path_factory
        _start_build(factory.mktemp('ws'))


@pytest.fixture(scope='session')
def workspace(tmp_path_factory):
    """Build the package with colcon in a temporary workspace, as ros2 run needs it."""
    if 'proc' not in _BUILD:
        _start_build(tmp_path_factory.mktemp('ws'))
    proc, log = _BUILD['proc'], _BUILD['log']
    rc = proc.wait(timeout=900)
    log.seek(0)
    assert rc == 0, log.read()
    return _BUILD['ws']


@pytest.fixture(scope='session')
def install_prefix(workspace):
    """Return the install prefix, its site-packages on PYTHONPATH for child processes."""
    prefix = workspace / 'install' / 'polode_ros'
    site = next((prefix / 'lib').glob('python3*/site-packages'))
    os.environ['PYTHONPATH'] = str(site) + os.pathsep + os.environ.get('PYTHONPATH', '')
    os.environ['AMENT_PREFIX_PATH'] = str(prefix) + os.pathsep + os.environ.get(
        'AMENT_PREFIX_PATH', '')
    return prefix


def energy_residual(traj):
    """
    Return (largest residual, energy dissipated) of a run's energy balance, J.

    Kinetic + stored + gravity change against the work of the external forces and the road
    less the dissipation.
    """
    from polode_ros.simulation.analysis import series
    assert traj.failure is None
    s = series(traj)
    energy = s['kinetic'] + s['spring'] + s['gravity']
    residual = (energy - energy[0]) - (s['work_ext'] - s['dissipated'])
    return float(np.max(np.abs(residual))), float(s['dissipated'][-1])


def executables():
    """Return setup.py's EXECUTABLES: console script name -> 'module:function'."""
    import ast
    with open(os.path.join(ROOT, 'setup.py'), encoding='utf-8') as stream:
        tree = ast.parse(stream.read())
    node = next(n for n in tree.body if isinstance(n, ast.Assign)
                and getattr(n.targets[0], 'id', '') == 'EXECUTABLES')
    return ast.literal_eval(node.value)


def ros_domain(offset=0):
    """Return a ROS_DOMAIN_ID of this test run (1-200), so parallel runs never meet."""
    return 1 + (os.getpid() * 7 + offset) % 200


def rng(seed=0):
    """Return a seeded generator, so every random test is reproducible."""
    return np.random.default_rng(seed)


def pytest_addoption(parser):
    """``--soak-seconds``: length of the 1 kHz soak run (default 30 s)."""
    parser.addoption('--soak-seconds', type=float, default=30.0,
                     help='length of the 1 kHz real-time soak run in test_fault_runs, s')


# The tiers.  ``ros``: a test that starts ROS nodes or processes (in this process or as
# ros2 run would), the colcon build included; ``fault``: the fault runs (the closed loop as
# processes under faults); ``study``: a whole study or benchmark run.  The fast tier
# (``scripts/test --fast``) is the library's tests: none of these.
ROS_MODULES = {'test_bound_input', 'test_echo_floor', 'test_fault_injection',
               'test_front_door', 'test_mr_damper_driver', 'test_nodes', 'test_package_build',
               'test_runtime_params', 'test_sros2_policy', 'test_stops', 'test_fault_runs',
               'test_state_estimator',
               'test_take_bench'}
FAULT_MODULES = {'test_fault_runs'}
STUDY_MODULES = {'test_actuator_study', 'test_elemental_study', 'test_general3d_study',
                 'test_paper_study', 'test_polode_study', 'test_runner', 'test_spatial_bench',
                 'test_study', 'test_sweep', 'test_sweep_bench', 'test_track_study',
                 'test_estimator_bench', 'test_wheel'}


@pytest.hookimpl(tryfirst=True)        # before -m deselects by these marks
def pytest_collection_modifyitems(config, items):
    """Mark each test with its tier (``ros``, ``fault``, ``study``) from its module, fixtures."""
    for item in items:
        module = item.module.__name__.rsplit('.', 1)[-1] if item.module else ''
        fixtures = set(getattr(item, 'fixturenames', ()))
        if module in ROS_MODULES or {'workspace', 'install_prefix'} & fixtures:
            item.add_marker(pytest.mark.ros)
        if module in FAULT_MODULES:
            item.add_marker(pytest.mark.fault)
        if module in STUDY_MODULES:
            item.add_marker(pytest.mark.study)
