# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
numba options for the engine's compiled code, and a cache that follows the element laws.

numba caches a compiled function by its own source file's modification time and size
only: a change in a function it calls from another file (an element law) would not
recompile it, and an identical copy of the sources (an install) would not reuse it.
:func:`follow_laws` stamps a compiled function's cache with the content hash of its own
file and of every engine source file (the kernel and each element module) instead, so
adding or editing an element recompiles what calls it, and a cache compiled for the same
sources is valid wherever they are (``setup.py`` copies it into the install).

Two processes that compile at once (precompile's two workers, two nodes started together on
a cold cache) would both write a function's cache index: numba's own save reads the index,
picks the first free data file number and writes the index, then the data, with no lock, so
two writers can take the same number or a reader can find an entry before its data.
:func:`follow_laws` gives each cache a save that holds a file lock over the read and both
writes and writes the data before the index entry that names it.
"""

import fcntl
import hashlib
import itertools
import os
import warnings

from numba.core.errors import NumbaExperimentalFeatureWarning

JIT = {'cache': True, 'nogil': True}

# literal_unroll over the tuple of element laws types each law as a first-class function
warnings.filterwarnings('ignore', category=NumbaExperimentalFeatureWarning)

_HERE = os.path.dirname(os.path.abspath(__file__))


def source_hash():
    """Hash of the engine's compiled sources: this folder and its ``elements`` package."""
    digest = hashlib.sha256()
    for folder in (_HERE, os.path.join(_HERE, 'elements')):
        for name in sorted(os.listdir(folder)):
            if name.endswith('.py'):
                with open(os.path.join(folder, name), 'rb') as stream:
                    digest.update(name.encode() + b'\0' + stream.read())
    return digest.hexdigest()


SOURCE_HASH = source_hash()


def _file_hash(path):
    with open(path, 'rb') as stream:
        return hashlib.sha256(stream.read()).hexdigest()


def follow_laws(dispatcher):
    """
    Stamp a cached numba function with the hash of its file and :data:`SOURCE_HASH`.

    The cache index stores a source stamp and discards its entries when the stamp differs;
    the stamp becomes (hash of the function's file, engine source hash) in place of
    numba's (mtime, size).  This reaches into numba's cache object
    (``_cache._cache_file._source_stamp``); a test checks it still exists.  Returns the
    dispatcher.
    """
    cache_file = dispatcher._cache._cache_file
    cache_file._source_stamp = (_file_hash(dispatcher.py_func.__code__.co_filename),
                                SOURCE_HASH)
    cache_file.save = _locked_save(cache_file)
    return dispatcher


LOCK_NAME = '.polode-cache.lock'


def _locked_save(cache_file):
    """
    Return numba's ``IndexDataCacheFile.save`` for ``cache_file``, under a file lock.

    The lock file (:data:`LOCK_NAME`) sits in the cache folder; where it cannot be opened
    the save is numba's own.  Inside the lock the index is read again, so an entry another
    process saved meanwhile keeps its data file; the data is written before the index names
    it (each write is numba's atomic replace).
    """
    unlocked = cache_file.save

    def save(key, data):
        try:
            handle = open(os.path.join(cache_file._cache_path, LOCK_NAME), 'a')
        except OSError:
            return unlocked(key, data)
        with handle:
            fcntl.flock(handle, fcntl.LOCK_EX)
            overloads = cache_file._load_index()
            name = overloads.get(key)
            if name is None:
                taken = set(overloads.values())
                name = next(n for n in map(cache_file._data_name, itertools.count(1))
                            if n not in taken)
            cache_file._save_data(name, data)
            overloads[key] = name
            cache_file._save_index(overloads)
    return save
