# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
controller: damping coefficients from the measured state, on standard topics.

Subscribes ``polode/state`` (sensor_msgs/JointState), ``polode/external_force``
(geometry_msgs/WrenchStamped, the paper's known y) and, for a model with a frame
acceleration, ``polode/frame_acceleration`` (geometry_msgs/AccelStamped, a manoeuvre's a_y);
publishes ``polode/damping_command``
(std_msgs/Float64MultiArray, N s/m in ``damper_names`` order -- what a forward command
controller in front of an MR damper driver takes), ``polode/roll_centre``
(geometry_msgs/PointStamped, the dynamic roll centre of eq. 1, only when defined) and
``/diagnostics``.  Topic names are relative to the node's namespace.  It computes on each
state message (no timer in the loop); a steady-clock timer only watches for a stale state,
one whose stamp is ``state_timeout`` behind the node clock (in lockstep simulated time, which
stands still while the loop waits: a stall of the machine is no stale state).
Stamps are checked against the node clock (ROS time, or /clock with ``use_sim_time``): one
more than 0.25 s ahead, or older than ``state_timeout``, is refused.  The control window counts
plant time from the first state of a run; states that resume after a stale silence start a
new run (``source_restarts``).  A state message with no positions and no velocities says
its source has no state at that stamp (a state_estimator whose sensor is missing): it is
answered at once with the fail-safe command, counted (``states_unavailable``), and the
states after it start a new run.  Bad states are rejected and counted, missing ones
counted from the stamps, late steps counted (docs/faults.md).  A lifecycle
node (:mod:`polode_ros.nodes.lifecycle`): with ``autostart`` false it waits for ``ros2
lifecycle set /controller configure`` and ``activate``; inactive, it answers no state.
Behind an actuator lag (``actuator_time_constant``) it linearizes about the damping it
estimates to act, or the one measured (``damping_feedback``: the plant's applied damping,
the MR driver's expected), and with ``lag_compensation`` commands what lands it on its
decision (:mod:`polode_ros.control.actuator`).  Contract: ``msg_defs/contract.yaml``;
parameters: ``params/settings.py``.
"""

import sys
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PointStamped
import numpy as np
from polode_ros import precompile
from polode_ros.control.factory import build_controller
from polode_ros.control.slqr import NO_AUTHORITY
from polode_ros.errors import PolodeError
from polode_ros.inputs.binding import SourceBinding
from polode_ros.inputs.rate import WindowedRate
from polode_ros.inputs.state_gate import FUTURE_NS, StateGate
from polode_ros.loops.controller_loop import (command_values, controller_status,
                                              motion_values, StatePeriod, StepTimes, warm_up)
from polode_ros.mechanics import diagnostics as diag
from polode_ros.models import load_model
from polode_ros.nodes import contract
from polode_ros.nodes.bound_input import BoundInput
from polode_ros.nodes.lifecycle import Managed
from polode_ros.nodes.ros_params import (counts_text, declare, flush, guard, publish_status,
                                         rate_timer, report_params_files, run_node,
                                         warn_every)
from polode_ros.params.settings import CONTROLLER, controller_spec, inapplicable
from rclpy.clock import Clock, ClockType
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, MultiArrayDimension
from std_srvs.srv import Trigger


REJECTED = {       # the log line of each rejection (the rules: polode_ros.inputs.state_gate)
    'rejected_future': f'stamped more than {FUTURE_NS / 1e9:g} s ahead of the node clock',
    'rejected_stale': 'stamped {age:.3g} s before the node clock (older than state_timeout; '
                      'from a lockstep plant, set use_sim_time)',
    'rejected_time': 'time not increasing',
    'rejected_jump': 'its coordinates jumped further than its velocities allow',
}


class DampingController(Managed):
    """The controller node (a lifecycle node: :mod:`polode_ros.nodes.lifecycle`)."""

    def __init__(self, argv=None):
        super().__init__('controller')
        self.values = declare(self, CONTROLLER)
        self.argv = argv
        self.ctl = None
        guard(self, CONTROLLER, self.values, self._build, self._apply)
        self.start()

    def configure_node(self):
        """Load the model, build and warm up the controller, create the topics (configure)."""
        self.params_report = report_params_files(self, CONTROLLER, self.values['strict_params'],
                                                 self.argv)
        self.mech = load_model(self.values['model'])
        mode = 'realtime' if self.values['state_qos'] == 'sensor_data' else 'lockstep'
        if not precompile.cached():
            self.get_logger().info('compiling the numerical kernels (once, about a minute; '
                                   'later starts load them from the cache)')
        self.ctl = None
        self.ctl = self._build(self.values)
        warm_up(self.ctl)
        mech = self.mech
        self.frame = contract.load_contract()['frame_id']
        self.pub_cmd = self.create_publisher(Float64MultiArray,
                                             contract.topic('damping_command')['name'],
                                             contract.qos_profile(
                                                 'damping_command',
                                                 name=contract.command_qos(
                                                     self.values['command_qos'], mode)))
        self.pub_rc = self.create_publisher(PointStamped, contract.topic('roll_centre')['name'],
                                            contract.qos_profile('roll_centre', mode))
        self.pub_diag = self.create_publisher(DiagnosticArray,
                                              contract.topic('diagnostics')['name'],
                                              contract.qos_profile('diagnostics'))
        timeout = self.values['state_timeout']
        self.state_in = BoundInput(self, JointState, contract.topic('state')['name'],
                                   contract.qos_profile('state', mode, True), self._on_state,
                                   SourceBinding(timeout),
                                   contract.max_message_bytes('state', mech.n))
        # the known inputs of the model, each from its topic: the point force (the paper's
        # y) and the road frame's acceleration (a manoeuvre's a_y)
        self.inputs = []
        for key, index in contract.model_inputs(mech):
            entry = {'key': key, 'index': index, 'dir': mech.force_dirs[index], 'ns': None}
            entry['bound'] = BoundInput(
                self, contract.message_class(contract.topic(key)['type']),
                contract.topic(key)['name'],
                contract.qos_profile(key, mode, True),
                lambda env, entry=entry: self._on_input(entry, env), SourceBinding(timeout),
                contract.max_message_bytes(key, 0))
            self.inputs.append(entry)
        self.sub_state = self.state_in.sub
        feedback = self.values['damping_feedback']
        if feedback != 'none':
            key = 'applied_damping' if feedback == 'applied' else 'expected_damping'
            self.create_subscription(Float64MultiArray, contract.topic(key)['name'],
                                     self._on_damping, contract.qos_profile(key))
        self.create_service(Trigger, '~/release_source', self._release_source)
        self.state_rate = WindowedRate()
        self.gate = StateGate(mech, self.values['state_timeout'], contract.INPUT_KEYS)
        self.input_keys = tuple(e['key'] for e in self.inputs)
        self.cmd_msg = Float64MultiArray(data=[0.0] * len(mech.dampers))
        self.cmd_view = np.frombuffer(self.cmd_msg.data, float)     # written in place
        self.cmd_msg.layout.dim = [MultiArrayDimension(label='damper', size=len(mech.dampers),
                                                       stride=len(mech.dampers))]
        self.force = np.zeros(len(mech.forces))
        self.rc_msg = PointStamped()
        self.rc_msg.header.frame_id = self.frame
        self.pending = None
        self.unavailable = False        # the source said it has no state (fail-safe sent)
        self.t0_ns = None
        self.last_cmd = None
        self.last_state = None
        self.times = StepTimes()
        self.counts = {'states_received': 0, 'commands_sent': 0, 'roll_centres_sent': 0,
                       'rejected_names': 0, 'rejected_sizes': 0, 'rejected_nonfinite': 0,
                       'rejected_time': 0, 'rejected_range': 0, 'rejected_future': 0,
                       'fallbacks': 0, 'stale_timeouts': 0, 'source_restarts': 0,
                       'no_force_yet': 0, 'state_gaps': 0, 'states_missed': 0,
                       'late_steps': 0, 'states_unanswered': 0, 'rejected_stale': 0,
                       'rejected_jump': 0, 'source_releases': 0, 'states_inactive': 0,
                       'damping_measured': 0, 'states_unavailable': 0, 'no_authority': 0}
        self.period = StatePeriod(self.counts)      # the states' period, the gaps
        self.reported_counts = {}
        self.ready = self.values['start_subscribers'] == 0
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(min(0.05, self.values['state_timeout'] / 2), self._watch,
                          clock=self.steady)
        self.diag_timer = rate_timer(self, None, self.values['diagnostics_rate'],
                                     self._publish_diagnostics, self.steady)
        self.get_logger().info(f'{mech.name}: {self.ctl.name} on {mech.dampers}; state from '
                               f'{self.sub_state.topic_name} ({self.values["state_qos"]}), '
                               f'commands on {self.pub_cmd.topic_name}')

    def final_report(self):
        """Send the fail-safe command and the diagnostics of the whole run as the node stops."""
        if self.active:
            self._publish_fallback()
        if self.configured:
            self._publish_diagnostics()
            # the whole run's counts also in the log: a reader starved of the diagnostics
            # (a recorder under load) can still count what the node did
            self.get_logger().info('stopped: ' + counts_text(self.counts))
            flush(self.pub_cmd, self.pub_diag)

    def fail_safe(self):
        """Publish the fail-safe command (deactivation, shutdown), with diagnostics."""
        if self.configured:
            self._publish_fallback()
            self._publish_diagnostics()
            flush(self.pub_cmd, timeout=0.2)

    def on_activate(self, state):
        """Start a new run: the controller reset, the control window from the next state."""
        if self.configured:
            self.ctl.reset()
            self.t0_ns = None
            self.period.reset()
            self.gate.reset()
        return super().on_activate(state)

    def _build(self, values):
        """Build the controller that ``values`` describe (validates; changes nothing)."""
        if getattr(self, 'mech', None) is None:          # before configure: values only
            return None
        if getattr(self, 'ctl', None) is not None:       # a change at run time
            changed = [k for k in values if values[k] != self.values.get(k)]
            reason = inapplicable(changed, values)
            if reason:
                raise PolodeError(reason)
        return build_controller(self.mech, controller_spec(self.mech, values),
                                'controller parameters')

    def _apply(self, ctl):
        """Swap in a validated controller, keeping the warm start (post-set callback)."""
        if ctl is None or self.ctl is None:
            return
        ctl.carry_over(self.ctl)
        self.ctl = ctl
        for bound in self._bound_inputs():
            bound.binding.timeout_s = self.values['state_timeout']
        self.gate.state_timeout = self.values['state_timeout']
        self.diag_timer = rate_timer(self, self.diag_timer, self.values['diagnostics_rate'],
                                     self._publish_diagnostics, self.steady)

    # ------------------------------------------------------------------ input
    def _release_source(self, request, response):
        """Service ``~/release_source``: forget the bound plant; the next valid state binds."""
        was = self.state_in.source_name()
        for bound in self._bound_inputs():
            bound.release()
        self.gate.release()
        self.counts['source_releases'] += 1
        response.success = True
        response.message = f'released {was}; the next valid state binds'
        self.get_logger().info(response.message)
        return response

    def _bound_inputs(self):
        return [self.state_in] + [e['bound'] for e in self.inputs]

    def _on_input(self, entry, env):
        """Take a known input (force or frame acceleration): its magnitude along its direction."""
        msg = env.message()
        vec = contract.input_vector(entry['key'], msg)
        value = vec.x * float(entry['dir'][0]) + vec.y * float(entry['dir'][1])
        if not np.isfinite(value):
            return
        entry['bound'].binding.accept(env.source, time.monotonic())
        self.force[entry['index']] = value
        entry['ns'] = contract.stamp_to_ns(msg.header.stamp)
        pending, self.pending = self.pending, None
        if pending is not None:
            self._route(*pending)

    def _on_damping(self, msg):
        """Take a measured (applied or driver-expected) damping for the next linearization."""
        if self.ctl.actuator is not None:
            self.ctl.actuator.measure(np.asarray(msg.data, float))
            self.counts['damping_measured'] += 1

    def _on_state(self, env):
        # the states a newer one overtook in the reader's queue (received, not missing) lie
        # before this one: they go with it, also when it waits for its inputs and an older
        # state is handled first
        self._route(env.message(), env.source, env.info.get('superseded', 0))

    def _take_carried(self, msg, ns):
        """Take the inputs a state carries (plant ``inputs_on`` state): no wait for them."""
        if not msg.effort:
            return
        carried = contract.state_inputs(msg.name, msg.effort, self.input_keys)
        for entry in self.inputs:
            if entry['key'] in carried:
                self.force[entry['index']] = carried[entry['key']]
                entry['ns'] = ns

    def _route(self, msg, source, skipped=0):
        ns = contract.stamp_to_ns(msg.header.stamp)
        if self.inputs:
            self._take_carried(msg, ns)
        # The inputs of the same stamp are the paper's known y at this instant; topics may
        # arrive in either order, so a state waits for its inputs while publishers of them
        # exist (a newer state releases it with the latest inputs).  States are handled in
        # stamp order: an older one still waiting goes first.
        older = self.pending
        if self.values['input_wait'] == 'stamp' and any(
                e['ns'] != ns and e['bound'].sub.get_publisher_count() > 0
                for e in self.inputs):
            self.pending = (msg, source, skipped)
            if older is not None:
                self._handle(*older)
            return
        if older is not None and contract.stamp_to_ns(older[0].header.stamp) <= ns:
            self.pending = None
            self._handle(*older)
        self._handle(msg, source, skipped)

    def _handle(self, msg, source=None, skipped=0):
        self.period.skipped += skipped
        if not self.active:
            self.counts['states_inactive'] += 1
            return
        t_in = time.monotonic_ns()
        ns = contract.stamp_to_ns(msg.header.stamp)
        if not len(msg.position) and not len(msg.velocity):
            self._unavailable(source)
            return
        self.counts['states_received'] += 1
        now_ns = self.get_clock().now().nanoseconds
        adm = self.gate.admit(ns, now_ns, msg.name, msg.position, msg.velocity)
        if adm.verdict == 'ok':
            self.unavailable = False
        if adm.restarted:
            # states resume after a silence (the source restarted, or was paused): a new run
            self.counts['source_restarts'] += 1
            self.get_logger().info('states resumed after a silence: a new run, controller '
                                   'reset')
            self.t0_ns = None
            self.period.reset()
            self.ctl.reset()
        if adm.verdict != 'ok':
            self.counts[adm.verdict] += 1
            why = REJECTED.get(adm.verdict, adm.verdict[9:])
            if adm.verdict == 'rejected_stale':
                why = why.format(age=(now_ns - ns) / 1e9)
            warn_every(self, 'rejected', f'state rejected: {why}')
            return
        x, q, qdot = adm.x, adm.q, adm.qdot
        now = time.monotonic()
        self.state_in.binding.accept(source, now)
        self.state_rate.add(now)
        if not self.ready:
            self.ready = (self.pub_cmd.get_subscription_count()
                          >= self.values['start_subscribers'])
            if not self.ready:
                self.counts['states_unanswered'] += 1
                return
        if any(e['ns'] is None for e in self.inputs):
            self.counts['no_force_yet'] += 1
        self.period.add(self.gate.last_ns, ns, self.values['state_timeout'])
        if self.t0_ns is None:
            self.t0_ns = ns           # plant time 0 of the run: the control window counts from it
        self.gate.acted(ns)
        cmd = self.ctl.step((ns - self.t0_ns) / 1e9, x, self.force)
        if cmd.fallback:    # the law's "no authority" apart: a decision, not a fault
            self.counts['no_authority' if cmd.fallback == NO_AUTHORITY else 'fallbacks'] += 1
        self.last_cmd, self.last_state = cmd, (q, qdot)
        if cmd.active and not cmd.fallback:
            self.times.solve_us.append(cmd.solve_time * 1e6)
        self._publish_command(cmd.u, ns)
        self._time_step(t_in)
        every = self.values['roll_centre_every']
        if not every or self.counts['commands_sent'] % every:
            return
        x_g, v_g, _, omega = diag.body_motion(self.mech, q, qdot)
        point, valid = diag.dynamic_instant_centre(x_g, v_g, omega)
        if valid:
            rc = self.rc_msg
            rc.header.stamp = msg.header.stamp
            rc.point.x, rc.point.y = float(point[0]), float(point[1])
            self.pub_rc.publish(rc)
            self.counts['roll_centres_sent'] += 1

    def _unavailable(self, source):
        """
        Answer a source's "no state" with the fail-safe command, now.

        The fail-safe label answers no particular state: in lockstep it steps the one the
        plant waits on (the one the source had no estimate for).  Sent for each, so a
        realtime plant holds it and a lockstep one goes on; the next state starts a run.
        """
        self.counts['states_unavailable'] += 1
        self.state_in.binding.accept(source, time.monotonic())
        if not self.gate.stale:
            warn_every(self, 'unavailable', 'the state source has no state: publishing the '
                       'fallback damping')
        self.gate.mark_stale()
        self.unavailable = True
        self._publish_fallback()

    def _time_step(self, t_in):
        """Time from the state's arrival to its command; count it late past the deadline."""
        us = (time.monotonic_ns() - t_in) / 1e3
        period_ns, deadline = self.period.period_ns, self.values['step_deadline']
        if self.times.step(us, period_ns, deadline):
            self.counts['late_steps'] += 1
            warn_every(self, 'late', f'late command: {us / 1e3:.2f} ms from state to command '
                       f'(deadline {deadline * period_ns / 1e6:.2f} ms)')

    def _publish_command(self, u, ns=None, fallback=False):
        self.cmd_msg.layout.dim[0].label = contract.command_label(ns, fallback)
        self.cmd_view[:] = u
        self.pub_cmd.publish(self.cmd_msg)
        self.counts['commands_sent'] += 1

    def _watch(self):
        # on the node clock: ROS time in realtime, /clock in lockstep, where simulated time
        # stands still while the loop waits for an answer -- a busy machine's stall is no
        # stale state there (a wall-clock watchdog gave the fallback to a loaded lockstep run)
        if not self.active or self.gate.last_ns is None or self.gate.stale:
            return
        now_ns = self.get_clock().now().nanoseconds
        if now_ns - self.gate.last_ns > self.values['state_timeout'] * 1e9:
            self.gate.mark_stale()
            self.counts['stale_timeouts'] += 1
            warn_every(self, 'stale', 'state is stale: publishing the fallback damping')
            self._publish_fallback()
            self._publish_diagnostics()

    def _publish_fallback(self):
        """Publish the fail-safe command (the fallback damping, labelled as such)."""
        self._publish_command(np.clip(self.ctl.fallback, self.ctl.u_min, self.ctl.u_max),
                              fallback=True)

    # ------------------------------------------------------------------ diagnostics
    def counts_now(self):
        """Return the counters, with those the bound inputs keep (what they dropped unseen)."""
        self.counts['states_other_publisher'] = self.state_in.binding.dropped
        self.counts['state_source_held'] = self.state_in.binding.held
        self.counts['states_oversize'] = sum(b.oversize for b in self._bound_inputs())
        self.counts['states_superseded'] = self.state_in.superseded
        self.counts['deadline_misses'] = getattr(self.ctl, 'deadline_misses', 0)
        return dict(self.counts)

    def _publish_diagnostics(self):
        st = DiagnosticStatus(name='polode controller: loop', hardware_id=self.mech.name)
        now = time.monotonic()
        self.counts_now()
        since = {k: v - self.reported_counts.get(k, 0) for k, v in self.counts.items()}
        self.reported_counts = dict(self.counts)
        values = dict(self.counts)
        publishers = self.sub_state.get_publisher_count()
        values['state_publishers'] = publishers
        values['state_source'] = self.state_in.source_name()
        values['source_identified'] = self.state_in.identified
        values['state_rate_hz'] = f'{self.state_rate.rate(now):.2f}'
        level, message = controller_status(since, publishers, self.last_cmd, self.gate.stale,
                                           self.unavailable)
        if self.last_state is not None:
            values.update(motion_values(self.mech, *self.last_state,
                                        getattr(self.ctl, 'last_a', None)))
        if self.last_cmd is not None:
            values.update(command_values(self.mech, self.last_cmd))
        values.update(self.times.values())
        if self.period.period_ns:
            values['state_period_s'] = f'{self.period.period_ns / 1e9:.6f}'
        st.level, st.message = getattr(DiagnosticStatus, level), message
        publish_status(self, self.pub_diag, st, values)


def main(args=None, stop=None):
    """Run the controller node (``ros2 run polode_ros controller``; ``stop``: see run_node)."""
    return run_node('controller', DampingController, args, stop)


if __name__ == '__main__':
    sys.exit(main())
