# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The report's readings (``polode_ros.tools.report``): final counts, the estimate's error."""

import numpy as np
from polode_ros.nodes.ros_params import counts_text
from polode_ros.tools import report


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
