# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Post-processing of a trajectory: full coordinates, diagnostics, energy and figures."""

import numpy as np

from polode_ros.mechanics import diagnostics as diag
from polode_ros.mechanics.dynamics import evaluate, report


def full_state(traj):
    """Full coordinates and velocities (N, n) of every sample, rebuilt by the kernel."""
    ev = evaluate(traj.mech, traj.x, traj.force, traj.qd_guess)
    return ev.q, ev.qdot


def series(traj, omega_min=diag.OMEGA_MIN):
    """
    Time series of what the study reports, as a dict of arrays (one row per sample).

    Keys: q, qdot (N, n); ic (N, 2) and ic_valid (N,): dynamic instant centre (eq. 1) of
    the diagnostics body; j33_eq (N,) its polar inertia about it (eq. 2), NaN where the
    centre is undefined; kinetic, spring (stored in the force elements), gravity (N,)
    energies; p_ext, p_diss (N,) power of the external forces (with the road's on the
    tires) and dissipated by the force elements; work_ext, dissipated (N,) their
    running integrals (trapezoid).
    """
    mech = traj.mech
    q, qdot = full_state(traj)
    x_g, v_g, angle, omega = diag.body_motion(mech, q, qdot)
    ic, valid = diag.dynamic_instant_centre(x_g, v_g, omega, omega_min)
    body, _ = mech.bodies[mech.diagnostics_body]
    j_eq = diag.equivalent_inertia(body.mass, diag.body_inertia_tensor(body), angle, ic, x_g)
    rep = report(mech, q, qdot, traj.u, traj.x, traj.force)
    kinetic, spring, gravity = rep.kinetic, rep.energy.sum(axis=1), rep.gravity
    p_ext, p_diss = rep.external + rep.road, rep.dissipation.sum(axis=1)
    dt = np.diff(traj.t)
    work = np.concatenate([[0.0], np.cumsum(0.5 * dt * (p_ext[1:] + p_ext[:-1]))])
    lost = np.concatenate([[0.0], np.cumsum(0.5 * dt * (p_diss[1:] + p_diss[:-1]))])
    return {
        'q': q, 'qdot': qdot, 'ic': ic, 'ic_valid': valid,
        'j_eq': j_eq, 'j33_eq': np.where(valid, j_eq[:, 2, 2], np.nan),
        'kinetic': kinetic, 'spring': spring, 'gravity': gravity,
        'p_ext': p_ext, 'p_diss': p_diss, 'work_ext': work, 'dissipated': lost,
    }


def roll_frequency_response(mech, u, frequency_hz, force_index=0):
    """|phi| / |F| (rad/N) of the linearization at rest, at ``frequency_hz``."""
    x0 = np.concatenate([mech.q0[mech.ind], np.zeros(mech.ni), mech.z0])
    a_mat, _, y_pf = diag.linearize(mech, x0, u)
    s = 2j * np.pi * np.asarray(frequency_hz, float)
    k = mech.independent.index('phi')
    resp = np.linalg.solve(s * np.eye(mech.nx) - a_mat, y_pf[:, force_index].astype(complex))
    return np.abs(resp[k])


def summary_figures(traj, s, window=None):
    """
    Scalar figures of a run: roll amplitude and RMS, mean J33_eq, energy balance.

    Parameters
    ----------
    traj : Trajectory
        The run.
    s : dict
        :func:`series` of ``traj``.
    window : (float, float), optional
        Time window of the roll figures; the last third of the run by default (steady
        state of a harmonic excitation).

    """
    mech = traj.mech
    t = traj.t
    k = mech.coordinates.index('phi')
    phi = s['q'][:, k]
    lo, hi = window if window is not None else (t[-1] * 2.0 / 3.0, t[-1])
    sel = (t >= lo - 1e-12) & (t <= hi + 1e-12)
    energy = s['kinetic'] + s['spring'] + s['gravity']
    change = energy - energy[0]
    balance = s['work_ext'] - s['dissipated']
    scale = max(np.max(np.abs(s['work_ext'])), np.max(np.abs(s['dissipated'])), 1e-300)
    j33 = s['j33_eq'][sel]
    return {
        'window_s': [float(lo), float(hi)],
        'roll_amplitude_rad': float(np.max(np.abs(phi[sel]))),
        'roll_peak_to_peak_half_rad': float(0.5 * (phi[sel].max() - phi[sel].min())),
        'roll_rms_rad': float(np.sqrt(np.mean(phi[sel] ** 2))),
        'J33_eq_mean': float(np.nanmean(j33)) if np.any(np.isfinite(j33)) else None,
        'J33_eq_median': float(np.nanmedian(j33)) if np.any(np.isfinite(j33)) else None,
        'instant_centre_valid_fraction': float(np.mean(s['ic_valid'][sel])),
        'work_external_J': float(s['work_ext'][-1]),
        'dissipated_J': float(s['dissipated'][-1]),
        'energy_change_J': float(change[-1]),
        'energy_balance_error_rel': float(np.max(np.abs(change - balance)) / scale),
        'max_link_error_m': float(np.max(np.abs(mech.length_residual(s['q'])), initial=0.0)),
    }
