# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The wire contract: topic keys under any namespace, command labels carrying stamps."""

from polode_ros.nodes import contract


def test_labels_carry_the_answered_stamp_and_malformed_ones_carry_none():
    for ns in (0, 5, 1_000_000_000, 1_765_000_000_123_456_789):
        assert contract.parse_command_label(contract.command_label(ns)) == ns
    assert contract.parse_command_label(contract.command_label()) is None
    assert contract.command_label(fallback=True) == contract.FALLBACK_LABEL
    for bad in ('damper', 'damper;stamp=x.1', 'damper;stamp=1.5', ''):
        assert contract.parse_command_label(bad) is None


def test_topic_keys_resolve_under_any_namespace():
    assert contract.key_of('/polode/state') == 'state'
    assert contract.key_of('/car2/polode/state') == 'state'
    assert contract.key_of('/diagnostics') == 'diagnostics'
    assert contract.key_of('/car2/diagnostics') is None
    assert contract.key_of('/polode/nothing') is None


def test_each_model_input_has_its_topic_and_vector():
    from geometry_msgs.msg import AccelStamped, WrenchStamped
    from polode_ros.models import load_model
    assert contract.model_inputs(load_model('half_car_dass')) == [('external_force', 0)]
    tires = load_model('half_car_dass_tires')
    assert contract.model_inputs(tires) == [('external_force', 0), ('frame_acceleration', 1)]
    wrench, accel = WrenchStamped(), AccelStamped()
    assert contract.input_vector('external_force', wrench) is wrench.wrench.force
    assert contract.input_vector('frame_acceleration', accel) is accel.accel.linear
    ns = 1_765_000_000_123_456_789
    assert contract.parse_command_label(contract.stamped_label('height,rate', ns)) == ns


def test_inputs_a_state_carries_are_read_by_name_from_effort():
    names = ['x_G', 'y_G', 'phi', 'external_force']
    assert contract.state_inputs(names, [0.0, 0.0, 0.0, -1234.5]) == {'external_force': -1234.5}
    assert contract.state_inputs(names, []) == {}                      # no effort: none
    assert contract.state_inputs(names, [0.0, 0.0, 0.0, float('nan')]) == {}
    assert contract.state_inputs(names[:3], [0.0] * 3) == {}
    assert set(contract.INPUT_KEYS) == {'external_force', 'frame_acceleration'}


def test_each_qos_name_a_parameter_picks_is_a_contract_profile():
    from rclpy.qos import ReliabilityPolicy
    for choice, name in contract.COMMAND_QOS.items():
        prof = contract.qos_profile('damping_command', name=name)
        assert prof.depth == 1
        assert (prof.reliability == ReliabilityPolicy.RELIABLE) == (choice == 'reliable')


def test_a_lockstep_topic_loses_nothing_to_a_stalled_reader():
    # a writer keeps what a reader has not acknowledged only up to its depth: a lockstep
    # writer of depth 10 lost 45 states from a recorder stalled 0.27 s (plant at ~170 Hz)
    from rclpy.qos import ReliabilityPolicy
    for key, entry in contract.load_contract()['topics'].items():
        if isinstance(entry['qos'], dict):
            prof = contract.qos_profile(key, 'lockstep')
            assert prof.reliability == ReliabilityPolicy.RELIABLE and prof.depth >= 1000, key
    assert contract.command_qos('reliable', 'lockstep') == 'lockstep'
    assert contract.command_qos('reliable', 'realtime') == 'command'
    assert contract.command_qos('best_effort', 'lockstep') == 'command_best_effort'
