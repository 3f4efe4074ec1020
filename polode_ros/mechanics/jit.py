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
"""

import hashlib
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
    return dispatcher
