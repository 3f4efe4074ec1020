# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The runner's benchmark: the Monte Carlo estimate and what bounds it, the overhead run."""

from polode_ros.bench import sweep_bench
import pytest

pytest.importorskip('distributed')


def test_the_estimate_is_bound_by_the_cases_until_the_scheduler_or_the_writer_is_slower():
    rows = sweep_bench.estimate(case_s=1.0, per_task_s=0.002, write_s=0.01, efficiency=0.9,
                                n=10000, worker_counts=(1, 2, 64, 100000), batch=8)
    one, two, many, huge = rows
    assert one['bound_by'] == 'cases' and one['wall_s'] == pytest.approx(10000.0)
    assert two['wall_s'] == pytest.approx(10000.0 / 1.8)
    assert many['wall_s'] == pytest.approx(10000.0 / (64 * 0.9))
    # 1250 tasks: 2.5 s of scheduling, 12.5 s of writing parts: the writer bounds it
    assert huge['bound_by'] == 'writing' and huge['wall_s'] == pytest.approx(12.5)
    assert huge['scheduler_s'] == pytest.approx(2.5)


def test_empty_tasks_give_a_finite_overhead_per_task():
    res = sweep_bench.task_overhead(n_tasks=400, workers=1)
    # the overhead is the difference of two wall times, each with a cluster's start and stop:
    # where the start varies by more than the 400 tasks cost (a fresh clone's loaded
    # machine), the difference is 0 (clamped), so only its range is the test's; its size is
    # the benchmark's figure
    assert res['tasks'] == 400 and res['wall_s'] > 0.0 and 0.0 <= res['per_task_ms'] < 1e3
