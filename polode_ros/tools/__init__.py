# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Command-line tools: study, report, bench."""
