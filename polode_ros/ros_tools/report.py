# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
``report``: the §4.2 report of a run recorded on the contract's topics.

Usage::

    report BAG [--out DIR] [--name NAME]

BAG is a rosbag2 folder (sqlite3 or mcap) recorded from these topics -- by ``closed_loop``
or by ``ros2 bag record /polode/state /polode/external_force /polode/applied_damping
/polode/damping_command /polode/roll_centre /diagnostics`` (a test-track run adds
``/polode/frame_acceleration /polode/road``).  The model is the one the plant's diagnostics
name (``hardware_id``).  The report has the same figures and table as ``study paper`` (for
the one case in the bag) plus the message counts; for a model on tires it adds the figures
of ``study track`` (:func:`polode_ros.simulation.metrics.track_metrics`), computed from the
recorded states and inputs (one sample per control period).
"""

import argparse
import json
import os
import sys

import numpy as np
from polode_ros.control.base import Command
from polode_ros.control.slqr import yardstick_reference
from polode_ros.errors import PolodeError
from polode_ros.mechanics.dynamics import report as dynamics_report
from polode_ros.models import load_model
from polode_ros.nodes import contract
from polode_ros.simulation.analysis import series
from polode_ros.simulation.metrics import track_metrics, window_metrics
from polode_ros.simulation.simulate import Trajectory
from polode_ros.studies import plots
from polode_ros.studies.paper_study import load_study, table
from rosbags.rosbag2 import Reader
from rosbags.typesys import get_typestore, Stores


def read_bag(path):
    """Messages of the contract topics in a bag, deserialized, grouped by contract key."""
    store = get_typestore(Stores.ROS2_JAZZY)
    out = {k: [] for k in contract.load_contract()['topics']}
    try:
        with Reader(path) as reader:
            names = {c.topic: contract.key_of(c.topic) for c in reader.connections}
            conns = [c for c in reader.connections if names[c.topic] is not None]
            for conn, stamp, raw in reader.messages(connections=conns):
                out[names[conn.topic]].append((stamp, store.deserialize_cdr(raw,
                                                                            conn.msgtype)))
    except Exception as err:   # noqa: BLE001 - any unreadable bag: one line
        raise PolodeError(f'{path}: cannot read the bag: {err}') from None
    return out


def diag_values(msgs, prefix):
    """Last key/values and hardware id of the diagnostics statuses whose name starts so."""
    last = {}
    model = None
    for _, arr in msgs:
        for st in arr.status:
            if st.name.startswith(prefix):
                last = {kv.key: kv.value for kv in st.values}
                model = st.hardware_id or model
    return last, model


# the line a node ends with, its counts after it (ros_params.counts_text writes them)
FINAL_LINE = {'plant_sim': 'run finished: ', 'controller': 'stopped: '}


def final_counts(path, marker):
    """
    Return the counts of the last ``marker`` line in a node's log (empty when none).

    The record of a run's end a node writes itself (the plant's ``run finished:``, the
    controller's ``stopped:``): its diagnostics in a bag can miss the last reports (a
    plant behind its clock under load starves its 4 Hz timer; a recorder that stalls past
    the plant's 0.5 s flush misses its final report: a fresh clone's lockstep MR run had 599
    of its 600 commands in the bag's last report).
    """
    if not os.path.exists(path):
        return {}
    with open(path, encoding='utf-8', errors='replace') as stream:
        lines = [line for line in stream if marker in line]
    if not lines:
        return {}
    pairs = (item.strip().rsplit(' ', 1) for item in
             lines[-1].split(marker, 1)[1].split(','))
    return {p[0]: p[1] for p in pairs if len(p) == 2}


def merged(reported, logged):
    """
    Return a node's last diagnostics values with its log's final counts merged in.

    Each count is cumulative, so the larger of the two is the later: the log's where the
    bag missed the last reports, the bag's where something was counted after the log line
    (a late answer the plant refused while it drained).
    """
    out = dict(reported)
    for key, value in logged.items():
        try:
            out[key] = value if float(value) >= float(out.get(key, '-inf')) else out[key]
        except ValueError:
            out[key] = value
    return out


def state_vector(mech, msg):
    """
    Return (x, q) of a JointState in the contract's layout (a state or a state estimate).

    ``x`` = (q_i, q_dot_i, z): the independent coordinates, their rates, the internal states
    by label (a lag's applied damping, an MR damper's z, e, i; the model's start where the
    message has none); ``q`` every coordinate.
    """
    names = list(msg.name)
    pos = np.asarray(msg.position, float)
    order = [names.index(c) for c in mech.coordinates]
    q = pos[order]
    qdot = np.asarray(msg.velocity, float)[order]
    z = np.array(mech.z0, float)
    for j, label in enumerate(mech.state_labels):
        if label in names:
            z[j] = pos[names.index(label)]
    return np.concatenate([q[mech.ind], qdot[mech.ind], z]), q


def estimation_errors(mech, msgs):
    """
    Return the state estimate's errors against the true state at the estimates' stamps.

    None without estimates; else a dict: ``samples`` (estimates whose stamp has a
    true state), ``rms`` (the estimation error's RMS per state, :meth:`.Mechanism.
    state_names`), ``nees_mean`` (the mean NEES of the coordinates and their rates, from
    ``polode/state_covariance`` of the same stamp: the internal states are left out, their
    variance may be 0) and ``nees_bounds_95``, the two-sided 95 % chi-square bounds of that
    mean for a consistent estimate (samples taken as independent); ``no_state``, the
    messages that said the estimator had no state (no positions: a sensor was missing).
    """
    from scipy.stats import chi2
    if not msgs.get('state_estimate'):
        return None
    truth = {contract.stamp_to_ns(m.header.stamp): state_vector(mech, m)[0]
             for _, m in msgs['state']}
    covs = {}
    for _, m in msgs.get('state_covariance', []):
        ns = contract.parse_command_label(m.layout.dim[0].label) if m.layout.dim else None
        n = int(m.layout.dim[0].size) if m.layout.dim else 0
        if ns is not None and len(m.data) == n * n:
            covs[ns] = np.asarray(m.data, float).reshape(n, n)
    dof = 2 * mech.ni
    errors, nees, no_state = [], [], 0
    for _, m in msgs['state_estimate']:
        ns = contract.stamp_to_ns(m.header.stamp)
        if not len(m.position):
            no_state += 1
            continue
        if ns not in truth:
            continue
        e = state_vector(mech, m)[0] - truth[ns]
        errors.append(e)
        if ns in covs:
            nees.append(float(e[:dof] @ np.linalg.solve(covs[ns][:dof, :dof], e[:dof])))
    if not errors:
        return {'samples': 0, 'no_state': no_state}
    rms = np.sqrt(np.mean(np.square(errors), axis=0))
    out = {'samples': len(errors), 'no_state': no_state,
           'rms': dict(zip(mech.state_names(), map(float, rms)))}
    if nees:
        k = len(nees)
        out.update(nees_mean=float(np.mean(nees)), nees_samples=k, nees_dof=dof,
                   nees_bounds_95=(float(chi2.ppf(0.025, k * dof) / k),
                                   float(chi2.ppf(0.975, k * dof) / k)))
    return out


def estimation_table(est):
    """Return :func:`estimation_errors`' figures as a Markdown section."""
    gone = (f"; {est['no_state']} times no state: a sensor was missing"
            if est.get('no_state') else '')
    out = (f"## The state estimate against the true state ({est['samples']} estimates{gone})"
           '\n\n| state | error RMS |\n|---|---|\n')
    out += ''.join(f'| {name} | {value:.4g} |\n' for name, value in est['rms'].items())
    if 'nees_mean' in est:
        lo, hi = est['nees_bounds_95']
        out += (f"\nMean NEES of the coordinates and rates: {est['nees_mean']:.3f} "
                f"({est['nees_dof']} states, {est['nees_samples']} estimates; a consistent "
                f'estimate lies within [{lo:.3f}, {hi:.3f}] at 95 %).\n')
    return out


def trajectory_from_bag(msgs, model=None):
    """Rebuild a :class:`Trajectory` (one sample per state message) and the commands."""
    plant_diag, plant_model = diag_values(msgs['diagnostics'], 'polode plant_sim')
    ctl_diag, ctl_model = diag_values(msgs['diagnostics'], 'polode controller')
    model = model or plant_model or ctl_model
    if model is None:
        raise PolodeError('the bag names no model (no plant diagnostics); give --model')
    mech = load_model(model)
    states = sorted(((contract.stamp_to_ns(m.header.stamp), m) for _, m in msgs['state']),
                    key=lambda s: s[0])
    if not states:
        raise PolodeError('the bag holds no state messages')
    # the model's input vector at each state: point force, frame acceleration, road
    inputs = {}

    def put(ns, index, values):
        inputs.setdefault(ns, np.zeros(mech.n_inputs))[index] = values
    for key, k in contract.model_inputs(mech):
        d = mech.force_dirs[k]
        for _, m in msgs.get(key, []):
            v = contract.input_vector(key, m)
            put(contract.stamp_to_ns(m.header.stamp), k, v.x * d[0] + v.y * d[1])
    keys = dict(contract.model_inputs(mech))
    for _, m in msgs['state']:          # inputs a state carries (plant inputs_on state)
        for key, value in contract.state_inputs(m.name, m.effort, tuple(keys)).items():
            put(contract.stamp_to_ns(m.header.stamp), keys[key], value)
    nf, nw = len(mech.forces), len(mech.roads)
    for _, m in msgs.get('road', []):
        ns = contract.parse_command_label(m.layout.dim[0].label) if m.layout.dim else None
        if ns is not None and len(m.data) == 2 * nw:
            put(ns, slice(nf, nf + 2 * nw), np.asarray(m.data, float))
    applied = {}
    for _, m in msgs['applied_damping']:
        ns = contract.parse_command_label(m.layout.dim[0].label) if m.layout.dim else None
        if ns is not None:
            applied[ns] = np.asarray(m.data, float)
    commands = {}
    for _, m in msgs['damping_command']:
        ns = contract.parse_command_label(m.layout.dim[0].label) if m.layout.dim else None
        if ns is not None:
            commands[ns] = np.asarray(m.data, float)
    t, x, u, f, qd = [], [], [], [], []
    last_u = mech.u_nominal.copy()
    ns0 = states[0][0]      # plant time 0: lockstep stamps are plant time, realtime ROS time
    if 'first_divergence_s' in plant_diag:     # the run up to where it left its range
        end = ns0 + int(round(float(plant_diag['first_divergence_s']) * 1e9))
        states = [s for s in states if s[0] <= end]
    for ns, m in states:
        t.append((ns - ns0) / 1e9)
        xk, q = state_vector(mech, m)
        x.append(xk)
        # the damping the plant applied from this state on; where the bag has none (the last
        # state, or a bag without /polode/applied_damping) the command, else the last one
        last_u = applied.get(ns, last_u) if applied else commands.get(ns, last_u)
        u.append(last_u)
        f.append(inputs.get(ns, np.zeros(mech.n_inputs)))
        qd.append(q[mech.dep])
    failure = plant_diag.get('failure')
    traj = Trajectory(mech, np.array(t), np.array(x), np.array(u), np.array(f), np.array(qd),
                      None if failure in (None, 'none') else failure)
    cmds = [((ns - ns0) / 1e9, commands[ns]) for ns, _ in states if ns in commands]
    return traj, cmds, plant_diag, ctl_diag


def divergence_note(mech, traj):
    """
    Why a run left its range, as the static analysis of its model tells.

    A saddle of the reduced potential at the static equilibrium (``study stability``) is
    something no damping holds; a stable model that left its range did so dynamically.
    """
    from polode_ros.mechanics.stability import stability
    res = stability(mech)
    lam = ', '.join(f'{v:.4g}' for v in res['eigenvalues'])
    head = (f'**Why it failed.** The plant left its range at {traj.t[-1]:.2f} s '
            f'({traj.failure}).  ')
    if res['stable']:
        return head + (f'{mech.name} is statically stable (potential Hessian eigenvalues '
                       f'{lam}): the excursion was dynamic.')
    return head + (
        f'At its static equilibrium the reduced potential Hessian of {mech.name} has the '
        f'eigenvalues {lam} (in {", ".join(res["independent"])}): a saddle.  Dampers add no '
        'stiffness, so no damping law, semi-active or passive, holds it; a spring of '
        f'k* = {res.get("k_star", float("nan")):.4g} N/m in parallel with each tunable damper '
        f'would (`python -m polode_ros.study stability {mech.name} --json`; the model '
        'half_car_mdss_stiff has 1.5 k*).')


# what makes a run degraded, by node: the loop's fault handling acted (docs/faults.md: "Faults and
# bad input") -- the plant's passive periods, the controller's fallbacks (its "no
# authority" decisions are the law, counted apart), stale states, restarts and answers to a
# source without a state, the MR driver's stale commands, the estimator's restarts
DEGRADING = {'plant_sim': ('timeouts',),
             'controller': ('fallbacks', 'stale_timeouts', 'source_restarts',
                            'states_unavailable'),
             'mr_damper_driver': ('stale_timeouts',), 'state_estimator': ('resets',)}


def _count(value):
    try:
        return int(float(value))
    except (TypeError, ValueError):
        return 0


def verdict(msgs, traj, final=None):
    """
    Return the run's verdict: ``clean``, ``degraded`` or ``failed``, with what and when.

    A run failed when the mechanism left its range (``traj.failure``, or a divergence the
    plant counted); it is degraded when a :data:`DEGRADING` count rose anywhere.  Each
    rise is located between the two diagnostics reports it fell between (their stamps, in
    s from the first state: simulated time in lockstep), a rise only the node's final
    counts (``final``: node -> counts) show after the last report.

    Returns
    -------
    dict
        ``verdict``; ``events``, each ``{'node', 'count', 'by', 'from_s', 'to_s'}``
        (``to_s`` None: up to the run's end); ``text``, one line for a table and a console.

    """
    states = [contract.stamp_to_ns(m.header.stamp) for _, m in msgs.get('state', [])]
    t0 = min(states) if states else 0
    final = final or {}
    events = []
    for node, keys in DEGRADING.items():
        series = sorted(((contract.stamp_to_ns(arr.header.stamp),
                          {kv.key: kv.value for kv in st.values})
                         for _, arr in msgs.get('diagnostics', []) for st in arr.status
                         if st.name.startswith(f'polode {node}')), key=lambda r: r[0])
        before, since = dict.fromkeys(keys, 0), t0
        for ns, values in series:
            for key in keys:
                now = _count(values.get(key))
                if now > before[key]:
                    _add(events, node, key, now - before[key], since, ns, t0)
                before[key] = max(before[key], now)
            since = ns
        for key in keys:
            now = _count(final.get(node, {}).get(key))
            if now > before[key]:
                _add(events, node, key, now - before[key], since, None, t0)
    divergences = _count(final.get('plant_sim', {}).get('divergences'))
    if traj.failure is not None or divergences:
        word = 'failed'
        why = (f'the mechanism left its range at {traj.t[-1]:.2f} s' if traj.failure
               is not None else f'{divergences} divergences (the plant reset)')
    else:
        word = 'degraded' if events else 'clean'
        why = ''
    parts = [why] if why else []
    parts += [f"{e['by']} {e['count']} ({e['node']}) "
              + (f"from {e['from_s']:.2f} s to {e['to_s']:.2f} s" if e['to_s'] is not None
                 else f"after {e['from_s']:.2f} s") for e in events]
    return {'verdict': word, 'events': events,
            'text': word + (': ' + '; '.join(parts) if parts else '')}


def _add(events, node, key, by, from_ns, to_ns, t0):
    """Add one rise of a count, joined to the last one of the same count where they touch."""
    a = (from_ns - t0) / 1e9
    b = None if to_ns is None else (to_ns - t0) / 1e9
    last = next((e for e in reversed(events) if e['node'] == node and e['count'] == key),
                None)
    if last is not None and last['to_s'] is not None and abs(last['to_s'] - a) < 1e-9:
        last['by'] += by
        last['to_s'] = b
        return
    events.append({'node': node, 'count': key, 'by': by, 'from_s': a, 'to_s': b})


def write_report(bag, out=None, name=None, model=None, logs=None):
    """
    Write the report of a recorded run into ``out``; returns the summary dict.

    ``logs``: the nodes' log files ({``plant_sim``/``controller``: path}) whose final counts
    (:func:`final_counts`) are merged into the bag's last reports.
    """
    msgs = read_bag(bag)
    traj, cmds, plant_diag, ctl_diag = trajectory_from_bag(msgs, model)
    logs = logs or {}
    plant_diag = merged(plant_diag, final_counts(logs.get('plant_sim', ''),
                                                 FINAL_LINE['plant_sim']))
    ctl_diag = merged(ctl_diag, final_counts(logs.get('controller', ''),
                                             FINAL_LINE['controller']))
    mech = traj.mech
    out = out or os.path.dirname(os.path.abspath(bag))
    plots.ensure_dir(out)
    _, study = load_study()
    window = study['window']
    u_cmd = np.array([c for _, c in cmds]) if cmds else np.zeros((0, len(mech.dampers)))
    inside = np.array([window[0] <= tc <= window[1] for tc, _ in cmds], bool)
    if inside.any():
        controllable = u_cmd[inside].max(axis=0) > u_cmd[inside].min(axis=0)
    else:
        controllable = np.zeros(len(mech.dampers), bool)
    if not controllable.any():
        controllable = mech.u_max > mech.u_min
    log = [(tc, Command(c, active=bool(window[0] <= tc <= window[1])))
           for tc, c in cmds]
    s = series(traj)
    m = window_metrics(traj, s, log, window, study['cost']['q_weights'],
                       float(study['cost']['r_weight']), controllable,
                       (mech.u_min, mech.u_max), yardstick_reference(mech))
    for key in ('step_us_median', 'step_us_p99'):
        m.pop(key, None)
    if 'solve_time_us_median' in ctl_diag:
        m['step_us_median'] = float(ctl_diag['solve_time_us_median'])
        m['step_us_p99'] = float(ctl_diag['solve_time_us_p99'])
    name = name or f'{mech.name} (ROS)'
    counts = {'/' + contract.topic(k)['name'].lstrip('/'): len(v) for k, v in msgs.items()}
    summary = {'bag': os.path.abspath(bag), 'model': mech.name, 'metrics': m,
               'messages_in_bag': counts, 'plant_reported': plant_diag,
               'controller_reported': ctl_diag}
    driver_diag, _ = diag_values(msgs['diagnostics'], 'polode mr_damper_driver')
    if driver_diag:
        summary['driver_reported'] = driver_diag
    judged = verdict(msgs, traj, {'plant_sim': plant_diag, 'controller': ctl_diag})
    summary['verdict'] = judged
    if judged['verdict'] == 'degraded':
        m['verdict_text'] = 'degraded'
    elif judged['verdict'] == 'failed' and m['completed']:
        m['verdict_text'] = 'no: failed'
    estimation = estimation_errors(mech, msgs)
    if estimation is not None:
        summary['estimation'] = estimation
    if mech.tires:         # a test-track run: the track's figures too
        rep = dynamics_report(mech, s['q'], s['qdot'], traj.u, traj.x, traj.force)
        summary['track_metrics'] = track_metrics(traj, s, rep)
    result = {'name': name, 'mech': mech, 'traj': traj, 's': s, 'metrics': m,
              'controllable': controllable,
              'spans': [(e['from_s'], traj.t[-1] if e['to_s'] is None else e['to_s'])
                        for e in judged['events']]}
    _figures(result, out)
    with open(os.path.join(out, 'summary.json'), 'w', encoding='utf-8') as stream:
        json.dump(summary, stream, indent=2, default=float)
    with open(os.path.join(out, 'table.md'), 'w', encoding='utf-8') as stream:
        stream.write(f'# Report of {os.path.abspath(bag)}\n\n')
        stream.write(f"**Verdict: {judged['text']}.**\n\n")
        stream.write(table([result]))
        if traj.failure:
            stream.write('\n' + divergence_note(mech, traj) + '\n')
        if 'track_metrics' in summary:
            stream.write('\n## Test-track figures (after the first 2 s)\n\n'
                         '| figure | value |\n|---|---|\n')
            for key, value in summary['track_metrics'].items():
                stream.write(f'| {key} | {value:.6g} |\n' if isinstance(value, float)
                             else f'| {key} | {value} |\n')
        if summary.get('estimation', {}).get('samples'):
            stream.write('\n' + estimation_table(summary['estimation']))
        stream.write('\n## Messages in the bag\n\n| topic | messages |\n|---|---|\n')
        for topic_name, n in counts.items():
            stream.write(f'| {topic_name} | {n} |\n')
        stream.write('\n## Sent, as the nodes report them\n\n')
        for who, values in (('plant_sim', plant_diag), ('controller', ctl_diag),
                            ('mr_damper_driver', driver_diag)):
            if not values:
                continue
            ends = ('_published', '_sent', '_received', '_applied', '_rejected', 'timeouts',
                    'fail_safe', 'saturated_periods')
            keys = [k for k in values if k.endswith(ends)]
            stream.write(f'- {who}: ' + ', '.join(f'{k} {values[k]}' for k in keys) + '\n')
    return summary


def _figures(r, out):
    mech, traj, s = r['mech'], r['traj'], r['s']
    t = traj.t
    k = mech.coordinates.index('phi')
    curves = {d: traj.u[:, j] / 1e3 for j, d in enumerate(mech.dampers)
              if r['controllable'][j]}
    plots.time_plot(os.path.join(out, 'damping.png'), t, curves, 'damping [kN s/m]',
                    f"{r['name']}: applied damping")
    plots.time_plot(os.path.join(out, 'roll_angle.png'), t, {'phi': s['q'][:, k]},
                    'roll angle [rad]', f"{r['name']}: roll angle", r.get('spans'))
    plots.time_plot(os.path.join(out, 'roll_rate.png'), t, {'phi_dot': s['qdot'][:, k]},
                    'roll rate [rad/s]', f"{r['name']}: roll rate")
    wheels = {c: s['q'][:, mech.coordinates.index(c)] for c in ('chi', 'psi')
              if c in mech.coordinates}
    plots.time_plot(os.path.join(out, 'wheel_angles.png'), t, wheels, 'angle [rad]',
                    f"{r['name']}: wheel angles")
    ic = np.where(s['ic_valid'][:, None], s['ic'], np.nan)
    plots.centre_path(os.path.join(out, 'roll_centre.png'), {'RC_D': ic}, {},
                      f"{r['name']}: dynamic roll centre", plots.robust_limits(ic, [0, 0]))
    plots.time_plot(os.path.join(out, 'J33_eq.png'), t, {'J33_eq': s['j33_eq']},
                    'J33_eq [kg m^2]', f"{r['name']}: equivalent roll inertia")


def main(argv=None):
    """Entry point of the ``report`` executable."""
    parser = argparse.ArgumentParser(prog='report', description=__doc__.split('\n')[1])
    parser.add_argument('bag')
    parser.add_argument('--out', default=None)
    parser.add_argument('--name', default=None)
    parser.add_argument('--model', default=None, help='model name if the bag has none')
    args = parser.parse_args(argv)
    try:
        write_report(args.bag, args.out, args.name, args.model)
    except PolodeError as err:
        print(f'report: error: {err}', file=sys.stderr)
        return 2
    out = args.out or os.path.dirname(os.path.abspath(args.bag))
    with open(os.path.join(out, 'table.md'), encoding='utf-8') as stream:
        print(stream.read())
    return 0


if __name__ == '__main__':
    sys.exit(main())
