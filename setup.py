# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""ament_python package polode_ros: executables go to lib/polode_ros for `ros2 run`."""

from glob import glob
import os
import shutil
import subprocess
import sys

from setuptools import find_packages, setup
from setuptools.command.build_py import build_py
from setuptools.command.install import install

PACKAGE = 'polode_ros'
HERE = os.path.dirname(os.path.abspath(__file__))
# a wheel (pip wheel / pip install of the folder, a Dask worker's install) is a plain Python
# package: its requirements declared, its config inside it, no compiled cache, console
# scripts named for the package.  colcon (setup.py install / develop) gets the ament_python
# layout: the executables in lib/polode_ros for ros2 run, the data under share/
WHEEL = 'bdist_wheel' in sys.argv
# the runtime requirements of the library and its CLI (requirements.txt pins them; the rest
# of that file is ROS, which a colcon workspace brings, and the tests' and lint's tools)
RUNTIME = ('numpy', 'scipy', 'numba', 'PyYAML', 'matplotlib', 'tqdm', 'rosbags', 'filterpy',
           'osqp', 'dask', 'distributed', 'pyarrow', 'pandas', 'bokeh')
EXECUTABLES = {'study': 'polode_ros.studies.study:main', 'bench': 'polode_ros.bench.bench:main',
               'plant_sim': 'polode_ros.nodes.entry:plant_sim',
               'controller': 'polode_ros.nodes.entry:controller',
               'mr_damper_driver': 'polode_ros.nodes.entry:mr_damper_driver',
               'state_estimator': 'polode_ros.nodes.entry:state_estimator',
               'report': 'polode_ros.ros_tools.report:main',
               'closed_loop': 'polode_ros.ros_tools.closed_loop:main',
               'fault_injection': 'polode_ros.ros_tools.fault_injection:main',
               'precompile': 'polode_ros.precompile:main'}


def runtime_requirements(path=os.path.join(HERE, 'requirements.txt')):
    """Return :data:`RUNTIME` with lower bounds: each pin's major.minor (``numpy>=2.4``)."""
    pins = {}
    with open(path, encoding='utf-8') as stream:
        for line in stream:
            name, sep, version = line.split('#')[0].strip().partition('==')
            if sep:
                pins[name.lower()] = version
    return [f"{name}>={'.'.join(pins[name.lower()].split('.')[:2])}" for name in RUNTIME]


class BuildWithData(build_py):
    """In a wheel, the config files and the wire contract go inside the package (share/)."""

    def run(self):
        super().run()
        if not WHEEL:
            return
        for folder, patterns in (('config', ('*.yaml', '*.md')),
                                 ('msg_defs', ('*.yaml', '*.md', '*.xml'))):
            target = os.path.join(self.build_lib, PACKAGE, 'share', folder)
            os.makedirs(target, exist_ok=True)
            for pattern in patterns:
                for name in glob(os.path.join(HERE, folder, pattern)):
                    shutil.copyfile(name, os.path.join(target, os.path.basename(name)))


def reuse_source_cache(here, lib):
    """
    Copy numba cache files compiled in the source tree into the install, where any exist.

    The kernels' caches are stamped with their sources' contents (``mechanics/jit.py``),
    so a cache compiled for the same files is valid in the install too; precompile then
    loads it instead of compiling again.  Where the sources differ it is ignored.
    """
    for folder, _, files in os.walk(os.path.join(here, PACKAGE)):
        found = [f for f in files if f.endswith(('.nbi', '.nbc'))]
        if not found or os.path.basename(folder) != '__pycache__':
            continue
        rel = os.path.relpath(folder, here)
        target = os.path.join(lib, rel)
        os.makedirs(target, exist_ok=True)
        for name in found:
            shutil.copyfile(os.path.join(folder, name), os.path.join(target, name))


class InstallAndCompile(install):
    """
    Run ``install`` (what ``colcon build`` runs), then compile the numba kernels into the cache.

    The kernels are compiled from the installed copy, so its ``__pycache__`` holds them and
    the first ``ros2 run`` loads instead of compiling (about 30 s).  Where that fails (no
    numba yet), the install still succeeds and the nodes compile at their first start.
    """

    def run(self):
        super().run()
        if WHEEL:               # a wheel carries no cache compiled for this machine
            return
        lib = os.path.abspath(self.install_lib)
        here = os.path.dirname(os.path.abspath(__file__))
        reuse_source_cache(here, lib)
        env = dict(os.environ, PYTHONPATH=lib + os.pathsep + os.environ.get('PYTHONPATH', ''),
                   POLODE_ROS_CONFIG=os.path.join(here, 'config'))   # not installed yet
        print('polode_ros: the numerical kernels into the cache (compiled once, ~1 min, or '
              'reused from the source tree where it compiled the same sources)')
        code = subprocess.call([sys.executable, '-m', 'polode_ros.precompile'],
                               env=env, cwd=lib)
        if code:
            print('polode_ros: kernels not precompiled; the nodes compile them at first start')


setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(include=[PACKAGE, PACKAGE + '.*']),
    data_files=[] if WHEEL else [
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml', 'README.md']),
        ('share/' + PACKAGE + '/config', glob('config/*.yaml') + glob('config/*.md')),
        ('share/' + PACKAGE + '/msg_defs', glob('msg_defs/*.yaml') + glob('msg_defs/*.md')
         + glob('msg_defs/*.xml')),
    ],
    install_requires=runtime_requirements() if WHEEL else ['setuptools'],
    python_requires='>=3.10',
    zip_safe=False,
    maintainer='polode_ros maintainers',
    maintainer_email='maintainers@polode-ros.dev',
    description='Damping control of polodes: semi-active suspension control for ROS 2',
    license='Apache-2.0',
    tests_require=['pytest'],
    cmdclass={'install': InstallAndCompile, 'build_py': BuildWithData},
    entry_points={
        'console_scripts': [
            f"{'polode-' + name.replace('_', '-') if WHEEL else name} = {target}"
            for name, target in EXECUTABLES.items()],
    },
)
