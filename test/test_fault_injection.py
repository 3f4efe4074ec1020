# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Bad state messages at a realtime controller node: each counted and rejected, no bad command.

The stamps are ROS time, the node clock: one 10 s ahead or 5 s behind it is refused.  Each
case runs on both executors a node accepts (``events``, the realtime default, and
``single``): a second publisher's state is dropped unseen on either.
"""

import json
import os
import subprocess
import sys

from conftest import ROOT, ros_domain
import pytest


@pytest.fixture(scope='module', params=['events', 'single'])
def results(request):
    env = dict(os.environ, ROS_DOMAIN_ID=str(ros_domain(40)),
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', ROS_PYTHON_CHECK_FIELDS='1',
               OPENBLAS_NUM_THREADS='1', PYTHONPATH=ROOT)
    proc = subprocess.run([sys.executable, '-m', 'polode_ros.ros_tools.fault_injection', '--json',
                           '--executor', request.param], capture_output=True, text=True,
                          env=env, timeout=300, cwd=ROOT)
    assert proc.returncode in (0, 1), proc.stderr[-2000:]
    assert 'Traceback' not in proc.stderr
    return {r['case']: r for r in json.loads(proc.stdout)}


def test_every_bad_state_is_counted_under_its_reason(results):
    assert len(results) == 23
    for name, r in results.items():
        assert r['ok'], (name, r)
        assert r['commands_safe'], name


def test_a_second_publisher_is_dropped_unseen(results):
    # dropped before it is deserialized: no check saw it, no command answered it
    moved = results['a second publisher (valid state)']['counters']
    assert moved['states_other_publisher'] == 1
    assert moved.get('states_received', 0) == 1 and moved.get('commands_sent', 0) == 1


@pytest.mark.parametrize('case', ['wrong joint names', 'missing velocities', 'NaN position',
                                  'roll of 3 rad', '1e6 m/s', 'stamp 10 s in the future',
                                  'stamp 5 s in the past (stale)'])
def test_a_rejected_state_makes_no_command_of_its_own(results, case):
    r = results[case]
    # the case sends one valid state first: exactly that one is answered
    assert r['counters']['states_received'] == 2
    assert r['counters'].get('commands_sent', 0) == 1


def test_a_source_without_a_state_gets_the_fail_safe_at_once(results):
    # a valid state first (answered), then the no-state message: the fallback, not a
    # rejection; the next state starts a new run and is answered
    moved = results['the source has no state (no positions, no velocities)']['counters']
    assert (moved['states_received'], moved['commands_sent'], moved['states_unavailable']) == (
        1, 2, 1)
    resumed = results['a state after the source had none (a new run)']['counters']
    assert resumed['source_restarts'] == 1 and resumed['commands_sent'] == 1


def test_silence_gives_the_fallback_and_a_restarted_source_is_followed(results):
    assert results['silence longer than state_timeout']['counters'] == {
        'commands_sent': 1, 'stale_timeouts': 1}
    resumed = results['states resume after the silence (a new run)']['counters']
    assert resumed['source_restarts'] == 1
    assert results['valid state after the restart']['counters']['commands_sent'] >= 1
