# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""What a node accepts: one bound source, plausible states, windowed rates (no rclpy)."""
