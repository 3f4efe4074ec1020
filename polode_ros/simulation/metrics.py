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


# ------------------------------------------------------------------ test-track figures
def lift_off(fz, t):
    """
    Lift-off of each tire from its vertical force (N, tires) at times t (N,).

    Returns (events, seconds): how often each tire left the road (a sample without force
    after one with it, or at the start) and the time without contact (the samples without
    force times their step).
    """
    fz = np.asarray(fz, float).reshape(len(t), -1)
    off = fz <= 0.0
    events = np.sum(off[1:] & ~off[:-1], axis=0) + off[0]
    dt = np.diff(t, append=t[-1] if len(t) < 2 else 2 * t[-1] - t[-2])
    seconds = np.sum(off * dt[:, None], axis=0)
    return events.astype(int), seconds


def dynamic_load_ratio(fz, fz_static):
    """RMS(F_z - F_z,static) / F_z,static per tire: road holding (0: a constant load)."""
    fz = np.asarray(fz, float)
    static = np.asarray(fz_static, float)
    return np.sqrt(np.mean((fz - static) ** 2, axis=0)) / static


def total_variation(u):
    """Sum of |u_k+1 - u_k| per damper over a command sequence (N, nd): chattering."""
    u = np.asarray(u, float)
    return np.sum(np.abs(np.diff(u, axis=0)), axis=0) if len(u) > 1 else np.zeros(u.shape[-1])


def at_bound_share(u, u_min, u_max, tol=1e-6):
    """
    Share of a command sequence (N, nd) at either bound, per damper: the bang-bang share.

    A command within ``tol`` of the range (u_max - u_min) of a bound counts as at it; a
    damper whose range is empty (u_min = u_max) is always at its bound.
    """
    u = np.atleast_2d(np.asarray(u, float))
    lo, hi = np.asarray(u_min, float), np.asarray(u_max, float)
    band = tol * np.maximum(hi - lo, 0.0)
    at = (u <= lo + band) | (u >= hi - band)
    return np.mean(at, axis=0) if len(u) else np.zeros(u.shape[-1])


def point_acceleration(mech, s, t, point):
    """Acceleration (N, 2) of a named point from a run's series ``s`` (q, qdot) at times t."""
    k = mech.point_index[point]
    _, rot = mech.point_positions(s['q'])
    jp = mech.point_jacobians(rot)[:, k]                     # (N, 2, n)
    vel = np.einsum('bin,bn->bi', jp, s['qdot'])
    return np.gradient(vel, t, axis=0)


def track_metrics(traj, s, rep, seat='seat', settle=2.0):
    """
    Figures of one test-track run, computed after ``settle`` seconds.

    Roll angle RMS and peak, roll rate RMS; ISO 2631-1 weighted RMS of the vertical
    acceleration at the ``seat`` point (W_k) and of the roll acceleration (W_e); per tire
    the dynamic load ratio RMS(dF_z) / F_z,static, lift-offs and time off the road; per
    strut (spring) the travel from the static length, RMS and peak, with the bump stops'
    free travel (jounce and rebound); the energy each damper dissipated, and the time and
    energy in which it gave power back (T l_dot < 0: hysteresis); the total variation of the
    commands and the share of the time they sit at a bound (chattering, bang-bang).

    Parameters
    ----------
    traj : Trajectory
        The run.
    s : dict
        :func:`polode_ros.simulation.analysis.series` of ``traj``.
    rep : Report
        :func:`polode_ros.mechanics.dynamics.report` of ``traj``.
    seat : str
        The point of the vehicle body where the driver sits.
    settle : float
        s at the start left out (the weighting filters settle from rest).

    """
    from polode_ros.simulation import comfort
    mech = traj.mech
    t = traj.t
    sel = t >= t[0] + settle
    if np.sum(sel) < 2:         # it left its range before the figures start
        return {'duration_s': 0.0, 'completed': False}
    tw = t[sel]
    span = tw[-1] - tw[0]

    def rms(v):
        return float(np.sqrt(_trapz(v[sel] ** 2, tw) / span))

    k_phi = mech.coordinates.index('phi')
    out = {'duration_s': float(span), 'completed': traj.failure is None}
    out['roll_rms_rad'] = rms(s['q'][:, k_phi])
    out['roll_peak_rad'] = float(np.max(np.abs(s['q'][sel, k_phi])))
    out['roll_rate_rms_rad_s'] = rms(s['qdot'][:, k_phi])
    fs = 1.0 / float(np.median(np.diff(t)))
    if seat in mech.point_index:
        a_seat = point_acceleration(mech, s, t, seat)[:, 1]
        weighted = comfort.weighted('Wk', a_seat, fs)
        out['seat_vertical_acc_wk_rms_m_s2'] = rms(weighted)
    roll_acc = np.gradient(s['qdot'][:, k_phi], t)
    out['roll_acc_we_rms_rad_s2'] = rms(comfort.weighted('We', roll_acc, fs))
    tires = [mech.elements.index(n) for n in mech.tires]
    if tires:
        fz = -rep.tension[:, tires]
        static = mech.preloads[[list(mech.preloaded).index(e) for e in tires]]
        ratio = dynamic_load_ratio(fz[sel], static)
        events, seconds = lift_off(fz[sel], tw)
        for k, name in enumerate(mech.tires):
            out[f'{name}.dynamic_load_ratio'] = float(ratio[k])
            out[f'{name}.lift_offs'] = int(events[k])
            out[f'{name}.lift_off_s'] = float(seconds[k])
    stops = [e for e, k in enumerate(mech.element_kinds) if k == 'bump_stop']
    for name, e in zip(mech.springs, mech.spring_index):
        travel = rep.lengths[:, e] - mech.element_len0[e]
        out[f'{name}.travel_rms_m'] = rms(travel)
        out[f'{name}.travel_peak_m'] = float(np.max(np.abs(travel[sel])))
        for b in stops:             # the free travel of the strut's jounce and rebound stops
            if mech.model.ea[b] == mech.model.ea[e] and mech.model.eb[b] == mech.model.eb[e]:
                fields = mech.element_specs[b].fields
                side = 'bump' if fields['side'] == 'compression' else 'rebound'
                out.setdefault(f'{name}.{side}_stop_travel_m', float(fields['travel']))
    for j, name in enumerate(mech.dampers):
        e = mech.elements.index(name)
        out[f'{name}.dissipated_J'] = _trapz(rep.dissipation[sel, e], tw)
        # power T l_dot the damper takes from the mechanism; where it is negative the
        # damper gives power back (an MR damper's hysteresis): its time and energy
        power = rep.tension[sel, e] * rep.rates[sel, e]
        back = np.minimum(power, 0.0)
        out[f'{name}.power_back_s'] = _trapz((power < 0.0).astype(float), tw)
        out[f'{name}.power_back_J'] = -_trapz(back, tw)
    tv = total_variation(traj.u[sel])
    bang = at_bound_share(traj.u[sel], mech.u_min, mech.u_max)
    for j, name in enumerate(mech.dampers):
        out[f'{name}.total_variation_Ns_m'] = float(tv[j])
        out[f'{name}.at_bound_share'] = float(bang[j])
    return out
