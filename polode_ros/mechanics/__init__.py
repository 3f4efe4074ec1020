# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Planar mechanism engine: specs, kinematics, reduced dynamics (A.1), diagnostics."""
