# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Controllers that choose damping coefficients (no rclpy)."""
