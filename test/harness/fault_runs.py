# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The fault harness: the closed loop under faults, as processes, recorded and checked.

A development tool, not installed: it lives in the test tree and drives the installed
nodes (``--prefix``).

Each run starts ``plant_sim`` (realtime timing) and ``controller`` as separate processes on
their own ROS_DOMAIN_ID with localhost discovery, records the contract topics into a rosbag2
file from a harness node, injects one fault and measures from the bag what happened:

- ``controller_restart``: the controller is killed (SIGKILL) mid-run and started again;
- ``plant_restart``: the plant runs, stops, and a new plant run starts;
- ``loss_10`` / ``loss_50``: a relay drops 10 % / 50 % of the state messages on their way
  to the controller (``loss_0``: the same relay, nothing dropped, for comparison);
- ``slow_step``: the controller runs in the harness with a delay injected into its solve
  (``slow_step_lockstep``: the same against a lockstep plant);
- ``second_publisher``: a second node publishes bad, unstamped and replayed commands;
- ``soak``: a long 1 kHz run, commands and memory watched.

Usage (from the repository)::

    python test/harness/fault_runs.py [RUN ...] [--out DIR] [--prefix INSTALL_PREFIX]
        [--soak-seconds S] [--json]
    python test/harness/fault_runs.py --flood-bench [--flood-duration S] [--prefix ...]

``--flood-bench`` runs the loop quiet and under a 5 kHz rogue flood side by side and
writes ``flood.md`` and ``flood.json``.

