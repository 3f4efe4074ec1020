# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The controller's state rules, without ROS: stamps, staleness, restarts, entries, jumps."""

import numpy as np
from polode_ros.inputs.state_gate import FUTURE_NS, joint_state_entries, StateGate
from test_lagged_damper import lagged_dass

MS = 1_000_000


def _entries(mech, phi=0.0, phi_dot=0.0):
    q = mech.solve_dependent(np.array([[phi]]), mech.q0[mech.dep])[0]
    qdot = np.zeros(mech.n)
    qdot[mech.ind[0]] = phi_dot
    return joint_state_entries(mech, q, qdot, mech.state_at([phi], [phi_dot]))


def test_stamps_ahead_or_too_old_are_refused(dass):
    g = StateGate(dass, 0.5)
    names, pos, vel = _entries(dass)
    now = 10_000 * MS
    assert g.admit(now + FUTURE_NS + 1, now, names, pos, vel).verdict == 'rejected_future'
    assert g.admit(now - 501 * MS, now, names, pos, vel).verdict == 'rejected_stale'
    assert g.admit(now, now, names, pos, vel).verdict == 'ok'
    assert g.admit(5, 0, names, pos, vel).verdict == 'ok'          # clock at 0: no check


def test_time_must_increase_and_a_silence_starts_a_new_run(dass):
    g = StateGate(dass, 0.5)
    names, pos, vel = _entries(dass)
    assert g.admit(100 * MS, 0, names, pos, vel).verdict == 'ok'
    g.acted(100 * MS)
    assert g.admit(100 * MS, 0, names, pos, vel).verdict == 'rejected_time'
    g.mark_stale()
    adm = g.admit(1 * MS, 0, names, pos, vel)              # the plant started again
    assert adm.verdict == 'ok' and adm.restarted


def test_malformed_entries_are_refused_by_kind(dass):
    g = StateGate(dass, 0.5)
    names, pos, vel = _entries(dass)
    assert g.parse(names[:-1], pos[:-1], vel[:-1]) == 'rejected_names'
    assert g.parse(names + names[:1], pos + pos[:1], vel + vel[:1]) == 'rejected_names'
    assert g.parse(names, pos[:-1], vel) == 'rejected_sizes'
    assert g.parse(names, [np.nan] + pos[1:], vel) == 'rejected_nonfinite'
    far = list(pos)
    far[names.index('phi')] = 0.9                          # beyond the model's limits
    assert g.parse(names, far, vel) == 'rejected_range'
    shuffled = list(reversed(range(len(names))))
    x, q, _ = g.parse([names[k] for k in shuffled], [pos[k] for k in shuffled],
                      [vel[k] for k in shuffled])
    assert np.allclose(q, pos)                             # order does not matter


def test_a_jump_costs_that_state_and_the_new_trajectory_follows(dass):
    g = StateGate(dass, 0.5)
    a = _entries(dass, 0.0)
    b = _entries(dass, 0.05)                                # 0.05 rad in 5 ms at rest
    assert g.admit(100 * MS, 0, *a).verdict == 'ok'
    assert g.admit(105 * MS, 0, *b).verdict == 'rejected_jump'
    assert g.admit(110 * MS, 0, *b).verdict == 'ok'


def test_internal_states_ride_in_the_joint_state():
    mech = lagged_dass()
    g = StateGate(mech, 0.5)
    q = mech.solve_dependent(np.array([[0.01]]), mech.q0[mech.dep])[0]
    x = mech.state_at([0.01], [0.2], [2500.0, 40000.0])
    names, pos, vel = joint_state_entries(mech, q, np.zeros(mech.n), x)
    assert names[-2:] == ['u_L.c', 'u_R.c'] and pos[-2:] == [2500.0, 40000.0]
    got, _, _ = g.parse(names, pos, vel)
    assert np.array_equal(got[2:], [2500.0, 40000.0])
    # a JointState without them is not this model's state
    n = mech.n
    assert g.parse(names[:n], pos[:n], vel[:n]) == 'rejected_names'


def test_reset_forgets_the_run_so_an_earlier_stamp_starts_a_new_one():
    from polode_ros.models import load_model
    mech = load_model('half_car_dass')
    gate = StateGate(mech, 0.5)
    names = list(mech.coordinates)
    pos, vel = mech.q0.tolist(), [0.0] * mech.n
    assert gate.admit(2_000_000_000, 0, names, pos, vel).verdict == 'ok'
    gate.acted(2_000_000_000)
    assert gate.admit(1_000_000_000, 0, names, pos, vel).verdict == 'rejected_time'
    gate.reset()
    assert gate.admit(1_000_000_000, 0, names, pos, vel).verdict == 'ok'


def test_entries_a_state_may_carry_are_taken_only_when_named(dass):
    """The inputs a plant sends on its state pass the names check only where expected."""
    names, pos, vel = _entries(dass)
    names, pos, vel = names + ['external_force'], pos + [0.0], vel + [0.0]
    assert StateGate(dass, 0.5).admit(1, 0, names, pos, vel).verdict == 'rejected_names'
    g = StateGate(dass, 0.5, extra=('external_force',))
    adm = g.admit(1, 0, names, pos, vel)
    assert adm.verdict == 'ok' and np.array_equal(adm.q, np.array(pos[:dass.n]))
    # the names' order is cached: a state with other names is checked again
    assert g.admit(2, 0, names[::-1], pos[::-1], vel[::-1]).verdict == 'ok'
    assert g.admit(3, 0, names + ['bogus'], pos + [0.0], vel + [0.0]).verdict == 'rejected_names'


def test_write_joint_state_in_place_matches_the_entries(dass):
    from polode_ros.inputs.state_gate import write_joint_state
    q = dass.solve_dependent(np.array([[0.02]]), dass.q0[dass.dep])[0]
    qdot = np.arange(dass.n) * 0.1
    x = dass.state_at([0.02], [0.3])
    names, pos, vel = joint_state_entries(dass, q, qdot, x)
    position, velocity = np.full(len(pos) + 1, 7.0), np.zeros(len(pos) + 1)
    write_joint_state(dass, q, qdot, x, position, velocity)
    assert np.array_equal(position[:-1], pos) and position[-1] == 7.0     # beyond: untouched
    assert np.array_equal(velocity[:-1], vel)
