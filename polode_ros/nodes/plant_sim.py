# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
plant_sim: the half-car (any mechanism) simulated, commanded through standard topics.

Publishes ``polode/state`` (sensor_msgs/JointState), ``polode/external_force``
(geometry_msgs/WrenchStamped), ``polode/applied_damping`` (std_msgs/Float64MultiArray, N s/m
per damper; with MR dampers also ``polode/damper_force``, N), ``/clock`` (lockstep) and
``/diagnostics``; subscribes ``polode/damping_command`` (std_msgs/Float64MultiArray, N s/m in
``damper_names`` order), or with ``actuator`` mr (a model with MR dampers)
``polode/coil_current`` (A, from ``mr_damper_driver``): then the applied damping is each
damper's T / l_dot.
Topic names are relative to the node's namespace (``/polode/...`` in the root one).
Topics, layouts, QoS and time base: ``msg_defs/contract.yaml``; parameters:
``params/settings.py``.

With no arguments it runs the DASS in realtime at 200 Hz under the paper's lateral force at
the model's own damped roll frequency, until shutdown.  Timing modes: ``realtime`` advances
on a steady-clock timer, stamps each state with the node clock (ROS time) and applies the
newest command (the previous one over a period whose answer has not come:
``commands_late``); ``lockstep`` advances one control period as soon as the command
answering the last state has arrived -- however long that takes, so a busy machine
cannot change the run (it says every 5 s that it waits; ``lockstep_timeout`` > 0 bounds the
wait, then the passive damping steps it) -- stamps with simulated time and publishes it on
/clock.  When the
mechanism leaves its range the plant reports ERROR, applies the passive damping and, as
``on_divergence`` says, starts again from rest (``reset``) or holds its last valid
configuration (``hold``); it never exits on its own but at the end of a finite duration.
Commands outside the bounds are clamped and counted; malformed,
foreign (stamped with a state never published, or unstamped while a stamped controller is
active), duplicate and stale ones are refused and counted; in realtime no command for
``command_timeout`` means the passive damping.  docs/faults.md, "Faults and bad input", lists
every case and its diagnostics key.
"""

import math
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
import numpy as np
from polode_ros import precompile
from polode_ros.errors import ConstraintError, PolodeError
from polode_ros.inputs.binding import SourceBinding
from polode_ros.inputs.command_gate import CommandGate
from polode_ros.inputs.latency import LatencyHistogram
from polode_ros.inputs.rate import WindowedRate
from polode_ros.inputs.state_gate import joint_state_entries, write_joint_state
from polode_ros.loops.plant_loop import plant_status, PlantLoop
from polode_ros.models import load_model
from polode_ros.nodes import contract
from polode_ros.nodes import sensor_messages
from polode_ros.nodes.bound_input import BoundInput
from polode_ros.nodes.ros_params import (counts_text, declare, flush, guard, NamesUndeclared,
                                         publish_status, rate_timer, report_params_files,
                                         run_node, warn_every)
from polode_ros.params.settings import check_actuator, PLANT, plant_settings
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, MultiArrayDimension
from std_srvs.srv import Trigger


WAIT_SAY_S = 5.0           # lockstep: how often a long wait for an answer is said (wall s)
DRAIN = 0.25               # s after the run's end: commands still in flight are counted
SENT_KEPT = 512            # stamps whose publication time is kept (states and readings)


class PlantSim(NamesUndeclared, Node):
    """The plant simulator node."""

    def __init__(self, argv=None):
        super().__init__('plant_sim')
        self.values = declare(self, PLANT)
        self.params_report = report_params_files(self, PLANT, self.values['strict_params'],
                                                 argv)
        v = self.values
        self.lockstep = v['timing_mode'] == 'lockstep'
        mode = v['timing_mode']
        # the measured topics' profile: the contract's of realtime (best effort) or lockstep
        # (reliable), as state_qos says
        measured = 'realtime' if v['state_qos'] == 'sensor_data' else 'lockstep'
        if not self.lockstep and self.get_parameter('use_sim_time').value:
            raise PolodeError('use_sim_time: a realtime plant stamps with the wall clock; '
                              'simulated time (/clock) needs timing_mode lockstep')
        self.mech = mech = load_model(v['model'])
        check_actuator(mech, v['actuator'])
        self.mr = v['actuator'] == 'mr'
        self.cmd_key = 'coil_current' if self.mr else 'damping_command'
        self.input_keys = contract.model_inputs(mech)
        self.counts = {'states_published': 0, 'commands_received': 0, 'commands_lost': 0,
                       'commands_applied': 0,
                       'commands_rejected': 0, 'commands_clamped': 0, 'commands_stale': 0,
                       'commands_duplicate': 0, 'commands_foreign': 0, 'commands_late': 0,
                       'commands_after_end': 0, 'applied_published': 0, 'timeouts': 0,
                       'missed_periods': 0, 'command_publishers_max': 0, 'divergences': 0,
                       'clock_resyncs': 0, 'commands_fallback': 0, 'source_releases': 0,
                       'answered_in_period': 0, 'sensor_readings': 0}
        # the run itself: the plant in blocks, stamps, divergences, sensors (loops/)
        self.loop = PlantLoop(mech, v, plant_settings(mech, v), self.counts,
                              dict(self.input_keys).get('external_force'))
        if not precompile.cached():
            self.get_logger().info('compiling the numerical kernels (once, about a minute; '
                                   'later starts load them from the cache)')
        self.loop.warm()        # the compiled kernels now, not inside the loop's first period
        guard(self, PLANT, self.values, self._validate, self._apply)
        frame = contract.load_contract()['frame_id']
        self.names = list(self.mech.coordinates) + list(self.mech.state_labels)
        _, pos0, vel0 = joint_state_entries(mech, mech.q0, np.zeros(mech.n),
                                            np.concatenate([mech.q0[mech.ind],
                                                            np.zeros(mech.ni), mech.z0]))
        # inputs_on state: each known input one more entry, its magnitude as the effort
        # (contract.state_inputs), after the state's own entries
        on_state = v['inputs_on'] != 'topics'
        self.carried = ([(len(self.names) + k, index)
                         for k, (_, index) in enumerate(self.input_keys)] if on_state else [])
        extra = [key for key, _ in self.input_keys] if on_state else []
        zeros = [0.0] * len(extra)
        self.state_msg = JointState(name=self.names + extra, position=pos0 + zeros,
                                    velocity=vel0 + zeros,
                                    effort=[0.0] * (len(pos0) + len(extra)) if extra else [])
        self.state_msg.header.frame_id = frame
        # numpy views of the message's own arrays: each state is written in place
        self.pos_view = np.frombuffer(self.state_msg.position, float)
        self.vel_view = np.frombuffer(self.state_msg.velocity, float)
        self.effort_view = np.frombuffer(self.state_msg.effort, float)
        nw = len(mech.roads)
        self.road_msg = Float64MultiArray()
        self.road_msg.layout.dim = [
            MultiArrayDimension(label='height,rate', size=2, stride=2 * nw),
            MultiArrayDimension(label=','.join(mech.roads), size=nw, stride=nw)]
        self.pub_state = self.create_publisher(JointState, contract.topic('state')['name'],
                                               contract.qos_profile('state', measured))
        # the inputs the model has, each on its contract topic: (publisher, index, message,
        # the message's vector)
        self.input_pubs = []
        for key, index in (self.input_keys if v['inputs_on'] != 'state' else ()):
            mtype = contract.message_class(contract.topic(key)['type'])
            msg = mtype()
            msg.header.frame_id = frame
            self.input_pubs.append((self.create_publisher(
                mtype, contract.topic(key)['name'], contract.qos_profile(key, measured)), index,
                msg,
                contract.input_vector(key, msg)))
        self.pub_road = None
        if nw:
            self.pub_road = self.create_publisher(
                Float64MultiArray, contract.topic('road')['name'],
                contract.qos_profile('road', mode))
        self.pub_applied = self.create_publisher(
            Float64MultiArray, contract.topic('applied_damping')['name'],
            contract.qos_profile('applied_damping', mode))
        nd = len(self.mech.dampers)
        self.applied_msg = Float64MultiArray(data=[0.0] * nd)
        self.applied_msg.layout.dim = [MultiArrayDimension(label='damper', size=nd, stride=nd)]
        self.applied_view = np.frombuffer(self.applied_msg.data, float)
        # MR dampers: their force and T / l_dot from the element report (only there: the
        # ideal damper's applied damping is its command)
        self.pub_force = (self.create_publisher(
            Float64MultiArray, contract.topic('damper_force')['name'],
            contract.qos_profile('damper_force', mode)) if self.mr else None)
        self.force_msg = Float64MultiArray(data=[0.0] * nd)
        self.force_msg.layout.dim = [MultiArrayDimension(label='damper', size=nd, stride=nd)]
        self.force_view = np.frombuffer(self.force_msg.data, float)
        self._sensors(v, measured)
        self.pub_diag = self.create_publisher(DiagnosticArray,
                                              contract.topic('diagnostics')['name'],
                                              contract.qos_profile('diagnostics', mode))
        self.pub_clock = (self.create_publisher(ClockMsg, contract.topic('clock')['name'],
                                                contract.qos_profile('clock', mode))
                          if self.lockstep else None)
        cmd_qos = contract.command_qos(v['command_qos'], mode)
        self.cmd_in = BoundInput(self, Float64MultiArray,
                                 contract.topic(self.cmd_key)['name'],
                                 contract.qos_profile(self.cmd_key, mode, True, cmd_qos),
                                 self._on_command, SourceBinding(v['command_timeout']),
                                 contract.max_message_bytes(self.cmd_key,
                                                            len(self.mech.dampers)))
        self.sub_cmd = self.cmd_in.sub
        self.create_service(Trigger, '~/release_source', self._release_source)
        self.state_rate = WindowedRate()
        self.latency = LatencyHistogram()       # the whole run's, in fixed memory
        self.last_seq = None
        self.sent_wall = {}
        cfg = self.loop.cfg
        self.gate = CommandGate(cfg['u_min'], cfg['u_max'], cfg['passive'],
                                self._wait_bound(), self.lockstep, self.counts)
        self.said_wait = 0          # lockstep: the 5 s of waiting last said
        self.started = False
        self.reported = False
        self.exit_code = None      # set when the run is over: the spin loop exits with it
        self.reported_counts = {}
        self.said_waiting = False
        self.t_finished = None
        self.t_start_wall = time.monotonic()
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)
        if self.lockstep:
            self.create_timer(0.002, self._poll_lockstep, clock=self.steady)
        else:
            self.create_timer(v['control_period'], self._tick_realtime, clock=self.steady)
        self.diag_timer = rate_timer(self, None, v['diagnostics_rate'],
                                     self._publish_diagnostics, self.steady)
        end_ns = self.loop.end_ns
        runs = 'until shutdown' if end_ns is None else f'for {end_ns / 1e9:g} s'
        if v['scenario']:
            drive = f"scenario {v['scenario']!r} of {v['scenario_file']}"
        else:
            drive = (f'F = {self.loop.force_law.amplitude:g} N at '
                     f"{v['excitation_frequency']:.4f} Hz")
        self.get_logger().info(
            f"{mech.name}, {v['timing_mode']}, period {v['control_period']} s, {drive}, "
            f'{runs}; state on {self.pub_state.topic_name}, commands on '
            f'{self.sub_cmd.topic_name}')

    def _sensors(self, v, measured):
        """Create a publisher per sensor topic of the loop's sensors (none without a file)."""
        self.sensor_pubs, self.sensor_variances = {}, {}
        suite = self.loop.suite
        sensors = suite.sensors if suite is not None else ()
        self.sensor_by_name = {s.name: s for s in sensors}
        for sensor in sensors:
            key = sensor_messages.topic_key(sensor)
            if key not in self.sensor_pubs:
                entry = contract.topic(key)
                self.sensor_pubs[key] = self.create_publisher(
                    contract.message_class(entry['type']), entry['name'],
                    contract.qos_profile(key, measured))
            self.sensor_variances[sensor.name] = suite.variances(sensor.name)

    def _publish_sensors(self, ns):
        """Publish the readings due by now, stamped at their own sample times; their stamps."""
        offset = ns - self.loop.plant.t_ns           # plant time to the state's time base
        stamps = []
        for reading in self.loop.readings():
            sensor = self.sensor_by_name[reading.sensor]
            stamps.append(reading.stamp_ns + offset)
            self.sensor_pubs[sensor_messages.topic_key(sensor)].publish(
                sensor_messages.to_message(sensor, stamps[-1], reading.values,
                                           self.sensor_variances[sensor.name]))
            self.counts['sensor_readings'] += 1
        return stamps

    def _validate(self, new):
        """Check a parameter change (``ros_params.guard``); returns the plant settings."""
        if (new['excitation_amplitude'] != self.values['excitation_amplitude']
                and self.values['scenario']):
            raise PolodeError('excitation_amplitude drives the harmonic force; this plant '
                              f"runs the scenario {self.values['scenario']!r}")
        return plant_settings(self.mech, new)

    def final_report(self):
        """Publish the diagnostics once more as the node stops (the counts of the whole run)."""
        self._publish_diagnostics()
        flush(self.pub_diag)

    # ------------------------------------------------------------------ parameters
    def _apply(self, cfg):
        """Swap in a validated change (the post-set callback; see ``ros_params.guard``)."""
        self.loop.cfg = cfg
        self.cmd_in.binding.timeout_s = self.values['command_timeout']
        self.gate.configure(cfg['u_min'], cfg['u_max'], cfg['passive'], self._wait_bound())
        if not self.values['scenario']:       # from the next step on, not the next block
            self.loop.set_amplitude(self.values['excitation_amplitude'])
        self.diag_timer = rate_timer(self, self.diag_timer, self.values['diagnostics_rate'],
                                     self._publish_diagnostics, self.steady)

    # ------------------------------------------------------------------ publishing
    def _publish_current(self):
        ns = self.loop.stamp_ns(self.get_clock().now().nanoseconds)
        if self.pub_clock is not None:
            msg = ClockMsg()
            contract.ns_to_stamp(ns, msg.clock)
            self.pub_clock.publish(msg)
        # the readings first: an estimator estimating at the force's stamp (publish_on
        # external_force) then has every reading delivered by now when the force comes
        readings = self._publish_sensors(ns)
        self._publish_inputs(ns)
        q, qdot = self.loop.full_state()
        contract.ns_to_stamp(ns, self.state_msg.header.stamp)
        write_joint_state(self.mech, q, qdot, self.loop.plant.x, self.pos_view, self.vel_view)
        y = self.loop.plant.force
        for k, index in self.carried:
            self.effort_view[k] = y[index] if index < y.size else 0.0
        self.pub_state.publish(self.state_msg)
        self.counts['states_published'] += 1
        self.state_rate.add(time.monotonic())
        self.gate.published(ns, time.monotonic())
        # when each stamp went out: a command answering it (the state's, or a sensor
        # reading's through a state estimator, whose estimate carries the reading's stamp)
        # is timed from there (answered_in_period)
        wall = time.monotonic_ns()
        for stamp in (ns, *readings):
            self.sent_wall[stamp] = wall
        while len(self.sent_wall) > SENT_KEPT:      # the last few periods are enough
            self.sent_wall.pop(next(iter(self.sent_wall)))

    def _publish_inputs(self, ns):
        """Publish the inputs acting now (force, frame acceleration, road), stamped ``ns``."""
        mech = self.mech
        y = self.loop.plant.force    # a held plant's is shorter: no force, flat road
        for pub, index, msg, vec in self.input_pubs:
            value = float(y[index]) if index < y.size else 0.0
            contract.ns_to_stamp(ns, msg.header.stamp)
            vec.x = value * float(mech.force_dirs[index, 0])
            vec.y = value * float(mech.force_dirs[index, 1])
            pub.publish(msg)
        if self.pub_road is not None:
            nf = len(mech.forces)
            self.road_msg.layout.dim[0].label = contract.stamped_label('height,rate', ns)
            self.road_msg.data = ([float(v) for v in y[nf:]] if y.size == mech.n_inputs
                                  else [0.0] * (mech.n_inputs - nf))
            self.pub_road.publish(self.road_msg)

    def _advance(self, u):
        loop = self.loop
        u = loop.applied_damping(u)
        label = contract.command_label(self.gate.published_ns)
        force, applied = loop.damper_forces(u)
        every = self.values['applied_every']
        if every and self.counts['states_published'] % every == 0:
            self.applied_msg.layout.dim[0].label = label
            self.applied_view[:] = applied
            self.pub_applied.publish(self.applied_msg)
            if force is not None:
                self.force_msg.layout.dim[0].label = label
                self.force_view[:] = force
                self.pub_force.publish(self.force_msg)
            self.counts['applied_published'] += 1
        t_last = loop.plant.t_ns
        if not loop.advance(u):
            self._diverged(t_last)
        try:
            self._publish_current()
        except ConstraintError as err:      # the kernel closed the links, the state cannot
            loop.plant.failure = f'{err} (t = {loop.plant.t:.6g} s)'
            self._diverged(t_last)
            self._publish_current()
        if loop.finished:
            self._finish()

    def _diverged(self, t_last):
        """Say the mechanism left its range (ERROR), hold the passive damping, log the action."""
        failure, action = self.loop.diverged(t_last, self.state_msg.position)
        self.get_logger().error(f'{failure}: passive damping, then {action}')
        self.gate.hold(self.loop.cfg['passive'], time.monotonic())
        self._publish_diagnostics()

    def _finish(self):
        """End the run; the final report follows after DRAIN s, once commands in flight are in."""
        self.gate.finish()
        self.t_finished = time.monotonic()

    # ------------------------------------------------------------------ commands
    def _release_source(self, request, response):
        """Service ``~/release_source``: forget the bound controller; the next command binds."""
        was = self.cmd_in.source_name()
        self.cmd_in.release()
        self.gate.release()             # a source without stamps may bind again
        self.counts['source_releases'] += 1
        response.success = True
        response.message = f'released {was}; the next valid command binds'
        self.get_logger().info(response.message)
        return response

    def _on_command(self, env):
        """Hand a command to the gate; apply, step or count what it decides."""
        msg = env.message()
        label = msg.layout.dim[0].label if msg.layout.dim else ''
        fallback = label == contract.FALLBACK_LABEL
        stamp = None if fallback else contract.parse_command_label(label)
        bound = self.cmd_in.binding.bound
        now = time.monotonic()
        d = self.gate.offer(msg.data, stamp, fallback,
                            env.source is None or bound is None or env.source == bound, now)
        if d.verdict == 'commands_rejected':
            u = np.asarray(msg.data, float)
            warn_every(self, 'rejected', f'command rejected: {u.size} values (want '
                       f'{len(self.mech.dampers)}), finite: {bool(np.all(np.isfinite(u)))}')
        elif d.verdict == 'commands_foreign' and not fallback:
            warn_every(self, 'foreign', 'command ignored: it answers no state this plant '
                       'published (a second command publisher?)')
        if d.binds:
            self.cmd_in.binding.accept(env.source, now)
            sent = self.sent_wall.get(d.stamp) if d.stamp is not None else None
            if sent is not None:
                lat = time.monotonic_ns() - sent
                self.latency.add(lat)
                if lat <= self.loop.period_ns:
                    self.counts['answered_in_period'] += 1
        if d.verdict == 'step':
            self._step_lockstep(d.u)

    # ------------------------------------------------------------------ loops
    def _poll_lockstep(self):
        if self._exit_if_finished():
            return
        now = time.monotonic()
        if not self.started:
            if not self._ready(now):
                return
            self.started = True
            self.t_start_wall = now
            self._publish_current()
            return
        if self.gate.lockstep_timed_out(now):
            self._lockstep_timeout()
        elif self.gate.awaiting:
            waited = int((now - self.gate.t_wait) // WAIT_SAY_S)
            if waited > self.said_wait:
                self.said_wait = waited
                bound = self.values['lockstep_timeout']
                self.get_logger().info(
                    f'waiting {waited * WAIT_SAY_S:.0f} s for the answer to the state at t = '
                    f'{self.loop.plant.t:.3f} s (lockstep_timeout: '
                    f"{f'{bound:g} s' if bound else 'none'})")
        else:
            self.said_wait = 0

    def _wait_bound(self):
        """Return the gate's timeout: command_timeout, or in lockstep lockstep_timeout."""
        if not self.lockstep:
            return self.values['command_timeout']
        return self.values['lockstep_timeout'] or math.inf

    def _ready(self, now):
        """Whether the subscribers the run waits for are there (or the wait is over)."""
        need = self.values['start_subscribers']
        if need and not self.said_waiting:
            self.said_waiting = True
            self.get_logger().info(f'waiting for {need} subscriber(s) of '
                                   f'{self.pub_state.topic_name} (start_subscribers), at most '
                                   f"{self.values['start_timeout']:g} s")
        ready = (self.pub_state.get_subscription_count() >= need
                 and (need == 0 or self.sub_cmd.get_publisher_count() >= 1))
        if need >= 2:      # a recorder besides the controller: it hears every topic
            pubs = tuple(p for p, *_ in self.input_pubs) + (
                self.pub_road, self.pub_applied, self.pub_force, self.pub_diag, self.pub_clock)
            ready = ready and all(p.get_subscription_count() >= 1 for p in pubs
                                  if p is not None)
        if need and self.sensor_pubs:      # the sensors' reader (a state estimator) too
            ready = ready and all(p.get_subscription_count() >= 1
                                  for p in self.sensor_pubs.values())
        readers = self.values['start_reader_subscribers']
        if readers:     # a state estimator's inputs: it and a recorder each hear the first
            read = [p for p, *_ in self.input_pubs] + [self.pub_applied]
            ready = ready and all(p.get_subscription_count() >= readers
                                  for p in read + list(self.sensor_pubs.values()))
        if not ready and now - self.t_start_wall > self.values['start_timeout']:
            self.get_logger().warn('starting without all subscribers')
            return True
        return ready

    def _lockstep_timeout(self):
        warn_every(self, 'timeout', 'no command within lockstep_timeout: passive damping')
        self._step_lockstep(self.loop.cfg['passive'])

    def _step_lockstep(self, u):
        """Advance one period with ``u``; publishing the new state awaits its answer."""
        self.gate.stepped()
        self._advance(u)

    def _exit_if_finished(self):
        """Report, then end the node's spin once the run is over (exit 3: the plant failed)."""
        if not self.gate.finished or time.monotonic() - self.t_finished < DRAIN:
            return self.gate.finished
        if not self.reported:
            self.reported = True
            self._publish_diagnostics()
            # with the state (or reading) to command latency, as diagnostics has it
            latency = ({k: round(v, 3) for k, v in self.latency.summary().items()}
                       if self.latency.count else {})
            self.get_logger().info('run finished: ' + counts_text({**self.counts, **latency}))
        if self.values['exit_when_done'] and self.exit_code is None:
            # the report reaches every reliable reader (a recorder) before the node goes: a
            # fixed 50 ms sleep lost it in a fresh clone's fault run under load, a 0.5 s
            # flush a fresh clone's lockstep MR run (the wait ends once every reader acked)
            flush(self.pub_diag, timeout=2.0)
            # the spin loop ends the process with it (ros_params.spin): an exception raised
            # here would end up in the EventsExecutor's C++ handler, a FATAL and a traceback
            self.exit_code = 0
        return True

    def _tick_realtime(self):
        if self._exit_if_finished():
            return
        if not self.started:
            now = time.monotonic()
            if self._ready(now):
                self.started = True
                self.t_start_wall = self.t_tick = now
                self._publish_current()
            return
        now = time.monotonic()
        if now - self.t_tick > 1.5 * self.values['control_period']:
            self.counts['missed_periods'] += 1
        self.t_tick = now
        self._advance(self.gate.realtime_damping(now))

    def _publish_diagnostics(self):
        st = DiagnosticStatus(name='polode plant_sim: loop', hardware_id=self.mech.name)
        publishers = self.get_publishers_info_by_topic(self.sub_cmd.topic_name)
        self.counts['command_publishers_max'] = max(self.counts['command_publishers_max'],
                                                    len(publishers))
        self.counts['commands_lost'] = self.cmd_in.lost
        self.counts['commands_superseded'] = self.cmd_in.superseded
        self.counts['commands_other_publisher'] = self.cmd_in.binding.dropped
        self.counts['command_source_held'] = self.cmd_in.binding.held
        self.counts['commands_oversize'] = self.cmd_in.oversize
        # WARN for what happened since the last report (or holds now), ERROR for a failure
        since = {k: v - self.reported_counts.get(k, 0) for k, v in self.counts.items()}
        self.reported_counts = dict(self.counts)
        binding = self.cmd_in.binding
        binding.expire(time.monotonic())
        lost = (binding.bound is None and binding.binds and binding.release_reason == 'silent'
                and not self.gate.finished)
        level, message = plant_status(since, len(publishers), lost,
                                      bool(since['divergences']) or self.loop.held,
                                      self.loop.divergence)
        st.level, st.message = getattr(DiagnosticStatus, level), message
        values = dict(self.counts)
        values['command_publishers'] = ','.join(sorted(
            f'{p.node_namespace.rstrip("/")}/{p.node_name}' for p in publishers))
        values['sim_time_s'] = f'{self.loop.plant.t:.6f}'
        now = time.monotonic()
        if self.started:
            values['loop_rate_hz'] = f'{self.state_rate.rate(now):.2f}'
            values['loop_gap_ms_max'] = f'{self.state_rate.longest_gap(now) * 1e3:.1f}'
        values['command_source'] = self.cmd_in.source_name()
        values['source_identified'] = self.cmd_in.identified
        values['failure'] = self.loop.divergence or 'none'
        values['scenario'] = self.values['scenario'] or 'none'
        if self.loop.first_divergence_s is not None:
            values['first_divergence_s'] = f'{self.loop.first_divergence_s:.6f}'
        if self.latency.count:
            for key, value in self.latency.summary().items():
                values[key] = f'{value:.4f}' if key != 'latency_count' else value
        publish_status(self, self.pub_diag, st, values)


def main(args=None, stop=None):
    """Run the plant_sim node (``ros2 run polode_ros plant_sim``; ``stop``: see run_node)."""
    return run_node('plant_sim', PlantSim, args, stop)


if __name__ == '__main__':
    sys.exit(main())
