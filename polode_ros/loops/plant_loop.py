# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The plant_sim node's run without ROS: the plant in blocks, stamps, divergences, sensors.

What ``plant_sim`` does each period between taking a command and publishing the next
state, as a pure class (no rclpy; the node keeps the topics and the timers):

- the plant: one :class:`.simulate.Plant` for a finite lockstep run (identical to the
  offline run), otherwise blocks of ``REALTIME_BLOCK`` s chained, so that a long run keeps
  its memory bounded;
- the damping applied: the command, with ``hold`` over it until ``hold_until``; for MR
  dampers each one's T / l_dot from the element report
  (:func:`polode_ros.control.mr_driver.equivalent_damping`);
- the sensors (a ``sensors`` file): sampled at the plant's steps, delivered after their
  latencies;
- the mechanism leaving its range: counted, then ``on_divergence`` -- a new start from
  rest (``reset``) or the last valid configuration held (``hold``), from the next period
  on, so that stamps keep increasing;
- realtime stamps: the node clock's ROS time on the plant's period grid (the run's start
  on the clock plus plant time), so the intervals are whole periods and a missing state
  shows as a gap; where the plant has fallen behind the clock (or the clock jumped) by
  more than ``RESYNC`` s, the grid moves to the clock again (``clock_resyncs``).

