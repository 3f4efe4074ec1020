# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The standard ROS 2 Python lint tests (flake8, pep257 at 99 columns) and license headers."""

import os
import re
import subprocess
import sys

from conftest import ROOT
import pytest

HEADER = ('# Copyright 2026 The polode_ros Authors', '# SPDX-License-Identifier: Apache-2.0')
LINT_PATHS = ['polode_ros', 'test', 'docs', 'setup.py']


def _python_files():
    for top in LINT_PATHS:
        path = os.path.join(ROOT, top)
        if os.path.isfile(path):
            yield path
            continue
        for folder, _, files in os.walk(path):
            for name in files:
                if name.endswith('.py'):
                    yield os.path.join(folder, name)


@pytest.mark.linter
def test_flake8():
    # in a process of its own: flake8 forks its workers, and a fork of this process, where
    # earlier tests ran rclpy (its middleware threads), can hang in the child
    code = ('import sys\nfrom ament_flake8.main import main_with_errors\n'
            'rc, errors = main_with_errors(argv=sys.argv[1:])\n'
            'print("\\n".join(errors))\nsys.exit(rc)')
    paths = [os.path.join(ROOT, p) for p in LINT_PATHS]
    proc = subprocess.run([sys.executable, '-c', code, *paths], capture_output=True,
                          text=True, timeout=600)
    errors = [line for line in proc.stdout.splitlines() if re.search(r'\.py:\d+:\d+: ', line)]
    assert proc.returncode == 0, f'{len(errors)} code style errors / warnings:\n' + \
        '\n'.join(errors)


@pytest.mark.linter
def test_pep257():
    from ament_pep257.main import main
    rc = main(argv=[os.path.join(ROOT, p) for p in LINT_PATHS])
    assert rc == 0, 'Found code style errors / warnings'


def test_every_source_file_has_the_license_header():
    missing = []
    for path in _python_files():
        with open(path, encoding='utf-8') as stream:
            head = stream.read(400)
        if not all(line in head for line in HEADER):
            missing.append(os.path.relpath(path, ROOT))
    scripts = [os.path.join(ROOT, 'scripts', n) for n in os.listdir(os.path.join(ROOT,
                                                                                 'scripts'))]
    scripts = [p for p in scripts if os.path.isfile(p)]     # vendor/: third-party sources
    for path in scripts:
        with open(path, encoding='utf-8') as stream:
            if 'SPDX-License-Identifier: Apache-2.0' not in stream.read(400):
                missing.append(os.path.relpath(path, ROOT))
    assert not missing, f'files without the license header: {missing}'


def test_git_tracks_no_generated_files():
    res = subprocess.run(['git', 'ls-files'], cwd=ROOT, capture_output=True, text=True)
    if res.returncode != 0:
        pytest.skip('not a git checkout')
    generated = ('.venv/', 'results/', 'build/', 'install/', 'log/')
    bad = [f for f in res.stdout.split() if f.startswith(generated) or '__pycache__' in f]
    assert not bad
