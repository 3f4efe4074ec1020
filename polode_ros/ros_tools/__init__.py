# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The ROS tooling: the loop as processes, its recorder and report, faults, the SROS2 policy."""