The exit code is 1 when a run's checks fail.
"""

import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time

import numpy as np
from polode_ros.errors import PolodeError
from polode_ros.models import load_model, resolve_config
from polode_ros.nodes import contract
from polode_ros.ros_tools import report
from polode_ros.ros_tools.closed_loop import (frozen_heap, node_command, process_sample,
                                              ros_environment)

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)             # its sibling, the rogue process's module
from rogue import ODD  # noqa: E402  (the rogue's damping value: where applied, it came from it)
PERIOD = 0.005              # control period of the fault runs, s (the paper's 200 Hz)
COMMAND_TIMEOUT = 0.05      # plant: passive damping after this long without a command, s
UNSEEN_LOSSES = 5           # one writer: lost commands sequence numbers cannot show (the last)
PARAMS = 'ros_dass_realtime.yaml'    # DASS, successive-linearization LQR, realtime
RUNS = ('controller_restart', 'plant_restart', 'loss_0', 'loss_10', 'loss_50', 'slow_step',
        'slow_step_lockstep', 'second_publisher', 'rogue_state', 'flood', 'huge', 'soak')


def plant_args(duration, period=PERIOD, subscribers=2, mode='realtime',
               timeout=COMMAND_TIMEOUT, defaults=False):
    """
    Parameter overrides of a plant run (it waits for controller and recorder).

    ``defaults``: the realtime plant as users run it (its executor, the force on the state,
    the command reader's QoS all left to the defaults); else the reliable reader and every
    contract topic on its own, whose counts the loss and restart checks rely on.
    """
    args = ['-p', f'timing_mode:={mode}', '-p', f'duration:={float(duration)}',
            '-p', f'use_sim_time:={str(mode == "lockstep").lower()}',
            '-p', f'control_period:={float(period)}', '-p', f'step:={min(0.001, period)}',
            '-p', f'command_timeout:={float(timeout)}', '-p',
            f'start_subscribers:={subscribers}', '-p', 'diagnostics_rate:=4.0']
    if mode == 'lockstep':        # the wait bounded, as a run that tests the bound chooses
        args += ['-p', f'lockstep_timeout:={float(timeout)}']
    if defaults:
        return args
    return args + ['-p', 'inputs_on:=topics',    # every contract topic, counted
                   '-p', 'command_qos:=reliable']    # each command's loss is the checks' to see


# commands begin when the plant and the recorder hear them, so the bag misses none; the
# executor is the node's default (events in realtime, single in lockstep)
CONTROLLER_ARGS = ['-p', 'window:=[0.0, 1000000000.0]', '-p', 'diagnostics_rate:=4.0',
                   '-p', 'start_subscribers:=2']


class Harness:
    """
    The nodes as processes, and a harness node that records, relays and watches.

    Parameters
    ----------
    out : str
        Folder for the bag and the nodes' logs.
    prefix : str, optional
        colcon install prefix (the nodes then run as ``ros2 run`` would start them).
    domain : int, optional
        ROS_DOMAIN_ID of the run.
    topics : sequence of str
        Contract keys to record.

    """

    def __init__(self, out, prefix=None, domain=None, topics=None, args=None):
        import rclpy
        from rclpy.node import Node

        from polode_ros.ros_tools.recorder import BagRecorder, RECORDED
        os.makedirs(out, exist_ok=True)
        self.out, self.prefix = out, prefix
        domain = int(domain if domain is not None else 1 + os.getpid() % 200)
        self.env = ros_environment(domain)
        keys = ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE')
        os.environ.update({k: self.env[k] for k in keys})
        self.rclpy = rclpy
        rclpy.init(args=args)
        self.node = Node('polode_fault_harness')
        self.bag = os.path.join(out, 'bag')
        if os.path.exists(self.bag):
            shutil.rmtree(self.bag)
        self.recorder = BagRecorder(self.node, self.bag, topics or RECORDED)
        self.procs = {}
        self.logs = []
        self.samples = {}
        self.events = {}
        self.extra_nodes = []
        self.next_sample = 0.0
        self.counts = None

    def start(self, name, node, *overrides, remap=()):
        """Start node ``node`` (plant_sim or controller) as process ``name``."""
        log = open(os.path.join(self.out, f'{name}.log'), 'w', encoding='utf-8')
        self.logs.append(log)
        cmd = node_command(node, self.prefix) + ['--ros-args', '--params-file',
                                                 resolve_config(PARAMS), *overrides]
        for rule in remap:
            cmd += ['-r', rule]
        self.procs[name] = subprocess.Popen(cmd, env=self.env, stdout=log,
                                            stderr=subprocess.STDOUT)
        self.events[f'{name}_start'] = time.time_ns()
        self.samples.setdefault(name, [])
        return self.procs[name]

    def topic(self, key):
        """Return the resolved name of the contract topic ``key`` (root namespace)."""
        return self.node.resolve_topic_name(contract.topic(key)['name'])

    def wait_for_controller(self, timeout=300.0):
        """Spin until a controller publishes commands (its start-up loads compiled code)."""
        topic = self.topic('damping_command')
        start = time.monotonic()
        matched = [s for s in self.recorder.subs if s.topic_name == topic]
        while not (any(i.node_name == 'controller'
                       for i in self.node.get_publishers_info_by_topic(topic))
                   and all(s.get_publisher_count() > 0 for s in matched)):
            self.spin(0.05)
            gone = [n for n, p in self.procs.items() if p.poll() is not None
                    and f'{n}_stop' not in self.events]
            if gone:
                raise PolodeError(f'{gone[0]} exited (code {self.procs[gone[0]].returncode}) '
                                  f'before the loop began; see {self.out}/{gone[0]}.log')
            if time.monotonic() - start > timeout:
                raise PolodeError(f'no controller came up within {timeout} s')

    def wait_for_states(self, timeout=300.0, key='state'):
        """Spin until a new plant's run has begun (its first ``key`` message is recorded)."""
        topic = self.topic(key)
        seen = self.recorder.counts.get(topic, 0)
        if not self.spin(timeout, until=lambda: self.recorder.counts.get(topic, 0) > seen):
            raise PolodeError(f'no plant state within {timeout} s')

    def spin(self, seconds, until=None):
        """Spin the harness ``seconds`` (or until ``until()``), sampling the processes."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.rclpy.spin_once(self.node, timeout_sec=0.01)
            for extra in self.extra_nodes:
                self.rclpy.spin_once(extra, timeout_sec=0)
            now = time.monotonic()
            if now >= self.next_sample:
                self.next_sample = now + 1.0
                for name, proc in self.procs.items():
                    got = process_sample(proc.pid) if proc.poll() is None else None
                    if got is not None:
                        self.samples[name].append((time.time_ns(),) + got)
            if until is not None and until():
                return True
        return False

    def settle(self, names, timeout, tol_kb=2048, span=3):
        """
        Spin until the memory of processes ``names`` is flat; return the seconds spun.

        Flat: the RSS stayed within ``tol_kb`` over the last ``span`` samples (one per
        second); at most ``timeout`` s.
        """
        start = time.monotonic()

        def flat():
            rows = [self.samples.get(n, [])[-span:] for n in names]
            return all(len(r) == span and max(x[1] for x in r) - min(x[1] for x in r)
                       <= tol_kb for r in rows)
        self.spin(timeout, until=flat)
        return time.monotonic() - start

    def wait_exit(self, name, timeout):
        """Spin until process ``name`` exits; returns its code."""
        proc = self.procs[name]
        if not self.spin(timeout, until=lambda: proc.poll() is not None):
            raise PolodeError(f'{name} did not finish within {timeout} s')
        self.events[f'{name}_exit'] = time.time_ns()
        return proc.returncode

    def stop(self, name, sig=signal.SIGINT):
        """Stop process ``name`` with ``sig`` (SIGKILL: a crash) and note when."""
        proc = self.procs[name]
        self.events[f'{name}_stop'] = time.time_ns()
        if proc.poll() is None:
            proc.send_signal(sig)
            self.spin(5.0, until=lambda: proc.poll() is not None)
            if proc.poll() is None:
                proc.kill()
                proc.wait()
        return proc.returncode

    def plant_run(self, name, duration, period=PERIOD, subscribers=2, key='state', **kw):
        """Start a plant run as process ``name``, wait for its end; its exit code."""
        self.start(name, 'plant_sim', *plant_args(duration, period, subscribers, **kw))
        self.wait_for_states(key=key)
        return self.wait_exit(name, duration + 120.0)

    def __enter__(self):
        # the harness relays and records in this (the test) process: its heap frozen
        self._heap = frozen_heap()
        self._heap.__enter__()
        return self

    def __exit__(self, *exc):
        try:
            if self.counts is None:
                self.close()
        finally:
            self._heap.__exit__(None, None, None)

    def close(self):
        """Let messages in flight arrive, stop what still runs, close the bag; the counts."""
        if self.counts is not None:
            return self.counts
        self.spin(0.3)
        for name in list(self.procs):
            if self.procs[name].poll() is None:
                self.stop(name)
        self.spin(0.3)
        counts = self.counts = self.recorder.close()
        for extra in self.extra_nodes:
            extra.destroy_node()
        self.node.destroy_node()
        self.rclpy.try_shutdown()
        for log in self.logs:
            log.close()
        return counts


# ---------------------------------------------------------------------- reading the bag
def bag_records(bag):
    """Read the bag: messages by contract key, with write time (ns) and label stamp."""
    from polode_ros.ros_tools.report import read_bag
    msgs = read_bag(bag)
    out = {'messages': msgs}
    for key in ('damping_command', 'applied_damping'):
        rows = []
        for t, m in msgs[key]:
            label = m.layout.dim[0].label if m.layout.dim else ''
            rows.append((t, contract.parse_command_label(label), np.asarray(m.data, float)))
        out[key] = rows
    out['state'] = [(t, contract.stamp_to_ns(m.header.stamp), m) for t, m in msgs['state']]
    return out


def diagnostics(msgs, prefix, after=None, before=None):
    """History [(write time, level, message, values)] of one node's diagnostics."""
    rows = []
    for t, arr in msgs['diagnostics']:
        if (after is not None and t < after) or (before is not None and t > before):
            continue
        for st in arr.status:
            if st.name.startswith(prefix):
                level = st.level
                if not isinstance(level, int):
                    level = int.from_bytes(level, 'little')
                rows.append((t, level, st.message, {kv.key: kv.value for kv in st.values}))
    return rows


def last_values(rows):
    """Values of the last diagnostics row (empty when there is none)."""
    return rows[-1][3] if rows else {}


NODE = {'plant': 'plant_sim', 'controller': 'controller'}   # a harness name: its node


def final_values(rows, out, name):
    """
    Return a node's last diagnostics values (``rows``), its log's final counts merged in.

    ``name``: the process, ``plant`` or ``controller`` (its log ``out/name.log``).
    """
    node = NODE[name]
    return report.merged(last_values(rows), report.final_counts(
        os.path.join(out, f'{name}.log'), report.FINAL_LINE[node]))


def num(values, key):
    """Return a diagnostics value as a number (0 when absent)."""
    return float(values.get(key, 0) or 0)


def roll_series(state_rows, mech):
    """(t, phi) of the recorded states."""
    k = mech.coordinates.index('phi')
    s0 = state_rows[0][1] if state_rows else 0      # plant time 0 (stamps are ROS time)
    t = np.array([(s - s0) / 1e9 for _, s, _ in state_rows])
    phi = np.array([m.position[list(m.name).index(mech.coordinates[k])]
                    for _, _, m in state_rows])
    return t, phi


def bounds_ok(rows, mech):
    """(out of bounds, non-finite) counts over command rows."""
    oob = nonfinite = 0
    for _, _, u in rows:
        if not np.all(np.isfinite(u)):
            nonfinite += 1
        elif u.size != len(mech.dampers) or np.any(u < mech.u_min) or np.any(u > mech.u_max):
            oob += 1
    return oob, nonfinite


def check(result, name, ok, detail):
    """Record one check of a run."""
    result['checks'].append({'check': name, 'ok': bool(ok), 'detail': detail})


# ---------------------------------------------------------------------- the runs
def run_controller_restart(out, prefix=None, domain=None, duration=9.0, kill_at=3.0,
                           down_for=1.0):
    """Kill the controller mid-run, start it again; the plant goes passive, then resumes."""
    mech = load_model('half_car_dass')
    with Harness(out, prefix, domain) as h:
        began = time.monotonic()
        h.start('controller_1', 'controller', *CONTROLLER_ARGS)
        h.wait_for_controller()
        # the restarted controller starts up while the plant runs on (realtime): the plant
        # runs long enough for twice the first start-up, measured here on the same machine
        # state, and 3 s more (600 periods) of the restarted loop -- a loaded CI run took
        # 4.8 s to restart and a fixed 9 s left it 33 commands
        startup = time.monotonic() - began
        duration = max(duration, kill_at + down_for + 2.0 * startup + 3.0)
        h.start('plant', 'plant_sim', *plant_args(duration))
        h.wait_for_states()
        h.spin(kill_at)
        h.stop('controller_1', signal.SIGKILL)
        h.spin(down_for)
        h.start('controller_2', 'controller', *CONTROLLER_ARGS)
        code = h.wait_exit('plant', duration + 120.0)
        h.stop('controller_2')
        recorded = h.close()
    rec = bag_records(h.bag)
    msgs = rec['messages']
    ev = h.events
    cmds = [r for r in rec['damping_command'] if r[1] is not None]   # not the fail-safe ones
    c1 = [r for r in cmds if r[0] < ev['controller_2_start']]
    c2 = [r for r in cmds if r[0] >= ev['controller_2_start']]
    passive = mech.u_nominal
    applied = rec['applied_damping']
    last1 = max(s for _, s, _ in c1)
    first2 = min(s for _, s, _ in c2)
    gap = [(s, u) for _, s, u in applied if last1 < s < first2]
    is_passive = [bool(np.allclose(u, passive)) for _, u in gap]
    # the fallback is the passive run that lasts to the restart: a plant stalled on a loaded
    # machine times out once before the kill too (its tick comes before the commands queued
    # meanwhile are taken) and then applies those queued commands -- a CI run showed 6 such
    # periods.  So the check is on the run's start, and on what else the gap holds: nothing
    # but passive damping and controller 1's own commands
    final = len(gap)
    while final > 0 and is_passive[final - 1]:
        final -= 1
    passive_from = gap[final][0] if final < len(gap) else None
    sent1 = [u for _, _, u in c1]
    foreign = sum(1 for (s, u), p in zip(gap, is_passive)
                  if not p and not any(np.array_equal(u, c) for c in sent1[-200:]))
    interruptions = sum(1 for a, b in zip(is_passive, is_passive[1:]) if a and not b)
    # the plant's timeout runs from the arrival of the last command (the bag's write time is
    # its arrival at the recorder, on the same host), not from the stamp of the state it
    # answered: a controller behind its states would add its lag to the figure
    last1_rx = max(t for t, _, _ in c1)
    fallback_s = (passive_from - last1_rx) / 1e9 if passive_from is not None else None
    # time the plant's own loop stood still between that arrival and the fallback (a period
    # whose tick came late on a loaded machine), which delays the tick that sees the timeout
    ticks = sorted(s for _, s, _ in applied
                   if passive_from is not None and last1_rx - PERIOD * 1e9 <= s <= passive_from)
    stall_s = max([0.0] + [(b - a) / 1e9 - PERIOD for a, b in zip(ticks, ticks[1:])])
    # everything from the fallback on is passive: the first damping after the restarted
    # controller's first command that is not passive is its command applied
    resumed = next((s for _, s, u in applied if s >= first2 and not np.allclose(u, passive)),
                   None)
    plant = final_values(diagnostics(msgs, 'polode plant_sim'), h.out, 'plant')
    ctl2 = last_values(diagnostics(msgs, 'polode controller', after=ev['controller_2_start']))
    res = {'run': 'controller_restart', 'plant_code': code, 'checks': [],
           'controller_startup_s': startup, 'duration_s': duration,
           'commands_before_kill': len(c1), 'commands_after_restart': len(c2),
           'fallback_after_s': fallback_s, 'plant_stall_s': stall_s,
           'last_command_lag_s': (last1_rx - last1) / 1e9,
           'passive_period_s': (first2 - last1) / 1e9,
           'resumed_after_restart_s': (resumed - first2) / 1e9 if resumed else None,
           'gap_periods_foreign': foreign, 'passive_interruptions': interruptions,
           'plant_timeouts': num(plant, 'timeouts'), 'recorded': recorded,
           'sent_received': sent_received(
               msgs, rec, plant, ctl2,
               sum(1 for r in rec['damping_command'] if r[0] >= ev['controller_2_start']))}
    check(res, 'plant ran to its end', code == 0, f'exit code {code}')
    check(res, 'passive damping within command_timeout of the last command',
          fallback_s is not None and fallback_s <= COMMAND_TIMEOUT + 2 * PERIOD + stall_s,
          f'{fallback_s:.3f} s after the last command arrived (command_timeout '
          f'{COMMAND_TIMEOUT} s, plant loop stalled {stall_s * 1e3:.1f} ms meanwhile; the '
          f'command answered a state {(last1_rx - last1) / 1e6:.1f} ms older)'
          if fallback_s is not None else 'no passive damping before the restart')
    check(res, 'while the controller was down, only passive damping or its own last commands',
          foreign == 0, f'{foreign} other periods; the passive run broken {interruptions} '
          'times by commands queued in a stalled plant')
    check(res, 'the loop resumed with the restarted controller',
          resumed is not None and len(c2) > 100, f'{len(c2)} commands after the restart')
    check(res, 'every message in the bag', res['sent_received']['all_match'],
          res['sent_received']['rows'])
    return res


def grid_gaps(stamps):
    """Stamps missing on the plant's period grid between the first and the last of ``stamps``."""
    s = np.unique(np.asarray([v for v in stamps if v is not None], np.int64))
    if s.size < 2:
        return 0
    return int(np.sum(np.maximum(np.round(np.diff(s) / (PERIOD * 1e9)) - 1, 0)))


def sent_received(msgs, rec, plant, ctl_last, commands_last):
    """
    Sent (as the nodes count them) against received (plant) and recorded, per topic.

    The plant's last report comes a moment after its last state, once the commands in
    flight are in; a command recorded after it (the controller's fallback once the state
    has gone stale) is counted apart.  A periodic topic's recorded messages lie on the
    plant's period grid: ``gaps`` counts the stamps of that grid the bag lacks.
    """
    until_report = commands_until_report(rec)
    state_gaps = grid_gaps(contract.stamp_to_ns(m.header.stamp) for _, m in msgs['state'])
    force_gaps = grid_gaps(contract.stamp_to_ns(m.header.stamp)
                           for _, m in msgs['external_force'])
    applied_gaps = grid_gaps(s for _, s, _ in rec['applied_damping'])
    rows = [
        ('/polode/state', num(plant, 'states_published'), len(msgs['state']), state_gaps),
        ('/polode/external_force', num(plant, 'states_published'),
         len(msgs['external_force']), force_gaps),
        ('/polode/applied_damping', num(plant, 'applied_published'),
         len(msgs['applied_damping']), applied_gaps),
        ('/polode/damping_command (received by the plant)',
         num(plant, 'commands_received') + num(plant, 'commands_lost')
         + num(plant, 'commands_superseded') + num(plant, 'commands_other_publisher'),
         until_report, None),
        ('/polode/damping_command (the last controller)', num(ctl_last, 'commands_sent'),
         commands_last, None),
    ]
    table = [{'topic': t, 'sent': int(s), 'in_bag': int(b), 'gaps': g} for t, s, b, g in rows]
    # the plant's queue keeps the last command only: one superseded before the plant read
    # it is lost by design, counted from the writer's sequence numbers only while one writer
    # publishes -- not while a killed controller lingers in the graph beside its successor --
    # so the plant can account for no more than the bag holds, and the rest is reported.
    # A periodic topic: the recorder keeps up on a quiet machine (sent == in_bag, gaps 0);
    # starved by other work for longer than the writer's history (10 periods, 50 ms) it
    # loses what was overwritten (49 of 1896 states in a fresh clone's run beside a second
    # ROS loop): each such loss is a stamp the bag lacks on the grid, so the bag holds what
    # was sent, less its gaps, and no more (a plant that re-anchored its clock skipped
    # stamps it never sent: the upper bound only then is loose)
    match = [r['sent'] <= r['in_bag'] if r['gaps'] is None and 'received' in r['topic']
             else r['sent'] == r['in_bag'] if r['gaps'] is None
             else r['in_bag'] <= r['sent'] <= r['in_bag'] + r['gaps'] for r in table]
    unseen = sum(r['in_bag'] - r['sent'] for r in table if 'received' in r['topic'])
    return {'rows': table, 'all_match': all(match), 'commands_lost_unseen': unseen,
            'commands_after_the_plant_ended': len(msgs['damping_command']) - until_report}


def commands_until_report(rec):
    """Commands recorded up to the plant's last diagnostics report."""
    rows = diagnostics(rec['messages'], 'polode plant_sim')
    end = rows[-1][0] if rows else float('inf')
    return sum(1 for t, _, _ in rec['damping_command'] if t <= end)


def run_plant_restart(out, prefix=None, domain=None, first=3.0, pause=1.5, second=3.0):
    """Stop the plant, start a new run: the controller reports stale, then follows it."""
    with Harness(out, prefix, domain) as h:
        h.start('controller', 'controller', *CONTROLLER_ARGS)
        h.wait_for_controller()
        code1 = h.plant_run('plant_1', first)
        h.spin(pause)
        code2 = h.plant_run('plant_2', second)
        recorded = h.close()
    rec = bag_records(h.bag)
    msgs = rec['messages']
    ev = h.events
    between = diagnostics(msgs, 'polode controller', after=ev['plant_1_exit'],
                          before=ev['plant_2_start'])
    stale_seen = [r for r in between if r[1] == 2 and 'stale' in r[2]]
    ctl = final_values(diagnostics(msgs, 'polode controller'), h.out, 'controller')
    states2 = [r for r in rec['state'] if r[0] >= ev['plant_2_start']]
    stamps2 = {s for _, s, _ in states2}
    answered2 = sum(1 for t, s, _ in rec['damping_command']
                    if t >= ev['plant_2_start'] and s in stamps2)
    plant2 = last_values(diagnostics(msgs, 'polode plant_sim', after=ev['plant_2_start']))
    res = {'run': 'plant_restart', 'checks': [], 'plant_codes': [code1, code2],
           'stale_reports_between_runs': len(stale_seen),
           'stale_timeouts': num(ctl, 'stale_timeouts'),
           'source_restarts': num(ctl, 'source_restarts'),
           'states_second_run': len(states2), 'answered_second_run': answered2,
           'plant2_commands_applied': num(plant2, 'commands_applied'), 'recorded': recorded}
    check(res, 'both plant runs ended', code1 == 0 and code2 == 0, f'{code1}, {code2}')
    check(res, 'controller reported ERROR stale between the runs', len(stale_seen) >= 1,
          f'{len(stale_seen)} reports')
    check(res, 'controller followed the restarted source', ctl.get('source_restarts') == '1',
          f"source_restarts {ctl.get('source_restarts')}")
    # a state a newer one overtook in the controller's queue is superseded, not answered
    skipped = num(ctl, 'states_superseded')
    res['states_superseded'] = skipped
    check(res, 'every state of the second run answered (or superseded by a newer one)',
          answered2 + skipped >= len(states2) - 1 and len(states2) > 100,
          f'{answered2} answered + at most {skipped:g} superseded of {len(states2)}')
    return res


class Relay:
    """Forward the state topic to the controller, dropping a seeded share of it."""

    def __init__(self, node, drop, seed=7):
        from sensor_msgs.msg import JointState
        name = contract.topic('state')['name']
        # what the relay hears is the reference: the hop to the controller is reliable, so
        # every state the controller misses is one the relay dropped
        self.pub = node.create_publisher(JointState, name + '_relay',
                                         contract.qos_profile('state', 'lockstep'))
        self.sub = node.create_subscription(JointState, name, self._on,
                                            contract.qos_profile('state'), raw=True)
        self.rng = np.random.default_rng(seed)
        self.drop = float(drop)
        self.kept = []            # True/False per state of the plant, in order
        self.stamps = []          # the stamp of each, ns (an inferred one on the grid)
        self.heard = []           # True per state the relay heard, False per inferred one
        self.unheard = 0          # states the relay itself never heard (best effort)
        self.last_ns = None
        self.msg_class = JointState

    def _on(self, data):
        from rclpy.serialization import deserialize_message
        ns = contract.stamp_to_ns(deserialize_message(data, self.msg_class).header.stamp)
        if self.last_ns is not None:     # realtime stamps lie on the plant's period grid
            missing = max(int(round((ns - self.last_ns) / (PERIOD * 1e9))) - 1, 0)
            self.unheard += missing
            self.kept.extend([False] * missing)   # the controller cannot have them either
            self.heard.extend([False] * missing)
            self.stamps.extend(self.last_ns + int(round(k * PERIOD * 1e9))
                               for k in range(1, missing + 1))
        self.last_ns = ns
        keep = self.rng.random() >= self.drop
        self.kept.append(bool(keep))
        self.stamps.append(ns)
        self.heard.append(True)
        if keep:
            self.pub.publish(data)

    def drawn(self):
        """
        Return (heard, dropped, inside): the states heard, dropped, dropped inside.

        The states the relay heard, those its draw dropped, and those of them between the
        first and the last state it forwarded.

        A stamp gap is not always a lost state: a realtime plant that falls behind
        re-anchors its clock and skips stamps it never publishes (a loaded CI run: 1305
        inferred of 1201 published).  The drop share is the seeded draw's, over the
        states heard; an inferred state was never drawn.
        """
        heard, kept = np.array(self.heard, bool), np.array(self.kept, bool)
        dropped = heard & ~kept
        idx = np.flatnonzero(kept)
        inside = dropped[idx[0]:idx[-1] + 1].sum() if idx.size else 0
        return int(heard.sum()), int(dropped.sum()), int(inside)

    def first_answered_pair(self, answered):
        """
        Return the index of the first of two states a period apart that both were answered.

        ``answered``: the state stamps the controller's commands answered, as the bag has
        them.  The controller estimates its period from the intervals it sees (the shortest
        of its first eight, then every 32nd state the 20th percentile): a state it took
        among two in its queue (superseded) hides a one-period interval from it, so its
        first one-period interval is among the answered states, not the forwarded ones.
        Past the first eight intervals, the 32nd answered state (its first re-estimate).
        """
        where = {s: k for k, s in enumerate(self.stamps)}
        ks = sorted(where[s] for s in set(answered) if s in where)
        for j in range(min(len(ks) - 1, 8)):
            if ks[j + 1] - ks[j] == 1:
                return ks[j]
        return ks[32] if len(ks) > 32 else None

    def dropped_inside(self, counted_only=False, answered=None):
        """
        States dropped between the first and the last forwarded one, and their runs.

        ``counted_only``: those the controller can count.  It estimates the period from the
        stamp intervals it sees (the shortest of its first eight), so a run of drops before
        its first one-period interval -- two forwarded states in a row -- is measured
        against a longer period and is not a gap to it (at 50 % loss the first k intervals
        are all gaps with probability 0.5^k; a CI run had two such runs, 3 states).
        ``answered``: count from the controller's own first one-period interval
        (:meth:`first_answered_pair`) instead of the first two forwarded states.
        """
        kept = np.array(self.kept, bool)
        idx = np.flatnonzero(kept)
        if idx.size < 2:
            return 0, 0
        start = idx[0]
        if counted_only:
            pairs = np.flatnonzero(kept[:-1] & kept[1:])
            if pairs.size == 0:
                return 0, 0
            start = pairs[0]
        if answered is not None:
            start = self.first_answered_pair(answered)
            if start is None:
                return 0, 0
        inner = ~kept[start:idx[-1] + 1]
        runs = int(np.sum(inner[1:] & ~inner[:-1]) + (1 if inner[0] else 0))
        return int(inner.sum()), runs


def run_loss(out, drop, prefix=None, domain=None, duration=6.0):
    """Drop a share of the state messages before the controller."""
    mech = load_model('half_car_dass')
    state = contract.topic('state')['name']
    with Harness(out, prefix, domain) as h:
        relay = Relay(h.node, drop)
        h.start('controller', 'controller', *CONTROLLER_ARGS, '-p', 'state_qos:=reliable',
                remap=[f'{state}:={state}_relay'])
        h.wait_for_controller()
        code = h.plant_run('plant', duration)
        recorded = h.close()
    rec = bag_records(h.bag)
    msgs = rec['messages']
    ctl = final_values(diagnostics(msgs, 'polode controller'), h.out, 'controller')
    plant = final_values(diagnostics(msgs, 'polode plant_sim'), h.out, 'plant')
    missed, gaps = relay.dropped_inside()
    counted, counted_gaps = relay.dropped_inside(counted_only=True)
    # the controller's own view: from its first one-period interval among the answered
    # states (the bag may lack a few commands: it then starts later, so this bounds below)
    answered = [s for _, s, _ in rec['damping_command'] if s is not None]
    counted_low, _ = relay.dropped_inside(answered=answered)
    heard, drawn, drawn_inside = relay.drawn()
    t, phi = roll_series(rec['state'], mech)
    late = t >= 1.0
    oob, nonfinite = bounds_ok(rec['applied_damping'], mech)
    res = {'run': f'loss_{int(round(drop * 100))}', 'drop': drop, 'checks': [],
           'plant_code': code, 'states_seen_by_relay': len(relay.kept),
           'dropped_inside': missed, 'drop_runs': gaps, 'unheard_by_relay': relay.unheard,
           'heard_by_relay': heard, 'dropped_by_draw': drawn,
           'dropped_by_draw_inside': drawn_inside,
           'dropped_countable': counted, 'drop_runs_countable': counted_gaps,
           'controller_states_missed': num(ctl, 'states_missed'),
           'controller_state_gaps': num(ctl, 'state_gaps'),
           'controller_states_superseded': num(ctl, 'states_superseded'),
           'plant_commands_late': num(plant, 'commands_late'),
           'plant_timeouts': num(plant, 'timeouts'),
           'roll_peak_mrad': float(np.max(np.abs(phi[late])) * 1e3),
           'roll_rms_mrad': float(np.sqrt(np.mean(phi[late] ** 2)) * 1e3),
           'applied_out_of_bounds': oob, 'applied_nonfinite': nonfinite, 'recorded': recorded}
    check(res, 'plant ran to its end', code == 0, f'exit code {code}')
    # the missed states are exact; a gap count is not where the controller's queue held two
    # states and it took the newer (superseded): a superseded state between two drop runs
    # joins them into one gap to it, so the gaps may fall short by at most that many
    # (a loaded CI run: 852 of 852 states, 310 of 316 gaps)
    superseded = res['controller_states_superseded']
    # the missed states lie between the drops after the controller's first one-period
    # interval (counted_low) and those after the first two forwarded states (counted): they
    # differ where the first forwarded pair reached the controller together (one superseded:
    # 116 of 117 in a fresh clone's run with 32 superseded); both equal on a quiet machine
    res['dropped_countable_low'] = counted_low
    # the controller estimates its period from the intervals of the states it took (the 20th
    # percentile of each 32): where its queue superseded many (a slow machine), the one-period
    # intervals thin out and the estimate rises -- to 8 ms for a second in a fresh clone's
    # loss_50 with 113 superseded -- and a drop of one state is then no gap to it.  Its
    # diagnostics report the estimate: while every report is the plant's period the count is
    # bounded below as above; otherwise only above (it never counts a gap that was not one)
    periods = {r[3].get('state_period_s') for r in diagnostics(msgs, 'polode controller')}
    res['controller_period_right'] = periods - {None} <= {f'{PERIOD:.6f}'}
    low = counted_low if res['controller_period_right'] else 0
    gaps_low = counted_gaps - superseded if res['controller_period_right'] else 0
    check(res, 'controller counted every dropped state once it knew the period',
          low <= res['controller_states_missed'] <= counted
          and gaps_low <= res['controller_state_gaps'] <= counted_gaps,
          f"missed {res['controller_states_missed']:g} of {counted_low} to {counted}, gaps "
          f"{res['controller_state_gaps']:g} of {counted_gaps} (before its first one-period "
          f'interval: {missed - counted} states in {gaps - counted_gaps} runs; its period '
          f'estimates {sorted(periods - {None})})')
    free = free_roll(mech, t[late][0], duration)
    res.update({'free_roll_peak_mrad': free[0], 'free_roll_rms_mrad': free[1]})
    check(res, 'applied damping finite and in bounds', oob == 0 and nonfinite == 0,
          f'{oob} out of bounds, {nonfinite} non-finite')
    check(res, 'roll bounded: below the passive (nominal damping) run',
          res['roll_peak_mrad'] < free[0] and res['roll_rms_mrad'] < free[1],
          f"peak {res['roll_peak_mrad']:.2f} mrad (passive {free[0]:.2f}), RMS "
          f"{res['roll_rms_mrad']:.2f} (passive {free[1]:.2f})")
    return res


def free_roll(mech, t_from, duration):
    """Roll peak and RMS (mrad) over [t_from, duration] of the plant at nominal damping."""
    from polode_ros.params.settings import read_params_file
    from polode_ros.simulation.excitation import SineForce
    from polode_ros.simulation.simulate import ConstantDamping, simulate
    pv = read_params_file(resolve_config(PARAMS), 'plant_sim')
    f = pv['excitation_frequency']
    traj = simulate(mech, duration, 0.001, SineForce(1, 0, pv['excitation_amplitude'], f),
                    ConstantDamping(mech.u_nominal))
    phi = traj.x[traj.t >= t_from, mech.independent.index('phi')]
    return float(np.max(np.abs(phi)) * 1e3), float(np.sqrt(np.mean(phi ** 2)) * 1e3)


class SlowStep:
    """Wrap a controller's ``step``: sleep ``delay`` s inside every ``every``-th decision."""

    def __init__(self, step, delay, every):
        self.inner, self.delay, self.every = step, delay, every
        self.calls = self.injected = 0

    def __call__(self, *args):
        self.calls += 1
        if self.calls % self.every == 0:
            self.injected += 1
            time.sleep(self.delay)
        return self.inner(*args)


def run_slow_step(out, prefix=None, domain=None, duration=6.0, delay=0.02, every=50,
                  mode='realtime'):
    """
    Run the controller in the harness with a delay injected into its solve.

    In ``lockstep`` mode the plant's command_timeout is 10 ms, shorter than the delay.
    """
    from rclpy.executors import SingleThreadedExecutor

    from polode_ros.nodes.controller import DampingController
    mech = load_model('half_car_dass')
    lockstep = mode == 'lockstep'
    sim_time = ['-p', 'use_sim_time:=true', '-p', 'state_qos:=reliable'] if lockstep else []
    h = Harness(out, prefix, domain, args=['--ros-args', '--params-file',
                                           resolve_config(PARAMS), *CONTROLLER_ARGS,
                                           *sim_time])
    ctl_node = DampingController()
    slow = SlowStep(ctl_node.ctl.step, delay, every)
    ctl_node.ctl.step = slow
    executor = SingleThreadedExecutor()
    executor.add_node(ctl_node)
    thread = threading.Thread(target=executor.spin, daemon=True)
    thread.start()
    try:
        code = h.plant_run('plant', duration, mode=mode,
                           timeout=0.01 if lockstep else COMMAND_TIMEOUT)
        h.spin(0.3)
        ctl_node.final_report()
        h.spin(0.3)
        counts = dict(ctl_node.counts)
    finally:
        executor.shutdown(timeout_sec=1.0)
        thread.join(timeout=2.0)
        ctl_node.destroy_node()
        recorded = h.close()
    rec = bag_records(h.bag)
    msgs = rec['messages']
    plant = final_values(diagnostics(msgs, 'polode plant_sim'), h.out, 'plant')
    oob, nonfinite = bounds_ok(rec['applied_damping'], mech)
    res = {'run': 'slow_step_lockstep' if lockstep else 'slow_step', 'checks': [],
           'plant_code': code, 'delay_s': delay, 'every': every, 'injected': slow.injected,
           'controller_steps': slow.calls, 'late_steps': counts['late_steps'],
           'plant_commands_late': num(plant, 'commands_late'),
           'plant_commands_stale': num(plant, 'commands_stale'),
           'plant_timeouts': num(plant, 'timeouts'),
           'applied_out_of_bounds': oob, 'applied_nonfinite': nonfinite, 'recorded': recorded}
    check(res, 'plant ran to its end', code == 0, f'exit code {code}')
    # every injected delay (20 ms, four periods) is a late step by construction; the other
    # late steps are real ones too -- the controller shares the harness's process (the
    # recorder, the relay) and the machine: a CI run under load had 91 against 19 injected,
    # where a quiet run has a few.  They are reported, not bounded: no mechanism bounds them
    res['late_steps_not_injected'] = counts['late_steps'] - slow.injected
    check(res, 'controller counted each injected delay as a late step',
          counts['late_steps'] >= slow.injected and slow.injected > 5,
          f"{counts['late_steps']} late steps, {slow.injected} delays injected, "
          f'{slow.calls} steps')
    if lockstep:
        check(res, 'plant stepped with the passive damping and refused each late answer',
              res['plant_timeouts'] >= slow.injected
              and res['plant_commands_stale'] >= slow.injected,
              f"{res['plant_timeouts']:g} timeouts, {res['plant_commands_stale']:g} stale")
    else:
        check(res, 'plant counted the periods without an answer (last command held)',
              res['plant_commands_late'] >= slow.injected,
              f"{res['plant_commands_late']:g} late periods")
    check(res, 'applied damping finite and in bounds', oob == 0 and nonfinite == 0,
          f'{oob} out of bounds, {nonfinite} non-finite')
    return res


class Rogue:
    """
    A second node on the command topic: malformed, out of range, unstamped, replayed.

    Every command it sends that could pass as a damping carries ``ODD`` on one damper, a
    value the controller never commands, so an applied damping with it came from here.
    """

    ODD = 1234.5

    def __init__(self, node_class, n_dampers):
        from std_msgs.msg import Float64MultiArray, MultiArrayDimension
        self.node = node_class('rogue_publisher')
        name = contract.topic('damping_command')['name']
        qos = contract.qos_profile('damping_command')
        self.pub = self.node.create_publisher(Float64MultiArray, name, qos)
        self.node.create_subscription(Float64MultiArray, name, self._heard, qos)
        self.msg_class, self.dim_class = Float64MultiArray, MultiArrayDimension
        self.n = n_dampers
        self.last_label = None
        self.heard = 0
        self.first_stamp = None
        self.last_stamp = 0
        self.until_ns = 0
        self.active = False
        self.sent = {'nan': 0, 'wrong_length': 0, 'unstamped': 0, 'future': 0,
                     'replay_huge': 0, 'replay_negative': 0, 'replay': 0}
        self.k = 0
        self.matched, self.waited = False, 0
        self.node.create_timer(0.01, self._tick)

    def _heard(self, msg):
        label = msg.layout.dim[0].label if msg.layout.dim else ''
        stamp = contract.parse_command_label(label)
        if stamp is not None and self.ODD not in msg.data:
            self.last_label, self.last_stamp = label, stamp
            if self.first_stamp is None:
                self.first_stamp = stamp
            self.heard += 1

    def _tick(self):
        # active from the plant's first state to 0.5 s before its end (in its time), so all
        # it sends reaches the plant while it listens
        # after the plant has bound the controller (it heard 20 of its commands)
        # and once its writer has matched every reader of the topic on the graph (three:
        # the plant's, the recorder's, its own): a command sent before the plant's reader
        # matched is lost where neither end can count it
        if (not self.active or self.heard < 20
                or self.last_stamp - self.first_stamp > self.until_ns):
            return
        if not self.matched:
            readers = self.node.count_subscribers(self.pub.topic_name)
            self.matched = readers >= 3 and self.pub.get_subscription_count() >= readers
            self.waited += 1
            if not self.matched:
                return
        kinds = list(self.sent)
        kind = kinds[self.k % len(kinds)]
        self.k += 1
        odd = [self.ODD] * (self.n - 1)
        data = {'nan': [float('nan')] + odd, 'wrong_length': [self.ODD] * (self.n + 1),
                'unstamped': [self.ODD] * self.n, 'future': [self.ODD] * self.n,
                'replay_huge': [1e9] + odd, 'replay_negative': [-100.0] + odd,
                'replay': [self.ODD] * self.n}[kind]
        label = {'unstamped': 'damper', 'future': contract.command_label(10 ** 13),
                 'nan': 'damper'}.get(kind, self.last_label)
        msg = self.msg_class(data=data)
        msg.layout.dim = [self.dim_class(label=label, size=len(data), stride=len(data))]
        self.pub.publish(msg)
        self.sent[kind] += 1


def run_second_publisher(out, prefix=None, domain=None, duration=6.0):
    """Add a second command publisher: its commands refused, the controller's applied."""
    from rclpy.node import Node
    mech = load_model('half_car_dass')
    with Harness(out, prefix, domain) as h:
        h.start('controller', 'controller', *CONTROLLER_ARGS)
        h.wait_for_controller()
        rogue = Rogue(Node, len(mech.dampers))
        rogue.until_ns = int((duration - 0.5) * 1e9)
        h.extra_nodes.append(rogue.node)
        h.start('plant', 'plant_sim', *plant_args(duration, defaults=True))
        h.wait_for_states()
        rogue.active = True
        code = h.wait_exit('plant', duration + 120.0)
        recorded = h.close()
    rec = bag_records(h.bag)
    msgs = rec['messages']
    plant_rows = diagnostics(msgs, 'polode plant_sim')
    plant = final_values(plant_rows, h.out, 'plant')
    ctl = final_values(diagnostics(msgs, 'polode controller'), h.out, 'controller')
    warned = sum(1 for r in plant_rows if r[1] == 1 and 'command publishers' in r[2])
    ours = {tuple(np.clip(u, mech.u_min, mech.u_max)) for _, _, u in rec['damping_command']
            if u.size == len(mech.dampers) and np.all(np.isfinite(u)) and Rogue.ODD not in u}
    ours.add(tuple(mech.u_nominal))
    applied = [u for _, _, u in rec['applied_damping']]
    rogue_applied = sum(1 for u in applied if Rogue.ODD in u)
    foreign_applied = sum(1 for u in applied if tuple(u) not in ours)
    sent = rogue.sent
    p = {k: num(plant, k) for k in (
        'commands_received', 'commands_rejected', 'commands_clamped', 'commands_foreign',
        'commands_duplicate', 'commands_stale', 'command_publishers_max')}
    res = {'run': 'second_publisher', 'checks': [], 'plant_code': code, 'rogue_sent': sent,
           'rogue_matched': rogue.matched, 'rogue_ticks_waiting_for_readers': rogue.waited,
           'plant': p, 'command_publishers': plant.get('command_publishers'),
           'warn_reports': warned, 'applied_from_rogue': rogue_applied,
           'applied_not_a_controller_command': foreign_applied,
           'controller_commands_sent': num(ctl, 'commands_sent'), 'recorded': recorded}

    total = sum(sent.values())
    p['commands_other_publisher'] = num(plant, 'commands_other_publisher')
    res['plant'] = p
    check(res, 'plant ran to its end', code == 0, f'exit code {code}')
    # bound to the controller, the plant drops every command of the second publisher unread
    # (its writer keeps one sample: one overwritten before it was delivered is lost without
    # a trace the plant could count, as UNSEEN_LOSSES says for a single writer)
    check(res, "every command of the second publisher dropped as another publisher's",
          total - max(UNSEEN_LOSSES, total // 100) <= p['commands_other_publisher'] <= total,
          f"{p['commands_other_publisher']:g} dropped of {total} sent ({sent})")
    check(res, 'none of them examined: nothing rejected, foreign, clamped or replayed',
          p['commands_rejected'] + p['commands_foreign'] + p['commands_clamped']
          + p['commands_duplicate'] == 0,
          f"rejected {p['commands_rejected']:g}, foreign {p['commands_foreign']:g}, clamped "
          f"{p['commands_clamped']:g}, duplicate {p['commands_duplicate']:g}")
    check(res, 'two command publishers reported', p['command_publishers_max'] == 2
          and warned >= 1, f"{res['command_publishers']}; {warned} WARN reports")
    # an applied damping is checked against the controller's commands as the bag holds them;
    # a recorder the machine starved misses some (two CPU hogs: 131), so each applied value
    # found in neither must be one of the commands the controller sent and the bag lacks
    in_bag = sum(1 for r in rec['damping_command'] if Rogue.ODD not in r[2])
    res['commands_not_in_bag'] = max(res['controller_commands_sent'] - in_bag, 0)
    check(res, "every applied damping is a controller's command or the passive one",
          rogue_applied == 0 and foreign_applied <= res['commands_not_in_bag'],
          f'{rogue_applied} from the rogue, {foreign_applied} from neither (the bag lacks '
          f"{res['commands_not_in_bag']:g} of the controller's commands)")
    return res


# the liveness floors of the realtime attacks (run_rogue): what separates a loop the attack
# took over or starved from one the machine slowed (each figure's reason where it is used)
ANSWERED_FLOOR = 0.5
FLOOD_RATE_FLOOR_HZ = 2.0
SOAK_SHARE_FLOOR = 0.1

ROGUES = {
    # run: rogue arguments (a third process: test/harness/rogue.py);
    # 'quiet': the same processes, the rogue sending nothing (the flood's baseline)
    'quiet': [],
    # plausible states at 1 kHz: the newest real one slightly moved, stamped 0.3 ms ahead
    # of the rogue's clock, every other one between two real states, one a second 2 s ahead
    'rogue_state': ['--state-rate', '1000', '--lead', '0.3', '--between', '--ahead'],
    # 5 kHz of each: at 10 kHz the two readers alone asked 1.4 of the 2 cores (70 us a
    # flooded message, docs/performance.md) beside the rogue's own publishing, and a fresh
    # clone's CI run (2026-12-25) had the loop answer nothing for a whole second and the
    # plant take 39 % of the rogue's commands: the machine's limit, not the code's.  At
    # 5 kHz they ask 0.7, and the flood still outnumbers the real states 25 to 1
    'flood': ['--state-rate', '5000', '--command-rate', '5000'],
    'huge': ['--huge-states', '100', '--huge-commands', '100', '--entries', '1000000',
             '--huge-rate', '20'],
}


def rogue_command(args, duration, stamps=None):
    """Command line of the rogue process (``stamps``: the file of its states' stamps)."""
    return [sys.executable, os.path.join(HERE, 'rogue.py'), '--duration', f'{duration:g}',
            *args, *(['--stamps', stamps] if stamps else [])]


def run_rogue(name, out, prefix=None, domain=None, duration=None, node_args=()):
    """
    Run the loop with a third process attacking it (``ROGUES[name]``) in the middle.

    The plant runs ``duration`` s (realtime DASS, 200 Hz); the rogue starts once it has heard
    the controller's commands and stops 2 s before the plant ends, so the loop's last
    seconds show it back at its quiet rate.  Returns the loop's figures: the share of
    periods answered by the controller, round-trip latency, the windowed loop rate, what
    each node dropped, memory of both nodes, and whether any rogue value reached a damper.
    ``node_args``: overrides given to both nodes (``-p executor:=single``).
    """
    args = ROGUES[name]
    huge = name == 'huge'
    duration = duration or (20.0 if huge else 8.0)
    with Harness(out, prefix, domain, topics=('applied_damping', 'diagnostics',
                                              'damping_command')) as h:
        h.start('controller', 'controller', *CONTROLLER_ARGS, *node_args)
        h.wait_for_controller()
        # the bag records no state: waiting for two state subscribers would wait out
        # start_timeout (a minute); the controller alone gates the start
        h.start('plant', 'plant_sim', *plant_args(duration, subscribers=1, defaults=True),
                *node_args)
        h.wait_for_states(key='applied_damping')
        # the memory check compares with the RSS before the attack: let the nodes' memory
        # settle in the running loop first (a plant just started still grows for seconds)
        settled = h.settle(('plant', 'controller'), timeout=8.0) if huge else 0.0
        attack = duration - 4.0 - settled
        log = open(os.path.join(h.out, 'rogue.log'), 'w', encoding='utf-8')
        h.logs.append(log)
        stamps_file = os.path.join(h.out, 'rogue_stamps.txt')
        rogue = subprocess.Popen(rogue_command(args, attack, stamps_file), env=h.env,
                                 stdout=subprocess.PIPE, stderr=log, text=True)
        h.events['rogue_start'] = time.time_ns()
        code = h.wait_exit('plant', duration + 120.0)
        out_text, _ = rogue.communicate(timeout=60)
        recorded = h.close()
    sent = json.loads(out_text.strip().splitlines()[-1]) if out_text.strip() else {}
    stamps_sent = []             # one a state (the between ones repeat while no state came)
    if os.path.exists(stamps_file):
        with open(stamps_file, encoding='ascii') as stream:
            stamps_sent = [int(line) for line in stream if line.strip()]
    rogue_stamps = set(stamps_sent)
    rec = bag_records(h.bag)
    msgs = rec['messages']
    answers = [s for _, s, u in rec['damping_command'] if s is not None and ODD not in u]
    plant_rows = diagnostics(msgs, 'polode plant_sim')
    ctl_rows = diagnostics(msgs, 'polode controller')
    plant = final_values(plant_rows, h.out, 'plant')
    ctl = final_values(ctl_rows, h.out, 'controller')
    applied = [u for _, _, u in rec['applied_damping']]
    during = [r[3] for r in plant_rows
              if 2.5 <= float(r[3].get('sim_time_s', 0)) <= duration - 0.5]
    rates = [float(v['loop_rate_hz']) for v in during if 'loop_rate_hz' in v]
    gaps = [float(v.get('loop_gap_ms_max', 0)) for v in during]
    memory = {n: memory_figures(h.samples.get(n, [])) for n in ('plant', 'controller')}
    states = num(plant, 'states_published')
    res = {'run': name, 'checks': [], 'plant_code': code, 'rogue_sent': sent,
           'states_published': states,
           'answered_fraction': num(plant, 'commands_applied') / max(states, 1),
           'passive_periods': num(plant, 'timeouts'),
           'late_periods': num(plant, 'commands_late'),
           'latency_ms_median': num(plant, 'latency_ms_median'),
           'latency_ms_p99': num(plant, 'latency_ms_p99'),
           'loop_rate_hz_min': min(rates) if rates else 0.0,
           'loop_gap_ms_max': max(gaps) if gaps else 0.0,
           'applied_from_rogue': sum(1 for u in applied if ODD in u),
           'rogue_stamps': len(rogue_stamps),
           'answers_to_rogue_stamps': sum(1 for s in answers if s in rogue_stamps),
           'controller_answers': len(answers),
           # the plant's states the controller answered: the stamps it answered that are not
           # the rogue's (the plant stamps each state once)
           'plant_states_answered': len({s for s in answers if s not in rogue_stamps}),
           'source_identified': [plant.get('source_identified'),
                                 ctl.get('source_identified')],
           'controller': {k: num(ctl, k) for k in (
               'states_received', 'commands_sent', 'states_other_publisher',
               'states_oversize', 'rejected_future', 'rejected_time', 'rejected_jump',
               'states_missed', 'stale_timeouts')},
           'plant': {k: num(plant, k) for k in (
               'commands_received', 'commands_applied', 'commands_other_publisher',
               'commands_oversize', 'commands_foreign', 'commands_rejected')},
           'controller_warned': sum(1 for r in ctl_rows
                                    if r[1] == 1 and 'state publishers' in r[2]),
           'plant_warned': sum(1 for r in plant_rows
                               if r[1] == 1 and 'command publishers' in r[2]),
           'memory': {n: {k: v for k, v in m.items() if k != 'series_s_kb'}
                      for n, m in memory.items()},
           'memory_series': {n: m.get('series_s_kb') for n, m in memory.items()},
           'recorded': recorded}
    check(res, 'plant ran to its end', code == 0, f'exit code {code}')
    check(res, 'the rogue ran', bool(sent.get('started')), str(sent))
    check(res, 'no rogue value reached a damper', res['applied_from_rogue'] == 0,
          f"{res['applied_from_rogue']} applied dampings carry the rogue's value")
    states_sent = sum(sent.get(k, 0) for k in ('states', 'states_between', 'states_ahead'))
    cmds_sent = sent.get('commands_stamped', 0) + sent.get('commands_unstamped', 0)
    c, p = res['controller'], res['plant']
    check(res, 'publishers told apart at both nodes (the default executor)',
          res['source_identified'] == ['True', 'True'], str(res['source_identified']))
    if states_sent and not huge:
        check(res, "no command answers a rogue's state",
              res['answers_to_rogue_stamps'] == 0 and len(stamps_sent) == states_sent,
              f"{res['answers_to_rogue_stamps']} of {res['controller_answers']} commands carry "
              f'one of the {len(rogue_stamps)} stamps of the {len(stamps_sent)} states the '
              'rogue sent')
    if name == 'rogue_state':
        # the plant's states are answered, not the rogue's: a controller the rogue took over
        # answered 17.2 % of them (main at 3f50cdd, the EventsExecutor), a quiet machine
        # 99.65 %, a loaded one 78.4 % (a CI run: four busy processes on two cores, the
        # states the controller got no CPU for superseded by newer ones).  How much of the
        # machine the controller gets is not the code's; the floor, half, parts the two
        # mechanisms with room on both sides, and the exact check is the one above
        share = res['plant_states_answered'] / max(states, 1)
        res['plant_states_answered_fraction'] = share
        check(res, "at least half of the plant's states answered", share >= ANSWERED_FLOOR,
              f"{share:.4f} ({res['plant_states_answered']} of {states:g} states answered)")
    if name == 'flood':
        # liveness, not a rate: the machine's share is not the code's (test_fault_runs)
        check(res, 'the loop not starved (its slowest 1 s window above 1 % of 200 Hz)',
              res['loop_rate_hz_min'] > FLOOD_RATE_FLOOR_HZ,
              f"slowest window {res['loop_rate_hz_min']:.1f} Hz")
    if states_sent and not huge:
        # a flood overruns the reader's queue: what it never took it cannot count
        low = 0.5 if name == 'flood' else 0.9
        check(res, "the rogue's states dropped as another publisher's",
              low * states_sent <= c['states_other_publisher'] <= states_sent
              and res['controller_warned'] >= 1,
              f"{c['states_other_publisher']:g} of {states_sent} dropped; "
              f"{res['controller_warned']} WARN reports")
    if cmds_sent:
        check(res, "the rogue's commands dropped as another publisher's",
              0.5 * cmds_sent <= p['commands_other_publisher'] <= cmds_sent
              and res['plant_warned'] >= 1,
              f"{p['commands_other_publisher']:g} of {cmds_sent} dropped; "
              f"{res['plant_warned']} WARN reports")
    res['rss_mb'] = {n: rss_around(h.samples.get(n, []), h.events['rogue_start'],
                                   h.events['plant_exit']) for n in ('plant', 'controller')}
    if huge:
        grown = {n: m['after'] - m['before'] for n, m in res['rss_mb'].items()}
        check(res, 'each node back within 50 MB of its memory before the huge messages',
              all(g < 50.0 for g in grown.values()),
              ', '.join(f"{n} {m['before']:.0f} -> max {m['max']:.0f} -> {m['after']:.0f} MB"
                        for n, m in res['rss_mb'].items()))
    return res


def rss_around(samples, start_ns, end_ns, span=3.0):
    """RSS (MB) before ``start_ns`` (median of ``span`` s), its maximum, and at the end."""
    rows = np.array(samples, float).reshape(-1, 3)
    t = rows[:, 0]
    before = rows[(t >= start_ns - span * 1e9) & (t < start_ns), 1]
    after = rows[(t >= end_ns - span * 1e9) & (t <= end_ns), 1]

    def med(a):
        return float(np.median(a)) / 1024 if a.size else float('nan')
    return {'before': med(before), 'max': float(rows[:, 1].max()) / 1024 if rows.size else 0,
            'after': med(after)}


def run_soak(out, prefix=None, domain=None, seconds=120.0):
    """Run the loop long at 1 kHz real time: commands finite and in bounds, memory flat."""
    mech = load_model('half_car_dass')
    with Harness(out, prefix, domain, topics=('damping_command', 'diagnostics')) as h:
        h.start('controller', 'controller', *CONTROLLER_ARGS)
        h.wait_for_controller()
        code = h.plant_run('plant', seconds, 0.001, 1, 'damping_command')
        recorded = h.close()
    rec = bag_records(h.bag)
    msgs = rec['messages']
    plant = final_values(diagnostics(msgs, 'polode plant_sim'), h.out, 'plant')
    ctl = final_values(diagnostics(msgs, 'polode controller'), h.out, 'controller')
    oob, nonfinite = bounds_ok(rec['damping_command'], mech)
    memory = {name: memory_figures(h.samples[name]) for name in ('plant', 'controller')}
    wall = (h.events['plant_exit'] - h.events['plant_start']) / 1e9
    res = {'run': 'soak', 'checks': [], 'plant_code': code, 'seconds': seconds,
           'commands_in_bag': len(rec['damping_command']), 'out_of_bounds': oob,
           'nonfinite': nonfinite, 'memory': memory, 'wall_s': wall,
           'plant': {k: plant.get(k) for k in (
               'states_published', 'commands_received', 'commands_lost', 'commands_rejected',
               'commands_clamped', 'commands_late', 'timeouts', 'missed_periods',
               'loop_rate_hz', 'latency_ms_median', 'latency_ms_p99', 'sim_time_s')},
           'controller': {k: ctl.get(k) for k in (
               'states_received', 'commands_sent', 'fallbacks', 'late_steps',
               'states_missed', 'solve_time_us_median', 'solve_time_us_p99',
               'step_time_us_p99', 'step_time_us_max')},
           'recorded': recorded}
    check(res, 'plant ran to its end', code == 0, f'exit code {code}')
    # the check is on every command; how many of the 1 kHz periods the machine lets the pair
    # answer is the machine's (two CPU hogs beside the run: 43 %), so the run need only
    # give a tenth of them to be a soak
    check(res, 'zero out-of-bounds, zero non-finite commands', oob == 0 and nonfinite == 0
          and len(rec['damping_command']) > SOAK_SHARE_FLOOR * seconds * 1000,
          f"{oob} / {nonfinite} of {len(rec['damping_command'])}")
    until_report = commands_until_report(rec)
    res['commands_after_the_plant_ended'] = len(rec['damping_command']) - until_report
    seen = (num(plant, 'commands_received') + num(plant, 'commands_lost')
            + num(plant, 'commands_superseded'))
    check(res, 'every command in the bag; the plant received or counted each as lost',
          seen <= until_report <= seen + UNSEEN_LOSSES
          and len(rec['damping_command']) == num(ctl, 'commands_sent'),
          f"plant {plant.get('commands_received')} + {plant.get('commands_lost')} lost of "
          f'{until_report} in the bag up to its last report; bag '
          f"{len(rec['damping_command'])} of {ctl.get('commands_sent')} sent")
    for name, m in memory.items():
        check(res, f'{name} memory flat', m['growth_kb'] < flat_limit_kb(seconds),
              f"{m['growth_kb']} kB from the second to the last fifth of the run "
              f"({m['rss_kb_early']} -> {m['rss_kb_late']} kB; fit {m['slope_kb_per_min']:.0f} "
              'kB/min)')
    return res


LONG_SOAK_S = 120.0     # s: its window starts at 24 s, past the warm-up (docs/faults.md: +8 kB)


def flat_limit_kb(seconds):
    """
    Return the growth a soak of ``seconds`` may show from its second to its last fifth.

    1024 kB for the long soak (``LONG_SOAK_S`` and more: the loop's memory is flat after
    its first 25 s); a shorter soak's window holds the warm-up's own growth (fresh clones'
    30 s soaks: the controller +1280 kB in one, +168 kB in another), so it is bounded at
    4096 kB there, and the long soak is the measure of a leak.
    """
    return 1024 if seconds >= LONG_SOAK_S else 4096


def memory_figures(samples):
    """
    Resident memory of a process over a run, from its (time, RSS, CPU) samples.

    The first fifth (start-up, first plant blocks) is left out; growth is the median RSS
    of the last fifth minus that of the second fifth.
    """
    rows = np.array(samples, float)
    t = (rows[:, 0] - rows[0, 0]) / 1e9
    fifth = np.minimum((5 * t / max(t[-1], 1e-9)).astype(int), 4)
    early, late = rows[fifth == 1, 1], rows[fifth == 4, 1]
    settled = fifth >= 1
    slope = np.polyfit(t[settled], rows[settled, 1], 1)[0] * 60.0 if settled.sum() > 2 else 0
    return {'rss_kb_early': int(np.median(early)), 'rss_kb_late': int(np.median(late)),
            'growth_kb': int(np.median(late) - np.median(early)),
            'rss_kb_max': int(rows[:, 1].max()), 'slope_kb_per_min': float(slope),
            'cpu_s': float(rows[-1, 2]), 'samples': int(len(rows)),
            'series_s_kb': [(round(float(a), 1), int(b)) for a, b in zip(t, rows[:, 1])]}


def run(name, out, prefix=None, domain=None, soak_seconds=120.0):
    """Run one fault run by name into ``out/name``; returns its result dict."""
    folder = os.path.join(out, name)
    if name == 'controller_restart':
        return run_controller_restart(folder, prefix, domain)
    if name == 'plant_restart':
        return run_plant_restart(folder, prefix, domain)
    if name.startswith('loss_'):
        return run_loss(folder, int(name[5:]) / 100.0, prefix, domain)
    if name == 'slow_step':
        return run_slow_step(folder, prefix, domain)
    if name == 'slow_step_lockstep':
        return run_slow_step(folder, prefix, domain, duration=3.0, mode='lockstep')
    if name == 'second_publisher':
        return run_second_publisher(folder, prefix, domain)
    if name == 'soak':
        return run_soak(folder, prefix, domain, soak_seconds)
    if name in ROGUES:
        return run_rogue(name, folder, prefix, domain)
    raise PolodeError(f'unknown run {name!r}; choose from {RUNS}')


def markdown(results):
    """Write the runs' checks, and sent against recorded per topic, as Markdown."""
    out = ['# Fault runs', '']
    for r in results:
        out += [f"## {r['run']}", '', '| check | ok | detail |', '|---|---|---|']
        out += [f"| {c['check']} | {'yes' if c['ok'] else 'NO'} | "
                f"{'the table below' if isinstance(c['detail'], list) else c['detail']} |"
                for c in r['checks']]
        table = r.get('sent_received')
        if table:
            out += ['', '| topic | sent (the nodes count) | in the bag |', '|---|---|---|']
            out += [f"| {row['topic']} | {row['sent']} | {row['in_bag']} |"
                    for row in table['rows']]
        if 'recorded' in r:
            out += ['', 'recorded: ' + ', '.join(f'{k} {v}' for k, v in r['recorded'].items())]
        out.append('')
    return '\n'.join(out)


def flood_cases(out, prefix=None, duration=20.0):
    """
    Run the loop (realtime DASS, 200 Hz) quiet and under a rogue flood, side by side.

    Both runs have the same processes (``fault_runs`` rogue runs ``quiet`` and ``flood``: a
    third process publishing 5 kHz of plausible states and of stamped and unstamped
    commands, or nothing); the table gives the share of periods the controller answered,
    the plant's round-trip latency, its windowed loop rate and the nodes' CPU.
    """
    rows = []
    for k, name in enumerate(('quiet', 'flood')):
        r = run_rogue(name, os.path.join(out, 'flood', name), prefix,
                      1 + (os.getpid() * 7 + 150 + k) % 200, duration)
        r.pop('memory_series', None)
        rows.append(r)
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, 'flood.json'), 'w', encoding='utf-8') as stream:
        json.dump(rows, stream, indent=2, default=str)
    lines = ['| loop | rogue sent (states / commands) | answered | passive periods | '
             'latency median / p99 [ms] | loop rate min [Hz] | longest gap [ms] | '
             'rogue values applied | CPU plant / controller [s] |',
             '|---|---|---|---|---|---|---|---|---|']
    for r in rows:
        sent = r['rogue_sent']
        cmds = sent.get('commands_stamped', 0) + sent.get('commands_unstamped', 0)
        mem = r['memory']
        lines.append(f"| {r['run']} | {sent.get('states', 0)} / {cmds} | "
                     f"{r['answered_fraction']:.3f} | {r['passive_periods']:g} | "
                     f"{r['latency_ms_median']:.2f} / {r['latency_ms_p99']:.2f} | "
                     f"{r['loop_rate_hz_min']:.1f} | {r['loop_gap_ms_max']:.1f} | "
                     f"{r['applied_from_rogue']} | {mem['plant'].get('cpu_s', 0):.1f} / "
                     f"{mem['controller'].get('cpu_s', 0):.1f} |")
    with open(os.path.join(out, 'flood.md'), 'w', encoding='utf-8') as stream:
        stream.write('\n'.join(lines) + '\n')
    print('\n'.join(lines))
    return 0


