# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The kernels compiled once into the cache: by set-up and by the colcon install."""

import glob
import os

from polode_ros.tools import precompile


def test_compile_all_leaves_every_kernel_cached():
    done = precompile.compile_all()
    assert set(precompile.node_kernels()) <= set(done)
    assert precompile.cached()
    assert 'polode_ros.mechanics.kernel.evaluate_one' in precompile.node_kernels()


def test_the_colcon_install_carries_the_compiled_kernels(install_prefix):
    site = glob.glob(os.path.join(str(install_prefix), 'lib', 'python3*', 'site-packages'))[0]
    index = glob.glob(os.path.join(site, 'polode_ros', '**', '__pycache__', '*.nbi'),
                      recursive=True)
    names = {os.path.basename(p).split('-')[0] for p in index}
    assert {'kernel.ros2_run', 'dynamics.linearized_problem'} <= names, names
