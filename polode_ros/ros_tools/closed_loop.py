# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
``closed_loop``: the closed loop as a user runs it, recorded and reported.

Starts ``plant_sim`` and ``controller`` as two separate processes with a scenario's
parameter file (``config/ros_<scenario>.yaml``; lockstep timing, simulated time on /clock),
records every contract topic into a rosbag2 (MCAP, as ``ros2 bag record`` in Jazzy;
``--storage sqlite3`` for the other), waits for the plant to finish, stops the controller
the way Ctrl-C does, and writes the report of :mod:`polode_ros.ros_tools.report` from the bag.

Usage::

    closed_loop [SCENARIO] [--out DIR] [--prefix INSTALL_PREFIX] [--domain ID]
                [--storage mcap|sqlite3]

SCENARIO is free, dass (the default: the paper's controlled DASS), mdss_2d or mdss_4d (the
paper's four-damper case, which leaves its range: the report says why), or track (the DASS
on tires over the bump of ``config/study_track.yaml``; the report adds the track's
figures) or mr (the same with MR dampers: a third process, ``mr_damper_driver``, turns the
controller's damping into the plant's coil currents).  Without
``--prefix`` the nodes
run as ``python -m polode_ros.nodes.<node>`` from this environment; with it, the executables
of a colcon install (``<prefix>/lib/polode_ros/<node>``) run, as ``ros2 run`` would.
Everything runs on its own ROS_DOMAIN_ID with localhost-only discovery.
"""

import argparse
import contextlib
import gc
import os
import shutil
import signal
import subprocess
import sys
import time

from polode_ros.errors import PolodeError
from polode_ros.models import resolve_config

SCENARIOS = ('free', 'dass', 'mdss_2d', 'mdss_4d', 'track', 'mr', 'estimator')
# the estimator's loop in lockstep (config/ros_estimator.yaml runs it in realtime)
PARAMS_FILES = {'estimator': 'ros_estimator_lockstep.yaml'}
STALL_S = 120.0     # s without a new state, once the run has begun: the loop is stuck


def node_command(name, prefix=None):
    """
    Command line that starts node ``name`` (plant_sim, controller, mr_damper_driver, ...).

    ``prefix`` is the package's colcon install prefix (``install/polode_ros``) or the
    workspace's (``install``, colcon's isolated layout: the package's is found under it).
    """
    if not prefix:
        return [sys.executable, '-m', f'polode_ros.nodes.{name}']
    for top in (prefix, os.path.join(prefix, 'polode_ros')):
        path = os.path.join(top, 'lib', 'polode_ros', name)
        if os.path.isfile(path):
            return [path]
    raise PolodeError(f'--prefix {prefix}: no lib/polode_ros/{name} under it or under its '
                      'polode_ros/ (give the colcon install prefix, install/polode_ros)')


def ros_environment(domain):
    """Environment for the nodes: own domain, localhost discovery, BLAS on one thread."""
    env = dict(os.environ)
    env.update({'ROS_DOMAIN_ID': str(domain), 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
                'OPENBLAS_NUM_THREADS': '1', 'OMP_NUM_THREADS': '1', 'MKL_NUM_THREADS': '1'})
    return env


def process_sample(pid):
    """(RSS in kB, CPU seconds) of a running process from /proc, or None."""
    try:
        with open(f'/proc/{pid}/status', encoding='ascii') as stream:
            rss = next(int(line.split()[1]) for line in stream if line.startswith('VmRSS:'))
        with open(f'/proc/{pid}/stat', encoding='ascii') as stream:
            fields = stream.read().rsplit(')', 1)[1].split()
        ticks = os.sysconf('SC_CLK_TCK')
        return rss, (int(fields[11]) + int(fields[12])) / ticks
    except (OSError, StopIteration, ValueError, IndexError):
        return None


def contract_publisher(key):
    """Who publishes a contract topic."""
    from polode_ros.nodes import contract
    return contract.topic(key)['publisher']


@contextlib.contextmanager
def frozen_heap():
    """
    Keep the garbage collector off what exists now while the block runs.

    A recorder in a process whose heap is large (a test process holding what every earlier
    test imported) stalls 0.1-0.3 s in each full collection: long enough for a best-effort
    subscription to lose states.  What exists now is never garbage of the run: frozen, the
    collector does not walk it.
    """
    gc.collect()
    gc.freeze()
    try:
        yield
    finally:
        gc.unfreeze()


def run_closed_loop(scenario='dass', out=None, prefix=None, domain=None, timeout=900.0,
                    extra_plant=(), extra_controller=(), diagnostics_only=False,
                    storage='mcap', extra_driver=(), say=None, on_start=None):
    """
    Run, record and report one scenario; returns a dict with paths and counts.

    ``diagnostics_only`` records /diagnostics alone and skips the report: the benchmark's
    mode, where a recorder of every topic would be a third busy process on the machine.
    ``say(text)`` is told of each stage (nodes started, the run's progress every 5 s, the
    report), with the seconds since the start.  ``on_start(processes)`` is called once the
    plant has started, with every node's ``subprocess.Popen`` by name (a test's disturbance).
    """
    if scenario not in SCENARIOS:
        raise PolodeError(f'unknown scenario {scenario!r}; choose one of {SCENARIOS}')
    began = time.monotonic()

    def tell(text):
        if say is not None:
            say(f'{text} ({time.monotonic() - began:.1f} s)')
    with frozen_heap():      # the recorder runs in this process (a test's, a bench's)
        return _run(scenario, out, prefix, domain, timeout, extra_plant, extra_controller,
                    diagnostics_only, storage, extra_driver, tell, on_start)


def _run(scenario, out, prefix, domain, timeout, extra_plant, extra_controller,
         diagnostics_only, storage, extra_driver, tell, on_start):
    """:func:`run_closed_loop`'s run."""
    params = resolve_config(PARAMS_FILES.get(scenario, f'ros_{scenario}.yaml'))
    estimator = scenario == 'estimator'
    out = out or os.path.join('results', f'closed_loop_{scenario}')
    bag = os.path.join(out, 'bag')
    if os.path.exists(bag):
        shutil.rmtree(bag)
    os.makedirs(out, exist_ok=True)
    domain = int(domain if domain is not None else 1 + os.getpid() % 200)
    env = ros_environment(domain)
    os.environ.update({k: env[k] for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE')})
    import rclpy
    from rclpy.node import Node

    from polode_ros.ros_tools.recorder import BagRecorder
    rclpy.init()
    from rclpy.experimental import EventsExecutor
    node = Node('polode_recorder')
    # the recorder takes about 18 000 messages in a DASS run: rclpy's single-threaded
    # spin_once cost it 11 s of CPU and the lockstep run 15 s, the EventsExecutor's 5 s and
    # 9 s (this machine's two cores are shared by three processes)
    executor = EventsExecutor()
    executor.add_node(node)
    from polode_ros.ros_tools.recorder import RECORDED
    recorder = BagRecorder(node, bag, ('diagnostics',) if diagnostics_only else RECORDED,
                           mode='lockstep', storage=storage)
    names = ('plant_sim', 'controller') + (('mr_damper_driver',) if scenario == 'mr' else ()) \
        + (('state_estimator',) if estimator else ())
    if estimator:       # the controller on the estimate (the standard remap)
        from polode_ros.nodes import contract
        state = contract.topic('state')['name']
        extra_controller = ['-r', f'{state}:={state}_estimate', *extra_controller]
    logs = {name: open(os.path.join(out, f'{name}.log'), 'w', encoding='utf-8')
            for name in names}
    ctl = subprocess.Popen(node_command('controller', prefix)
                           + ['--ros-args', '--params-file', params, *extra_controller],
                           env=env, stdout=logs['controller'], stderr=subprocess.STDOUT)
    procs = {'controller': ctl}
    if scenario == 'mr':
        procs['mr_damper_driver'] = subprocess.Popen(
            node_command('mr_damper_driver', prefix)
            + ['--ros-args', '--params-file', params, *extra_driver],
            env=env, stdout=logs['mr_damper_driver'], stderr=subprocess.STDOUT)
    if estimator:
        procs['state_estimator'] = subprocess.Popen(
            node_command('state_estimator', prefix)
            # its estimate's readers: the controller and the recorder
            + ['--ros-args', '--params-file', params, '-p', 'start_subscribers:=2'],
            env=env, stdout=logs['state_estimator'], stderr=subprocess.STDOUT)
    tell(f"started {', '.join(procs)} ({os.path.basename(params)}); waiting for their topics")
    # the recorder must hear the controller's (and driver's) topics before the plant starts
    wait = time.monotonic()
    wanted = [recorder.subs[k] for k, key in enumerate(recorder.keys)
              if set(procs) & {p.strip().split(' ')[0]
                               for p in contract_publisher(key).split(',')}]
    while any(s.get_publisher_count() == 0 for s in wanted):
        executor.spin_once(timeout_sec=0.05)
        if any(p.poll() is not None for p in procs.values()):
            break
        if time.monotonic() - wait > 900.0:     # a first start compiles the kernels
            raise PolodeError('the controller did not come up within 900 s')
    # the state's subscribers: the controller, the driver, the recorder
    need = 1 if diagnostics_only else len(procs) + 1 - (2 if estimator else 0)
    # the estimator's inputs: the estimator (and the recorder) each hear the first of them
    readers = ['-p', f'start_reader_subscribers:={1 if diagnostics_only else 2}'] \
        if estimator else []
    plant = subprocess.Popen(node_command('plant_sim', prefix)
                             + ['--ros-args', '--params-file', params, '-p',
                                f'start_subscribers:={need}', *readers,
                                *extra_plant],
                             env=env, stdout=logs['plant_sim'], stderr=subprocess.STDOUT)
    start = time.monotonic()
    tell(f"{', '.join(procs)} up; plant_sim started, recording into {bag}")
    if on_start is not None:
        on_start(dict(procs, plant_sim=plant))
    samples = {'plant_sim': [], 'controller': []}
    next_sample, next_tell = start, start + 5.0
    state_topic = recorder.keys.index('state') if 'state' in recorder.keys else None
    seen, moved = 0, start       # states recorded, and when that count last moved
    try:
        while plant.poll() is None:
            executor.spin_once(timeout_sec=0.05)
            now = time.monotonic()
            if state_topic is not None:
                stamps = recorder.counts[recorder.subs[state_topic].topic_name]
                if stamps != seen:
                    seen, moved = stamps, now
                elif seen and now - moved > STALL_S:
                    # a lockstep loop waits for each answer without bound: one that never
                    # comes (a message lost to a reader matched late) is said, not sat out
                    raise PolodeError(f'no state for {STALL_S:.0f} s after {seen}: the loop '
                                      f"waits for an answer; see {os.path.join(out, '*.log')}")
            if now >= next_tell and state_topic is not None:
                next_tell = now + 5.0
                tell(f'running: {seen} states recorded')
            if now >= next_sample:
                next_sample = now + 1.0
                for name, proc in (('plant_sim', plant), ('controller', ctl)):
                    got = process_sample(proc.pid)
                    if got is not None:
                        samples[name].append((now - start,) + got)
            if time.monotonic() - start > timeout:
                raise PolodeError(f'the plant did not finish within {timeout} s')
            for name, proc in procs.items():
                if proc.poll() is not None:
                    raise PolodeError(f'the {name} exited early (code {proc.returncode}); see '
                                      f"{os.path.join(out, name + '.log')}")
        drain = time.monotonic()
        while time.monotonic() - drain < 0.5:
            executor.spin_once(timeout_sec=0.05)
    finally:
        for proc in procs.values():
            if proc.poll() is None:
                proc.send_signal(signal.SIGINT)
                try:
                    proc.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    proc.kill()
        if plant.poll() is None:
            plant.kill()
        end = time.monotonic()
        while time.monotonic() - end < 0.3:
            executor.spin_once(timeout_sec=0.05)
        counts = recorder.close()
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
        for f in logs.values():
            f.close()
    if plant.returncode not in (0, 3):
        log = os.path.join(out, 'plant_sim.log')
        raise PolodeError(f'plant_sim failed (code {plant.returncode}); see {log}')
    tell(f'run done: {sum(counts.values())} messages recorded; the report')
    from polode_ros.ros_tools import report
    paths = {name: os.path.join(out, f'{name}.log') for name in names}
    if diagnostics_only:
        msgs = report.read_bag(bag)
        summary = {key: report.merged(
            report.diag_values(msgs['diagnostics'], f'polode {name}')[0],
            report.final_counts(paths[name], report.FINAL_LINE[name]))
            for key, name in (('plant_reported', 'plant_sim'),
                              ('controller_reported', 'controller'))}
        summary['diagnostics'] = [(stamp, {st.name: {kv.key: kv.value for kv in st.values}
                                           for st in arr.status})
                                  for stamp, arr in msgs['diagnostics']]
    else:
        summary = report.write_report(bag, out, logs=paths)
    return {'bag': bag, 'out': out, 'recorded': counts, 'summary': summary,
            'process_samples': samples,
            'plant_code': plant.returncode, 'controller_code': ctl.returncode,
            'driver_code': procs['mr_damper_driver'].returncode if scenario == 'mr' else None,
            'wall_s': time.monotonic() - start}


def main(argv=None):
    """Entry point of the ``closed_loop`` executable."""
    parser = argparse.ArgumentParser(prog='closed_loop', description=__doc__.split('\n')[1])
    parser.add_argument('scenario', nargs='?', default='dass', choices=SCENARIOS)
    parser.add_argument('--out', default=None)
    parser.add_argument('--prefix', default=None, help='colcon install prefix of polode_ros')
    parser.add_argument('--domain', type=int, default=None)
    parser.add_argument('--storage', default='mcap', choices=('mcap', 'sqlite3'),
                        help="rosbag2 storage plugin (mcap: Jazzy's default)")
    args = parser.parse_args(argv)
    try:
        res = run_closed_loop(args.scenario, args.out, args.prefix, args.domain,
                              storage=args.storage,
                              say=lambda text: print(f'closed_loop: {text}', file=sys.stderr,
                                                     flush=True))
    except PolodeError as err:
        print(f'closed_loop: error: {err}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    print(f"bag: {res['bag']} ({sum(res['recorded'].values())} messages)")
    print(f"report: {res['out']}/table.md")
    judged = res['summary'].get('verdict')
    if judged:
        print(f"verdict: {judged['text']}")
    with open(os.path.join(res['out'], 'table.md'), encoding='utf-8') as stream:
        print(stream.read())
    return 0


if __name__ == '__main__':
    sys.exit(main())
