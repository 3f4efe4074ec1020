# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The compiled mechanism: one typed structure that every compiled kernel takes.

A :class:`Model` is a numba structure of arrays (a ``structref``), built from a validated
:class:`~polode_ros.mechanics.spec.MechanismSpec` by
:class:`~polode_ros.mechanics.mechanism.Mechanism`.  Points are ``p(q) = base + (q[tx],
q[ty]) + R(q[th]) r`` with index ``n`` meaning "no such coordinate".  Force elements are
rows of one table: end points, kind (an index into
:data:`polode_ros.mechanics.elements.TYPES`), parameters, the damping command they take
(-1: none) and where their internal states sit in z.

A structref and not a NamedTuple: numba passes it to a compiled function as one pointer,
where a NamedTuple of 25 arrays is typed field by field at every call from Python (bench:
an empty kernel call 0.9 us against 4.7 us; the plant and the controller call kernels once
per step).  Python reads the same arrays by attribute (the structure holds references to
them, not copies).
"""

import numba as nb
from numba.core import types
from numba.experimental import structref
import numpy as np

FIELDS = ('n', 'ind', 'dep', 'mass', 'base', 'r', 'tx', 'ty', 'th', 'la', 'lb', 'llen',
          'com', 'comw', 'fp', 'fdir', 'ff', 'nf', 'ea', 'eb', 'eaxis', 'ew', 'nw', 'ekind',
          'eparam', 'eu', 'ez', 'enz', 'uel', 'nz')
_INTS = ('ind', 'dep', 'tx', 'ty', 'th', 'la', 'lb', 'com', 'fp', 'ff', 'ea', 'eb', 'ew',
         'ekind', 'eu', 'ez', 'enz', 'uel')


@structref.register
class ModelType(types.StructRef):
    """numba type of :class:`Model` (its fields' types without literal values)."""

    def preprocess_fields(self, fields):
        """Type integer fields as plain int64, not as literals."""
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class Model(structref.StructRefProxy):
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
    fp : (L,) int; fdir : (L, 2); ff : (L,) int
        Load rows of the external forces: point, vector per unit magnitude (a unit
        direction, or -m_b times a frame acceleration's direction), and the force.
    nf : int
        Number of external forces (magnitudes y of A.1).
    ea, eb, ekind : (E,) int; eparam : (E, MAX_PARAMS)
        Force elements: end points, type index, parameters.
    eaxis : (E, 2)
        The fixed direction an element acts along (l = axis . (x_a - x_b)); zero: along
        the line between its points (l = |x_a - x_b|).
    ew : (E,) int; nw : int
        The road track whose height an element's length is measured from (-1: none), and
        the number of tracks: the kernels' input vector is (force magnitudes (nf), track
        heights (nw), their rates (nw)).
    eu : (E,) int
        Index of the damping command an element takes, -1 for none.
    ez, enz : (E,) int
        Offset of an element's internal states in z, and their number.
    uel : (nu,) int
        The element of each damping command.
    nz : int
        Number of internal states; the state is x = (q_i, q_dot_i, z).

    """

    def __new__(cls, **fields):
        """Build the structure from the named arrays (C-contiguous int64 and float64)."""
        if set(fields) != set(FIELDS):
            raise TypeError(f'Model needs exactly the fields {FIELDS}')
        values = []
        for name in FIELDS:
            value = fields[name]
            if name in ('n', 'nz', 'nf', 'nw'):
                value = int(value)
            else:
                value = np.ascontiguousarray(value, np.int64 if name in _INTS else np.float64)
            values.append(value)
        # a cached compiled constructor: numba's own (StructRefProxy.__new__) compiles at
        # every process start (0.6-1.1 s, the nodes' start-up)
        self = _construct(*values)
        self._arrays = dict(zip(FIELDS, values))
        return self

    def __reduce__(self):
        """Pickle as the named arrays (a worker process rebuilds the structure)."""
        return _rebuild, (self._arrays,)

    def __getattr__(self, name):
        """Return a field (the same array the compiled code reads)."""
        arrays = self.__dict__.get('_arrays')
        if arrays is None or name not in arrays:
            raise AttributeError(name)
        return arrays[name]


def _rebuild(arrays):
    return Model(**arrays)


structref.define_proxy(Model, ModelType, list(FIELDS))


@nb.njit(cache=True)
def _construct(n, ind, dep, mass, base, r, tx, ty, th, la, lb, llen, com, comw, fp, fdir, ff,
               nf, ea, eb, eaxis, ew, nw, ekind, eparam, eu, ez, enz, uel, nz):
    return Model(n, ind, dep, mass, base, r, tx, ty, th, la, lb, llen, com, comw, fp, fdir, ff,
                 nf, ea, eb, eaxis, ew, nw, ekind, eparam, eu, ez, enz, uel, nz)
