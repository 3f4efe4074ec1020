# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The nodes' parameters as data: one table a node, and what follows from it (no rclpy)."""
