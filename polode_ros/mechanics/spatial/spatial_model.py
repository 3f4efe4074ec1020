# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
A 3D body model as data: one rigid body, N telescopic links to fixed anchors, gravity.

The model file reads like a planar one, in three coordinates::

    name: hexapod
    gravity: [0.0, 0.0, -9.81]
    body: {mass: 10.0, inertia: [Ixx, Iyy, Izz] | 3x3 about G in body axes,
           centre_of_mass: [x, y, z]}
    points:
      P1: {body: body, at: [x, y, z]}      # a body point, in the file's (world) axes
      A1: {body: ground, at: [x, y, z]}    # a fixed anchor
    springs: [{name: k1, between: [P1, A1], stiffness: 2.0e+4, preload: auto}]
    dampers: [{name: c1, between: [P1, A1], nominal: 500.0, bounds: [0.0, 5.0e+4]}]
    links:   [{name: r1, between: [P2, A2]}]          # rigid
    loads:   {force: {amplitude: [0, 0, 100], frequency_hz: 1.0},
              torque: {amplitude: [10, 0, 0], frequency_hz: 1.0}}

Every force entry is an element of :mod:`polode_ros.mechanics.elements` (the section's
default type, or ``type: lagged_damper`` ...), parsed, parametrized and evaluated by the
same law module as in the planar engine.  The file's geometry is the body's reference
pose (attitude identity, G at ``centre_of_mass``); ``preload: auto`` springs are given the
preloads that hold it in static equilibrium with gravity (least squares with the rigid
links' tensions; refused if the pose cannot be held).
"""

from dataclasses import dataclass, field

import numpy as np
from polode_ros.errors import ConfigError
from polode_ros.mechanics import elements
from polode_ros.mechanics.elements.schema import number

SECTIONS = ('springs', 'dampers')


@dataclass
class Body3D:
    """The arrays of a 3D body model (every vector in metres, kilograms, seconds)."""

    name: str
    mass: float
    inertia: np.ndarray                 # 3x3 about G, body axes
    x_g0: np.ndarray                    # G in the reference pose
    gravity: np.ndarray
    element_names: list
    kinds: list                         # element type module per force element
    params: np.ndarray                  # (n_elements, MAX_PARAMS)
    rho: np.ndarray                     # (n_elements, 3) G to the body point, body axes
    anchor: np.ndarray                  # (n_elements, 3) fixed anchors
    state_start: np.ndarray             # first internal state of each element
    z0: np.ndarray                      # initial internal states
    dampers: list                       # names of the controlled elements, in order
    damper_index: np.ndarray            # their element indices
    u_nominal: np.ndarray
    u_min: np.ndarray
    u_max: np.ndarray
    rigid_names: list
    rigid_rho: np.ndarray               # (n_rigid, 3)
    rigid_anchor: np.ndarray
    rigid_length: np.ndarray
    loads: dict = field(default_factory=dict)
    kind_index: np.ndarray = None       # element kind per element (the kernel's dispatch)
    state_count: np.ndarray = None      # internal states per element
    damper_of: np.ndarray = None        # damper index per element, -1 if none

    def __post_init__(self):
        """Derive the kernel's flat arrays from the element list."""
        self.kind_index = np.array([elements.KIND[k.__name__.rsplit('.', 1)[1]]
                                    for k in self.kinds], np.int64)
        self.state_count = np.array([len(k.STATES) for k in self.kinds], np.int64)
        self.damper_of = np.full(len(self.kinds), -1, np.int64)
        self.damper_of[self.damper_index] = np.arange(self.damper_index.size)
        self.state_start = np.asarray(self.state_start, np.int64)
        self.inv_inertia = np.linalg.inv(self.inertia)

    def load_terms(self):
        """Return (force amplitude, Hz, torque amplitude, Hz) of the loads (zeros if none)."""
        fa, fh = self.loads.get('force', (np.zeros(3), 0.0))
        ta, th = self.loads.get('torque', (np.zeros(3), 0.0))
        return np.asarray(fa, float), float(fh), np.asarray(ta, float), float(th)

    @property
    def n_elements(self):
        """Return the number of force elements."""
        return len(self.element_names)

    @property
    def n_states(self):
        """Return the length of the state x = (x_G, q, v_G, omega_body, z)."""
        return 13 + self.z0.size


def _vector(value, key, source, size=3):
    if not isinstance(value, (list, tuple)) or len(value) != size:
        raise ConfigError(source, key, f'expected a list of {size} numbers, got {value!r}')
    return np.array([number(v, f'{key}[{i}]', source) for i, v in enumerate(value)])


def _inertia(value, source):
    if isinstance(value, (list, tuple)) and len(value) == 3 and not isinstance(value[0], list):
        j = np.diag(_vector(value, 'body.inertia', source))
    elif isinstance(value, (list, tuple)) and len(value) == 3:
        j = np.array([_vector(row, f'body.inertia[{i}]', source) for i, row in enumerate(value)])
    else:
        raise ConfigError(source, 'body.inertia', 'expected [Ixx, Iyy, Izz] or a 3x3 list')
    if not np.allclose(j, j.T) or np.min(np.linalg.eigvalsh(j)) <= 0.0:
        raise ConfigError(source, 'body.inertia', 'must be symmetric positive definite')
    return j


def parse_body(data, source='<model>'):
    """Return the :class:`Body3D` of a model mapping (a 3D model file's content)."""
    if not isinstance(data, dict) or 'body' not in data:
        raise ConfigError(source, 'body', 'missing: a 3D model has one body')
    body = data['body']
    mass = number(body.get('mass'), 'body.mass', source, positive=True)
    inertia = _inertia(body.get('inertia'), source)
    x_g0 = _vector(body.get('centre_of_mass', [0.0, 0.0, 0.0]), 'body.centre_of_mass',
                   source)
    gravity = _vector(data.get('gravity', [0.0, 0.0, -9.81]), 'gravity', source)
    points = {}
    for name, entry in (data.get('points') or {}).items():
        if not isinstance(entry, dict) or entry.get('body') not in ('body', 'ground'):
            raise ConfigError(source, f'points.{name}.body', 'expected body or ground')
        points[name] = (entry['body'], _vector(entry.get('at'), f'points.{name}.at', source))

    def ends(entry, key):
        pair = entry.get('between')
        if not isinstance(pair, (list, tuple)) or len(pair) != 2 or any(
                p not in points for p in pair):
            raise ConfigError(source, key + '.between', 'expected two named points')
        (ba, pa), (bb, pb) = points[pair[0]], points[pair[1]]
        if {ba, bb} != {'body', 'ground'}:
            raise ConfigError(source, key + '.between', 'a link joins a body point to a '
                              'ground anchor')
        return (pa, pb) if ba == 'body' else (pb, pa)

    names, kinds, params, rho, anchor, starts, z0, auto = [], [], [], [], [], [], [], []
    dampers, damper_index, nominal, lo, hi = [], [], [], [], []
    for section in SECTIONS:
        for k, entry in enumerate(data.get(section) or []):
            key = f'{section}[{k}]'
            kind = entry.get('type', elements.SECTIONS[section])
            if kind not in elements.TYPES:
                raise ConfigError(source, key + '.type', f'no element type {kind!r}')
            module = elements.TYPES[kind]
            fields = module.parse(entry, key, source)
            point, fixed = ends(entry, key)
            length = float(np.linalg.norm(point - fixed))
            if length <= 0.0:
                raise ConfigError(source, key + '.between', 'its two points coincide')
            row = np.zeros(elements.MAX_PARAMS)
            if getattr(module, 'PRELOADED', False):
                pre = fields['preload']
                auto.append(len(names) if pre == 'auto' else None)
                values = module.parameters(fields, length, 0.0 if pre == 'auto' else pre)
            else:
                auto.append(None)
                values = module.parameters(fields, length)
            row[:len(values)] = values
            names.append(entry.get('name', key))
            kinds.append(module)
            params.append(row)
            rho.append(point - x_g0)
            anchor.append(fixed)
            starts.append(len(z0))
            z0.extend(module.initial_states(fields))
            if module.CONTROLLED:
                dampers.append(names[-1])
                damper_index.append(len(names) - 1)
                nominal.append(fields['nominal'])
                lo.append(fields['bounds'][0])
                hi.append(fields['bounds'][1])
    rigid = []
    for k, entry in enumerate(data.get('links') or []):
        point, fixed = ends(entry, f'links[{k}]')
        rigid.append((entry.get('name', f'links[{k}]'), point - x_g0, fixed,
                      float(np.linalg.norm(point - fixed))))
    loads = {}
    for key in ('force', 'torque'):
        spec = (data.get('loads') or {}).get(key)
        if spec is not None:
            loads[key] = (_vector(spec.get('amplitude'), f'loads.{key}.amplitude', source),
                          number(spec.get('frequency_hz', 0.0), f'loads.{key}.frequency_hz',
                                 source, nonneg=True))
    model = Body3D(
        name=str(data.get('name', 'body3d')), mass=mass, inertia=inertia, x_g0=x_g0,
        gravity=gravity, element_names=names, kinds=kinds,
        params=np.array(params).reshape(len(names), elements.MAX_PARAMS),
        rho=np.array(rho).reshape(-1, 3), anchor=np.array(anchor).reshape(-1, 3),
        state_start=np.array(starts, int), z0=np.array(z0, float), dampers=dampers,
        damper_index=np.array(damper_index, int), u_nominal=np.array(nominal, float),
        u_min=np.array(lo, float), u_max=np.array(hi, float),
        rigid_names=[r[0] for r in rigid],
        rigid_rho=np.array([r[1] for r in rigid]).reshape(-1, 3),
        rigid_anchor=np.array([r[2] for r in rigid]).reshape(-1, 3),
        rigid_length=np.array([r[3] for r in rigid]), loads=loads)
    if any(a is not None for a in auto):
        _resolve_preloads(model, [a for a in auto if a is not None], source)
    return model


def _resolve_preloads(model, which, source):
    """Give the ``auto`` springs the preloads that hold the reference pose at rest."""
    from polode_ros.mechanics.spatial import spatial_dynamics as dynamics
    x0 = dynamics.initial_state(model)
    # at rest in the reference pose: gravity and the elements' forces (the auto springs'
    # without preload) against each unknown preload (T = k l - (k l0 + P): dT/dP = -1,
    # its force P w) and each rigid link's tension (force -lambda w)
    base = np.concatenate([model.mass * model.gravity, np.zeros(3)])
    cols = []
    for e in range(model.n_elements):
        w, s, s_dot = dynamics.link_rate(model.rho[e], model.anchor[e], x0)
        base -= dynamics.tension(model, e, s, s_dot, 0.0, x0) * w
        if e in which:
            cols.append(w)
    for r in range(model.rigid_length.size):
        cols.append(-dynamics.link_rate(model.rigid_rho[r], model.rigid_anchor[r], x0)[0])
    a = np.column_stack(cols)
    sol, *_ = np.linalg.lstsq(a, -base, rcond=None)
    resid = a @ sol + base
    if np.max(np.abs(resid)) > 1e-9 * max(1.0, np.max(np.abs(base))):
        raise ConfigError(source, 'springs', 'the auto preloads cannot hold the reference '
                          f'pose in static equilibrium (residual {np.max(np.abs(resid)):.3g})')
    for e, pre in zip(which, sol[:len(which)]):
        model.params[e, 2] += pre        # (k, l0, k l0 + P)
