# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Scenarios, excitations, the integrator and simulation runs (no rclpy)."""
