# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The instantaneous screw axis of the body and its equivalent inertia tensor (§2.1).

The screw axis has the direction of omega and passes through the point of eq. 1,

    x_IC = x_G + omega x v_G / |omega|^2,

the point of the axis nearest G; the body moves along it with the pitch
p = omega . v_G / |omega|^2 (m/rad).  The trace of x_IC is the fixed axode (in the plane,
the fixed polode).  The equivalent inertia tensor about x_IC in the fixed axes (eq. 2)

    J_eq = R J'_G R^T + m (|d|^2 I - d d^T),   d = x_IC - x_G,

with the full Huygens-Steiner tensor: the paper's eq. 2 writes its scalar |d|^2 m, which
is the tensor's value about an axis normal to d only.  About the screw axis itself (unit
e = omega / |omega|, normal to d) J_axis = e^T J_eq e = e^T R J'_G R^T e + m |d|^2.
"""

import numpy as np
from polode_ros.mechanics.spatial import attitude as rotation

OMEGA_MIN = 1e-9          # rad/s: below it the body translates and the axis is undefined


def screw_axis(x, mass, inertia):
    """
    Return the screw axis of a state: x_IC, unit omega, pitch, J_eq and J about the axis.

    Parameters
    ----------
    x : ndarray
        A state (x_G, q, v_G, omega body, ...) of :mod:`.dynamics`.
    mass : float
        The body's mass, kg.
    inertia : ndarray
        The 3x3 inertia tensor about G in body axes.

    Returns
    -------
    dict
        ``x_ic`` (3), ``direction`` (3, unit), ``pitch`` (m/rad), ``j_eq`` (3x3) and
        ``j_axis``; NaN where |omega| < OMEGA_MIN.

    """
    x_g, q, v_g, omega_b = x[0:3], x[3:7], x[7:10], x[10:13]
    r = rotation.matrix(q)
    omega = r @ omega_b
    w2 = float(omega @ omega)
    if w2 < OMEGA_MIN ** 2:
        nan3 = np.full(3, np.nan)
        return {'x_ic': nan3, 'direction': nan3, 'pitch': np.nan,
                'j_eq': np.full((3, 3), np.nan), 'j_axis': np.nan}
    x_ic = x_g + np.cross(omega, v_g) / w2
    d = x_ic - x_g
    j_eq = r @ inertia @ r.T + mass * ((d @ d) * np.eye(3) - np.outer(d, d))
    e = omega / np.sqrt(w2)
    return {'x_ic': x_ic, 'direction': e, 'pitch': float(omega @ v_g) / w2, 'j_eq': j_eq,
            'j_axis': float(e @ j_eq @ e)}
