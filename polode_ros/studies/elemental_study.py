# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The paper's §2.2 elemental example: the damping settings move the instant centre (Fig. 2).

``study elemental [--out DIR]`` linearizes ``config/elemental_square.yaml`` at rest over a grid
of (c1, c2), follows the least-damped oscillatory mode, and reports its natural frequency and
its instant centre (eq. 1 applied to the mode shape) against the closed forms eq. 5 (c1 locked:
IC_1, sqrt(3k/2m)) and eq. 7 (c2 locked: IC_2 = G, sqrt(3k/m)).
"""

import json
import os

import numpy as np

from polode_ros.mechanics import diagnostics as diag
from polode_ros.models import load_model
from polode_ros.studies import plots

LOCKED = 1e8        # N s/m: a locked damper (paper: c -> +inf)
SMALL = 1e-3        # N s/m: a free damper


def closed_form(mech):
    """
    Eq. 5 and eq. 7 from the model's own data: (omega_1, omega_2) in rad/s and l in m.

    m is the body mass, k the (equal) spring stiffness and l the distance from G to a spring
    attachment (half the side of the square).
    """
    body, _ = mech.bodies[mech.diagnostics_body]
    k = float(mech.spring_k[0])
    if not np.allclose(mech.spring_k, k):
        raise ValueError('the elemental example needs two equal springs')
    g = mech.spec.points['G'].at
    half = float(np.hypot(*(np.asarray(mech.spec.points['S_top'].at) - g)))
    return np.sqrt(3 * k / (2 * body.mass)), np.sqrt(3 * k / body.mass), half


def dominant_mode(mech, c1, c2):
    """
    Least-damped oscillatory mode at rest with damping (c1, c2).

    Returns
    -------
    dict
        ``omega`` natural frequency |lambda| (rad/s), ``zeta`` damping ratio, ``ic`` the
        mode's instant centre (2,), ``spread`` its imaginary part (m); NaN entries where no
        mode oscillates (both dampers near critical).

    """
    x0 = np.concatenate([mech.q0[mech.ind], np.zeros(mech.ni)])
    a_mat, _, _ = diag.linearize(mech, x0, np.array([c1, c2], float))
    lam, vec = np.linalg.eig(a_mat)
    osc = np.flatnonzero(lam.imag > 1e-9 * np.maximum(np.abs(lam), 1.0))
    if not osc.size:
        return {'omega': np.nan, 'zeta': np.nan, 'ic': np.full(2, np.nan), 'spread': np.nan}
    zeta = -lam.real / np.abs(lam)
    k = osc[np.argmin(zeta[osc])]
    ic, spread = diag.mode_instant_centre(mech, mech.q0, vec[:, k])
    return {'omega': float(abs(lam[k])), 'zeta': float(zeta[k]), 'ic': ic, 'spread': spread}


def locked_cases(mech):
    """Eq. 5 and eq. 7 against the engine: frequencies and instant centres, both ways."""
    w1, w2, _ = closed_form(mech)
    rows = []
    for label, locked, u, omega_cf, centre_cf, eq in (
            ('c1 locked', 'c1', (LOCKED, SMALL), w1, 'C', 'eq. 5'),
            ('c2 locked', 'c2', (SMALL, LOCKED), w2, 'G', 'eq. 7')):
        mode = dominant_mode(mech, *u)
        kin = diag.kinematic_instant_centre(mech, mech.q0, [locked])
        target = np.asarray(mech.spec.points[centre_cf].at)
        rows.append({
            'case': label, 'equation': eq, 'c1': u[0], 'c2': u[1],
            'omega_closed_form': float(omega_cf), 'omega_engine': mode['omega'],
            'omega_error': mode['omega'] / omega_cf - 1.0, 'zeta': mode['zeta'],
            'ic_expected': target.tolist(), 'ic_mode': mode['ic'].tolist(),
            'ic_kinematic': kin.point.tolist(), 'j33_kinematic': kin.j33,
            'ic_error': float(np.hypot(*(mode['ic'] - target))),
        })
    return rows


def trade_sweep(mech, n=81, c_lo=1e-1, c_hi=1e6):
    """
    Sweep from case 1 to case 2 through the free system.

    c1 falls from ``c_hi`` to ``c_lo`` with c2 = ``c_lo`` (s in [0, 1/2]), then c2 rises to
    ``c_hi`` with c1 = ``c_lo`` (s in [1/2, 1]).

    Returns a dict of arrays over the sweep parameter s.
    """
    s = np.linspace(0.0, 1.0, n)
    down = np.clip(2.0 * s, 0.0, 1.0)
    up = np.clip(2.0 * s - 1.0, 0.0, 1.0)
    c1 = c_hi * (c_lo / c_hi) ** down
    c2 = c_lo * (c_hi / c_lo) ** up
    modes = [dominant_mode(mech, a, b) for a, b in zip(c1, c2)]
    return {'s': s, 'c1': c1, 'c2': c2,
            'omega': np.array([m['omega'] for m in modes]),
            'zeta': np.array([m['zeta'] for m in modes]),
            'ic': np.array([m['ic'] for m in modes]),
            'spread': np.array([m['spread'] for m in modes])}


def grid_sweep(mech, n=41, c_lo=1e-1, c_hi=1e6):
    """Natural frequency and instant centre of the dominant mode over a log grid of (c1, c2)."""
    c = np.logspace(np.log10(c_lo), np.log10(c_hi), n)
    omega = np.full((n, n), np.nan)
    ic = np.full((n, n, 2), np.nan)
    for i, c1 in enumerate(c):
        for j, c2 in enumerate(c):
            m = dominant_mode(mech, c1, c2)
            omega[i, j], ic[i, j] = m['omega'], m['ic']
    return {'c': c, 'omega': omega, 'ic': ic}


def figures(mech, trade, grid, out):
    """Write the sweep figures; return their paths."""
    import matplotlib.pyplot as plt
    w1, w2, _ = closed_form(mech)
    ic1, ic2 = mech.spec.points['C'].at, mech.spec.points['G'].at
    paths = []
    fig, axes = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    axes[0].plot(trade['s'], trade['omega'], lw=1.2, label='engine, dominant mode')
    axes[0].axhline(w1, ls='--', color='k', lw=0.8, label='eq. 5 sqrt(3k/2m)')
    axes[0].axhline(w2, ls=':', color='k', lw=0.8, label='eq. 7 sqrt(3k/m)')
    axes[0].set_ylabel('omega_n [rad/s]')
    axes[0].legend(fontsize=8)
    axes[1].plot(trade['s'], trade['ic'][:, 0], label='x_IC')
    axes[1].plot(trade['s'], trade['ic'][:, 1], '--', label='y_IC')
    axes[1].axhline(ic1[0], ls='--', color='k', lw=0.8, label='IC_1')
    axes[1].axhline(ic2[0], ls=':', color='k', lw=0.8, label='IC_2 = G')
    axes[1].set_ylabel('modal IC [m]')
    axes[1].set_xlabel('s: c1 from %.0e to %.0e (c2 = %.0e), then c2 up to %.0e'
                       % (trade['c1'][0], trade['c1'][-1], trade['c2'][0], trade['c2'][-1]))
    axes[1].legend(fontsize=8)
    for ax in axes:
        ax.grid(True, alpha=0.3)
    paths.append(plots.save(fig, os.path.join(out, 'elemental_trade.png')))

    paths.append(plots.centre_path(
        os.path.join(out, 'elemental_ic_path.png'), {'modal IC, c1 -> c2': trade['ic']},
        {'IC_1': ic1, 'IC_2 = G': ic2}, 'Migration of the instant centre (Fig. 2)',
        limits=((-0.8, 0.3), (-0.8, 0.3))))

    fig, ax = plt.subplots(figsize=(6, 5))
    lc = np.log10(grid['c'])
    mesh = ax.pcolormesh(lc, lc, grid['omega'].T, shading='auto', cmap='viridis')
    fig.colorbar(mesh, ax=ax, label='omega_n of the dominant mode [rad/s]')
    ax.set_xlabel('log10 c1 [N s/m]')
    ax.set_ylabel('log10 c2 [N s/m]')
    ax.set_title('Natural frequency over (c1, c2); blank: no oscillatory mode')
    paths.append(plots.save(fig, os.path.join(out, 'elemental_frequency_map.png')))
    return paths


def table(rows):
    """Markdown table of eq. 5 / eq. 7 against the engine."""
    lines = ['| case | closed form | omega closed form [rad/s] | omega engine [rad/s] | error '
             '| IC expected | IC engine (mode) | IC (kinematic) |',
             '|---|---|---|---|---|---|---|---|']
    for r in rows:
        lines.append(
            f"| {r['case']} | {r['equation']} | {r['omega_closed_form']:.6f} | "
            f"{r['omega_engine']:.6f} | {100 * r['omega_error']:+.2e} % | "
            f"({r['ic_expected'][0]:.3f}, {r['ic_expected'][1]:.3f}) | "
            f"({r['ic_mode'][0]:.4f}, {r['ic_mode'][1]:.4f}) | "
            f"({r['ic_kinematic'][0]:.4f}, {r['ic_kinematic'][1]:.4f}) |")
    return '\n'.join(lines) + '\n'


def run_elemental(out='results/elemental', model='elemental_square', n_grid=41):
    """Run the §2.2 study: comparison table, sweeps and figures in ``out``; return the rows."""
    mech = load_model(model)
    rows = locked_cases(mech)
    trade = trade_sweep(mech)
    grid = grid_sweep(mech, n_grid)
    plots.ensure_dir(out)
    figures(mech, trade, grid, out)
    with open(os.path.join(out, 'table.md'), 'w', encoding='utf-8') as stream:
        stream.write('# §2.2 elemental example: eq. 5 and eq. 7 against the engine\n\n')
        stream.write(table(rows))
        valid = np.isfinite(trade['omega'])
        stream.write(f'\nSweep c1 {trade["c1"][0]:.0e} -> {trade["c1"][-1]:.0e}, then c2 '
                     f'{trade["c2"][0]:.0e} -> {trade["c2"][-1]:.0e}: the dominant mode\'s '
                     f'frequency spans {np.nanmin(trade["omega"]):.3f}-'
                     f'{np.nanmax(trade["omega"]):.3f} rad/s; no oscillatory mode at '
                     f'{int(np.sum(~valid))} of {valid.size} settings.\n')
    with open(os.path.join(out, 'elemental.json'), 'w', encoding='utf-8') as stream:
        json.dump({'cases': rows,
                   'trade': {k: np.asarray(v).tolist() for k, v in trade.items()}},
                  stream, indent=1, allow_nan=True)
    return rows
