# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The estimator's loop in ROS: plant_sim with sensors, state_estimator, controller on it.

In lockstep the three processes reproduce the offline chain of the same loop
(:func:`polode_ros.estimation.offline.lockstep_chain`) to 1e-9: the plant's states, and
the damping the controller chose on the estimate.  The run's IMU fails at ``FAILS_AT``: the
estimator says it has no state once the IMU is ``sensor_timeout`` silent, and the
controller's fail-safe holds from then on.
"""

from conftest import ros_domain
import numpy as np
from polode_ros.control.factory import build_controller
from polode_ros.estimation.estimator import prior_sigma, StateEstimator
from polode_ros.estimation.offline import lockstep_chain
from polode_ros.models import load_model, resolve_config
from polode_ros.params.settings import controller_spec, plant_settings, read_params_file
from polode_ros.ros_tools.closed_loop import run_closed_loop
from polode_ros.ros_tools.report import read_bag, trajectory_from_bag
from polode_ros.simulation.excitation import SineForce
from polode_ros.simulation.sensors import load_sensors, SensorSuite
from polode_ros.simulation.simulate import Plant
import pytest


DURATION = 1.5      # s: two of the force's half periods (the shipped file runs 3 s)
FAILS_AT = 1.2      # s: the IMU's failure (the plant's sensors file in this run)


def failing_sensors(path):
    """Write the shipped sensors file with the IMU failing at ``FAILS_AT``; its path."""
    import yaml
    from polode_ros.simulation.sensors import read_sensors
    _, data = read_sensors('sensors')
    data['sensors']['imu']['fails_at'] = FAILS_AT
    path.write_text(yaml.safe_dump(data))
    return str(path)


def offline_chain(duration=DURATION, plant_sensors=None):
    """
    Return the offline chain of ``config/ros_estimator_lockstep.yaml``'s loop.

    ``plant_sensors``: the plant's sensors file in place of the shipped one (the estimator's
    stays the shipped one, as in the ROS run).
    """
    path = resolve_config('ros_estimator_lockstep.yaml')
    pv = read_params_file(path, 'plant_sim')
    ev = read_params_file(path, 'state_estimator')
    cv = read_params_file(path, 'controller')
    mech = load_model(pv['model'])
    cfg = plant_settings(mech, pv)
    force = SineForce(1, 0, pv['excitation_amplitude'], pv['excitation_frequency'])
    plant = Plant(mech, duration, pv['step'], force, pv['control_period'])
    suite = SensorSuite(mech, load_sensors(mech, plant_sensors or pv['sensors']),
                        seed=pv['sensor_seed'])
    est = StateEstimator(mech, load_sensors(mech, ev['sensors']), ev['filter'], ev['step'],
                         ev['accel_q'], None, ev['gate'], ev['sensor_timeout'],
                         ev['stuck_after'], hold=ev['hold'],
                         sigma_x=prior_sigma(mech, ev['prior_sigma_q'], ev['prior_sigma_qdot']))
    ctl = build_controller(load_model(cv['model']), controller_spec(mech, cv))

    def policy(t, x, force):
        u = np.clip(ctl.step(t, x, force).u, cfg['u_min'], cfg['u_max'])
        if t < cfg['hold_until']:
            u[cfg['hold'] > 0] = cfg['hold'][cfg['hold'] > 0]
        return u
    # the controller's fail-safe as the plant applies it: the node clips it to the
    # controller's bounds, the plant to its own
    fallback = np.clip(np.clip(ctl.fallback, ctl.u_min, ctl.u_max), cfg['u_min'], cfg['u_max'])
    return lockstep_chain(plant, suite, est, policy, fallback), pv, ev


@pytest.fixture(scope='module')
def est_run(install_prefix, tmp_path_factory):
    out = tmp_path_factory.mktemp('closed_loop_estimator')
    sensors = failing_sensors(out / 'sensors_imu_fails.yaml')
    result = run_closed_loop('estimator', str(out), prefix=str(install_prefix),
                             domain=ros_domain(43), timeout=600,
                             extra_plant=('-p', f'duration:={DURATION}',
                                          '-p', f'sensors:={sensors}'))
    return dict(result, plant_sensors=sensors)


def test_three_processes_in_lockstep_equal_the_offline_estimator_chain(est_run):
    run, pv, _ = offline_chain(plant_sensors=est_run['plant_sensors'])
    times, truth, estimate, sigma, _, damping = run.arrays()
    msgs = read_bag(est_run['bag'])
    traj, _, _, _ = trajectory_from_bag(msgs)
    assert traj.t.size == times.size
    assert np.max(np.abs(traj.x - truth)) < 1e-9
    applied = np.array([m.data for _, m in msgs['applied_damping']])
    assert applied.shape[0] >= times.size - 1
    assert np.max(np.abs(applied[:times.size - 1] - damping[:-1])) < 1e-9
    # the estimate on the wire is the chain's, and it follows the truth: after the first
    # 0.2 s the roll's error RMS is under 1 % of the roll's RMS (a strut's sample has 0.14
    # mm of noise, 3e-4 rad over its lever; the filter's average of them on the model ends
    # near 3e-5 rad).  Its consistency is the library's to test (test_offline: the same
    # chain's roll in its sigma).  Once the IMU failed, no estimate (NaN in the chain)
    assert len(msgs['state_estimate']) == times.size and msgs['state_covariance']
    known = ~np.isnan(estimate[:, 0])
    late = (times > 0.2) & known
    err = estimate[late, 0] - truth[late, 0]
    assert np.sqrt(np.mean(err ** 2)) < 0.01 * np.sqrt(np.mean(truth[late, 0] ** 2))
    assert np.ptp(damping[known]) > 0      # the controller works the dampers on the estimate
    # the report from the bag adds the estimate's error per state and its NEES, the chain's
    est = est_run['summary']['estimation']
    n = int(known.sum())
    assert est['samples'] == n and est['nees_samples'] == n
    assert est['no_state'] == times.size - n > 0
    k = list(traj.mech.state_names()).index('phi')
    rms = np.sqrt(np.mean((estimate[known, k] - truth[known, k]) ** 2))
    assert abs(est['rms']['phi'] - rms) < 1e-9
    assert np.isfinite(est['nees_mean'])


def test_a_failed_imu_brings_the_fail_safe_within_sensor_timeout_and_two_periods(est_run):
    from polode_ros.nodes import contract
    _, pv, ev = offline_chain(plant_sensors=est_run['plant_sensors'])
    msgs = read_bag(est_run['bag'])
    period = pv['control_period']
    # the IMU's last reading with data, on the wire (its failed ones have covariance -1)
    imu = [(contract.stamp_to_ns(m.header.stamp), m.linear_acceleration_covariance[0])
           for _, m in msgs['imu']]
    last_data = max(ns for ns, c in imu if c != -1.0) / 1e9
    assert last_data < FAILS_AT and any(c == -1.0 for _, c in imu)
    # the estimator said it had no state from the first period past sensor_timeout
    gone = [contract.stamp_to_ns(m.header.stamp) / 1e9
            for _, m in msgs['state_estimate'] if not len(m.position)]
    timeout = ev['sensor_timeout']
    assert last_data + timeout < gone[0] <= last_data + timeout + 2 * period
    # and each was answered by the fail-safe: the controller's fallback commands, and the
    # plant applied them (the run did not wait for an answer: it ran its whole duration)
    fallbacks = [m for _, m in msgs['damping_command']
                 if m.layout.dim and m.layout.dim[0].label == contract.FALLBACK_LABEL]
    assert len(fallbacks) >= len(gone)
    applied = {contract.parse_command_label(m.layout.dim[0].label): np.array(m.data)
               for _, m in msgs['applied_damping']}
    soft = np.array(fallbacks[0].data)
    for t in gone:
        stamp = int(round(t * 1e9))
        if stamp in applied:
            np.testing.assert_array_equal(applied[stamp], soft)
    counts = est_run['summary']['controller_reported']
    assert int(counts['states_unavailable']) == len(gone)
    # the report's verdict: degraded, by those answers alone, over the time they took
    judged = est_run['summary']['verdict']
    assert judged['verdict'] == 'degraded' and len(judged['events']) == 1, judged
    event = judged['events'][0]
    assert (event['node'], event['count'], event['by']) == (
        'controller', 'states_unavailable', len(gone))
    assert event['from_s'] < gone[0] and (event['to_s'] is None or event['to_s'] >= gone[-1])


def record_estimates(probe):
    """Subscribe ``probe`` to the estimate; return the list of (stamp_ns, values) it fills."""
    from sensor_msgs.msg import JointState

    from polode_ros.nodes import contract
    estimates = []
    probe.create_subscription(JointState, contract.topic('state_estimate')['name'],
                              lambda m: estimates.append(
                                  (contract.stamp_to_ns(m.header.stamp),
                                   np.array(list(m.position) + list(m.velocity)))),
                              contract.qos_profile('state_estimate', 'lockstep'))
    return estimates


# ---------------------------------------------------------------- bad sensor input
STUCK_RUN = 25          # identical strut readings in a row; stuck_after (20) refuses 6


@pytest.fixture(scope='module')
def bad_input(tmp_path_factory):
    """
    Feed a state_estimator node (in this process) good readings, then each bad one.

    The readings come from the plant's own sensor model on a car at rest; each message is
    published once the node has taken the one before, so the counts are exact.
    """
    import os
    import time

    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node

    from polode_ros.nodes import contract, sensor_messages
    from polode_ros.nodes.state_estimator import StateEstimatorNode

    os.environ['ROS_DOMAIN_ID'] = str(ros_domain(44))
    rclpy.init(args=['--ros-args', '-p', 'state_qos:=reliable'])
    try:
        node = StateEstimatorNode()
        probe, other = Node('sensor_probe'), Node('second_sensor_publisher')
        by_kind = {s.kind: s for s in node.sensors}
        imu, strut = by_kind['imu'], by_kind['strut_travel']
        pubs = {s.name: probe.create_publisher(
            contract.message_class(contract.topic(sensor_messages.topic_key(s))['type']),
            contract.topic(sensor_messages.topic_key(s))['name'],
            contract.qos_profile(sensor_messages.topic_key(s), 'lockstep'))
            for s in node.sensors}
        rogue = other.create_publisher(contract.message_class(contract.topic('imu')['type']),
                                       contract.topic('imu')['name'],
                                       contract.qos_profile('imu', 'lockstep'))
        estimates = record_estimates(probe)
        ex = SingleThreadedExecutor()
        for n in (node, probe, other):
            ex.add_node(n)
        deadline = time.monotonic() + 10.0
        while (not all(p.get_subscription_count() for p in list(pubs.values()) + [rogue])
               and time.monotonic() < deadline):
            ex.spin_once(timeout_sec=0.05)

        def taken():        # a reading in the node's buffer waits for an earlier one
            return (node.est.counts['readings'] + len(node.buffered) + node.bad_messages
                    + sum(i.binding.dropped for i in node.inputs.values()))

        def send(pub, sensor, stamp, values):
            before = taken()
            pub.publish(sensor_messages.to_message(sensor, stamp, values,
                                                   suite.variances(sensor.name)))
            end = time.monotonic() + 5.0
            while taken() == before and time.monotonic() < end:
                ex.spin_once(timeout_sec=0.01)
            assert taken() == before + 1, 'the node did not take the message'

        mech = node.mech
        t0 = node.get_clock().now().nanoseconds
        suite = SensorSuite(mech, node.sensors, seed=5, t0_ns=t0)
        x = mech.dynamics().initial_state()
        force = np.zeros(mech.n_inputs)
        for j in range(1001):                                  # 1 s of readings at rest
            suite.sample(t0 + j * 1_000_000, x, mech.u_nominal, force)
        good = suite.deliver(t0 + 2 * 10 ** 9)
        half = [r for r in good if r.stamp_ns < t0 + 500_000_000]
        rest = [r for r in good if r.stamp_ns >= t0 + 500_000_000]
        for r in half:                                         # past the gate's warm-up
            send(pubs[r.sensor], node.est.sensors[r.sensor], r.stamp_ns, r.values)
        last_imu = next(r for r in reversed(half) if r.sensor == imu.name)
        last_strut = next(r for r in reversed(half) if r.sensor == strut.name)
        now = max(r.stamp_ns for r in half)
        counts0 = dict(node.est.counts)
        nan = np.array(last_imu.values, float)
        nan[0] = np.nan
        send(pubs[imu.name], imu, now, nan)
        hot = np.array(last_imu.values, float)
        hot[2] = 2.0 * imu.channels[2].limit                  # past the gyro's range
        send(pubs[imu.name], imu, now, hot)
        send(pubs[imu.name], imu, now - 100_000_000, last_imu.values)   # 0.1 s old
        off = np.array(last_strut.values, float)
        off[0] += 0.05                                         # 50 mm: 350 sigma
        send(pubs[strut.name], strut, now, off)
        send(rogue, imu, now, last_imu.values)
        wrong = sensor_messages.to_message(strut, now, last_strut.values,
                                           suite.variances(strut.name))
        wrong.name = ['not_a_damper'] * len(wrong.name)
        before = taken()
        pubs[strut.name].publish(wrong)
        end = time.monotonic() + 5.0
        while taken() == before and time.monotonic() < end:
            ex.spin_once(timeout_sec=0.01)
        counts1 = dict(node.est.counts)
        # then the IMU falls silent for 0.2 s of stamps while the struts go on
        silent_from = rest[0].stamp_ns
        struts = [r for r in rest if r.sensor == strut.name
                  and r.stamp_ns < silent_from + 200_000_000]
        published0, withheld0 = node.published, node.withheld
        for r in struts:
            send(pubs[r.sensor], strut, r.stamp_ns, r.values)
        timeout = {'published': node.published - published0,
                   'withheld': node.withheld - withheld0,
                   'struts': [r.stamp_ns for r in struts],
                   'last_imu_ns': last_imu.stamp_ns}
        # a stuck strut sensor: the same reading STUCK_RUN times (IMU back first)
        after = [r for r in rest if r.stamp_ns >= silent_from + 200_000_000]
        imu_back = [r for r in after if r.sensor == imu.name][:5]
        for r in imu_back:
            send(pubs[r.sensor], imu, r.stamp_ns, r.values)
        t = imu_back[-1].stamp_ns
        for k in range(STUCK_RUN):
            send(pubs[strut.name], strut, t + (k + 1) * strut.period_ns, last_strut.values)
        result = {'before': counts0, 'after': counts1, 'end': dict(node.est.counts),
                  'bad_messages': node.bad_messages, 'estimates': estimates,
                  'other': node.inputs['imu'].binding.dropped, 'timeout': timeout}
        for n in (node, probe, other):
            n.destroy_node()
        return result
    finally:
        rclpy.try_shutdown()


def test_each_bad_reading_is_refused_and_counted_under_its_reason(bad_input):
    b, a = bad_input['before'], bad_input['after']
    moved = {k: a[k] - b.get(k, 0) for k in a if a[k] != b.get(k, 0)}
    # six messages: NaN, saturated, 0.1 s old (past the 0.05 s horizon), an outlier, the
    # other publisher's (dropped unread), wrong strut names (refused before the filter)
    assert moved == {'readings': 4, 'nonfinite': 1, 'saturated': 1, 'out_of_order': 1,
                     'outlier': 1}
    assert bad_input['other'] == 1 and bad_input['bad_messages'] == 1


def test_a_stuck_sensor_is_refused_after_stuck_after_readings(bad_input):
    # 25 identical readings: the 20th and later (6) are refused; the NIS judges the first 19
    e = bad_input['end']
    assert e['stuck'] == STUCK_RUN - 20 + 1


def test_a_silent_sensor_stops_the_estimates_past_sensor_timeout(bad_input):
    # by the stamps: an estimate at a strut reading more than 0.1 s after the IMU's last
    # taken reading is withheld, every one before it published
    t = bad_input['timeout']
    late = sum(1 for s in t['struts'] if s - t['last_imu_ns'] > 100_000_000)
    assert late > 0 and t['withheld'] == late
    assert t['published'] == len(t['struts']) - late


def test_every_estimate_published_is_finite(bad_input):
    assert len(bad_input['estimates']) > 50
    assert all(np.isfinite(v).all() for _, v in bad_input['estimates'])


def test_on_the_plants_tick_each_estimate_answers_the_forces_stamp():
    """
    ``publish_on: external_force`` (the shipped realtime file): an estimate per force.

    Each 5 ms period the plant's readings come first, then its force stamped t_k: the node
    takes the readings, publishes the estimate at t_k (the stamp the controller's command
    then answers) and relinearizes after it, so the next period's readings take held maps.
    """
    import os
    import time

    import rclpy
    from geometry_msgs.msg import WrenchStamped
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node

    from polode_ros.nodes import contract, sensor_messages
    from polode_ros.nodes.state_estimator import StateEstimatorNode

    os.environ['ROS_DOMAIN_ID'] = str(ros_domain(45))
    rclpy.init(args=['--ros-args', '-p', 'state_qos:=reliable', '-p',
                     'publish_on:=external_force'])
    try:
        node = StateEstimatorNode()
        probe = Node('tick_probe')
        keys = {sensor_messages.topic_key(s) for s in node.sensors} | {'external_force'}
        pubs = {k: probe.create_publisher(contract.message_class(contract.topic(k)['type']),
                                          contract.topic(k)['name'],
                                          contract.qos_profile(k, 'lockstep'))
                for k in keys}
        estimates = record_estimates(probe)
        ex = SingleThreadedExecutor()
        for n in (node, probe):
            ex.add_node(n)
        deadline = time.monotonic() + 10.0
        while (not all(p.get_subscription_count() for p in pubs.values())
               and time.monotonic() < deadline):
            ex.spin_once(timeout_sec=0.05)
        mech = node.mech
        t0 = node.get_clock().now().nanoseconds
        suite = SensorSuite(mech, node.sensors, seed=5, t0_ns=t0)
        x = mech.dynamics().initial_state()
        zero = np.zeros(mech.n_inputs)
        period = 5_000_000
        ticks = [t0 + k * period for k in range(1, 61)]         # 0.3 s of the plant's loop
        for j in range(0, ticks[-1] - t0 + 1, 1_000_000):     # the plant's 1 ms steps
            suite.sample(t0 + j, x, mech.u_nominal, zero)
        force = WrenchStamped()
        for t in ticks:
            # the node has the tick's readings before its force, as the plant sends them
            # (the topics are apart: published back to back, a reading could come after the
            # force and move the filter past the maps relinearized at it)
            heard = node.est.counts['readings'] + len(node.buffered)
            due = suite.deliver(t)
            for r in due:
                sensor = node.est.sensors[r.sensor]
                pubs[sensor_messages.topic_key(sensor)].publish(sensor_messages.to_message(
                    sensor, r.stamp_ns, r.values, suite.variances(sensor.name)))
            end = time.monotonic() + 5.0
            while (node.est.counts['readings'] + len(node.buffered) < heard + len(due)
                   and time.monotonic() < end):
                ex.spin_once(timeout_sec=0.01)
            contract.ns_to_stamp(t, force.header.stamp)
            pubs['external_force'].publish(force)
            end = time.monotonic() + 5.0
            while (not estimates or estimates[-1][0] < t) and time.monotonic() < end:
                ex.spin_once(timeout_sec=0.01)
        relinearized = node.est.filt.held_a[0]
        for n in (node, probe):
            n.destroy_node()
    finally:
        rclpy.try_shutdown()
    stamps = [s for s, _ in estimates]
    # every tick answered once at its own stamp (the first few may find no reading yet)
    assert stamps == ticks[-len(stamps):] and len(stamps) >= len(ticks) - 2
    assert all(np.isfinite(v).all() for _, v in estimates)
    # the maps were taken at the filter's time after the last estimate: its last reading's
    assert relinearized == node.est.filt.steps
