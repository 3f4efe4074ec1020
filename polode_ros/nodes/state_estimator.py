# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
state_estimator: the car's state from what it can measure.

Subscribes the sensors of its sensors file -- ``polode/imu`` (sensor_msgs/Imu),
``polode/strut_travel`` (sensor_msgs/JointState), ``polode/wheel_acceleration``
(sensor_msgs/Imu, by frame_id) -- and the known inputs, ``polode/applied_damping``
(std_msgs/Float64MultiArray, the label's stamp) and ``polode/external_force``
(geometry_msgs/WrenchStamped); every input is a bound input (another publisher's message
is dropped unread).  Publishes ``polode/state_estimate`` (sensor_msgs/JointState in exactly
``polode/state``'s layout, so ``controller -r polode/state:=polode/state_estimate`` runs on
it; with a sensor silent past ``sensor_timeout``, the same message with its names and no
positions or velocities: no state at that stamp, which the controller answers with its
fail-safe), ``polode/state_covariance`` (std_msgs/Float64MultiArray, row-major P, labelled) and
``/diagnostics`` (NIS per sensor, the innovations, the refused readings by reason, the time
since each sensor was seen).  A lifecycle node (:mod:`polode_ros.nodes.lifecycle`); the logic
is :class:`polode_ros.estimation.estimator.StateEstimator`; parameters:
``params/settings.py`` (``ESTIMATOR``).

Realtime: an estimate at the stamp of each reading of ``publish_on`` taken, or, with
``publish_on: external_force`` (``config/ros_estimator.yaml``), at each external force's
stamp t_k -- the plant's state's, which the plant sends after the readings it delivered by
t_k -- from every reading heard by then: the command then answers the plant's state.  There
the EKF's linearizations are taken once a period, when the damping of the period is heard
(after the command went out), not on a reading's path.  Lockstep: an estimate at each
external force's stamp t_k (the plant's state's), once the damping the plant applied from
the state before it is heard too, from the readings the plant delivered by t_(k-1) (those
whose stamp plus their sensor's latency is at most t_(k-1): sent a whole loop before, so
they are here), so the chain is deterministic and equals
:func:`polode_ros.estimation.offline.lockstep_chain`.
"""

import sys
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import WrenchStamped
import numpy as np
from polode_ros.estimation.augmented import road_model
from polode_ros.estimation.estimator import prior_sigma, StateEstimator
from polode_ros.inputs.binding import SourceBinding
from polode_ros.inputs.state_gate import write_joint_state
from polode_ros.loops.estimator_loop import estimator_status, sensor_values
from polode_ros.models import load_model
from polode_ros.nodes import contract, sensor_messages
from polode_ros.nodes.bound_input import BoundInput
from polode_ros.nodes.lifecycle import Managed
from polode_ros.nodes.ros_params import (counts_text, declare, flush, guard, publish_status,
                                         rate_timer, report_params_files, run_node,
                                         warn_every)
from polode_ros.params.settings import ESTIMATOR
from polode_ros.simulation.sensors import load_sensors
from rclpy.clock import Clock, ClockType
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

TICK = 'external_force'     # publish_on: the plant's tick, not a sensor


class StateEstimatorNode(Managed):
    """The state estimator node."""

    def __init__(self, argv=None):
        super().__init__('state_estimator')
        self.values = declare(self, ESTIMATOR)
        self.argv = argv
        self.est = None
        guard(self, ESTIMATOR, self.values, lambda v: v, self._apply)
        self.start()

    def _apply(self, values):
        """
        Act on a change at run time (``ros_params.guard``'s post-set callback).

        ``sensor_timeout``, ``stuck_after`` and ``diagnostics_rate``, the run-time ones:
        before this, each was accepted and the estimator went on with the value it was
        configured with.  Before configure they wait for it (it reads them).
        """
        if self.est is None:
            return
        self.est.sensor_timeout_ns = int(round(values['sensor_timeout'] * 1e9))
        self.est.stuck_after = int(values['stuck_after'])
        for bound in self.inputs.values():
            bound.binding.timeout_s = values['sensor_timeout']
        self.diag_timer = rate_timer(self, self.diag_timer, values['diagnostics_rate'],
                                     self._publish_diagnostics, self.steady)

    # ------------------------------------------------------------------ lifecycle
    def configure_node(self):
        """Load the model and sensors, build the filter, create the topics (configure)."""
        v = self.values
        report_params_files(self, ESTIMATOR, v['strict_params'], self.argv)
        self.mech = mech = load_model(v['model'])
        self.sensors = load_sensors(mech, v['sensors'])
        names = [s.name for s in self.sensors]
        if v['timing_mode'] == 'realtime' and v['publish_on'] not in names + [TICK]:
            raise ValueError(f"publish_on: {v['publish_on']!r} is neither {TICK} nor a sensor "
                             f"of {v['sensors']} ({', '.join(names)})")
        self.on_tick = v['timing_mode'] == 'realtime' and v['publish_on'] == TICK
        road = road_model(v['road_class'], v['road_speed']) if mech.roads else None
        sigma = prior_sigma(mech, v['prior_sigma_q'], v['prior_sigma_qdot'])
        self.est = StateEstimator(mech, self.sensors, v['filter'], v['step'], v['accel_q'],
                                  road, v['gate'], v['sensor_timeout'], v['stuck_after'],
                                  sigma_x=sigma, hold=v['hold'], scheduled=self.on_tick)
        self.est.warm()                 # load the kernels now, not at the first readings
        mode = 'realtime' if v['state_qos'] == 'sensor_data' else 'lockstep'
        self.lockstep = v['timing_mode'] == 'lockstep'
        timeout = v['sensor_timeout']
        # every message of the known inputs, as of the readings: the newest only (a state's
        # rule) skipped the forces of the periods a busy turn gathered -- 94 of 1000 in 5 s
        # of the realtime loop, gaps of up to 180 ms held along the old rate -- and each
        # such gap refused 20 IMU readings in a row (NIS 1.5 to 8 against 1).  The damping
        # first, the force (the tick) last: where messages wait together, the executor
        # serves the subscription made first; a reading taken before the damping it was
        # sampled under is taken again (the timeline's input_rewinds)
        self.groups, self.inputs = {}, {}
        self.inputs['applied_damping'] = BoundInput(
            self, Float64MultiArray, contract.topic('applied_damping')['name'],
            contract.qos_profile('applied_damping', mode, True), self._on_applied,
            SourceBinding(timeout), contract.max_message_bytes('applied_damping',
                                                               len(mech.dampers)),
            every=True)
        for s in self.sensors:
            self.groups.setdefault(sensor_messages.topic_key(s), []).append(s)
        for key in self.groups:
            entry = contract.topic(key)
            self.inputs[key] = BoundInput(
                self, contract.message_class(entry['type']), entry['name'],
                contract.qos_profile(key, mode, True),
                lambda env, k=key: self._on_sensor(env, k), SourceBinding(timeout),
                contract.max_message_bytes(key, len(mech.dampers)), every=True)
        self.inputs['external_force'] = BoundInput(
            self, WrenchStamped, contract.topic('external_force')['name'],
            contract.qos_profile('external_force', mode, True), self._on_force,
            SourceBinding(timeout), contract.max_message_bytes('external_force', 1),
            every=True)
        self.pub_est = self.create_publisher(JointState, contract.topic('state_estimate')['name'],
                                             contract.qos_profile('state_estimate', mode))
        self.pub_cov = self.create_publisher(
            Float64MultiArray, contract.topic('state_covariance')['name'],
            contract.qos_profile('state_covariance', mode))
        self.pub_diag = self.create_publisher(DiagnosticArray,
                                              contract.topic('diagnostics')['name'],
                                              contract.qos_profile('diagnostics'))
        n = self.est.model.n
        self.est_msg = JointState(name=list(mech.coordinates) + list(mech.state_labels),
                                  position=[0.0] * (mech.n + len(mech.state_labels)),
                                  velocity=[0.0] * (mech.n + len(mech.state_labels)))
        self.est_msg.header.frame_id = contract.load_contract()['frame_id']
        self.none_msg = JointState(name=list(self.est_msg.name))     # no state at its stamp
        self.none_msg.header.frame_id = self.est_msg.header.frame_id
        self.cov_msg = Float64MultiArray()
        self.cov_msg.layout.dim = [
            MultiArrayDimension(label='row', size=n, stride=n * n),
            MultiArrayDimension(label=','.join(self.est.model.names), size=n, stride=n)]
        self.estimate_matched = False   # lockstep: the estimate has its start_subscribers
        self.match_timer = None
        self.buffered = []          # readings heard, not yet taken
        self.heard_ns = dict.fromkeys(names)    # each sensor's newest stamp heard
        self.pending = None         # lockstep: the force stamp whose estimate is due
        self.force_ns = None        # lockstep: the force stamp before it
        self.applied_ns = None      # the stamp of the applied damping last heard
        self.published = 0
        self.withheld = 0
        self.no_state = 0
        self.bad_messages = 0
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.diag_timer = rate_timer(self, None, v['diagnostics_rate'],
                                     self._publish_diagnostics, self.steady)
        self.active_text = ('estimating once the sensors report on '
                            + ', '.join(contract.topic(k)['name'] for k in self.groups))
        self.get_logger().info(
            f"{mech.name}: {v['filter']} on {', '.join(names)} ({v['sensors']}), "
            f"{v['timing_mode']}; estimate on {self.pub_est.topic_name}")

    def fail_safe(self):
        """Publish nothing: without an estimate the controller falls back by itself."""

    def final_report(self):
        """Publish the last diagnostics as it stops."""
        if self.configured:
            self._publish_diagnostics()
            flush(self.pub_diag)
            nis = ', '.join(f'{k} {v:.3f}' for k, v in self.est.nis_per_channel().items())
            self.get_logger().info(f'stopped: {counts_text(self._counts())}; NIS per channel: '
                                   + nis)

    # ------------------------------------------------------------------ inputs
    def _on_sensor(self, env, key):
        msg = env.message()
        group = self.groups[key]
        sensor = group[0]
        if len(group) > 1 or isinstance(msg, Imu):      # Imu topics: by frame_id
            sensor = next((s for s in group if s.name == msg.header.frame_id), None)
        if sensor is None:
            self.bad_messages += 1
            return
        try:
            stamp, values = sensor_messages.from_message(sensor, msg)
        except ValueError:
            self.bad_messages += 1
            return
        self.inputs[key].binding.accept(env.source, time.monotonic())
        if self.lockstep:
            self.buffered.append((stamp, sensor.name, values))
            heard = self.heard_ns[sensor.name]
            self.heard_ns[sensor.name] = stamp if heard is None else max(heard, stamp)
            self._lockstep_estimate()          # the reading an estimate waited for
            return
        # realtime: taken in stamp order as soon as no sensor can still bring an earlier one
        # (on the force's tick the rest at the force, which comes after them: those taken
        # before it are filtered while the plant still sends the others)
        self.buffered.append((stamp, sensor.name, values))
        heard = self.heard_ns[sensor.name]
        self.heard_ns[sensor.name] = stamp if heard is None else max(heard, stamp)
        self._take(self._due())
        if sensor.name == self.values['publish_on']:
            self._publish(stamp)

    def _take(self, batch):
        """Take a batch of readings; say so where the estimate started over (it lost the car)."""
        resets = self.est.counts['resets']
        self.est.readings(batch)
        if self.est.counts['resets'] > resets:
            warn_every(self, 'reset', f'estimate lost at {self.est.line.t_ns / 1e9:.3f} s: '
                       f'{self.est.reset_after} readings of one sensor in a row refused; '
                       'starting over from the prior')

    def _due(self):
        """
        Realtime: the buffered readings no sensor can still precede; they leave the buffer.

        A sensor samples on its grid, so after a reading stamped h its next is stamped h +
        its period or later: a reading stamped before that of every sensor still heard
        comes in its place.  Taken as they arrived, the IMU's readings (2 ms latency) came
        after the struts' stamped later (1 ms), and each rewound the filter: the node did
        2.4 updates a reading and saturated a core.  A sensor silent for ``sensor_timeout``
        (by the newest stamp heard) holds nothing back; the estimates stop then anyway.  A
        shorter wait failed: the plant publishes the readings due once a period, in bursts,
        and a sensor taken for overdue two periods and its latency after its last reading
        came a moment later, rewound the filter at each burst, and the node fell 2 s behind.
        """
        heard = [(ns, s.period_ns) for s in self.sensors
                 if (ns := self.heard_ns[s.name]) is not None]
        newest = max(ns for ns, _ in heard)
        timeout = int(round(self.values['sensor_timeout'] * 1e9))
        horizon = min(ns + period for ns, period in heard if newest - ns <= timeout)
        due = [r for r in self.buffered if r[0] < horizon]
        if due:
            self.buffered = [r for r in self.buffered if r[0] >= horizon]
        return due

    def _on_applied(self, env):
        msg = env.message()
        label = msg.layout.dim[0].label if msg.layout.dim else ''
        stamp = contract.parse_command_label(label)
        data = np.asarray(msg.data, float)
        if stamp is None or data.size != len(self.mech.dampers) or not np.isfinite(data).all():
            self.bad_messages += 1
            return
        self.inputs['applied_damping'].binding.accept(env.source, time.monotonic())
        self.est.set_damping(stamp, data)
        self.applied_ns = stamp if self.applied_ns is None else max(self.applied_ns, stamp)
        if self.lockstep:
            self._lockstep_estimate()
        elif self.on_tick and stamp == self.applied_ns and env.info.get('last_of_turn', True):
            # the damping of the period the command answering the estimate began: the maps
            # for its readings, taken with it (A and each accelerometer's H hold Theta u:
            # with the damping before, every held H missed and each reading linearized
            # again), after the command went out; the newest damping's only
            self.est.relinearize(data)

    def _on_force(self, env):
        msg = env.message()
        stamp = contract.stamp_to_ns(msg.header.stamp)
        f = msg.wrench.force
        dirs = self.mech.force_dirs
        point = [k for k, name in enumerate(self.mech.forces)
                 if name in self.mech.point_forces]
        force = np.zeros(len(self.mech.forces))
        for k in point:              # the magnitude along the force's own direction
            force[k] = f.x * dirs[k, 0] + f.y * dirs[k, 1]
        if not np.isfinite(force).all():
            self.bad_messages += 1
            return
        self.inputs['external_force'].binding.accept(env.source, time.monotonic())
        self.est.set_force(stamp, force)
        if self.lockstep:
            self.pending = stamp
            self._lockstep_estimate()
        elif self.on_tick and env.info.get('last_of_turn', True):
            # the plant's tick: every reading it delivered, then the estimate at t_k (at the
            # newest force of the turn only: a node behind catches up, as on states)
            self._take(self.buffered)
            self.buffered = []
            self._publish(stamp)
            if self.applied_ns is None:     # no damping heard: the maps for the next period
                self.est.relinearize()

    def _lockstep_estimate(self):
        """Publish the due estimate once the damping of the period before it is heard."""
        stamp, before = self.pending, self.force_ns
        if stamp is None or (before is not None and (self.applied_ns is None
                                                     or self.applied_ns < before
                                                     or not self._readings_in(before))):
            return
        if not self._matched():
            return
        if before is not None:
            latency = {s.name: int(round(s.latency * 1e9)) for s in self.sensors}
            due = [r for r in self.buffered if r[0] + latency[r[1]] <= before]
            self.buffered = [r for r in self.buffered if r[0] + latency[r[1]] > before]
            self._take(due)
        self.pending, self.force_ns = None, stamp
        self._publish(stamp)

    def _matched(self):
        """
        Lockstep: whether the estimate has its ``start_subscribers`` (retried until it has).

        The loop waits for each answer, so an estimate published before the controller's
        reader was matched is lost and the plant waits out its command_timeout for it: the
        plant starts once the recorder hears its state, not once the controller hears the
        estimator.  Checked every 10 ms (steady time) until they are there, then never.
        """
        if self.estimate_matched:
            return True
        if self.pub_est.get_subscription_count() < self.values['start_subscribers']:
            if self.match_timer is None:
                self.match_timer = self.create_timer(0.01, self._lockstep_estimate,
                                                     clock=self.steady)
            return False
        self.estimate_matched = True
        if self.match_timer is not None:
            self.match_timer.cancel()
        return True

    def _readings_in(self, before):
        """
        Lockstep: whether every reading delivered by ``before`` (stamp plus latency) came.

        A sensor without dropouts samples on its grid (multiples of its period, as the
        plant's suite), so the newest reading due by then is known; the damping applied is
        no barrier for them (another topic: a reading in flight may come after it).  A
        sensor with dropouts cannot be waited for: its readings are taken as they came.
        """
        for s in self.sensors:
            if s.dropout > 0:
                continue
            last = (before - int(round(s.latency * 1e9))) // s.period_ns * s.period_ns
            heard = self.heard_ns[s.name]
            if last >= 0 and (heard is None or heard < last):
                return False
        return True

    # ------------------------------------------------------------------ output
    def _publish(self, stamp):
        if not self.active:
            return
        out = self.est.estimate(stamp)
        if out is None:
            self.withheld += 1
            if self.est.started and self.est.missing(stamp):
                # a sensor is missing: say so at this stamp, so the controller falls back
                # now (and, in lockstep, the loop goes on) rather than at its own timeout
                contract.ns_to_stamp(stamp, self.none_msg.header.stamp)
                self.pub_est.publish(self.none_msg)
                self.no_state += 1
            return
        x, p = out
        mech = self.mech
        nx = mech.nx
        dyn = self.est.model.measure_model.dyn
        try:
            ev = dyn.evaluate(x[:nx], self.est.model.inputs(x, np.zeros(len(mech.forces))))
        except Exception:   # noqa: BLE001 - links that cannot close: no estimate this time
            self.withheld += 1
            return
        pos = np.zeros(len(self.est_msg.position))
        vel = np.zeros(len(self.est_msg.velocity))
        write_joint_state(mech, ev.q[0], ev.qdot[0], x[:nx], pos, vel)
        self.est_msg.position, self.est_msg.velocity = pos.tolist(), vel.tolist()
        contract.ns_to_stamp(stamp, self.est_msg.header.stamp)
        self.pub_est.publish(self.est_msg)
        self.cov_msg.layout.dim[0].label = contract.stamped_label('row', stamp)
        self.cov_msg.data = p.ravel().tolist()
        self.pub_cov.publish(self.cov_msg)
        self.published += 1

    def _counts(self):
        """Return the estimator's counters (readings by verdict) and the node's."""
        values = dict(self.est.counts)
        values.update({'estimates_published': self.published,
                       'estimates_withheld': self.withheld, 'no_state_published': self.no_state,
                       'bad_messages': self.bad_messages,
                       'rewinds': self.est.line.rewinds,
                       'input_rewinds': self.est.line.input_rewinds,
                       'linearizations': getattr(self.est.filt, 'linearized', 0),
                       'inputs_other_publisher': sum(i.binding.dropped
                                                     for i in self.inputs.values()),
                       **{f'lost.{k}': i.lost for k, i in self.inputs.items()}})
        return values

    def _publish_diagnostics(self):
        st = DiagnosticStatus(name='polode state_estimator: estimate',
                              hardware_id=self.mech.name)
        values = {**self._counts(), **sensor_values(self.est)}
        level, st.message = estimator_status(self.est.missing(self.est.line.t_ns),
                                             self.published)
        st.level = getattr(DiagnosticStatus, level)
        publish_status(self, self.pub_diag, st, values)


def main(args=None, stop=None):
    """Run the state_estimator node (``ros2 run polode_ros state_estimator``)."""
    return run_node('state_estimator', StateEstimatorNode, args, stop)


if __name__ == '__main__':
    sys.exit(main())
