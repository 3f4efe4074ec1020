# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The rates a command is driven with: its own state's, by stamp; who waits, and why."""

import numpy as np
from polode_ros.inputs.rate_match import RateMatch


def test_a_command_takes_the_rates_of_the_state_it_answers():
    m = RateMatch(2, kept=3)
    for k in range(5):
        m.keep(k, [k, -k])
    assert m.offer(3, 'c').tolist() == [3.0, -3.0] and m.counts['matched_stamp'] == 1
    # a state no longer kept (only the last three are), or no stamp: the newest rates
    assert m.offer(0, 'c').tolist() == [4.0, -4.0]
    assert m.offer(None, 'c').tolist() == [4.0, -4.0]
    assert m.counts['matched_stamp'] == 1


def test_a_command_before_its_state_waits_for_it_and_is_released_by_it():
    m = RateMatch(2)
    m.keep(10, [1.0, 1.0])
    assert m.offer(20, 'c20') is None                # ahead of every state: it waits
    stamp, cmd = m.keep(20, [2.0, 2.0])             # its state comes and hands it back
    assert (stamp, cmd) == (20, 'c20')
    assert m.offer(stamp, cmd, released=True).tolist() == [2.0, 2.0]
    assert m.counts == {'matched_stamp': 1, 'no_rates': 0, 'commands_superseded': 0,
                        'commands_ahead': 0}


def test_a_command_stamped_far_ahead_is_driven_at_the_next_state_and_counted_as_ahead():
    # before: it waited for a state that never came, until a newer command dropped it
    # (counted as superseded)
    m = RateMatch(2)
    m.keep(10, [1.0, 1.0])
    assert m.offer(10 + 10 ** 10, 'future') is None
    released = m.keep(15, [1.5, 1.5])
    assert released == (10 + 10 ** 10, 'future')
    assert m.offer(*released, released=True).tolist() == [1.5, 1.5]
    assert m.counts['commands_ahead'] == 1 and m.counts['commands_superseded'] == 0
    assert m.pending is None


def test_a_newer_command_drops_the_waiting_one():
    m = RateMatch(2)
    m.keep(10, [1.0, 1.0])
    assert m.offer(20, 'c20') is None
    assert m.offer(30, 'c30') is None                # c20 dropped, c30 waits
    assert m.counts['commands_superseded'] == 1 and m.pending == (30, 'c30')


def test_without_waiting_or_rates():
    # rates on their own topic: the newest at once; none yet: NaN (the fail-safe current)
    m = RateMatch(2, wait=False)
    assert np.all(np.isnan(m.offer(5, 'c'))) and m.counts['no_rates'] == 1
    m.keep(1, [0.5, 0.5])
    assert m.offer(5, 'c').tolist() == [0.5, 0.5]
