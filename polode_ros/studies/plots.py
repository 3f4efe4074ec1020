# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""PNG figures of a run (matplotlib, Agg backend: no display needed)."""

import os

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def save(fig, path):
    """Lay out, write and close a figure; return its path."""
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def time_plot(path, t, curves, ylabel, title, spans=None):
    """
    One axis of curves against time; ``curves`` maps a label to values.

    ``spans``: (from, to) intervals shaded as degraded (a report's verdict).
    """
    fig, ax = plt.subplots(figsize=(8, 3.2))
    for k, (a, b) in enumerate(spans or ()):
        ax.axvspan(a, b, color='tab:red', alpha=0.15, lw=0,
                   label='degraded' if k == 0 else None)
    for label, values in curves.items():
        ax.plot(t, values, label=label, lw=1.0)
    ax.set_xlabel('t [s]')
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    if len(curves) > 1 or spans:
        ax.legend(fontsize=8)
    return save(fig, path)


def centre_path(path, paths, markers, title, limits=None):
    """Instant-centre paths (label -> (N, 2), NaN where undefined) and marked points."""
    fig, ax = plt.subplots(figsize=(6, 5))
    for label, pts in paths.items():
        ax.plot(pts[:, 0], pts[:, 1], '.', ms=1.5, label=label)
    for label, (x, y) in markers.items():
        ax.plot([x], [y], 'x', ms=9, mew=2, label=label)
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    if limits is not None:
        ax.set_xlim(*limits[0])
        ax.set_ylim(*limits[1])
    return save(fig, path)


def robust_limits(points, centre, spread=4.0):
    """Axis limits showing the bulk of a far-running centre path around ``centre``."""
    pts = points[np.all(np.isfinite(points), axis=1)]
    if not pts.size:
        return None
    lo = np.percentile(pts, 5, axis=0)
    hi = np.percentile(pts, 95, axis=0)
    half = max(np.max(hi - lo) * 0.5 * 1.3, 0.5)
    mid = 0.5 * (lo + hi) if spread else np.asarray(centre)
    return ((mid[0] - half, mid[0] + half), (mid[1] - half, mid[1] + half))


def ensure_dir(path):
    """Create ``path`` (and parents); return it."""
    os.makedirs(path, exist_ok=True)
    return path
