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
from polode_ros.mechanics import elements
from polode_ros.mechanics.elements.schema import number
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
    """
    A two-point element: a rigid link (kind ``rigid_link``) or a force element.

    ``kind`` names its module in :mod:`polode_ros.mechanics.elements`; ``fields`` holds what
    that module's ``parse`` returned.
    """

    name: str
    a: str
    b: str
    kind: str = 'rigid_link'
    fields: dict = field(default_factory=dict)

    @property
    def law(self):
        """Return the element module (None for a rigid link)."""
        return elements.TYPES.get(self.kind)

    @property
    def controlled(self):
        """Whether it takes a damping command."""
        return self.law is not None and self.law.CONTROLLED

    @property
    def stiffness(self):
        """Spring rate, N/m (0 for elements without one)."""
        return self.fields.get('stiffness', 0.0)

    @property
    def preload(self):
        """Spring preload: N, ``auto`` or ``{from: file}``."""
        return self.fields.get('preload', 0.0)

    @property
    def nominal(self):
        """Nominal damping command, N s/m."""
        return self.fields.get('nominal', 0.0)

    @property
    def bounds(self):
        """Damping command bounds [u_min, u_max], N s/m."""
        return self.fields.get('bounds', (0.0, math.inf))


@dataclass(frozen=True)
class ForceSpec:
    """
    An external force of given global direction applied at a point, or a frame acceleration.

    With ``point`` None the input is an acceleration of the reference frame along
    ``direction`` (m/s^2, a steering manoeuvre's a_y): every body then carries the
    d'Alembert force -m a at its centre of mass.
    """

    name: str
    point: str
    direction: tuple

    @property
    def frame(self):
        """Return True for a frame acceleration."""
        return self.point is None


@dataclass
class MechanismSpec:
    """Everything a mechanism file says, validated."""

    name: str
    source: str
    bodies: list
    points: dict
    links: list
    elements: list
    forces: list
    independent: tuple
    gravity: tuple = (0.0, -9.81)
    diagnostics_body: str = None
    notes: dict = field(default_factory=dict)
    limits: dict = field(default_factory=dict)

    @property
    def springs(self):
        """Return the force elements of kind ``spring``."""
        return [e for e in self.elements if e.kind == 'spring']

    @property
    def dampers(self):
        """Return the controlled force elements in file order (the commands' order)."""
        return [e for e in self.elements if e.controlled]


def _need(d, key, where, source):
    if not isinstance(d, dict) or key not in d:
        raise ConfigError(source, where + key, 'missing')
    return d[key]


def _vector(value, key, source, size=2):
    if not isinstance(value, (list, tuple)) or len(value) != size:
        raise ConfigError(source, key, f'expected a list of {size} numbers, got {value!r}')
    return tuple(number(v, f'{key}[{i}]', source) for i, v in enumerate(value))


def _name(value, key, source):
    if not isinstance(value, str) or not value.strip():
        raise ConfigError(source, key, f'expected a name, got {value!r}')
    return value


ELEMENT_SECTIONS = tuple(elements.SECTIONS)
TOP_KEYS = ('name', 'gravity', 'bodies', 'points', 'links') + ELEMENT_SECTIONS + (
    'forces', 'independent', 'limits', 'diagnostics_body', 'notes')
