# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The plant's command rules, without ROS: admission, staleness, lockstep, fallback."""

import numpy as np
from polode_ros.inputs.command_gate import CommandGate

LO, HI, PASSIVE = np.array([1e3, 1e3]), np.array([5e4, 5e4]), np.array([3593.0, 3593.0])


def gate(lockstep=False):
    return CommandGate(LO, HI, PASSIVE, 0.05, lockstep)


def test_bad_commands_are_counted_and_change_nothing():
    g = gate()
    g.published(100, 0.0)
    for bad in ([1e4], [1e4, np.nan], [np.inf, 1e4], []):
        assert g.offer(bad, 100, False, True, 0.0).verdict == 'commands_rejected'
    assert g.counts['commands_rejected'] == 4
    assert np.array_equal(g.realtime_damping(0.001), PASSIVE)     # still nothing applied


def test_out_of_bounds_values_are_clipped_and_counted():
    g = gate()
    g.published(100, 0.0)
    d = g.offer([0.0, 1e9], 100, False, True, 0.0)
    assert d.verdict == 'apply' and np.array_equal(d.u, [1e3, 5e4])
    assert g.counts['commands_clamped'] == 1


def test_realtime_newest_answer_stands_replays_and_old_ones_do_not():
    g = gate()
    g.published(100, 0.0)
    assert g.offer([2e3, 2e3], 100, False, True, 0.0).verdict == 'apply'
    assert g.offer([4e4, 4e4], 100, False, True, 0.0).verdict == 'commands_duplicate'
    g.published(200, 0.005)
    assert g.offer([3e3, 3e3], 200, False, True, 0.005).verdict == 'apply'
    assert g.offer([4e4, 4e4], 100, False, True, 0.006).verdict == 'commands_stale'
    assert np.array_equal(g.realtime_damping(0.006), [3e3, 3e3])


def test_a_stamp_ahead_of_every_state_is_foreign():
    g = gate()
    assert g.offer([2e3, 2e3], 5, False, True, 0.0).verdict == 'commands_foreign'  # none yet
    g.published(100, 0.0)
    assert g.offer([2e3, 2e3], 101, False, True, 0.0).verdict == 'commands_foreign'


def test_unstamped_commands_until_a_stamped_controller_then_only_after_release():
    g = gate()
    g.published(100, 0.0)
    assert g.offer([2e3, 2e3], None, False, True, 0.0).verdict == 'apply'   # a plain driver
    assert g.offer([3e3, 3e3], 100, False, True, 0.001).verdict == 'apply'
    assert g.offer([4e3, 4e3], None, False, True, 1.0).verdict == 'commands_foreign'
    g.release()
    assert g.offer([4e3, 4e3], None, False, True, 1.0).verdict == 'apply'


def test_stale_command_gives_the_passive_damping_and_a_late_one_is_counted():
    g = gate()
    g.published(100, 0.0)
    g.offer([2e3, 2e3], 100, False, True, 0.0)
    g.published(200, 0.005)
    assert np.array_equal(g.realtime_damping(0.006), [2e3, 2e3])         # late, goes on
    assert g.counts['commands_late'] == 1
    assert np.array_equal(g.realtime_damping(0.051), PASSIVE)             # timed out
    assert g.counts['timeouts'] == 1


def test_lockstep_one_answer_per_state_and_a_timeout_steps_passively():
    g = gate(lockstep=True)
    assert g.offer([2e3, 2e3], None, False, True, 0.0).verdict == 'commands_stale'  # no state
    g.published(100, 0.0)
    assert g.awaiting
    assert g.offer([2e3, 2e3], 50, False, True, 0.0).verdict == 'commands_stale'  # older
    d = g.offer([2e3, 2e3], 100, False, True, 0.001)
    assert d.verdict == 'step' and d.binds
    g.stepped()
    assert g.offer([2e3, 2e3], 100, False, True, 0.002).verdict == 'commands_stale'  # twice
    g.published(200, 0.01)
    assert not g.lockstep_timed_out(0.03)
    assert g.lockstep_timed_out(0.07) and g.counts['timeouts'] == 1


def test_fallback_only_from_the_bound_source_and_never_after_the_end():
    g = gate()
    g.published(100, 0.0)
    assert g.offer([1e3, 1e3], None, True, False, 0.0).verdict == 'commands_foreign'
    d = g.offer([1e3, 1e3], None, True, True, 0.0)
    assert d.verdict == 'apply' and not d.binds                # it does not bind a source
    assert np.array_equal(g.realtime_damping(0.001), [1e3, 1e3])
    g.finish()
    assert g.offer([2e3, 2e3], 100, False, True, 0.002).verdict == 'commands_after_end'
    assert g.counts['commands_after_end'] == 1
