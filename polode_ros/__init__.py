# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
polode_ros: damping control of polodes, inertia and natural frequencies (ROS 2 Jazzy).

Library first (``mechanics``, ``models``, ``control``, ``simulation``: no rclpy), then thin
ROS 2 nodes in ``nodes`` and command-line tools in ``tools``.
"""

__version__ = '0.1.0'
