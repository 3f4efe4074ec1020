# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The controller-step timing's pieces: its statistics and the study cases it times."""

import numpy as np
from polode_ros.bench.controller_steps import CONTROLLER_CASES, stats
from polode_ros.studies.paper_study import load_study


def test_stats_are_median_and_p99_in_microseconds():
    med, p99 = stats(np.arange(1, 101) * 1e-6)
    assert med == 50.5 and abs(p99 - np.percentile(np.arange(1, 101), 99)) < 1e-9


def test_every_timed_case_is_a_study_case():
    _, study = load_study()
    names = {c['name'] for c in study['scenarios']}
    assert set(CONTROLLER_CASES) <= names
