# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Whether a measured state can follow the last: no jump beyond what its velocities allow."""

import numpy as np


A_MAX = 1000.0        # m/s^2 or rad/s^2 (about 100 g): no body of a vehicle accelerates faster


def jump(q0, qdot0, q1, qdot1, dt, a_max=A_MAX, tol=1e-9):
    """
    Index of the first coordinate that moved further than its velocities allow, or None.

    Over ``dt`` a coordinate moves at most ``dt * (max(|qdot0|, |qdot1|) + a_max * dt / 2)``:
    its rate between the two instants exceeds the larger end rate by at most ``a_max * dt/2``
    (mean-value theorem with |qddot| <= a_max).  ``tol`` absorbs rounding.

    Parameters
    ----------
    q0, qdot0 : array_like
        The earlier state's coordinates and rates.
    q1, qdot1 : array_like
        The later state's.
    dt : float
        Time between them, s (> 0).
    a_max : float, optional
        Bound on the coordinates' accelerations.
    tol : float, optional
        Absolute slack.

    Returns
    -------
    int or None

    """
    q0, q1 = np.asarray(q0, float), np.asarray(q1, float)
    rate = np.maximum(np.abs(qdot0), np.abs(qdot1)) + 0.5 * a_max * dt
    bad = np.flatnonzero(np.abs(q1 - q0) > dt * rate + tol)
    return int(bad[0]) if bad.size else None
