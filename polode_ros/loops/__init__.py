# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Each node's loop as a pure class (no rclpy): what the node does between its topics."""
