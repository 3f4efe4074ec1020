# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
numba options for the engine's compiled code, and a cache that follows the element laws.

numba caches a compiled function by its own source file only: a change in a function it
calls from another file (an element law) would not recompile it.  :func:`follow_laws`
salts a compiled function's cache with a hash of every engine source file (the kernel and
each element module), so adding or editing an element recompiles what calls it.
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


def follow_laws(dispatcher):
    """
    Salt a cached numba function with :data:`SOURCE_HASH`; return it.

    The cache index stores a source stamp and discards its entries when the stamp differs;
    the stamp becomes (file stamp, engine source hash).  This reaches into numba's cache
    object (``_cache._cache_file._source_stamp``); a test checks it still exists.
    """
    cache_file = dispatcher._cache._cache_file
    stamp = cache_file._source_stamp
    if not (isinstance(stamp, tuple) and len(stamp) == 2 and stamp[1] == SOURCE_HASH):
        cache_file._source_stamp = (stamp, SOURCE_HASH)
    return dispatcher
