# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The studies: each study of the paper and of the package, the runner and the sweep."""
