# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Force elements as plug-ins: one module per element type, found here by name.

A two-point force element acts along the line between its points a and b; its law gives
the tension T (positive pulls a and b together) from the length l, the elongation rate
l_dot, its input u (a damping command, for a controlled element) and its internal states z.
The engine adds -T grad(l) to the generalized forces, and the element's internal states
to the state vector x = (q_i, q_dot_i, z).

An element module defines:

``SECTION``
    The model-file section whose entries default to this type (an entry elsewhere names
    it with ``type: <module name>``).
``KEYS``, ``parse(entry, key, source) -> dict``
    Its keys beside ``name``, ``between`` and ``type``, and their validation.
``CONTROLLED``
    True when it takes one damping command u (N s/m): it is then one of the model's
    dampers, with ``nominal`` and ``bounds``.
``STATES``
    Names of its internal states (may be empty); ``initial_states(fields)`` their start.
``parameters(fields, length) -> tuple``
    Its parameter row, from its fields and its length in the file's geometry.
``law(p, length, ldot, u, z, out)``
    Compiled.  Writes T, dT/dl, dT/dl_dot, dT/du, then dT/dz_k into ``out``.  T is affine
    in u (the control-affine form A.1).
``rate(p, length, ldot, u, z, out)``
    Compiled.  Writes, per internal state k, the row (z_dot_k, its derivatives by l,
    l_dot, u, then by each z) into ``out[k]``.  Affine in u.  Nothing without states.
``energy(p, length, z)``, ``dissipation(p, length, ldot, u, z)``
    Compiled.  Stored energy (J) and dissipated power (W, >= 0 for a passive element).

Every compiled function is dtype-generic (real and complex), so complex-step derivatives
pass through it.  Adding an element type is adding a module here: the registry below,
the model file parser and the kernel's dispatch pick it up.
"""

import importlib
import pkgutil

# modules here that are not force elements: constraints, point loads, validation
_NOT_FORCE = ('rigid_link', 'point_load', 'schema')
MAX_PARAMS = 12         # parameters per element
MAX_STATES = 3          # internal states per element
OUT_SIZE = 4 + MAX_STATES


def _discover():
    names = sorted(m.name for m in pkgutil.iter_modules(__path__)
                   if not m.name.startswith('_') and m.name not in _NOT_FORCE)
    return {n: importlib.import_module(f'{__name__}.{n}') for n in names}


TYPES = _discover()
"""Element type name -> module, in a fixed (alphabetical) order: a type's kind index."""

KIND = {name: k for k, name in enumerate(TYPES)}
LAWS = tuple((m.law, m.rate) for m in TYPES.values())
ENERGIES = tuple(m.energy for m in TYPES.values())
DISSIPATIONS = tuple(m.dissipation for m in TYPES.values())
SECTIONS = {}
for _name, _module in TYPES.items():
    SECTIONS.setdefault(_module.SECTION, _name)
    if len(_module.STATES) > MAX_STATES:
        raise ImportError(f'element {_name}: more than {MAX_STATES} internal states')
