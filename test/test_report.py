# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The report's readings (``polode_ros.ros_tools.report``): final counts, the estimate's error."""

import numpy as np
from polode_ros.nodes.ros_params import counts_text
from polode_ros.ros_tools import report


def test_the_log_line_a_node_writes_is_the_one_read(tmp_path):
    counts = {'states_published': 601, 'commands_applied': 600, 'commands_late': 0}
    log = tmp_path / 'plant_sim.log'
    log.write_text('[INFO] [1.0] [plant_sim]: starting\n'
                   f"[INFO] [2.0] [plant_sim]: {report.FINAL_LINE['plant_sim']}"
                   + counts_text({**counts, 'commands_applied': 3}) + '\n'
                   f"[INFO] [3.0] [plant_sim]: {report.FINAL_LINE['plant_sim']}"
                   + counts_text(counts) + '\n', encoding='utf-8')
    got = report.final_counts(str(log), report.FINAL_LINE['plant_sim'])
    assert got == {k: str(v) for k, v in counts.items()}        # the last line's
    assert report.final_counts(str(tmp_path / 'absent.log'), 'run finished: ') == {}


def test_the_later_of_a_cumulative_count_wins():
    bag = {'commands_applied': '599', 'commands_late': '2', 'rss_kb': '81000'}
    log = {'commands_applied': '600', 'commands_late': '1', 'status': 'done'}
    got = report.merged(bag, log)
    # the bag missed the final report (599 < 600); the late count came after the log line
    assert got == {'commands_applied': '600', 'commands_late': '2', 'rss_kb': '81000',
                   'status': 'done'}


def _joint_state(mech, ns, x):
    """Return a JointState-like message of the model's state x at stamp ns (contract layout)."""
    from types import SimpleNamespace
    q = np.array(mech.q0, float)
    qdot = np.zeros(mech.n)
    q[mech.ind], qdot[mech.ind] = x[:mech.ni], x[mech.ni:2 * mech.ni]
    stamp = SimpleNamespace(sec=ns // 10 ** 9, nanosec=ns % 10 ** 9)
    return SimpleNamespace(header=SimpleNamespace(stamp=stamp), name=list(mech.coordinates),
                           position=list(q), velocity=list(qdot))


def test_the_estimation_error_and_nees_are_the_closed_forms():
    from types import SimpleNamespace

    from polode_ros.models import load_model
    from polode_ros.nodes import contract
    mech = load_model('half_car_dass')
    x0 = mech.dynamics().initial_state()
    dof = 2 * mech.ni
    sigma = np.linspace(0.01, 0.02, dof)
    p = np.diag(sigma ** 2)
    # errors of +-1 sigma on every state, alternating: NEES = dof at each estimate, RMS =
    # sigma; a second estimate without a true state of its stamp is left out
    stamps = [k * 5_000_000 for k in range(6)]
    states = [(0, _joint_state(mech, ns, x0)) for ns in stamps]
    ests, covs = [], []
    for k, ns in enumerate(stamps):
        e = np.zeros_like(x0)
        e[:dof] = sigma * (1 if k % 2 else -1)
        ests.append((0, _joint_state(mech, ns, x0 + e)))
        dim = SimpleNamespace(label=contract.stamped_label('row', ns), size=p.shape[0])
        covs.append((0, SimpleNamespace(layout=SimpleNamespace(dim=[dim]),
                                        data=list(p.ravel()))))
    ests.append((0, _joint_state(mech, stamps[-1] + 1, x0)))
    got = report.estimation_errors(mech, {'state': states, 'state_estimate': ests,
                                          'state_covariance': covs})
    assert got['samples'] == 6 and got['nees_samples'] == 6 and got['nees_dof'] == dof
    rms = np.array(list(got['rms'].values()))
    assert np.allclose(rms[:dof], sigma, rtol=1e-9) and np.allclose(rms[dof:], 0.0)
    assert abs(got['nees_mean'] - dof) < 1e-6
    lo, hi = got['nees_bounds_95']
    assert lo < dof < hi                        # dof is the mean a consistent estimate has
    assert report.estimation_errors(mech, {'state': states, 'state_estimate': []}) is None
    assert '| phi |' in report.estimation_table(got)


def _diagnostics(node, series):
    """Return (t, DiagnosticArray-like) messages of ``node``: one per (stamp ns, counts)."""
    from types import SimpleNamespace as NS
    return [(ns, NS(header=NS(stamp=NS(sec=ns // 10 ** 9, nanosec=ns % 10 ** 9)),
                    status=[NS(name=f'polode {node}: loop',
                               values=[NS(key=k, value=str(v)) for k, v in counts.items()])]))
            for ns, counts in series]


def _states(*stamps):
    from types import SimpleNamespace as NS
    return [(ns, NS(header=NS(stamp=NS(sec=ns // 10 ** 9, nanosec=ns % 10 ** 9))))
            for ns in stamps]


def test_a_run_is_clean_degraded_or_failed_with_what_and_when():
    from types import SimpleNamespace as NS
    sec = 10 ** 9
    t0 = 100 * sec                  # a realtime run: stamps in ROS time, from its first state
    ran = NS(failure=None, t=np.array([0.0, 3.0]))
    quiet = {'fallbacks': 0, 'stale_timeouts': 0, 'no_authority': 4}
    msgs = {'state': _states(t0, t0 + 3 * sec),
            'diagnostics': _diagnostics('controller', [(t0 + k * sec // 2, quiet)
                                                       for k in range(1, 7)])}
    # the law's "no authority" decisions are no fault: clean
    assert report.verdict(msgs, ran) == {'verdict': 'clean', 'events': [], 'text': 'clean'}
    series = [(t0 + sec // 2, quiet), (t0 + sec // 2, quiet),    # two at one stamp: no matter
              (t0 + sec, {**quiet, 'fallbacks': 2}),
              (t0 + 3 * sec // 2, {**quiet, 'fallbacks': 5}),
              (t0 + 2 * sec, {**quiet, 'fallbacks': 5, 'stale_timeouts': 1})]
    msgs['diagnostics'] = _diagnostics('controller', series) + _diagnostics(
        'plant_sim', [(t0 + sec, {'timeouts': 0})])
    got = report.verdict(msgs, ran, {'controller': {'fallbacks': '6'},
                                     'plant_sim': {'timeouts': '3'}})
    assert got['verdict'] == 'degraded'
    # two rises that touch are one interval; the final counts' rise is after the last report
    assert got['events'] == [
        {'node': 'plant_sim', 'count': 'timeouts', 'by': 3, 'from_s': 1.0, 'to_s': None},
        {'node': 'controller', 'count': 'fallbacks', 'by': 5, 'from_s': 0.5, 'to_s': 1.5},
        {'node': 'controller', 'count': 'stale_timeouts', 'by': 1, 'from_s': 1.5,
         'to_s': 2.0},
        {'node': 'controller', 'count': 'fallbacks', 'by': 1, 'from_s': 2.0, 'to_s': None}]
    assert got['text'].startswith('degraded: 3 timeouts (plant_sim) after 1.00 s; 5 fallbacks')
    left = NS(failure='the links cannot close', t=np.array([0.0, 7.28]))
    assert report.verdict(msgs, left)['text'].startswith(
        'failed: the mechanism left its range at 7.28 s')
    reset = report.verdict({'state': msgs['state'], 'diagnostics': []}, ran,
                           {'plant_sim': {'divergences': '1'}})
    assert reset['verdict'] == 'failed' and 'divergences' in reset['text']
