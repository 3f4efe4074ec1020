# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Params files under any namespace; unknown names and unmatched sections reported or refused."""

import glob
import os

from conftest import ROOT, ros_domain
from polode_ros.errors import PolodeError
from polode_ros.params.settings import NODES, params_file_problems, PLANT
from polode_ros.params.settings import section_matches
import pytest
import yaml


@pytest.mark.parametrize('key, fqn, hit', [
    ('plant_sim', '/plant_sim', True), ('plant_sim', '/car2/plant_sim', False),
    ('/**/plant_sim', '/plant_sim', True), ('/**/plant_sim', '/car2/plant_sim', True),
    ('/**/plant_sim', '/a/b/plant_sim', True), ('/**', '/car2/controller', True),
    ('/*/plant_sim', '/car2/plant_sim', True), ('/*/plant_sim', '/plant_sim', False),
    ('/car2/plant_sim', '/car2/plant_sim', True), ('/car2/plant_sim', '/car1/plant_sim', False),
    ('controler', '/controller', False)])
def test_sections_match_as_rcl_matches_them(key, fqn, hit):
    assert section_matches(key, fqn) is hit


def test_problems_name_the_typo_and_the_section():
    data = {'/**/plant_sim': {'ros__parameters': {'duration': 1.0, 'durtion': 2.0}},
            'plant_sim_x': {'ros__parameters': {}}, '/**/controller': {}}
    problems = params_file_problems(data, '/car2/plant_sim', PLANT)
    assert any("'plant_sim_x'" in p for p in problems)
    assert any('durtion' in p and 'duration' not in p.split(':')[-1] for p in problems)
    # a plain section, seen by a namespaced node, is one that matches nothing
    assert params_file_problems({'plant_sim': {}}, '/car2/plant_sim', PLANT)
    assert not params_file_problems({'plant_sim': {}}, '/plant_sim', PLANT)


def test_shipped_params_files_work_under_any_namespace():
    for path in glob.glob(os.path.join(ROOT, 'config', 'ros_*.yaml')):
        with open(path, encoding='utf-8') as stream:
            data = yaml.safe_load(stream)
        nodes = {'plant_sim', 'controller'} | (
            {'mr_damper_driver'} if path.endswith('ros_mr.yaml') else set()) | (
            {'state_estimator'} if 'ros_estimator' in path else set())
        assert set(data) == {f'/**/{n}' for n in nodes}, path
        for ns in ('', '/car2', '/a/b'):
            for node in nodes:
                assert not params_file_problems(data, f'{ns}/{node}', NODES[node]), path


@pytest.fixture()
def ros():
    os.environ['ROS_DOMAIN_ID'] = str(ros_domain(95))
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    import rclpy
    made = []

    def init(args):
        rclpy.init(args=args)
        made.append(True)
    yield init
    rclpy.try_shutdown()


def _file(tmp_path, text):
    path = tmp_path / 'params.yaml'
    path.write_text(text)
    return str(path)


def test_a_namespaced_node_takes_its_section_and_warns_of_the_rest(ros, tmp_path):
    from polode_ros.nodes.controller import DampingController
    path = _file(tmp_path, '/**/controller:\n  ros__parameters:\n    r_weight: 3.0\n'
                 '    q_weigths: [1.0, 2.0]\ncontroler:\n  ros__parameters:\n'
                 '    r_weight: 5.0\n')
    argv = ['--ros-args', '-r', '__ns:=/car2', '--params-file', path]
    ros(argv)
    node = DampingController(argv=argv)
    try:
        assert node.get_fully_qualified_name() == '/car2/controller'
        assert node.values['r_weight'] == 3.0
        assert 'q_weigths' in node.params_report and "'controler'" in node.params_report
        assert '\n' not in node.params_report
    finally:
        node.destroy_node()


def test_strict_params_refuses_to_start(ros, tmp_path):
    from polode_ros.nodes.plant_sim import PlantSim
    path = _file(tmp_path, '/**/plant_sim:\n  ros__parameters:\n    durtion: 3.0\n')
    argv = ['--ros-args', '--params-file', path, '-p', 'strict_params:=true']
    ros(argv)
    with pytest.raises(PolodeError, match='durtion'):
        PlantSim(argv=argv)


def test_a_shipped_file_sets_a_namespaced_plant(ros):
    from polode_ros.nodes.plant_sim import PlantSim
    path = os.path.join(ROOT, 'config', 'ros_dass.yaml')
    argv = ['--ros-args', '-r', '__ns:=/car2', '--params-file', path]
    ros(argv)
    node = PlantSim(argv=argv)
    try:
        assert node.values['timing_mode'] == 'lockstep' and node.values['duration'] == 15.0
        assert node.params_report is None
    finally:
        node.destroy_node()


# each node's run-time parameters, the value set and what it changes in the running node:
# (value, read it back from the node, what it reads after the change)
ESTIMATOR_EFFECTS = {
    'sensor_timeout': (0.3, lambda n: (n.est.sensor_timeout_ns, {b.binding.timeout_s
                                                                 for b in n.inputs.values()}),
                       (300_000_000, {0.3})),
    'stuck_after': (7, lambda n: n.est.stuck_after, 7),
    'diagnostics_rate': (5.0, lambda n: n.diag_timer.timer_period_ns, 200_000_000),
}
DRIVER_EFFECTS = {
    'compensate_lag': (False, lambda n: n.driver.compensate_lag, False),
    'fail_safe': ('fixed', lambda n: n.driver.fail_safe, 'fixed'),
    'fail_safe_current': (0.5, lambda n: n.driver.fail_safe_current, 0.5),
    'command_timeout': (0.3, lambda n: n.cmd_in.binding.timeout_s, 0.3),
    'diagnostics_rate': (5.0, lambda n: n.diag_timer.timer_period_ns, 200_000_000),
}


@pytest.mark.parametrize('node_name, effects', [('state_estimator', ESTIMATOR_EFFECTS),
                                                ('mr_damper_driver', DRIVER_EFFECTS)])
def test_every_parameter_set_at_run_time_takes_effect(ros, node_name, effects):
    # before, the estimator accepted all three and kept what it was configured with, and
    # the driver's command_timeout reached its stale watch only, not its bound sources
    from polode_ros.nodes.mr_damper_driver import MRDamperDriver
    from polode_ros.nodes.state_estimator import StateEstimatorNode
    from polode_ros.params.settings import NODES
    from rclpy.parameter import Parameter
    assert {p.name for p in NODES[node_name] if not p.read_only} == set(effects)
    ros(None)
    node = {'state_estimator': StateEstimatorNode, 'mr_damper_driver': MRDamperDriver}[
        node_name]()
    try:
        for name, (value, read, want) in effects.items():
            assert read(node) != want, name
            res = node.set_parameters([Parameter(name, value=value)])[0]
            assert res.successful, res.reason
            assert read(node) == want, name
    finally:
        node.destroy_node()