:func:`plant_status` gives the diagnostics' level and message from the counts.
"""

import numpy as np
from polode_ros.control.mr_driver import equivalent_damping
from polode_ros.errors import ConstraintError, PolodeError
from polode_ros.mechanics.dynamics import report
from polode_ros.simulation.excitation import SineForce
from polode_ros.simulation.sensors import load_sensors, SensorSuite
from polode_ros.simulation.simulate import HeldPlant, Plant
from polode_ros.simulation.track import build_inputs, scenario_entry

REALTIME_BLOCK = 10.0      # s of plant history kept in realtime mode
RESYNC = 0.1               # s: realtime stamps follow the clock again beyond this lag


def excitation(mech, v, i_force):
    """
    Return the input law and the run's duration (s) that the parameters ``v`` give.

    A scenario of the track file (its inputs over the model's whole input vector, its own
    duration unless ``duration`` is shorter), or the paper's harmonic force on the model's
    point force (input ``i_force``).
    """
    if v['scenario']:
        entry, path = scenario_entry(v['scenario'], v['scenario_file'])
        law, length = build_inputs(mech, entry, path)
        return law, min(length, v['duration'])
    if i_force is None:
        raise PolodeError(f'model {mech.name} has no point force for the harmonic '
                          'excitation: give a scenario (-p scenario:=NAME)')
    return (SineForce(mech.n_inputs, i_force, v['excitation_amplitude'],
                      v['excitation_frequency']), v['duration'])


class PlantLoop:
    """
    The plant's run period by period (see the module).

    Parameters
    ----------
    mech : Mechanism
    values : dict
        The node's parameter values (``params.settings.PLANT``), kept by reference: a
        change at run time is seen at the next period.
    cfg : dict
        :func:`polode_ros.params.settings.plant_settings` of them (bounds, passive, hold);
        replace :attr:`cfg` when they change.
    counts : dict
        The node's counts, written in place (``divergences``, ``clock_resyncs``).
    i_force : int or None
        The input index of the model's point force (the harmonic excitation's).

    """

    def __init__(self, mech, values, cfg, counts, i_force):
        self.mech, self.values, self.cfg, self.counts = mech, values, cfg, counts
        self.lockstep = values['timing_mode'] == 'lockstep'
        self.mr = values['actuator'] == 'mr'
        self.damper_rows = [mech.elements.index(d) for d in mech.dampers]
        self.force_law, duration = excitation(mech, values, i_force)
        self.period_ns = int(round(values['control_period'] * 1e9))
        self.end_ns = (None if duration == float('inf') else
                       int(round(duration / values['step'])) * int(round(values['step'] * 1e9)))
        self.plant = self.new_plant(0)
        self.suite = (SensorSuite(mech, load_sensors(mech, values['sensors']),
                                  seed=values['sensor_seed']) if values['sensors'] else None)
        self.anchor_ns = None
        self.q_now = self.qdot_now = None
        self.divergence = None              # the last failure and the action taken
        self.first_divergence_s = None

    def warm(self):
        """Run the compiled kernels once, so the first period of the loop only loads them."""
        v = self.values
        Plant(self.mech, 2 * v['control_period'], v['step'], self.force_law,
              v['control_period']).advance(self.cfg['passive'])
        if self.mr:            # the element report, which an MR plant evaluates every period
            q, qdot = self.plant.full_state()
            report(self.mech, q, qdot, self.cfg['passive'], self.plant.x, self.plant.force)
            equivalent_damping(self.mech, self.plant.x, np.zeros(len(self.mech.dampers)))

    # ------------------------------------------------------------------ blocks
    def block(self, t0_ns):
        """Length of the plant block from ``t0_ns``: REALTIME_BLOCK or what is left, s."""
        if self.end_ns is None:
            return REALTIME_BLOCK
        return min((self.end_ns - t0_ns) / 1e9, REALTIME_BLOCK)

    def new_plant(self, t0_ns):
        """Start a plant block at ``t0_ns`` from the initial state at rest."""
        v = self.values
        whole = self.lockstep and self.end_ns is not None and t0_ns == 0
        length = self.end_ns / 1e9 if whole else self.block(t0_ns)
        return Plant(self.mech, length, v['step'], self.force_law, v['control_period'],
                     t0_ns=t0_ns)

    @property
    def finished(self):
        """Whether a finite run has reached its end."""
        return self.end_ns is not None and self.plant.t_ns >= self.end_ns

    def set_amplitude(self, amplitude):
        """Change the harmonic force's amplitude from the next step on (not a scenario's)."""
        if self.force_law.amplitude != float(amplitude):
            self.force_law.amplitude = float(amplitude)
            self.plant.force_changed()

    # ------------------------------------------------------------------ time
    def stamp_ns(self, now_ns):
        """Stamp of the current state (ns): simulated time, or realtime's (see the module)."""
        if self.lockstep:
            return self.plant.t_ns
        ns = None if self.anchor_ns is None else self.anchor_ns + self.plant.t_ns
        if ns is None or abs(now_ns - ns) > RESYNC * 1e9:
            if ns is not None:
                self.counts['clock_resyncs'] += 1
            self.anchor_ns = now_ns - self.plant.t_ns
            ns = now_ns
        return ns

    def full_state(self):
        """Return (q, q_dot) of the current state, kept for the MR dampers' report."""
        self.q_now, self.qdot_now = self.plant.full_state()
        return self.q_now, self.qdot_now

    # ------------------------------------------------------------------ a period
    def applied_damping(self, u):
        """Return the damping the plant applies for the command ``u`` (``hold`` over it)."""
        u = np.array(u, float)
        if self.plant.t < self.cfg['hold_until']:
            held = self.cfg['hold'] > 0
            u[held] = self.cfg['hold'][held]
        return u

    def damper_forces(self, u):
        """
        Return each damper's force (N) and applied damping (N s/m) at the current state.

        The applied damping is the command for an ideal damper (force None), T / l_dot for
        an MR one.
        """
        n = len(self.mech.dampers)
        if not self.mr:
            return None, u
        if self.q_now is None or isinstance(self.plant, HeldPlant):
            return np.zeros(n), np.zeros(n)
        x = self.plant.x
        rep = report(self.mech, self.q_now, self.qdot_now, u, x, self.plant.force)
        force = rep.tension[0, self.damper_rows]
        rates = rep.rates[0, self.damper_rows]
        return force, equivalent_damping(self.mech, x, rates, force)

    def advance(self, u):
        """
        Advance one period with the applied damping ``u``; return False where it diverged.

        The sensors are sampled at the period's steps, and a block at its end is continued
        (a finite run's last one is not).
        """
        k_last = self.plant.k
        if not self.plant.advance(u):
            return False
        if self.suite is not None and not isinstance(self.plant, HeldPlant):
            plant = self.plant
            for k in range(k_last + 1, plant.k + 1):
                self.suite.sample(plant.t0_ns + k * plant.step_ns, plant.xs[k], u,
                                  plant.forces[k])
        if self.plant.done and (self.end_ns is None or self.plant.t_ns < self.end_ns):
            self.plant = self.plant.continued(self.block(self.plant.t_ns))
        return True

    def readings(self):
        """Return the sensor readings due by the plant's time (none without sensors)."""
        return [] if self.suite is None else self.suite.deliver(self.plant.t_ns)

    def diverged(self, t_last, last_position):
        """
        Handle the mechanism leaving its range in the period that began at ``t_last`` (ns).

        Counts it and starts the next period as ``on_divergence`` says; ``last_position``
        is the configuration last published (held where the plant's own cannot be closed).
        Returns the failure and the action, as the diagnostics say them.
        """
        failure = self.plant.failure
        self.counts['divergences'] += 1
        if self.first_divergence_s is None:
            self.first_divergence_s = self.plant.t     # plant time of that period's start
        action = self.values['on_divergence']
        self.divergence = f'{failure}; {action}'
        t0 = t_last + self.period_ns        # the next period: stamps keep increasing
        if action == 'reset':
            self.plant = self.new_plant(t0)
        else:
            try:
                q, _ = self.plant.full_state()
            except ConstraintError:
                q = np.asarray(last_position, float)[:self.mech.n]
            self.plant = HeldPlant(self.mech, q, self.block(t0), self.values['step'],
                                   self.values['control_period'], t0)
        return failure, action

    @property
    def held(self):
        """Whether the plant holds a configuration after a divergence (``hold``)."""
        return isinstance(self.plant, HeldPlant)


def plant_status(since, publishers, source_lost, diverged, divergence):
    """
    Return the plant's diagnostics level ('OK', 'WARN' or 'ERROR') and message.

    Parameters
    ----------
    since : dict
        The counts' rise since the last report.
    publishers : int
        The command publishers seen now.
    source_lost : bool
        The bound command source fell silent for ``command_timeout`` (passive damping).
    diverged : bool
        A divergence since the last report, or a configuration held after one.
    divergence : str
        Its failure and action.

    """
    warnings = []
    if publishers > 1 or since['commands_other_publisher']:
        warnings.append(f'{max(publishers, 2)} command publishers: '
                        f"{since['commands_other_publisher']} commands of another dropped")
    if since['timeouts']:
        warnings.append('command timeouts')
    bad = since['commands_rejected'] + since['commands_foreign'] + since['commands_oversize']
    if bad:
        warnings.append(f'{bad} commands refused')
    level, message = 'OK', 'running'
    if warnings:
        level, message = 'WARN', '; '.join(warnings)
    if source_lost:
        level, message = 'ERROR', ('command source lost (silent for command_timeout): '
                                   'passive damping')
    if diverged:
        level, message = 'ERROR', divergence
    return level, message
