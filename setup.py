# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""ament_python package polode_ros: executables go to lib/polode_ros for `ros2 run`."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'polode_ros'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(include=[PACKAGE, PACKAGE + '.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml', 'README.md']),
        ('share/' + PACKAGE + '/config', glob('config/*.yaml') + glob('config/*.md')),
        ('share/' + PACKAGE + '/msg_defs', glob('msg_defs/*.yaml') + glob('msg_defs/*.md')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='polode_ros maintainers',
    maintainer_email='maintainers@polode-ros.dev',
    description='Damping control of polodes: semi-active suspension control for ROS 2',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'study = polode_ros.tools.study:main',
            'bench = polode_ros.tools.bench:main',
            'plant_sim = polode_ros.nodes.plant_sim:main',
            'controller = polode_ros.nodes.controller:main',
            'report = polode_ros.tools.report:main',
            'closed_loop = polode_ros.tools.closed_loop:main',
            'fault_injection = polode_ros.tools.fault_injection:main',
            'fault_runs = polode_ros.tools.fault_runs:main',
        ],
    },
)
