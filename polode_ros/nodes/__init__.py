# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""ROS 2 nodes: thin adapters over the library."""
