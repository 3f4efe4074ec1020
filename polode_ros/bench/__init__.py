# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The benchmarks: what each part costs on this machine (a benchmark, never a test)."""
