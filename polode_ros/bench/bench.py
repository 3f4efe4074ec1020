# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
``bench``: how many times faster than real time the offline scenarios run (one core).

Usage::

    bench [--repeat N] [--out DIR]
    bench --sweep [--spec SPEC] [--tasks N] [--external] [--out DIR]   (bench/sweep_bench.py)
    bench --spatial [--repeat N] [--out DIR]                  (bench/spatial_bench.py)
    bench --ros-loop [--rate HZ ...] [--seconds S] [--executor events|single ...]
                                                              (bench/ros_loop_bench.py)
    bench --take [--rounds N] [--out DIR]                     (bench/take_bench.py)

Pins the process to one CPU and BLAS to one thread, runs each 15 s scenario N times after a
warm-up (numba's compiled kernels are loaded from cache, not timed), and writes
``bench.json`` and ``bench.md`` (median and p99 of the wall time per run, real-time factor,
machine and versions) into DIR (``results/bench``).
"""

import argparse
import json
import os
import platform
import signal
import sys
import time

import numpy as np
from polode_ros.bench.controller_steps import (CONTROLLER_CASES, stats as _stats,
                                               time_controller_steps)

THREAD_VARS = ('OPENBLAS_NUM_THREADS', 'OMP_NUM_THREADS', 'MKL_NUM_THREADS')

SCENARIOS = ['scenario_free', 'scenario_mdss_locked']


def pin_one_thread(argv):
    """Re-run this command with BLAS on one thread if it is not (set before numpy loads)."""
    if all(os.environ.get(v) == '1' for v in THREAD_VARS):
        return
    env = dict(os.environ, **dict.fromkeys(THREAD_VARS, '1'))
    os.execve(sys.executable, [sys.executable, '-m', 'polode_ros.bench.bench'] + argv, env)


def machine_info():
    """Machine and library versions, printed with every benchmark table."""
    import numba
    import scipy
    return {'python': platform.python_version(), 'machine': platform.machine(),
            'processor': platform.processor() or platform.machine(),
            'cpus': os.cpu_count(), 'numpy': np.__version__, 'scipy': scipy.__version__,
            'numba': numba.__version__,
            'affinity': sorted(os.sched_getaffinity(0)) if hasattr(os, 'sched_getaffinity')
            else None}


def time_scenario(name, repeat):
    """Wall times (s) of ``repeat`` runs of a scenario's plant, after one warm-up run."""
    from polode_ros.simulation.scenario import load_scenario
    from polode_ros.simulation.simulate import ConstantDamping, simulate
    sc = load_scenario(name)
    policy = ConstantDamping(sc.damping)
    simulate(sc.mech, 0.5, sc.step, sc.force, policy)
    walls = []
    for _ in range(repeat):
        start = time.perf_counter()
        simulate(sc.mech, sc.duration, sc.step, sc.force, policy)
        walls.append(time.perf_counter() - start)
    return sc, np.array(walls)


def time_integrator_paths(n=300):
    """
    One ROS2 step through the compiled kernel (us per step), and its dense solves.

    ``solve`` is the kernel's hand-written small solve against numba's LAPACK
    ``np.linalg.solve`` on the same 4 x 4 system (us per call): why the kernel keeps it.
    """
    from polode_ros.mechanics.dynamics import Dynamics
    from polode_ros.models import load_model
    from polode_ros.simulation.excitation import SineForce
    from polode_ros.simulation.integrator import Ros2Integrator
    rows = []
    for model, u in (('half_car_dass', None), ('half_car_mdss', [1e8, 1e8, 3593.0, 3593.0])):
        mech = load_model(model)
        u = mech.u_nominal if u is None else np.array(u)
        force = SineForce(1, 0, 2000.0, 0.7)
        row = {'model': model}
        for path in ('step',):
            dyn = Dynamics(mech)
            integ = Ros2Integrator(dyn, 1e-3, force, force.rate)
            x = dyn.initial_state()
            step = getattr(integ, path)
            x = step(x, 0.0, u)
            times = []
            for k in range(n):
                start = time.perf_counter()
                x = step(x, k * 1e-3, u)
                times.append(time.perf_counter() - start)
            row[f'{path}_us_median'], row[f'{path}_us_p99'] = _stats(times)
        rows.append(row)
    rows.append(_solve_costs())
    return rows


def _solve_costs(n=20000):
    """Kernel ``solve`` against numba's LAPACK solve on a 4 x 4 system, us per call."""
    import numba as nb
    from polode_ros.mechanics import kernel

    @nb.njit(cache=True)
    def lapack(a, b, n):
        acc = 0.0
        for _ in range(n):
            acc += np.linalg.solve(a, b)[0, 0]
        return acc

    @nb.njit(cache=True)
    def loops(a, b, n):
        acc = 0.0
        for _ in range(n):
            acc += kernel.solve(a, b)[0, 0]
        return acc

    g = np.random.default_rng(0)
    a = g.normal(size=(4, 4)) + 4 * np.eye(4)
    b = g.normal(size=(4, 3))
    row = {'model': 'solve 4x4 (3 right-hand sides)'}
    for name, fn in (('lapack', lapack), ('kernel', loops)):
        fn(a, b, 10)
        start = time.perf_counter()
        fn(a, b, n)
        row[f'{name}_us'] = (time.perf_counter() - start) / n * 1e6
    return row


def time_closed_loops(rates=(200, 1000)):
    """Offline 15 s closed loops (successive LQR) at each control rate: x real time."""
    from polode_ros.control.factory import build_controller
    from polode_ros.mechanics.diagnostics import roll_frequency
    from polode_ros.models import load_model
    from polode_ros.simulation.excitation import SineForce
    from polode_ros.simulation.simulate import simulate
    from polode_ros.studies.paper_study import WindowedPolicy, load_study
    _, study = load_study()
    freq, _ = roll_frequency(load_model('half_car_dass'))
    force = SineForce(1, 0, 2000.0, freq)
    rows = []
    for case in study['scenarios']:
        if case['name'] not in CONTROLLER_CASES:
            continue
        mech = load_model(case['model'])
        for rate in rates:
            spec = dict(case['controller'], window=study['window'])
            ctl = build_controller(mech, spec)
            pre = None
            if 'pre_damping' in case:
                pre = mech.u_nominal.copy()
                for d, v in case['pre_damping'].items():
                    pre[mech.dampers.index(d)] = float(v)
            start = time.perf_counter()
            traj = simulate(mech, study['duration'], study['step'], force,
                            WindowedPolicy(ctl, pre, study['window'][0], []),
                            control_period=1.0 / rate, stop_on_failure=True)
            wall = time.perf_counter() - start
            rows.append({'case': case['name'], 'control_hz': rate,
                         'simulated_s': float(traj.t[-1]), 'wall_s': wall,
                         'real_time_factor': float(traj.t[-1]) / wall,
                         'completed': traj.failure is None})
    return rows


def ros_loop(rates=(200, 500, 1000), executors=('single_threaded',), duration=60.0,
             out='results/bench'):
    """
    Real-time ROS closed loop (DASS, successive LQR) at each rate and executor.

    Two processes on this machine (the launcher records only /diagnostics); the plant
    stamps each state, the controller answers with the stamp, the plant measures the
    latency on arrival.  Returns one row per run: achieved
    rate, latency median/p99, missed periods, CPU seconds and peak / first-10-s / last-10-s
    resident memory of each node.
    """
    from polode_ros.ros_tools.closed_loop import run_closed_loop
    rows = []
    for rate in rates:
        for ex in executors:
            period = 1.0 / rate
            res = run_closed_loop(
                'dass', os.path.join(out, f'ros_{rate}hz_{ex}'), domain=150 + len(rows),
                timeout=duration * 3 + 120,
                extra_plant=['-p', 'timing_mode:=realtime', '-p', f'control_period:={period}',
                             '-p', f'duration:={float(duration)}', '-p',
                             'command_timeout:=0.05', '-p', 'use_sim_time:=false'],
                extra_controller=['-p', 'use_sim_time:=false', '-p',
                                  'state_qos:=sensor_data'], diagnostics_only=True)
            p = res['summary']['plant_reported']
            row = {'rate_hz': rate, 'executor': ex,
                   'achieved_hz': float(p.get('loop_rate_hz', 'nan')),
                   'latency_ms_median': float(p.get('latency_ms_median', 'nan')),
                   'latency_ms_p99': float(p.get('latency_ms_p99', 'nan')),
                   'periods': int(p['states_published']),
                   'missed_periods': int(p.get('missed_periods', 0)),
                   'command_timeouts': int(p['timeouts']),
                   'answered_fraction': int(p['commands_applied']) / max(
                       int(p['states_published']), 1),
                   'answered_in_period_fraction': 1.0 - (
                       int(p['commands_late']) + int(p['timeouts'])) / max(
                       int(p['states_published']), 1)}
            row['on_time_fraction'] = 1.0 - row['missed_periods'] / max(row['periods'], 1)
            for name, smp in res['process_samples'].items():
                if smp:
                    arr = np.array(smp)
                    row[f'{name}_cpu_s'] = float(arr[-1, 2])
                    row[f'{name}_rss_peak_mb'] = float(arr[:, 1].max() / 1024)
            # memory over the run itself, from the nodes' own diagnostics (wall seconds
            # since the run started: the plant's sim time runs at wall pace)
            series = {'plant_sim': [], 'controller': []}
            t_run = None
            for stamp, statuses in res['summary']['diagnostics']:
                plant = statuses.get('polode plant_sim: loop')
                if plant and float(plant.get('sim_time_s', 0)) > 0 and t_run is None:
                    t_run = stamp - float(plant['sim_time_s']) * 1e9
                for name in series:
                    st = statuses.get(f'polode {name}: loop')
                    if st and 'rss_kb' in st and t_run is not None:
                        series[name].append(((stamp - t_run) / 1e9, int(st['rss_kb'])))
            for name, pts in series.items():
                arr = np.array(pts, float).reshape(-1, 2)
                if not arr.size:
                    continue
                first = arr[arr[:, 0] <= 10.0, 1]
                last = arr[arr[:, 0] >= arr[-1, 0] - 10.0, 1]
                row[f'{name}_rss_first10_mb'] = float(first.mean() / 1024) if first.size else None
                row[f'{name}_rss_last10_mb'] = float(last.mean() / 1024)
            rows.append(row)
    return rows


def installed_command(name, prefix, env):
    """
    Command line of node ``name``: ``ros2 run`` of a colcon install where there is one.

    With ``prefix``, ``env`` gets what the install's ``setup.bash`` would set (PYTHONPATH,
    AMENT_PREFIX_PATH); without, the node runs from this environment.
    """
    import glob

    from polode_ros.ros_tools.closed_loop import node_command
    if not prefix:
        return node_command(name)
    site = glob.glob(os.path.join(prefix, 'lib', 'python3*', 'site-packages'))
    env['PYTHONPATH'] = os.pathsep.join(site + [env.get('PYTHONPATH', '')])
    env['AMENT_PREFIX_PATH'] = os.pathsep.join([prefix, env.get('AMENT_PREFIX_PATH', '')])
    ros2 = os.path.join(os.path.dirname(sys.executable), 'ros2')
    if os.path.exists(ros2):
        return [ros2, 'run', 'polode_ros', name]
    return node_command(name, prefix)


def startup_time(cold=False, prefix=None, timeout=300.0):
    """
    Wall time from starting ``plant_sim`` (no arguments) to its first state message, s.

    ``cold`` points numba at an empty cache folder (``NUMBA_CACHE_DIR``), as a first start
    without ``precompile`` would be; otherwise the cache that set-up and install wrote.
    With ``prefix`` the executable of a colcon install runs, as ``ros2 run`` starts it.
    """
    import subprocess
    import tempfile

    import rclpy
    from rclpy.node import Node
    from sensor_msgs.msg import JointState

    from polode_ros.nodes import contract
    from polode_ros.ros_tools.closed_loop import ros_environment
    domain = 190 + int(cold)
    env = ros_environment(domain)
    os.environ.update({k: env[k] for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE')})
    command = installed_command('plant_sim', prefix, env)
    tmp = tempfile.mkdtemp(prefix='numba_cold_')
    if cold:
        env['NUMBA_CACHE_DIR'] = tmp
    rclpy.init()
    node = Node('polode_startup_probe')
    got = []
    node.create_subscription(JointState, contract.topic('state')['name'],
                             lambda m: got.append(time.monotonic()),
                             contract.qos_profile('state'))
    start = time.monotonic()
    proc = subprocess.Popen(command, env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        while not got and time.monotonic() - start < timeout and proc.poll() is None:
            rclpy.spin_once(node, timeout_sec=0.01)
    finally:
        os.killpg(proc.pid, signal.SIGINT)      # Ctrl-C: ros2 run and its node alike
        proc.wait(timeout=20)
        node.destroy_node()
        rclpy.try_shutdown()
    return got[0] - start if got else float('nan')


def default_loop(seconds=60.0, prefix=None):
    """
    Run both nodes with no arguments for ``seconds`` of real time; the roll they give.

    Returns the roll RMS and peak over the run (states recorded by a subscriber in this
    process) and the same figures of the passive DASS at nominal damping under the same
    force over the same span (the offline library run), for comparison.
    """
    import subprocess

    import rclpy
    from rclpy.node import Node
    from sensor_msgs.msg import JointState

    from polode_ros.models import load_model
    from polode_ros.nodes import contract
    from polode_ros.params.settings import PLANT, resolve
    from polode_ros.simulation.excitation import SineForce
    from polode_ros.simulation.simulate import ConstantDamping, simulate
    from polode_ros.ros_tools.closed_loop import ros_environment
    env = ros_environment(193)
    os.environ.update({k: env[k] for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE')})
    rclpy.init()
    node = Node('polode_default_loop_probe')
    phi = []
    node.create_subscription(
        JointState, contract.topic('state')['name'],
        lambda m: phi.append((contract.stamp_to_ns(m.header.stamp),
                              m.position[list(m.name).index('phi')])),
        contract.qos_profile('state'))
    procs = [subprocess.Popen(installed_command(n, prefix, env), env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              start_new_session=True) for n in ('plant_sim', 'controller')]
    try:
        start = time.monotonic()
        while not phi and time.monotonic() - start < 300.0:
            rclpy.spin_once(node, timeout_sec=0.05)
        if not phi:
            raise RuntimeError('default loop: no state within 300 s')
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
    finally:
        for p in procs:
            os.killpg(p.pid, signal.SIGINT)
            p.wait(timeout=20)
        node.destroy_node()
        rclpy.try_shutdown()
    arr = np.array(phi)
    t = (arr[:, 0] - arr[0, 0]) / 1e9
    v = resolve(PLANT, {})
    mech = load_model(v['model'])
    traj = simulate(mech, float(t[-1]), v['step'], SineForce(1, 0, v['excitation_amplitude'],
                                                             v['excitation_frequency']),
                    ConstantDamping(mech.u_nominal))
    ref = traj.x[:, mech.independent.index('phi')]
    return {'seconds': float(t[-1]), 'states': int(arr.shape[0]),
            'roll_rms_mrad': float(np.sqrt(np.mean(arr[:, 1] ** 2)) * 1e3),
            'roll_peak_mrad': float(np.max(np.abs(arr[:, 1])) * 1e3),
            'passive_roll_rms_mrad': float(np.sqrt(np.mean(ref ** 2)) * 1e3),
            'passive_roll_peak_mrad': float(np.max(np.abs(ref)) * 1e3)}


def main(argv=None):
    """Entry point of the ``bench`` executable."""
    rest = sys.argv[1:] if argv is None else list(argv)
    if rest[:1] == ['--sweep']:              # the runner's benchmark: both cores, its own args
        from polode_ros.bench import sweep_bench
        return sweep_bench.main(rest[1:])
    if rest[:1] == ['--ros-loop']:           # the realtime ROS loop against the floor
        from polode_ros.bench import ros_loop_bench
        pin_one_thread(rest)
        return ros_loop_bench.main(rest[1:], machine_info)
    if rest[:1] == ['--take']:               # what the publisher check costs a message
        from polode_ros.bench import take_bench
        pin_one_thread(rest)
        return take_bench.main(rest[1:], machine_info)
    if rest[:1] == ['--spatial']:            # the 3D engine's
        from polode_ros.bench import spatial_bench
        pin_one_thread(rest)
        return spatial_bench.main(rest[1:])
    modes = __doc__.split('Usage::')[1].split('Pins the process')[0]
    parser = argparse.ArgumentParser(
        prog='bench', description=__doc__.split('\n')[1].strip(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog='modes (each takes its own options; `bench --sweep --help` lists them):'
               + modes.rstrip())
    parser.add_argument('--repeat', type=int, default=5,
                        help='timed runs of each scenario after the warm-up (default 5)')
    parser.add_argument('--out', default=os.path.join('results', 'bench'),
                        help='folder of bench.json and bench.md (default results/bench)')
    parser.add_argument('--ros', action='store_true',
                        help='also the real-time ROS loop at 200, 500, 1000 Hz (minutes)')
    parser.add_argument('--ros-duration', type=float, default=60.0,
                        help='seconds of each --ros loop (default 60)')
    parser.add_argument('--rates', type=int, nargs='+', default=[200, 500, 1000],
                        help='rates of the --ros loop, Hz')
    parser.add_argument('--ros-only', action='store_true',
                        help='only the start-up time and the --ros loop')
    parser.add_argument('--prefix', default=None,
                        help='colcon install prefix: time the installed executables')
    args = parser.parse_args(argv)
    pin_one_thread(sys.argv[1:] if argv is None else list(argv))
    if hasattr(os, 'sched_setaffinity'):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    rows = []
    for name in ([] if args.ros_only else SCENARIOS):
        sc, walls = time_scenario(name, args.repeat)
        med, p99 = float(np.median(walls)), float(np.percentile(walls, 99))
        rows.append({'scenario': sc.name, 'model': sc.mech.name, 'duration_s': sc.duration,
                     'step_s': sc.step, 'runs': args.repeat, 'wall_median_s': med,
                     'wall_p99_s': p99, 'real_time_factor_median': sc.duration / med,
                     'step_us_median': med / (sc.duration / sc.step) * 1e6})
    ctl_rows = [] if args.ros_only else time_controller_steps()
    int_rows = [] if args.ros_only else time_integrator_paths()
    loop_rows = [] if args.ros_only else time_closed_loops()
    ros_rows = []
    startup = {}
    if args.ros or args.ros_only:   # processes on this machine: give them both cores back
        if hasattr(os, 'sched_setaffinity'):
            os.sched_setaffinity(0, set(range(os.cpu_count())))
        startup = {'warm_s': startup_time(False, args.prefix),
                   'cold_s': startup_time(True, args.prefix)}
        startup['default_loop'] = default_loop(args.ros_duration, args.prefix)
        ros_rows = ros_loop(rates=tuple(args.rates), duration=args.ros_duration, out=args.out)
    info = machine_info()
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, 'bench.json'), 'w', encoding='utf-8') as stream:
        json.dump({'machine': info, 'offline': rows, 'controller_step': ctl_rows,
                   'integrator_step': int_rows, 'closed_loop_offline': loop_rows,
                   'startup_to_first_state': startup, 'ros_loop': ros_rows}, stream, indent=2)
    lines = ['| scenario | model | step | wall median [s] | wall p99 [s] | x real time | '
             'us/step |', '|---|---|---|---|---|---|---|']
    for r in rows:
        lines.append(f"| {r['scenario']} | {r['model']} | {r['step_s'] * 1e3:g} ms | "
                     f"{r['wall_median_s']:.3f} | {r['wall_p99_s']:.3f} | "
                     f"{r['real_time_factor_median']:.1f} | {r['step_us_median']:.1f} |")
    lines += ['', '| controller step | states | dampers | Riccati | steps | median [us] | '
              'p99 [us] | linearize med/p99 | Riccati med/p99 | rest med | plain scipy CARE '
              'med/p99 |', '|---|---|---|---|---|---|---|---|---|---|---|']
    for r in ctl_rows:
        plain = (f"{r['plain_scipy_care_us_median']:.0f} / {r['plain_scipy_care_us_p99']:.0f}"
                 if 'plain_scipy_care_us_median' in r else '')
        lines.append(f"| {r['case']} | {r['states']} | {r['dampers_controlled']} | "
                     f"{r['riccati']} | {r['steps']} | {r['step_us_median']:.0f} | "
                     f"{r['step_us_p99']:.0f} | {r['linearize_us_median']:.0f} / "
                     f"{r['linearize_us_p99']:.0f} | {r['riccati_us_median']:.0f} / "
                     f"{r['riccati_us_p99']:.0f} | {r['rest_us_median']:.0f} | {plain} |")
    lines += ['', '| integrator step | compiled kernel median / p99 [us] |', '|---|---|']
    for r in int_rows:
        if 'step_us_median' in r:
            lines.append(f"| {r['model']} | {r['step_us_median']:.1f} / "
                         f"{r['step_us_p99']:.1f} |")
        else:
            lines.append(f"| {r['model']}: numba LAPACK / kernel loop [us] | "
                         f"{r['lapack_us']:.2f} / {r['kernel_us']:.2f} |")
    lines += ['', '| offline closed loop | control rate | simulated [s] | wall [s] | '
              'x real time |', '|---|---|---|---|---|']
    for r in loop_rows:
        lines.append(f"| {r['case']} | {r['control_hz']} Hz | {r['simulated_s']:.2f}"
                     f"{'' if r['completed'] else ' (left its range)'} | {r['wall_s']:.2f} | "
                     f"{r['real_time_factor']:.1f} |")
    if startup:
        d = startup['default_loop']
        lines += ['', f"start to first state: warm {startup['warm_s']:.2f} s, cold (empty "
                  f"kernel cache) {startup['cold_s']:.2f} s",
                  '', f"default loop (no arguments), {d['seconds']:.1f} s realtime, "
                  f"{d['states']} states: roll RMS {d['roll_rms_mrad']:.2f} mrad, peak "
                  f"{d['roll_peak_mrad']:.2f} mrad (passive at nominal damping: RMS "
                  f"{d['passive_roll_rms_mrad']:.2f}, peak {d['passive_roll_peak_mrad']:.2f})"]
    if ros_rows:
        lines += ['', '| ROS loop | answered | answered in its period | executor | achieved [Hz] '
                  '| on time | latency median / p99 [ms] | timeouts | CPU plant / controller [s] '
                  '| RSS peak plant / controller '
                  '[MB] | RSS first / last 10 s of the run, plant; controller [MB] |',
                  '|---|---|---|---|---|---|---|---|---|---|---|']
        for r in ros_rows:
            lines.append(
                f"| {r['rate_hz']} Hz | {100 * r['answered_fraction']:.2f} % | "
                f"{100 * r['answered_in_period_fraction']:.2f} % | {r['executor']} | "
                f"{r['achieved_hz']:.1f} | "
                f"{100 * r['on_time_fraction']:.2f} % | {r['latency_ms_median']:.3f} / "
                f"{r['latency_ms_p99']:.3f} | {r['command_timeouts']} | "
                f"{r.get('plant_sim_cpu_s', float('nan')):.1f} / "
                f"{r.get('controller_cpu_s', float('nan')):.1f} | "
                f"{r.get('plant_sim_rss_peak_mb', float('nan')):.0f} / "
                f"{r.get('controller_rss_peak_mb', float('nan')):.0f} | "
                f"{r.get('plant_sim_rss_first10_mb') or float('nan'):.1f} / "
                f"{r.get('plant_sim_rss_last10_mb', float('nan')):.1f}; "
                f"{r.get('controller_rss_first10_mb') or float('nan'):.1f} / "
                f"{r.get('controller_rss_last10_mb', float('nan')):.1f} |")
    lines.append('')
    lines.append('machine: ' + ', '.join(f'{k} {v}' for k, v in info.items()))
    text = '\n'.join(lines) + '\n'
    with open(os.path.join(args.out, 'bench.md'), 'w', encoding='utf-8') as stream:
        stream.write(text)
    print(text)
    return 0


if __name__ == '__main__':
    sys.exit(main())
