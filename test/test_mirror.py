# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Test modules mirror the package modules."""

import os

from conftest import ROOT

HERE = os.path.join(ROOT, 'test')
# modules tested through another test module, and the word that shows it there: the nodes
# and tools run as processes or through the studies that use them
COVERED_BY = {
    'control/factory.py': ('test_slqr.py', 'build_controller'),
    'nodes/lifecycle.py': ('test_mr_damper_driver.py', 'lifecycle'),
    'nodes/bound_input.py': ('test_runtime_params.py', 'bound_input'),
    'nodes/controller.py': ('test_nodes.py', 'controller'),
    'nodes/plant_sim.py': ('test_nodes.py', 'plant_sim'),
    'nodes/entry.py': ('test_stops.py', 'SIGTERM'),
    'nodes/ros_params.py': ('test_runtime_params.py', 'SetParameters'),
    'simulation/analysis.py': ('test_dynamics.py', 'analysis'),
    'ros_tools/closed_loop.py': ('test_nodes.py', 'closed_loop'),
    'ros_tools/recorder.py': ('test_fault_runs.py', 'in_bag'),
    'ros_tools/report.py': ('test_nodes.py', 'report'),
    'studies/run_report.py': ('test_study.py', 'summary.json'),
}
# test modules that check the package as a whole, not one module
SUITES = {'test_lint.py', 'test_layers.py', 'test_mirror.py', 'test_properties.py',
          'test_physics_properties.py', 'test_front_door.py', 'test_fault_runs.py',
          'test_package_build.py', 'test_half_car.py', 'test_nodes.py',
          'test_runtime_params.py', 'test_params_files.py', 'test_stops.py',
          'test_sros2_policy.py', 'test_setup_env.py', 'test_wheel.py', 'test_docs.py'}


def _modules():
    pkg = os.path.join(ROOT, 'polode_ros')
    for folder, _, files in os.walk(pkg):
        for name in files:
            if name.endswith('.py') and name != '__init__.py':
                yield os.path.relpath(os.path.join(folder, name), pkg).replace(os.sep, '/')


def test_every_module_has_its_test_module():
    missing = []
    for rel in _modules():
        own = 'test_' + os.path.basename(rel)
        if os.path.exists(os.path.join(HERE, own)):
            continue
        if rel in COVERED_BY:
            test, word = COVERED_BY[rel]
            with open(os.path.join(HERE, test), encoding='utf-8') as stream:
                if word in stream.read():
                    continue
        missing.append(rel)
    assert not missing, missing


def test_every_test_module_is_named_for_a_module_or_is_a_suite():
    names = {'test_' + os.path.basename(rel) for rel in _modules()}
    stray = [f for f in os.listdir(HERE) if f.startswith('test_') and f.endswith('.py')
             and f not in names and f not in SUITES]
    assert not stray, stray
