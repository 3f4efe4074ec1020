# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
mr_damper_driver: coil currents that realize the controller's damping commands.

Subscribes ``polode/damping_command`` (std_msgs/Float64MultiArray, N s/m, damper order: the
controller's command as it is) and the damper elongation rates: from ``polode/state``
(sensor_msgs/JointState, through the model's kinematics; ``rate_source`` state, the
default) or from ``polode/damper_rates`` (std_msgs/Float64MultiArray, m/s, what a real
suspension's stroke sensors feed).  On each command it publishes ``polode/coil_current``
(std_msgs/Float64MultiArray, A in [0, i_max], the forward-command convention, with the
command's label: the stamp of the state it answers) and ``polode/expected_damping`` (N s/m),
plus ``/diagnostics``.  The rates are those of the state the command answers (by stamp; a
command that comes before its state waits for it, and one the next state does not match is
counted ``commands_ahead`` and driven with the newest rates), else the newest.  An invalid
command
(not finite, negative, the wrong length) gets the fail-safe current for that period; no
command for ``command_timeout`` of the node clock (simulated time in lockstep) gets it every
``command_timeout`` (labelled
``damper;fallback``), as does deactivation.  A lifecycle node
(:mod:`polode_ros.nodes.lifecycle`); the logic is
:class:`polode_ros.control.mr_driver.MRDriver`; parameters: ``params/settings.py``
(``DRIVER``).
"""

import sys
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
import numpy as np
from polode_ros import precompile
from polode_ros.control.actuated import damper_rates
from polode_ros.control.mr_driver import MRDriver
from polode_ros.inputs.binding import SourceBinding
from polode_ros.inputs.rate_match import RateMatch
from polode_ros.inputs.state_gate import StateGate
from polode_ros.models import load_model
from polode_ros.nodes import contract
from polode_ros.nodes.bound_input import BoundInput
from polode_ros.nodes.lifecycle import Managed
from polode_ros.nodes.ros_params import (declare, flush, guard, publish_status, rate_timer,
                                         report_params_files, run_node, warn_every)
from polode_ros.params.settings import check_actuator, check_dampers, DRIVER
from rclpy.clock import Clock, ClockType
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

KEPT_STATES = 64           # recent states' rates, by stamp, for the commands answering them


class MRDamperDriver(Managed):
    """The MR damper driver node."""

    def __init__(self, argv=None):
        super().__init__('mr_damper_driver')
        self.values = declare(self, DRIVER)
        self.argv = argv
        self.driver = None
        guard(self, DRIVER, self.values, self._prepare, self._apply)
        self.start()

    # ------------------------------------------------------------------ lifecycle
    def configure_node(self):
        """Load the model, build the driver, create the topics (the configure transition)."""
        v = self.values
        report_params_files(self, DRIVER, v['strict_params'], self.argv)
        self.mech = mech = load_model(v['model'])
        check_actuator(mech, 'mr')
        check_dampers(mech, v['damper_names'])
        self.driver = self._prepare(v)
        self.gate = StateGate(mech, 1e9, contract.INPUT_KEYS)
        n = len(mech.dampers)
        # load the compiled code now, not in the loop's first period (a lockstep plant and
        # controller would wait for it)
        if not precompile.cached():
            self.get_logger().info('compiling the numerical kernels (once, about a minute; '
                                   'later starts load them from the cache)')
        MRDriver(mech).step(np.full(n, 1.0e4), np.full(n, 0.1), v['control_period'])
        damper_rates(mech, mech.q0, np.zeros(mech.n))
        mode = 'realtime' if v['state_qos'] == 'sensor_data' else 'lockstep'
        self.pub_current = self.create_publisher(
            Float64MultiArray, contract.topic('coil_current')['name'],
            contract.qos_profile('coil_current', mode))
        self.pub_expected = self.create_publisher(
            Float64MultiArray, contract.topic('expected_damping')['name'],
            contract.qos_profile('expected_damping', mode))
        self.pub_diag = self.create_publisher(DiagnosticArray,
                                              contract.topic('diagnostics')['name'],
                                              contract.qos_profile('diagnostics'))
        self.current_msg = Float64MultiArray()
        self.current_msg.layout.dim = [MultiArrayDimension(label='damper', size=n, stride=n)]
        self.expected_msg = Float64MultiArray()
        self.expected_msg.layout.dim = [MultiArrayDimension(label='damper', size=n, stride=n)]
        # bound inputs, as the plant's and the controller's: commands from one controller,
        # rates from one source; another publisher's message is dropped unread, and so is
        # one larger than the contract's (its label too: no label of any size is copied on)
        timeout = v['command_timeout']
        self.cmd_in = BoundInput(self, Float64MultiArray,
                                 contract.topic('damping_command')['name'],
                                 contract.qos_profile('damping_command', mode),
                                 self._on_command_env, SourceBinding(timeout),
                                 contract.max_message_bytes('damping_command', n))
        if v['rate_source'] == 'state':
            self.rates_in = BoundInput(self, JointState, contract.topic('state')['name'],
                                       contract.qos_profile('state', mode, True),
                                       self._on_state_env, SourceBinding(timeout),
                                       contract.max_message_bytes('state', mech.n))
        else:
            self.rates_in = BoundInput(self, Float64MultiArray,
                                       contract.topic('damper_rates')['name'],
                                       contract.qos_profile('damper_rates', mode, True),
                                       self._on_rates_env, SourceBinding(timeout),
                                       contract.max_message_bytes('damper_rates', n))
        self.match = RateMatch(n, KEPT_STATES, wait=v['rate_source'] == 'state')
        self.t_command = None
        self.t_fail_safe = None
        self.last = None
        self.others_reported = 0
        self.counts = {'commands': 0, 'currents_sent': 0, 'stale_timeouts': 0,
                       'rates_rejected': 0, 'rates_received': 0}
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(0.01, self._watch, clock=self.steady)
        self.diag_timer = rate_timer(self, None, v['diagnostics_rate'],
                                     self._publish_diagnostics, self.steady)
        self.get_logger().info(
            f'{mech.name}: coil currents for {mech.dampers} (0-{float(mech.u_max[0]):g} A) on '
            f"{self.pub_current.topic_name}, rates from {v['rate_source']}, fail-safe "
            f"{v['fail_safe']}")

    def _prepare(self, values):
        """Build the MRDriver of ``values`` (validates; the running one is untouched)."""
        if getattr(self, 'mech', None) is None:
            return None                   # before configure: the values only
        driver = MRDriver(self.mech, values['fail_safe'], float(values['fail_safe_current']),
                          bool(values['compensate_lag']))
        if self.driver is not None:       # a change at run time: keep the observer
            driver.states = [s.copy() for s in self.driver.states]
            driver.counts = self.driver.counts
        return driver

    def _apply(self, driver):
        """Swap in the driver of a change at run time, its timeouts and diagnostics rate."""
        if driver is not None:
            self.driver = driver
            # the bound sources are released after command_timeout of silence too (a change
            # reached only the stale watch before)
            for bound in (self.cmd_in, getattr(self, 'rates_in', None)):
                if bound is not None:
                    bound.binding.timeout_s = self.values['command_timeout']
            self.diag_timer = rate_timer(self, self.diag_timer,
                                         self.values['diagnostics_rate'],
                                         self._publish_diagnostics, self.steady)

    def fail_safe(self):
        """Publish the fail-safe current, labelled as the fallback (deactivation, staleness)."""
        if self.driver is None:
            return
        n = len(self.mech.dampers)
        out = self.driver.step(np.full(n, np.nan), np.zeros(n), self.values['control_period'])
        self._publish(out, contract.FALLBACK_LABEL)
        flush(self.pub_current, timeout=0.2)

    def final_report(self):
        """Send the fail-safe current (when active) and the last diagnostics as it stops."""
        if self.active:
            self.fail_safe()
        if self.configured:
            self._publish_diagnostics()
            flush(self.pub_diag)

    # ------------------------------------------------------------------ input
    def _on_state_env(self, env):
        msg = env.message()
        res = self.gate.parse(msg.name, msg.position, msg.velocity)
        if isinstance(res, str):
            self.counts['rates_rejected'] += 1
            return
        self.rates_in.binding.accept(env.source, time.monotonic())
        _, q, qdot = res
        self.counts['rates_received'] += 1
        ns = contract.stamp_to_ns(msg.header.stamp)
        pending = self.match.keep(ns, damper_rates(self.mech, q, qdot))
        if pending is not None:          # a command that came before its state
            self._on_command(pending[1], released=True)

    def _on_rates_env(self, env):
        msg = env.message()
        data = np.asarray(msg.data, float)
        if data.size != len(self.mech.dampers) or not np.all(np.isfinite(data)):
            self.counts['rates_rejected'] += 1
            return
        self.rates_in.binding.accept(env.source, time.monotonic())
        self.counts['rates_received'] += 1
        label = msg.layout.dim[0].label if msg.layout.dim else ''
        self.match.keep(contract.parse_command_label(label), data)

    def _on_command_env(self, env):
        msg = env.message()
        data = np.asarray(msg.data, float)
        if data.size == len(self.mech.dampers) and np.all(np.isfinite(data)):
            self.cmd_in.binding.accept(env.source, time.monotonic())    # a command binds
        self._on_command(msg)

    def _on_command(self, msg, released=False):
        if not self.active:
            return
        label = msg.layout.dim[0].label if msg.layout.dim else 'damper'
        stamp = contract.parse_command_label(label)
        # the label passed on is made here from what it says (its stamp, or the fallback),
        # not copied: nothing else a publisher wrote reaches the coil currents
        label = contract.command_label(stamp, label == contract.FALLBACK_LABEL)
        rates = self.match.offer(stamp, msg, released)
        if rates is None:       # the state it answers is still on its way: it waits
            return
        self.counts['commands'] += 1
        out = self.driver.step(np.asarray(msg.data, float), rates,
                               self.values['control_period'])
        self.t_command = self._now()
        self.t_fail_safe = None
        self._publish(out, label)           # the command's label (its stamp) carried on

    def _publish(self, out, label):
        self.last = out
        self.current_msg.layout.dim[0].label = label
        self.current_msg.data = [float(v) for v in out.current]
        self.pub_current.publish(self.current_msg)
        self.expected_msg.layout.dim[0].label = label
        self.expected_msg.data = [float(v) for v in out.expected_damping]
        self.pub_expected.publish(self.expected_msg)
        self.counts['currents_sent'] += 1

    def _now(self):
        """
        Return the node clock, s: ROS time in realtime, /clock in lockstep.

        Simulated time stands still while a lockstep loop waits for an answer, so a busy
        machine's stall is no missing command there (a wall-clock watchdog would give the
        fail-safe current to a loaded lockstep run and change its result).
        """
        return self.get_clock().now().nanoseconds / 1e9

    def _watch(self):
        """Publish the fail-safe every command_timeout (node clock) while no command comes."""
        if not self.active or self.t_command is None:
            return
        now = self._now()
        timeout = self.values['command_timeout']
        if now - self.t_command > timeout and (self.t_fail_safe is None
                                               or now - self.t_fail_safe > timeout):
            if self.t_fail_safe is None:
                self.counts['stale_timeouts'] += 1
                warn_every(self, 'stale', 'no damping command within command_timeout: fail-safe '
                           f"current ({self.values['fail_safe']})")
            self.t_fail_safe = now
            self.fail_safe()

    # ------------------------------------------------------------------ diagnostics
    def _publish_diagnostics(self):
        st = DiagnosticStatus(name='polode mr_damper_driver: loop', hardware_id=self.mech.name)
        values = dict(self.counts, **self.match.counts)
        # the driver's own counts of what it did: every period it answered with the fail-safe
        # (invalid commands, staleness, deactivation) and every one with a damper saturated
        values['fail_safe'] = self.driver.counts['fail_safe']
        values['saturated_periods'] = self.driver.counts['saturated']
        values['commands_other_publisher'] = self.cmd_in.binding.dropped
        values['rates_other_publisher'] = self.rates_in.binding.dropped
        values['inputs_oversize'] = self.cmd_in.oversize + self.rates_in.oversize
        values['command_source'] = self.cmd_in.source_name()
        values['source_identified'] = self.cmd_in.identified
        st.level, st.message = DiagnosticStatus.OK, 'driving' if self.active else 'inactive'
        others = values['commands_other_publisher'] + values['rates_other_publisher']
        if others > self.others_reported:
            st.level = DiagnosticStatus.WARN
            st.message = (f'{others - self.others_reported} messages of another publisher '
                          'dropped')
        self.others_reported = others
        if self.t_command is None:
            st.level, st.message = DiagnosticStatus.WARN, 'no damping command yet'
        elif self.t_fail_safe is not None:
            st.level, st.message = DiagnosticStatus.ERROR, 'command stale: fail-safe current'
        if self.last is not None:
            values['coil_current_A'] = ','.join(f'{v:.4f}' for v in self.last.current)
            values['expected_damping_Ns_m'] = ','.join(
                f'{v:.1f}' for v in self.last.expected_damping)
            values['applied_current_A'] = ','.join(
                f'{v:.4f}' for v in self.driver.applied_current())
            values['saturated'] = ','.join(d for d, s in zip(self.mech.dampers,
                                                             self.last.saturated) if s)
        publish_status(self, self.pub_diag, st, values)


def main(args=None, stop=None):
    """Run the mr_damper_driver node (``ros2 run polode_ros mr_damper_driver``)."""
    return run_node('mr_damper_driver', MRDamperDriver, args, stop)


if __name__ == '__main__':
    sys.exit(main())
