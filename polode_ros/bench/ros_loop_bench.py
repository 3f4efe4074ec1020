# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
``bench --ros-loop``: the realtime ROS loop against this machine's transport floor.

Usage::

    bench --ros-loop [--rate HZ ...] [--seconds S] [--executor events|single ...]
                     [--qos sensor_data|best_effort|reliable ...] [--floor-seconds S]
                     [--no-variants] [--out DIR]

For each executor x QoS x rate (by default both executors, the three QoS choices and 200,
500 and 1000 Hz) it runs, in this one run:

- the **floor**: a trivial echo between two rclpy processes (:mod:`.echo_floor`) with the
  same executor, QoS and rate;
- the **loop**: ``plant_sim`` (the DASS, realtime) and ``controller`` (the paper's
  successive LQR) as two processes for ``--seconds`` s, the plant measuring each state's
  round trip to its command.

Each row: the fraction of states answered within their own period, latency median / p99 /
p99.9, late commands (the plant applied the previous command over a period: its answer
had not come), CPU % of each process over the run, and the same figures of the floor, the
loop's p99 as a multiple of the floor's.  At the highest rate, with the first executor and
QoS given, the **variants** show what the messages per period (the force on its own topic,
the applied damping and the roll centre) cost and what one CPU per process, realtime
scheduling and the step budget buy.  The **controller step** table times the controller's
steps on the study's closed-loop states at the highest rate's period, the step p99 beside a plain
scipy CARE's p99 on the same linearizations, in the same run.  Writes ``bench.json`` and
``bench.md`` into DIR (``results/bench_ros_loop``).
"""

import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np

QOS_PARAMS = {   # node parameters of each QoS choice (both nodes take them, set explicitly)
    'sensor_data': {'state_qos': 'sensor_data', 'command_qos': 'reliable'},
    'best_effort': {'state_qos': 'sensor_data', 'command_qos': 'best_effort'},
    'reliable': {'state_qos': 'reliable', 'command_qos': 'reliable'},
}
VARIANTS = (   # (name, plant parameters, controller parameters), at the highest rate
    ('as the matrix (the plant reads commands reliably)', {}, {}),
    ('the force on its own topic (inputs_on topics: five messages)', {'inputs_on': 'topics'},
     {}),
    ('two messages fewer: no applied damping, no roll centre', {'applied_every': 0},
     {'roll_centre_every': 0}),
    ('one CPU each (cpu_affinity 0 / 1)', {'cpu_affinity': 0}, {'cpu_affinity': 1}),
    ('SCHED_FIFO 50, both (realtime_priority)', {'realtime_priority': 50},
     {'realtime_priority': 50}),
    ('no step budget (step_budget 0)', {}, {'step_budget': 0.0}),
    ('commands read best effort (plant command_qos best_effort, the realtime default; the '
     'controller writes reliably)', {'command_qos': 'best_effort'}, {}),
)


def ros_args(params):
    """Return the ``-p name:=value`` arguments of a parameter dict."""
    out = []
    for key, value in params.items():
        out += ['-p', f'{key}:={value}']
    return out


def floor(rate, seconds, executor, qos, domain):
    """Run the trivial echo at ``rate`` for ``seconds``; return the ping's, echo's figures."""
    from polode_ros.ros_tools.closed_loop import ros_environment
    env = ros_environment(domain)
    base = [sys.executable, '-m', 'polode_ros.bench.echo_floor']
    common = ['--executor', executor, '--qos', qos]
    echo = subprocess.Popen(base + ['echo'] + common, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL, text=True)
    try:
        ping = subprocess.run(base + ['ping', '--rate', str(rate), '--seconds', str(seconds)]
                              + common, env=env, capture_output=True, text=True,
                              timeout=seconds + 180, check=False)
    finally:
        echo.send_signal(2)
        try:
            out, _ = echo.communicate(timeout=20)
        except subprocess.TimeoutExpired:
            echo.kill()
            out, _ = echo.communicate()
    try:
        row = json.loads(ping.stdout.strip().splitlines()[-1])
    except (ValueError, IndexError):       # the ping did not report: say why, go on
        tail = (ping.stderr or '').strip().splitlines()
        return {'error': tail[-1] if tail else f'ping exited with {ping.returncode}'}
    try:
        row['echo_cpu_percent'] = json.loads(out.strip().splitlines()[-1])['cpu_percent']
    except (ValueError, IndexError, KeyError):
        row['echo_cpu_percent'] = float('nan')
    return row


def cpu_percent(samples, seconds):
    """Return the CPU % of a process over the steady part of a run (t, rss, cpu_s samples)."""
    arr = np.array(samples, float).reshape(-1, 3)
    if arr.shape[0] < 3:
        return float('nan')
    late = arr[arr[:, 0] >= arr[-1, 0] - 0.6 * seconds]
    if late.shape[0] < 2 or late[-1, 0] <= late[0, 0]:
        return float('nan')
    return float(100.0 * (late[-1, 2] - late[0, 2]) / (late[-1, 0] - late[0, 0]))


def loop(rate, seconds, executor, qos, domain, out, plant=None, controller=None):
    """Run the realtime closed loop; returns its row (figures of the plant's diagnostics)."""
    from polode_ros.ros_tools.closed_loop import run_closed_loop
    period = 1.0 / rate
    p_params = dict(QOS_PARAMS[qos], timing_mode='realtime', control_period=period,
                    duration=float(seconds), command_timeout=0.05, use_sim_time='false',
                    executor=executor, **(plant or {}))
    c_params = dict(QOS_PARAMS[qos], use_sim_time='false', executor=executor,
                    **(controller or {}))
    res = run_closed_loop('dass', out, domain=domain, timeout=seconds * 3 + 120,
                          extra_plant=ros_args(p_params), extra_controller=ros_args(c_params),
                          diagnostics_only=True)
    p = res['summary']['plant_reported']
    c = res['summary']['controller_reported']
    states = max(int(p['states_published']), 1)

    def num(d, key):
        return float(d[key]) if key in d else float('nan')
    return {'rate_hz': rate, 'executor': executor, 'qos': qos, 'states': states,
            'in_period_fraction': int(p.get('answered_in_period', 0)) / states,
            'latency_ms_median': num(p, 'latency_ms_median'),
            'latency_ms_p99': num(p, 'latency_ms_p99'),
            'latency_ms_p999': num(p, 'latency_ms_p999'),
            'late_commands': int(p['commands_late']) + int(p['timeouts']),
            'late_fraction': (int(p['commands_late']) + int(p['timeouts'])) / states,
            'missed_periods': int(p.get('missed_periods', 0)),
            'achieved_hz': num(p, 'loop_rate_hz'),
            'controller_step_us_p99': num(c, 'step_time_us_p99'),
            'controller_deadline_misses': int(c.get('deadline_misses', 0)),
            'plant_cpu_percent': cpu_percent(res['process_samples']['plant_sim'], seconds),
            'controller_cpu_percent': cpu_percent(res['process_samples']['controller'],
                                                  seconds)}


def controller_steps(rate):
    """Return the controller-step table at the loop's period (``bench.time_controller_steps``)."""
    from polode_ros.bench.controller_steps import time_controller_steps
    allowed = os.sched_getaffinity(0)
    os.sched_setaffinity(0, {max(allowed)})      # one core, as the node pinned would be
    try:
        return time_controller_steps(period=1.0 / rate, modes=('care_warm',))
    finally:
        os.sched_setaffinity(0, allowed)


def run(rates, seconds, executors, qoses, floor_seconds, variants, out, log=print,
        save=None):
    """
    Run the whole bench; returns its JSON-ready result.

    ``save(result)`` is called after every run with what is there so far (a long bench
    that stops keeps its rows).  Each loop and each floor has a ROS domain of its own
    (100 + k and 150 + k: Fast DDS's ports allow domains up to 232).
    """
    rows, var_rows, domain = [], [], 100
    result = {'seconds': seconds, 'floor_seconds': floor_seconds, 'matrix': rows,
              'variants': var_rows, 'controller_step': []}
    save = save or (lambda r: None)
    for rate in rates:
        for ex in executors:
            for qos in qoses:
                domain += 1
                row = loop(rate, seconds, ex, qos, domain,
                           os.path.join(out, f'loop_{rate}hz_{ex}_{qos}'))
                row['floor'] = floor(rate, floor_seconds, ex, qos, domain + 50)
                row['p99_over_floor'] = row['latency_ms_p99'] / row['floor'].get(
                    'latency_ms_p99', float('nan'))
                rows.append(row)
                log(line(row))
                save(result)
    if variants:
        rate, ex, qos = max(rates), executors[0], qoses[0]
        for name, plant, ctl in VARIANTS:
            domain += 1
            row = loop(rate, seconds, ex, qos, domain,
                       os.path.join(out, f'variant_{len(var_rows)}'), plant, ctl)
            row['variant'] = name
            var_rows.append(row)
            log(f'{name}: ' + line(row))
            save(result)
    result['controller_step'] = controller_steps(max(rates))
    return result


def line(r):
    """Return one row of the matrix as a short log line."""
    return (f"{r['rate_hz']} Hz {r['executor']} {r['qos']}: in period "
            f"{100 * r['in_period_fraction']:.2f} %, p99 {r['latency_ms_p99']:.3f} ms")


def _f(value, fmt):
    return 'n/a' if value is None or not np.isfinite(value) else format(value, fmt)


def table(result):
    """Return the Markdown tables of a result."""
    lines = ['| rate | executor | QoS | states | answered in period | latency median / p99 / '
             'p99.9 [ms] | late commands | CPU plant / controller [%] | controller step p99 '
             '[us] | floor: in period | floor median / p99 / p99.9 [ms] | floor CPU ping / echo '
             '[%] | loop p99 / floor p99 |', '|' + '---|' * 13]
    for r in result['matrix']:
        f = r.get('floor', {})
        lines.append(
            f"| {r['rate_hz']} Hz | {r['executor']} | {r['qos']} | {r['states']} | "
            f"{_f(100 * r['in_period_fraction'], '.2f')} % | "
            f"{_f(r['latency_ms_median'], '.3f')} / {_f(r['latency_ms_p99'], '.3f')} / "
            f"{_f(r['latency_ms_p999'], '.3f')} | {r['late_commands']} "
            f"({_f(100 * r['late_fraction'], '.2f')} %) | "
            f"{_f(r['plant_cpu_percent'], '.0f')} / {_f(r['controller_cpu_percent'], '.0f')} | "
            f"{_f(r['controller_step_us_p99'], '.0f')} | "
            f"{_f(100 * f.get('in_period_fraction', float('nan')), '.2f')} % | "
            f"{_f(f.get('latency_ms_median', float('nan')), '.3f')} / "
            f"{_f(f.get('latency_ms_p99', float('nan')), '.3f')} / "
            f"{_f(f.get('latency_ms_p999', float('nan')), '.3f')} | "
            f"{_f(f.get('cpu_percent', float('nan')), '.0f')} / "
            f"{_f(f.get('echo_cpu_percent', float('nan')), '.0f')} | "
            f"{_f(r['p99_over_floor'], '.2f')} |")
    if result['variants']:
        lines += ['', '| variant | rate | executor / QoS | answered in period | latency median / '
                  'p99 / p99.9 [ms] | late commands | CPU plant / controller [%] |',
                  '|' + '---|' * 7]
        for r in result['variants']:
            lines.append(
                f"| {r['variant']} | {r['rate_hz']} Hz | {r['executor']} / {r['qos']} | "
                f"{_f(100 * r['in_period_fraction'], '.2f')} % | "
                f"{_f(r['latency_ms_median'], '.3f')} / {_f(r['latency_ms_p99'], '.3f')} / "
                f"{_f(r['latency_ms_p999'], '.3f')} | {r['late_commands']} | "
                f"{_f(r['plant_cpu_percent'], '.0f')} / "
                f"{_f(r['controller_cpu_percent'], '.0f')} |")
    lines += ['', '| controller step | states | period | steps | step median / p99 [us] | '
              'linearize p99 | Riccati p99 | plain scipy CARE median / p99 [us] | Riccati paths '
              '| deadline misses |', '|' + '---|' * 10]
    for r in result['controller_step']:
        lines.append(
            f"| {r['case']} | {r['states']} | {r['period_ms']:g} ms | {r['steps']} | "
            f"{r['step_us_median']:.0f} / {r['step_us_p99']:.0f} | "
            f"{r['linearize_us_p99']:.0f} | {r['riccati_us_p99']:.0f} | "
            f"{_f(r.get('plain_scipy_care_us_median'), '.0f')} / "
            f"{_f(r.get('plain_scipy_care_us_p99'), '.0f')} | "
            f"{', '.join(f'{k} {v}' for k, v in sorted(r['paths'].items()))} | "
            f"{r['deadline_misses']} |")
    return '\n'.join(lines) + '\n'


def main(argv=None, machine_info=None):
    """Entry point of ``bench --ros-loop`` (``machine_info``: bench's, for the table)."""
    parser = argparse.ArgumentParser(prog='bench --ros-loop', description=__doc__.split('\n')[1])
    parser.add_argument('--rate', type=int, nargs='+', default=[200, 500, 1000])
    parser.add_argument('--seconds', type=float, default=60.0)
    parser.add_argument('--executor', nargs='+', choices=('events', 'single'),
                        default=['events', 'single'])
    parser.add_argument('--qos', nargs='+', choices=tuple(QOS_PARAMS),
                        default=list(QOS_PARAMS))
    parser.add_argument('--floor-seconds', type=float, default=10.0)
    parser.add_argument('--no-variants', action='store_true')
    parser.add_argument('--out', default=os.path.join('results', 'bench_ros_loop'))
    args = parser.parse_args(argv)
    if min(args.rate) <= 0 or args.seconds <= 0 or args.floor_seconds <= 0:
        parser.error('--rate, --seconds and --floor-seconds must be positive')
    os.makedirs(args.out, exist_ok=True)
    start = time.monotonic()
    machine = machine_info() if machine_info else {}

    def save(result):
        result['machine'], result['wall_s'] = machine, time.monotonic() - start
        part = os.path.join(args.out, 'bench.json.part')
        with open(part, 'w', encoding='utf-8') as stream:
            json.dump(result, stream, indent=2)
        os.replace(part, os.path.join(args.out, 'bench.json'))
    result = run(args.rate, args.seconds, args.executor, args.qos, args.floor_seconds,
                 not args.no_variants, args.out,
                 log=lambda s: print(s, file=sys.stderr, flush=True), save=save)
    save(result)
    text = table(result) + '\nmachine: ' + ', '.join(
        f'{k} {v}' for k, v in result['machine'].items()) + '\n'
    with open(os.path.join(args.out, 'bench.md'), 'w', encoding='utf-8') as stream:
        stream.write(text)
    print(text)
    return 0
