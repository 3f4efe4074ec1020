# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The compiled kernels' cache follows the element laws."""

import hashlib
import os
import shutil
import subprocess
import sys

from conftest import ROOT
from polode_ros.mechanics import jit, kernel


def test_every_kernel_cache_is_stamped_with_the_sources_contents():
    from polode_ros.tools.precompile import dispatchers
    for name, fn in dispatchers().items():
        stamp = fn._cache._cache_file._source_stamp       # numba's internals: still there
        assert stamp[1] == jit.SOURCE_HASH, name
        with open(fn.py_func.__code__.co_filename, 'rb') as stream:
            assert stamp[0] == hashlib.sha256(stream.read()).hexdigest(), name
    assert kernel.evaluate_one._cache._cache_file._source_stamp[1] == jit.source_hash()


def test_a_new_element_module_changes_the_hash(tmp_path):
    """Copy the engine, add an element: the hash (so the kernels' cache) changes."""
    copy = tmp_path / 'polode_ros'
    shutil.copytree(os.path.join(ROOT, 'polode_ros'), copy,
                    ignore=shutil.ignore_patterns('__pycache__'))
    code = 'from polode_ros.mechanics import jit; print(jit.SOURCE_HASH)'
    env = dict(os.environ, PYTHONPATH=str(tmp_path))

    def hash_of():
        return subprocess.run([sys.executable, '-c', code], env=env, cwd=tmp_path,
                              capture_output=True, text=True, check=True).stdout.strip()
    before = hash_of()
    assert before == jit.SOURCE_HASH            # the copy, not the checkout, was read
    elements = copy / 'mechanics' / 'elements'
    (elements / 'extra_spring.py').write_text((elements / 'spring.py').read_text())
    assert hash_of() != before
