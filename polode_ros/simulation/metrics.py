# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Figures of merit of a controlled run over a time window (the §4.2 comparison table)."""

import numpy as np


def _trapz(y, t):
    return float(np.sum(0.5 * np.diff(t) * (y[1:] + y[:-1]))) if t.size > 1 else 0.0


def window_metrics(traj, s, log, window, q_weights, r_weight, controllable, bounds,
                   reference=None):
    """
    Roll, acceleration, energy, LQR cost, saturation and compute time over ``window``.

    Parameters
    ----------
    traj : Trajectory
        The run (possibly cut short by a failure).
    s : dict
        :func:`polode_ros.simulation.analysis.series` of ``traj``.
    log : list of (t, Command)
        The controller's decisions.
    window : (float, float)
        s.
    q_weights : dict
        The common state weights of the yardstick; names the model lacks are ignored.
    r_weight : float
        Weight on (u / u_max)^2 of the controllable dampers.
    controllable : ndarray of bool
        Which dampers the controller could change.
    bounds : (ndarray, ndarray)
        The controller's u_min and u_max per damper.
    reference : callable, optional
        ``reference(t, x) -> (x_r, xdot_r)``, the yardstick's reference (a controller's,
        passed in); by default the model's geometry at rest, internal states as measured.

    Returns
    -------
    dict

    """
    mech = traj.mech
    t = traj.t
    sel = (t >= window[0] - 1e-12) & (t <= window[1] + 1e-12)
    k_phi = mech.coordinates.index('phi')
    phi = s['q'][sel, k_phi]
    tw = t[sel]
    k_x = mech.coordinates.index('x_G') if 'x_G' in mech.coordinates else None
    out = {'completed': traj.failure is None, 'failure': traj.failure,
           'end_time_s': float(t[-1])}
    if tw.size < 2:
        return out
    out['roll_rms_rad'] = float(np.sqrt(_trapz(phi ** 2, tw) / (tw[-1] - tw[0])))
    out['roll_peak_rad'] = float(np.max(np.abs(phi)))
    rate = s['qdot'][sel, k_phi]
    out['roll_rate_rms_rad_s'] = float(np.sqrt(_trapz(rate ** 2, tw) / (tw[-1] - tw[0])))
    if k_x is not None:
        acc = np.gradient(s['qdot'][:, k_x], t)[sel]
        out['lateral_acc_rms_m_s2'] = float(np.sqrt(_trapz(acc ** 2, tw) / (tw[-1] - tw[0])))
    out['dissipated_J'] = _trapz(s['p_diss'][sel], tw)
    j33 = s['j33_eq'][sel]
    if np.any(np.isfinite(j33)):
        out['J33_eq_mean'] = float(np.nanmean(j33))
        out['J33_eq_median'] = float(np.nanmedian(j33))
    names = mech.state_names()
    weights = {k: v for k, v in q_weights.items() if k in names}
    q = np.array([weights.get(n, 0.0) for n in names])
    if reference is None:
        x_r = np.array([mech.state_at(mech.q0[mech.ind], z=x[2 * mech.ni:])
                        for x in traj.x[sel]])
    else:
        x_r = np.array([reference(tk, x)[0] for tk, x in zip(tw, traj.x[sel])])
    x_err = traj.x[sel] - x_r
    scaled = traj.u[sel][:, controllable] / bounds[1][controllable]
    running = np.sum(q * x_err ** 2, axis=1) + r_weight * np.sum(scaled ** 2, axis=1)
    out['lqr_cost'] = _trapz(running, tw)
    active = [c for tc, c in log if c.active and window[0] <= tc <= window[1]]
    if active:
        u = np.array([c.u for c in active])[:, controllable]
        lo, hi = bounds[0][controllable], bounds[1][controllable]
        at_bound = np.isclose(u, lo, rtol=5e-3) | np.isclose(u, hi, rtol=5e-3)
        out['fraction_at_bound'] = float(np.mean(np.any(at_bound, axis=1)))
        solve = np.array([c.solve_time for c in active]) * 1e6
        out['step_us_median'] = float(np.median(solve))
        out['step_us_p99'] = float(np.percentile(solve, 99))
        out['fallbacks'] = int(sum(1 for c in active if c.fallback))
        out['commands'] = len(active)
    return out
