# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The wheel, as pip or a Dask worker installs it: a plain Python package that works alone.

It is built from the checkout (``uv build``), installed into a fresh venv with its declared
requirements (the pinned set as constraints), and run from a folder outside the checkout:
``polode-study analyze`` and a two-case sweep on a LocalCluster.  The fresh install gets the
checkout's compiled kernels copied in (their cache is stamped with their sources' contents,
as ``setup.py``'s colcon install reuses it), so the test loads them instead of compiling.
"""

import glob
import os
import shutil
import subprocess
import sys
import zipfile

from conftest import ROOT
import pytest


@pytest.fixture(scope='module')
def installed(tmp_path_factory):
    top = tmp_path_factory.mktemp('wheel')
    uv = os.path.join(os.path.dirname(sys.executable), 'uv')
    if not os.path.exists(uv):      # the set-up's pip fallback (no uv to be had)
        pytest.skip('no uv in the venv: the wheel is built and installed with uv')
    subprocess.run([uv, 'build', '--wheel', '--out-dir', str(top / 'dist'), ROOT], check=True,
                   capture_output=True, timeout=600)
    wheel = glob.glob(str(top / 'dist' / '*.whl'))[0]
    venv = top / 'venv'
    subprocess.run([uv, 'venv', '-q', '--python', sys.executable, str(venv)], check=True,
                   timeout=300)
    py = str(venv / 'bin' / 'python')
    subprocess.run([uv, 'pip', 'install', '-q', '--python', py, '-c',
                    os.path.join(ROOT, 'constraints.txt'), wheel], check=True, timeout=900)
    site = glob.glob(str(venv / 'lib' / 'python3*' / 'site-packages'))[0]
    for path in glob.glob(os.path.join(ROOT, 'polode_ros', '**', '__pycache__', '*.nb[ic]'),
                          recursive=True):
        target = os.path.join(site, os.path.relpath(path, ROOT))
        os.makedirs(os.path.dirname(target), exist_ok=True)
        shutil.copyfile(path, target)
    work = top / 'elsewhere'
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ('PYTHONPATH', 'POLODE_ROS_CONFIG')}
    env.update(OPENBLAS_NUM_THREADS='1', OMP_NUM_THREADS='1', MKL_NUM_THREADS='1')
    return {'wheel': wheel, 'bin': venv / 'bin', 'work': work, 'env': env, 'site': site}


def test_the_wheel_declares_its_requirements_and_carries_its_data_but_no_cache(installed):
    with zipfile.ZipFile(installed['wheel']) as z:
        names = z.namelist()
        meta = z.read(next(n for n in names if n.endswith('METADATA'))).decode()
        entry = z.read(next(n for n in names if n.endswith('entry_points.txt'))).decode()
    assert not [n for n in names if n.endswith(('.nbi', '.nbc', '.pyc'))]
    assert 'polode_ros/share/config/half_car_dass.yaml' in names
    assert 'polode_ros/share/msg_defs/contract.yaml' in names
    for need in ('numpy>=', 'scipy>=', 'numba>=', 'PyYAML>=', 'dask>=', 'distributed>='):
        assert f'Requires-Dist: {need}' in meta, need
    # console scripts named for the package; no generic `study` or `controller` in bin/
    assert 'polode-study = polode_ros.studies.study:main' in entry
    assert '\ncontroller =' not in entry and '\nstudy =' not in entry
    assert os.path.getsize(installed['wheel']) < 2_000_000


def test_the_installed_cli_runs_from_any_folder(installed):
    proc = subprocess.run([str(installed['bin'] / 'polode-study'), 'analyze', 'half_car_dass'],
                          cwd=installed['work'], env=installed['env'], capture_output=True,
                          text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert 'damped roll frequency: 0.7099 Hz' in proc.stdout
    # it ran the installed copy, with the config inside it
    code = ('import polode_ros, polode_ros.models as m; print(polode_ros.__file__); '
            'print(m.config_dirs()[0])')
    proc = subprocess.run([str(installed['bin'] / 'python'), '-c', code], cwd=installed['work'],
                          env=installed['env'], capture_output=True, text=True, timeout=120)
    where, config = proc.stdout.split()
    assert where.startswith(installed['site']) and config.startswith(installed['site'])


def test_a_two_case_sweep_runs_on_a_local_cluster_from_the_wheel(installed):
    spec = installed['work'] / 'two_cases.yaml'
    spec.write_text('model: half_car_dass_tires\ntrack: study_track\nstep: 0.001\n'
                    'control_period: 0.005\nsettle: 0.2\n'
                    'controllers:\n  passive max: {type: passive, u: max}\n'
                    'scenarios:\n  - {roads: {class: [C], speed_kmh: [50], seed: [1]}, '
                    'duration: 0.5}\n'
                    'parameters:\n  mass_scale: [0.9, 1.1]\nplan: {kind: product}\n')
    proc = subprocess.run([str(installed['bin'] / 'polode-study'), 'sweep', str(spec),
                           '--workers', '2', '--out', 'out'], cwd=installed['work'],
                          env=installed['env'], capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    found = glob.glob(str(installed['work'] / 'out' / '**' / '*.parquet'), recursive=True)
    assert found, os.listdir(installed['work'] / 'out')
