# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""ament_python package polode_ros: executables go to lib/polode_ros for `ros2 run`."""

from glob import glob
import os
import subprocess
import sys

from setuptools import find_packages, setup
from setuptools.command.install import install

PACKAGE = 'polode_ros'


class InstallAndCompile(install):
    """
    Run ``install`` (what ``colcon build`` runs), then compile the numba kernels into the cache.

    The kernels are compiled from the installed copy, so its ``__pycache__`` holds them and
    the first ``ros2 run`` loads instead of compiling (about 30 s).  Where that fails (no
    numba yet), the install still succeeds and the nodes compile at their first start.
    """

    def run(self):
        super().run()
        lib = os.path.abspath(self.install_lib)
        here = os.path.dirname(os.path.abspath(__file__))
        env = dict(os.environ, PYTHONPATH=lib + os.pathsep + os.environ.get('PYTHONPATH', ''),
                   POLODE_ROS_CONFIG=os.path.join(here, 'config'))   # not installed yet
        print('polode_ros: compiling the numerical kernels into the cache (once, ~1 min)')
        code = subprocess.call([sys.executable, '-m', 'polode_ros.tools.precompile'],
                               env=env, cwd=lib)
        if code:
            print('polode_ros: kernels not precompiled; the nodes compile them at first start')


setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(include=[PACKAGE, PACKAGE + '.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml', 'README.md']),
        ('share/' + PACKAGE + '/config', glob('config/*.yaml') + glob('config/*.md')),
        ('share/' + PACKAGE + '/msg_defs', glob('msg_defs/*.yaml') + glob('msg_defs/*.md')
         + glob('msg_defs/*.xml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='polode_ros maintainers',
    maintainer_email='maintainers@polode-ros.dev',
    description='Damping control of polodes: semi-active suspension control for ROS 2',
    license='Apache-2.0',
    tests_require=['pytest'],
    cmdclass={'install': InstallAndCompile},
    entry_points={
        'console_scripts': [
            'study = polode_ros.tools.study:main',
            'bench = polode_ros.tools.bench:main',
            'plant_sim = polode_ros.nodes.entry:plant_sim',
            'controller = polode_ros.nodes.entry:controller',
            'report = polode_ros.tools.report:main',
            'closed_loop = polode_ros.tools.closed_loop:main',
            'fault_injection = polode_ros.tools.fault_injection:main',
            'precompile = polode_ros.tools.precompile:main',
        ],
    },
)