ORIGINS = '__sections_from__'  # model_data's note: section -> the base file it came from
BODY_KEYS = ('joint', 'coordinates', 'mass', 'inertia', 'centre_of_mass', 'hinge',
             'inertia_in_plane')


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
    data = dict(data)
    origins = data.pop(ORIGINS, {})        # sections a ``base`` gave: the file they are in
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
        mass = number(_need(b, 'mass', key + '.', source), key + '.mass', source,
                      positive=True)
        inertia = number(_need(b, 'inertia', key + '.', source), key + '.inertia', source,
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

    def section(name):
        items = data.get(name, []) or []
        if not isinstance(items, list):
            raise ConfigError(source, name, 'expected a list')
        out = []
        for i, e in enumerate(items):
            key = f'{name}[{i}]'
            ename = _name(_need(e, 'name', key + '.', source), key + '.name', source)
            key = f'{name}.{ename}'
            kind = 'rigid_link' if name == 'links' else e.get('type', elements.SECTIONS[name])
            law = elements.TYPES.get(kind)
            if name != 'links' and law is None:
                raise ConfigError(source, key + '.type', f'unknown element type {kind!r} '
                                  '(expected one of: ' + ', '.join(elements.TYPES) + ')')
            keys = ('name', 'between') + (() if law is None else ('type',) + law.KEYS)
            _known(e, keys, key + '.', source)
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
            # an element's own files (an MR damper's parameter table) lie beside the model
            # file its entry is written in: a variant's base's, for a section it inherits
            fields = {} if law is None else law.parse(e, key, origins.get(name, source))
            out.append(ElementSpec(ename, between[0], between[1], kind, fields))
        return out

    links = section('links')
    force_elements = [e for name in ELEMENT_SECTIONS for e in section(name)]
    names = [e.name for e in links + force_elements]
    if len(set(names)) != len(names):
        raise ConfigError(source, '/'.join(('links',) + ELEMENT_SECTIONS),
                          'element names repeat')

    forces = []
    for i, f in enumerate(data.get('forces', []) or []):
        key = f'forces[{i}]'
        fname = _name(_need(f, 'name', key + '.', source), key + '.name', source)
        _known(f, ('name', 'point', 'direction', 'frame_acceleration'), f'forces.{fname}.',
               source)
        if 'frame_acceleration' in f:
            if 'point' in f or 'direction' in f:
                raise ConfigError(source, f'forces.{fname}', 'a frame_acceleration has no '
                                  'point or direction of its own')
            pn = None
            direction = _vector(f['frame_acceleration'],
                                f'forces.{fname}.frame_acceleration', source)
        else:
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
    return MechanismSpec(name, str(source), bodies, points, links, force_elements, forces,
                         tuple(independent), gravity, diag_body, data.get('notes', {}) or {},
                         limits)


def load_mechanism_spec(path):
    """Read and validate a mechanism YAML file; see :func:`parse_mechanism`."""
    path = os.fspath(path)
    return parse_mechanism(model_data(path), path)


def model_data(path):
    """Return a mechanism YAML file's mapping, its ``base`` filled in (not yet validated)."""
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
    return _with_base(data, path)


def _with_base(data, path, seen=()):
    """
    Fill in a model file's ``base``: return its mapping with the base's sections added.

    ``base: NAME`` takes every top-level section of that model file (``NAME.yaml`` or
    ``NAME`` beside this file, or a path) that this file does not give itself: a variant
    lists only what it changes, e.g. its ``dampers``.
    """
    if not isinstance(data, dict) or 'base' not in data:
        return data
    name = data['base']
    if not isinstance(name, str):
        raise ConfigError(path, 'base', f'expected a model name, got {name!r}')
    here = os.path.dirname(os.path.abspath(path))
    found = [c for c in (os.path.join(here, name + '.yaml'), os.path.join(here, name), name)
             if os.path.isfile(c)]
    if not found:
        raise ConfigError(path, 'base', f'no model file {name!r} beside {path}')
    base_path = found[0]
    if os.path.abspath(base_path) in seen:
        raise ConfigError(path, 'base', f'{name} is its own base (a cycle)')
    try:
        with open(base_path, encoding='utf-8') as stream:
            base = yaml_loader.load(stream)
    except (OSError, yaml.YAMLError) as exc:
        raise ConfigError(path, 'base', f'{base_path}: {str(exc).splitlines()[0]}') from None
    base = _with_base(base, base_path, seen + (os.path.abspath(path),))
    if not isinstance(base, dict):
        raise ConfigError(base_path, '<file>', 'expected a mapping')
    merged = dict(base)
    origins = dict(merged.pop(ORIGINS, {}))
    origins.update({k: base_path for k in base if k not in origins and k != ORIGINS})
    merged.update({k: v for k, v in data.items() if k != 'base'})
    merged[ORIGINS] = {k: v for k, v in origins.items() if k not in data}
    return merged