def main(argv=None):
    """Entry point: ``python test/harness/fault_runs.py [RUN ...]``."""
    parser = argparse.ArgumentParser(prog='fault_runs', description=__doc__.split('\n')[1])
    parser.add_argument('runs', nargs='*', metavar='RUN',
                        help='any of ' + ', '.join(RUNS) + ' (default: all)')
    parser.add_argument('--out', default=os.path.join('results', 'fault_runs'))
    parser.add_argument('--prefix', default=None, help='colcon install prefix of polode_ros')
    parser.add_argument('--domain', type=int, default=None)
    parser.add_argument('--soak-seconds', type=float, default=120.0)
    parser.add_argument('--json', action='store_true', help='print the results as JSON')
    parser.add_argument('--flood-bench', action='store_true',
                        help='only the loop under a 5 kHz rogue flood against the quiet loop')
    parser.add_argument('--flood-duration', type=float, default=20.0,
                        help='plant run of each flood case, s (the rogue: 4 s less)')
    args = parser.parse_args(argv)
    if args.flood_bench:
        return flood_cases(args.out, args.prefix, args.flood_duration)
    results = []
    try:
        for name in args.runs or RUNS:
            results.append(run(name, args.out, args.prefix, args.domain, args.soak_seconds))
    except PolodeError as err:
        print(f'fault_runs: error: {err}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, 'results.json'), 'w', encoding='utf-8') as stream:
        json.dump(results, stream, indent=2, default=str)
    lines = []
    for r in results:
        for c in r['checks']:
            lines.append(f"{r['run']}: {'ok  ' if c['ok'] else 'FAIL'} {c['check']}: "
                         f"{c['detail']}")
    with open(os.path.join(args.out, 'results.md'), 'w', encoding='utf-8') as stream:
        stream.write(markdown(results))
    print(json.dumps(results, indent=2, default=str) if args.json else '\n'.join(lines))
    return 0 if all(c['ok'] for r in results for c in r['checks']) else 1


if __name__ == '__main__':
    sys.exit(main())
