# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Mechanism descriptions as data: parse and validate a mechanism YAML file.

A mechanism file lists bodies, points (by their initial global coordinates), rigid links,
springs, tunable dampers, gravity, external forces and the independent coordinates.  The
format is documented in ``config/README.md``; this module turns it into plain dataclasses
and refuses anything it cannot use with a :class:`~polode_ros.errors.ConfigError` that names
the file, the key and the reason.
"""

from dataclasses import dataclass, field
import math
import os

from polode_ros import yaml_loader
from polode_ros.errors import ConfigError
import yaml

GROUND = 'ground'


@dataclass(frozen=True)
class BodySpec:
    """A rigid body: ``free`` (coordinates x, y, angle) or ``hinge`` (one angle)."""

    name: str
    joint: str
    coordinates: tuple
    mass: float
    inertia: float
    centre_of_mass: tuple
    hinge: tuple = None
    inertia_in_plane: tuple = None


@dataclass(frozen=True)
class PointSpec:
    """A named point fixed on a body (or on ground), given by its initial global position."""

    name: str
    body: str
    at: tuple


@dataclass(frozen=True)
class ElementSpec:
    """A two-point element: a rigid link, a spring or a tunable damper."""

    name: str
    a: str
    b: str
    stiffness: float = 0.0
    preload: object = 0.0
    nominal: float = 0.0
    bounds: tuple = (0.0, math.inf)


@dataclass(frozen=True)
class ForceSpec:
    """An external force of given global direction applied at a point."""

    name: str
    point: str
    direction: tuple


@dataclass
class MechanismSpec:
    """Everything a mechanism file says, validated."""

    name: str
    source: str
    bodies: list
    points: dict
    links: list
    springs: list
    dampers: list
    forces: list
    independent: tuple
    gravity: tuple = (0.0, -9.81)
    diagnostics_body: str = None
    notes: dict = field(default_factory=dict)
    limits: dict = field(default_factory=dict)


def _need(d, key, where, source):
    if not isinstance(d, dict) or key not in d:
        raise ConfigError(source, where + key, 'missing')
    return d[key]


def _number(value, key, source, positive=False, nonneg=False):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(source, key, f'expected a number, got {value!r}')
    value = float(value)
    if not math.isfinite(value):
        raise ConfigError(source, key, f'must be finite, got {value!r}')
    if positive and value <= 0.0:
        raise ConfigError(source, key, f'must be positive, got {value!r}')
    if nonneg and value < 0.0:
        raise ConfigError(source, key, f'must not be negative, got {value!r}')
    return value


def _vector(value, key, source, size=2):
    if not isinstance(value, (list, tuple)) or len(value) != size:
        raise ConfigError(source, key, f'expected a list of {size} numbers, got {value!r}')
    return tuple(_number(v, f'{key}[{i}]', source) for i, v in enumerate(value))


def _name(value, key, source):
    if not isinstance(value, str) or not value.strip():
        raise ConfigError(source, key, f'expected a name, got {value!r}')
    return value


TOP_KEYS = ('name', 'gravity', 'bodies', 'points', 'links', 'springs', 'dampers', 'forces',
            'independent', 'limits', 'diagnostics_body', 'notes')
BODY_KEYS = ('joint', 'coordinates', 'mass', 'inertia', 'centre_of_mass', 'hinge',
             'inertia_in_plane')
ELEMENT_KEYS = {'link': ('name', 'between'),
                'spring': ('name', 'between', 'stiffness', 'preload'),
                'damper': ('name', 'between', 'bounds', 'nominal')}


def _known(d, allowed, where, source):
    """Refuse a key that is not one of ``allowed`` (a typo would otherwise be ignored)."""
    if isinstance(d, dict):
        for k in d:
            if k not in allowed:
                raise ConfigError(source, f'{where}{k}',
                                  'unknown key (expected one of: ' + ', '.join(allowed) + ')')


def parse_mechanism(data, source='<mechanism>'):
    """
    Validate a mechanism description (the parsed YAML mapping).

    Parameters
    ----------
    data : dict
        The mapping read from a mechanism YAML file.
    source : str
        File name used in error messages; relative ``preload: {from: ...}`` paths are
        resolved against its folder.

    Returns
    -------
    MechanismSpec

    """
    if not isinstance(data, dict):
        raise ConfigError(source, '<top>', 'expected a mapping of mechanism keys')
    _known(data, TOP_KEYS, '', source)
    name = _name(data.get('name', os.path.splitext(os.path.basename(source))[0]), 'name',
                 source)
    gravity = _vector(data.get('gravity', [0.0, -9.81]), 'gravity', source)

    bodies_in = _need(data, 'bodies', '', source)
    if not isinstance(bodies_in, dict) or not bodies_in:
        raise ConfigError(source, 'bodies', 'expected a mapping of body names')
    bodies, coords = [], []
    for bname, b in bodies_in.items():
        key = f'bodies.{bname}'
        _name(bname, key, source)
        if bname == GROUND:
            raise ConfigError(source, key, f'"{GROUND}" is reserved')
        _known(b, BODY_KEYS, key + '.', source)
        joint = _need(b, 'joint', key + '.', source)
        if joint not in ('free', 'hinge'):
            raise ConfigError(source, key + '.joint', f'expected free or hinge, got {joint!r}')
        names = _need(b, 'coordinates', key + '.', source)
        want = 3 if joint == 'free' else 1
        if not isinstance(names, list) or len(names) != want:
            raise ConfigError(source, key + '.coordinates',
                              f'a {joint} body needs {want} coordinate names')
        for c in names:
            _name(c, key + '.coordinates', source)
        mass = _number(_need(b, 'mass', key + '.', source), key + '.mass', source,
                       positive=True)
        inertia = _number(_need(b, 'inertia', key + '.', source), key + '.inertia', source,
                          positive=True)
        com = _vector(_need(b, 'centre_of_mass', key + '.', source),
                      key + '.centre_of_mass', source)
        hinge = None
        if joint == 'hinge':
            hinge = _vector(_need(b, 'hinge', key + '.', source), key + '.hinge', source)
        in_plane = None
        if 'inertia_in_plane' in b:
            in_plane = _vector(b['inertia_in_plane'], key + '.inertia_in_plane', source, 3)
            if in_plane[0] < 0 or in_plane[1] < 0:
                raise ConfigError(source, key + '.inertia_in_plane',
                                  'J11 and J22 must not be negative')
        bodies.append(BodySpec(bname, joint, tuple(names), mass, inertia, com, hinge,
                               in_plane))
        coords.extend(names)
    if len(set(coords)) != len(coords):
        raise ConfigError(source, 'bodies', f'coordinate names repeat: {coords}')

    body_names = {b.name for b in bodies} | {GROUND}
    points_in = _need(data, 'points', '', source)
    if not isinstance(points_in, dict):
        raise ConfigError(source, 'points', 'expected a mapping of point names')
    points = {}
    for pname, p in points_in.items():
        key = f'points.{pname}'
        _name(pname, key, source)
        _known(p, ('body', 'at'), key + '.', source)
        body = _need(p, 'body', key + '.', source)
        if body not in body_names:
            raise ConfigError(source, key + '.body', f'unknown body {body!r}')
        points[pname] = PointSpec(pname, body, _vector(_need(p, 'at', key + '.', source),
                                                       key + '.at', source))

    def elements(section, kind):
        items = data.get(section, []) or []
        if not isinstance(items, list):
            raise ConfigError(source, section, 'expected a list')
        out = []
        for i, e in enumerate(items):
            key = f'{section}[{i}]'
            ename = _name(_need(e, 'name', key + '.', source), key + '.name', source)
            key = f'{section}.{ename}'
            _known(e, ELEMENT_KEYS[kind], key + '.', source)
            between = _need(e, 'between', key + '.', source)
            if not isinstance(between, list) or len(between) != 2:
                raise ConfigError(source, key + '.between', 'expected two point names')
            for pn in between:
                if pn not in points:
                    raise ConfigError(source, key + '.between', f'unknown point {pn!r}')
            if between[0] == between[1]:
                raise ConfigError(source, key + '.between', 'the two points must differ')
            pa, pb = points[between[0]], points[between[1]]
            if pa.body == pb.body:
                raise ConfigError(source, key + '.between', 'both points are on one body')
            length = math.dist(pa.at, pb.at)
            if length < 1e-6:
                raise ConfigError(source, key + '.between', 'the points coincide')
            kw = {}
            if kind == 'spring':
                kw['stiffness'] = _number(_need(e, 'stiffness', key + '.', source),
                                          key + '.stiffness', source, nonneg=True)
                pre = e.get('preload', 0.0)
                if pre == 'auto' or (isinstance(pre, dict) and set(pre) == {'from'}):
                    kw['preload'] = pre
                else:
                    kw['preload'] = _number(pre, key + '.preload', source)
            elif kind == 'damper':
                lo, hi = _vector(_need(e, 'bounds', key + '.', source), key + '.bounds',
                                 source)
                if lo < 0.0:
                    raise ConfigError(source, key + '.bounds', f'u_min must be >= 0, got {lo}')
                if lo > hi:
                    raise ConfigError(source, key + '.bounds',
                                      f'u_min {lo} is greater than u_max {hi}')
                nominal = _number(_need(e, 'nominal', key + '.', source), key + '.nominal',
                                  source, nonneg=True)
                kw['nominal'] = nominal
                kw['bounds'] = (lo, hi)
            out.append(ElementSpec(ename, between[0], between[1], **kw))
        return out

    links = elements('links', 'link')
    springs = elements('springs', 'spring')
    dampers = elements('dampers', 'damper')
    names = [e.name for e in links + springs + dampers]
    if len(set(names)) != len(names):
        raise ConfigError(source, 'links/springs/dampers', 'element names repeat')

    forces = []
    for i, f in enumerate(data.get('forces', []) or []):
        key = f'forces[{i}]'
        fname = _name(_need(f, 'name', key + '.', source), key + '.name', source)
        _known(f, ('name', 'point', 'direction'), f'forces.{fname}.', source)
        pn = _need(f, 'point', key + '.', source)
        if pn not in points:
            raise ConfigError(source, f'forces.{fname}.point', f'unknown point {pn!r}')
        direction = _vector(_need(f, 'direction', key + '.', source),
                            f'forces.{fname}.direction', source)
        norm = math.hypot(*direction)
        if norm == 0.0:
            raise ConfigError(source, f'forces.{fname}.direction', 'must not be zero')
        forces.append(ForceSpec(fname, pn, (direction[0] / norm, direction[1] / norm)))

    independent = _need(data, 'independent', '', source)
    if not isinstance(independent, list) or not independent:
        raise ConfigError(source, 'independent', 'expected a list of coordinate names')
    for c in independent:
        if c not in coords:
            raise ConfigError(source, 'independent', f'unknown coordinate {c!r}')
    if len(set(independent)) != len(independent):
        raise ConfigError(source, 'independent', 'names repeat')
    if len(coords) - len(independent) != len(links):
        raise ConfigError(
            source, 'independent',
            f'{len(coords)} coordinates minus {len(independent)} independent ones must equal '
            f'the {len(links)} rigid links')

    limits = {}
    for cname, pair in (data.get('limits') or {}).items():
        if cname not in coords:
            raise ConfigError(source, f'limits.{cname}', 'unknown coordinate')
        lo, hi = _vector(pair, f'limits.{cname}', source)
        if lo >= hi:
            raise ConfigError(source, f'limits.{cname}', f'need lower < upper, got {pair}')
        limits[cname] = (lo, hi)

    diag_body = data.get('diagnostics_body', bodies[0].name)
    if diag_body not in {b.name for b in bodies if b.joint == 'free'}:
        raise ConfigError(source, 'diagnostics_body', f'{diag_body!r} is not a free body')
    return MechanismSpec(name, str(source), bodies, points, links, springs, dampers, forces,
                         tuple(independent), gravity, diag_body, data.get('notes', {}) or {},
                         limits)


def load_mechanism_spec(path):
    """Read and validate a mechanism YAML file; see :func:`parse_mechanism`."""
    path = os.fspath(path)
    try:
        with open(path, encoding='utf-8') as stream:
            data = yaml_loader.load(stream)
    except FileNotFoundError:
        raise ConfigError(path, '<file>', 'no such file') from None
    except OSError as exc:
        raise ConfigError(path, '<file>', exc.strerror or str(exc)) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        where = f'line {mark.line + 1}' if mark is not None else '<yaml>'
        raise ConfigError(path, where, 'malformed YAML: ' +
                          str(getattr(exc, 'problem', exc))) from None
    return parse_mechanism(data, path)
