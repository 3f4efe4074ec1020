# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The set-up script installs what requirements.txt pins, the kernels' core first."""

import os
import re
import subprocess
import sys
import tarfile

from conftest import ROOT


def _pins(name):
    with open(os.path.join(ROOT, name), encoding='utf-8') as stream:
        return {m.group(1).lower(): m.group(2) for m in
                (re.match(r'([A-Za-z0-9_.\-]+)(?:\[[^\]]*\])?==([^\s#]+)', line.strip())
                 for line in stream) if m}


def _script(name):
    with open(os.path.join(ROOT, 'scripts', *name.split('/')), encoding='utf-8') as stream:
        return stream.read()


def test_the_core_installed_first_is_pinned_and_is_what_the_compile_imports():
    core = re.search(r'^core=\(([^)]*)\)', _script('setup_env.sh'), re.M).group(1).split()
    pins = _pins('requirements.txt')
    assert core and all(name.lower() in pins for name in core), core
    # the compile's imports need nothing beyond the core: a module a part imports that is not
    # installed yet would fail the set-up (checked in the test venv, which has all: every
    # top-level package the compile loads is the core's, the stdlib's or polode_ros)
    listing = 'print(" ".join(sorted({m.split(".")[0] for m in sys.modules})))'
    code = ('import sys; from polode_ros import precompile; precompile.dispatchers(); '
            'import polode_ros.control.factory, polode_ros.simulation.simulate, '
            'polode_ros.control.actuated, polode_ros.control.riccati; ' + listing)
    python = os.path.join(ROOT, '.venv', 'bin', 'python')

    def loaded(text):
        return set(subprocess.run([python, '-c', text], cwd=ROOT, capture_output=True,
                                  text=True, check=True).stdout.split())
    # what the interpreter loads before any import (the venv's .pth hooks) is not the compile's
    third = {m for m in loaded(code) - loaded('import sys; ' + listing)
             if m not in sys.stdlib_module_names and not m.startswith('_')
             and m not in ('polode_ros', 'cython_runtime')}
    # (numba imports coverage where it is installed, for its own support, and numpy's f2py,
    # which numba loads, charset_normalizer, which the docs' Sphinx brings: each goes on
    # without them, as the set-up's compile does)
    assert third <= {'numpy', 'scipy', 'numba', 'llvmlite', 'yaml', 'coverage',
                     'charset_normalizer'}, third


def test_uv_is_pinned_and_the_command_line_installs_every_vendored_package():
    assert 'uv' in _pins('constraints.txt')
    listed = re.search(r'^pkgs=\(([^)]*)\)', _script('vendor/install_ros2cli.sh'),
                       re.M).group(1).split()
    with tarfile.open(os.path.join(ROOT, 'scripts', 'vendor', 'ros2cli-jazzy.tar.gz')) as tar:
        shipped = {n.removeprefix('./').split('/')[0] for n in tar.getnames()
                   if n.endswith('/setup.py')}
    assert set(listed) == shipped, (set(listed) ^ shipped)


def test_the_package_imports_from_any_folder_with_the_venv(tmp_path):
    # the set-up's .pth puts the checkout on the venv's path; run from a folder outside it
    env = {k: v for k, v in os.environ.items() if k != 'PYTHONPATH'}
    proc = subprocess.run([sys.executable, '-m', 'polode_ros.study', '--help'], cwd=tmp_path,
                          capture_output=True, text=True, env=env, timeout=120)
    assert proc.returncode == 0, proc.stderr[-500:]
    assert 'analyze' in proc.stdout
    proc = subprocess.run([sys.executable, '-c', 'import polode_ros; print(polode_ros.__file__)'],
                          cwd=tmp_path, capture_output=True, text=True, env=env, timeout=60)
    assert os.path.dirname(os.path.dirname(proc.stdout.strip())) == ROOT


def test_every_mode_of_bench_is_in_its_help():
    proc = subprocess.run([sys.executable, '-m', 'polode_ros.bench.bench', '--help'], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0
    for mode in ('--sweep', '--spatial', '--ros-loop', '--take', '--ros', '--repeat'):
        assert mode in proc.stdout, mode
