# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The compiled kernels' cache follows the element laws."""

import fcntl
import hashlib
import os
import shutil
import subprocess
import sys
import threading

from conftest import ROOT
from polode_ros.mechanics import jit, kernel


def test_every_kernel_cache_is_stamped_with_the_sources_contents():
    from polode_ros.precompile import dispatchers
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


def _fresh_cache_file(tmp_path):
    """Return a compiled function's numba cache file object, moved into ``tmp_path``."""
    cache_file = kernel.evaluate_one._cache._cache_file
    clone = type(cache_file)(str(tmp_path), 'probe', cache_file._source_stamp)
    clone.save = jit._locked_save(clone)
    return clone


def test_a_cache_save_waits_for_the_lock_and_writes_the_data_before_the_index(tmp_path):
    """Two processes compiling at once never both take a data file, nor index it early."""
    cache_file = _fresh_cache_file(tmp_path)
    order = []
    save_data, save_index = cache_file._save_data, cache_file._save_index
    cache_file._save_data = lambda name, data: (order.append('data'), save_data(name, data))
    cache_file._save_index = lambda overloads: (order.append('index'),
                                                save_index(overloads))
    with open(tmp_path / jit.LOCK_NAME, 'a') as held:
        fcntl.flock(held, fcntl.LOCK_EX)          # another process is saving
        saver = threading.Thread(target=cache_file.save, args=('k1', b'one'))
        saver.start()
        saver.join(0.5)
        # it cannot have written while the lock is held (a slow start passes here too)
        assert not order and saver.is_alive()
        # meanwhile the other process indexed its own entry under data file 1
        other = type(cache_file)(str(tmp_path), 'probe', cache_file._source_stamp)
        other._save_data('probe.1.nbc', b'theirs')
        other._save_index({'k0': 'probe.1.nbc'})
    saver.join(10.0)
    assert order == ['data', 'index']
    index = cache_file._load_index()
    assert index == {'k0': 'probe.1.nbc', 'k1': 'probe.2.nbc'}   # theirs kept, a new file
    assert cache_file.load('k0') == b'theirs' and cache_file.load('k1') == b'one'


def test_every_kernel_saves_through_the_lock():
    from polode_ros.precompile import dispatchers
    for name, fn in dispatchers().items():
        assert fn._cache._cache_file.save.__qualname__.startswith('_locked_save'), name
