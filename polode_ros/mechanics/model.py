# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The compiled mechanism: one typed structure that every compiled kernel takes.

A :class:`Model` is a NamedTuple of arrays (numba passes it as one typed argument), built
from a validated :class:`~polode_ros.mechanics.spec.MechanismSpec` by
:class:`~polode_ros.mechanics.mechanism.Mechanism`.  Points are ``p(q) = base + (q[tx],
q[ty]) + R(q[th]) r`` with index ``n`` meaning "no such coordinate".  Force elements are
rows of one table: end points, kind (an index into
:data:`polode_ros.mechanics.elements.TYPES`), parameters, the damping command they take
(-1: none) and where their internal states sit in z.
"""

from typing import NamedTuple

import numpy as np


class Model(NamedTuple):
    """
    Arrays of a compiled mechanism.

    Attributes
    ----------
    n : int
        Number of generalized coordinates.
    ind, dep : (ni,), (nc,) int
        Independent and dependent coordinates.
    mass : (n,)
        The constant diagonal mass matrix.
    base, r : (P, 2); tx, ty, th : (P,) int
        Points.
    la, lb : (nc,) int; llen : (nc,)
        Rigid links: end points and lengths.
    com : (B,) int; comw : (B, 2)
        Centre-of-mass points and body weights (N).
    fp : (F,) int; fdir : (F, 2)
        External force points and unit directions.
    ea, eb, ekind : (E,) int; eparam : (E, MAX_PARAMS)
        Force elements: end points, type index, parameters.
    eu : (E,) int
        Index of the damping command an element takes, -1 for none.
    ez, enz : (E,) int
        Offset of an element's internal states in z, and their number.
    uel : (nu,) int
        The element of each damping command.
    nz : int
        Number of internal states; the state is x = (q_i, q_dot_i, z).

    """

    n: int
    ind: np.ndarray
    dep: np.ndarray
    mass: np.ndarray
    base: np.ndarray
    r: np.ndarray
    tx: np.ndarray
    ty: np.ndarray
    th: np.ndarray
    la: np.ndarray
    lb: np.ndarray
    llen: np.ndarray
    com: np.ndarray
    comw: np.ndarray
    fp: np.ndarray
    fdir: np.ndarray
    ea: np.ndarray
    eb: np.ndarray
    ekind: np.ndarray
    eparam: np.ndarray
    eu: np.ndarray
    ez: np.ndarray
    enz: np.ndarray
    uel: np.ndarray
    nz: int
