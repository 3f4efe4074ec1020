# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""colcon builds the package as ament_python; what `ros2 run` relies on is in place."""

import os
import subprocess
import sys
import xml.etree.ElementTree as ET

from conftest import executables, ROOT
import pytest


EXECUTABLES = executables()
NODES = {'plant_sim', 'controller', 'mr_damper_driver', 'state_estimator'}


def test_package_xml_is_format_3_with_a_valid_maintainer():
    from catkin_pkg.package import parse_package
    pkg = parse_package(os.path.join(ROOT, 'package.xml'))
    assert pkg.package_format == 3 and pkg.name == 'polode_ros'
    assert pkg.get_build_type() == 'ament_python'
    deps = {d.name for d in pkg.exec_depends}
    assert {'rclpy', 'std_msgs', 'sensor_msgs', 'geometry_msgs', 'diagnostic_msgs',
            'rosgraph_msgs'} <= deps
    assert ET.parse(os.path.join(ROOT, 'package.xml')).getroot().get('format') == '3'


def test_colcon_build_is_ament_python(workspace):
    colcon = os.path.join(os.path.dirname(sys.executable), 'colcon')
    res = subprocess.run([colcon, 'list', '--base-paths', 'src'], cwd=workspace,
                         capture_output=True, text=True, timeout=60)
    line = next(ln for ln in res.stdout.splitlines() if ln.startswith('polode_ros'))
    assert line.split()[-1] == '(ros.ament_python)', line
    # and what ament_python installs: the console scripts where ros2 run looks for them
    assert (workspace / 'install' / 'polode_ros' / 'lib' / 'polode_ros' / 'controller').exists()


def test_ament_index_resolves_the_package(workspace):
    prefix = workspace / 'install' / 'polode_ros'
    marker = prefix / 'share' / 'ament_index' / 'resource_index' / 'packages' / 'polode_ros'
    assert marker.is_file()
    code = ('from ament_index_python.packages import get_package_prefix, '
            'get_package_share_directory;'
            'print(get_package_prefix("polode_ros")); '
            'print(get_package_share_directory("polode_ros"))')
    env = dict(os.environ, AMENT_PREFIX_PATH=str(prefix))
    res = subprocess.run([sys.executable, '-c', code], env=env, capture_output=True,
                         text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    assert res.stdout.split() == [str(prefix), str(prefix / 'share' / 'polode_ros')]
    assert (prefix / 'share' / 'polode_ros' / 'config' / 'half_car_dass.yaml').is_file()
    assert (prefix / 'share' / 'polode_ros' / 'package.xml').is_file()


@pytest.mark.parametrize('name', sorted(EXECUTABLES))
def test_executables_are_where_ros2_run_looks(workspace, name):
    exe = workspace / 'install' / 'polode_ros' / 'lib' / 'polode_ros' / name
    assert exe.is_file() and os.access(exe, os.X_OK)


@pytest.mark.parametrize('name', sorted(set(EXECUTABLES) - NODES))
def test_each_command_line_tool_answers_help_from_the_install_space(workspace, name):
    # every module:function the console scripts name imports and parses its arguments
    # (a module moved between folders and an entry point left behind fails here)
    prefix = workspace / 'install' / 'polode_ros'
    site = next((prefix / 'lib').glob('python3*/site-packages'))
    env = dict(os.environ, AMENT_PREFIX_PATH=str(prefix), PYTHONPATH=str(site))
    res = subprocess.run([sys.executable, str(prefix / 'lib' / 'polode_ros' / name), '--help'],
                         env=env, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert 'usage' in res.stdout.lower(), res.stdout


def test_every_node_entry_point_is_a_function_of_the_nodes():
    import importlib
    for name in NODES:
        module, func = EXECUTABLES[name].split(':')
        assert module == 'polode_ros.nodes.entry' and callable(
            getattr(importlib.import_module(module), func))


def test_installed_study_runs_from_the_install_space(workspace, tmp_path):
    prefix = workspace / 'install' / 'polode_ros'
    site = next((prefix / 'lib').glob('python3*/site-packages'))
    env = dict(os.environ, AMENT_PREFIX_PATH=str(prefix), PYTHONPATH=str(site))
    env.pop('POLODE_ROS_CONFIG', None)
    res = subprocess.run([sys.executable, str(prefix / 'lib' / 'polode_ros' / 'study'),
                          'analyze', 'half_car_dass', '--json'], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert '"dof": 1' in res.stdout


def test_closed_loop_takes_the_package_or_the_workspace_prefix_and_refuses_others(
        workspace, tmp_path):
    # a workspace's install/ (colcon's isolated layout) ended in a FileNotFoundError traceback
    from polode_ros.errors import PolodeError
    from polode_ros.ros_tools.closed_loop import node_command
    package = workspace / 'install' / 'polode_ros'
    exe = str(package / 'lib' / 'polode_ros' / 'plant_sim')
    assert node_command('plant_sim', str(package)) == [exe]
    assert node_command('plant_sim', str(workspace / 'install')) == [exe]
    with pytest.raises(PolodeError, match='no lib/polode_ros/plant_sim'):
        node_command('plant_sim', str(tmp_path))
    res = subprocess.run([sys.executable, '-m', 'polode_ros.ros_tools.closed_loop', '--prefix',
                          str(tmp_path)], capture_output=True, text=True, timeout=120,
                         env=dict(os.environ, PYTHONPATH=ROOT))
    assert res.returncode == 2 and len(res.stderr.strip().splitlines()) == 1, res.stderr
    assert res.stderr.startswith('closed_loop: error: --prefix')
