# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""``python -m polode_ros.study``: the study tool (see :mod:`polode_ros.studies.study`)."""

import sys

from polode_ros.studies.study import main

if __name__ == '__main__':
    sys.exit(main())
