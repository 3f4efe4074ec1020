# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Planar mechanism kinematics: points, distance elements and exact rigid-link constraints.

Generalized coordinates ``q``: a free body contributes (x_G, y_G, angle), a body hinged to
ground its angle.  Every body starts at angle 0 in the geometry its file gives.  Rigid links
are distance constraints (paper eq. 42)::

    Gamma_k(q) = |x_a - x_b|^2 - l_k^2 = 0

solved exactly for the dependent coordinates by Newton's method (coordinate partitioning,
DESIGN §3); the paper's first-order linearized constraints (53) are not used.

Every array function takes a leading batch axis and works in real or complex arithmetic
(no ``abs``, no conjugation), so complex-step derivatives pass through it.
"""

import math
import os

import numpy as np

from polode_ros.errors import ConfigError, ConstraintError
from polode_ros.mechanics import kernel
from polode_ros.mechanics.elements import KIND, MAX_PARAMS
from polode_ros.mechanics.kernel import NEWTON_MAX_ITER, NEWTON_TOL
from polode_ros.mechanics.model import Model
from polode_ros.mechanics.spec import GROUND, load_mechanism_spec


class Mechanism:
    """
    A mechanism compiled into index arrays for vectorized evaluation.

    Parameters
    ----------
    spec : MechanismSpec
        The validated description (see :mod:`polode_ros.mechanics.spec`).

    """

    def __init__(self, spec):
        self.spec = spec
        self.name = spec.name
        self.coordinates = [c for b in spec.bodies for c in b.coordinates]
        self.n = len(self.coordinates)
        cidx = {c: i for i, c in enumerate(self.coordinates)}
        self.independent = list(spec.independent)
        self.ind = np.array([cidx[c] for c in self.independent], dtype=int)
        self.dep = np.array([i for i in range(self.n) if i not in set(self.ind)], dtype=int)
        self.dependent = [self.coordinates[i] for i in self.dep]
        self.ni = len(self.ind)

        # Mass matrix: constant and diagonal in these coordinates (free bodies use G, hinged
        # bodies rotate about the hinge: J = J_C + m |C - hinge|^2, the paper's eq. 63).
        masses = np.zeros(self.n)
        self.bodies = {}
        for b in spec.bodies:
            idx = [cidx[c] for c in b.coordinates]
            if b.joint == 'free':
                masses[idx] = (b.mass, b.mass, b.inertia)
            else:
                masses[idx[0]] = b.inertia + b.mass * math.dist(b.centre_of_mass, b.hinge) ** 2
            self.bodies[b.name] = (b, idx)
        self.mass_diag = masses

        # Points: a fixed point p on its body; p(q) = base + trans(q) + R(angle) r.
        names = list(spec.points)
        hidden = [f'__com_{b.name}' for b in spec.bodies]
        self.point_names = names + hidden
        self.point_index = {p: i for i, p in enumerate(self.point_names)}
        npts = len(self.point_names)
        self.p_base = np.zeros((npts, 2))
        self.p_r = np.zeros((npts, 2))
        self.p_tx = np.full(npts, self.n)
        self.p_ty = np.full(npts, self.n)
        self.p_th = np.full(npts, self.n)
        owners = [spec.points[p].body for p in names] + [b.name for b in spec.bodies]
        ats = [spec.points[p].at for p in names] + [b.centre_of_mass for b in spec.bodies]
        for k, (owner, at) in enumerate(zip(owners, ats)):
            at = np.asarray(at, float)
            if owner == GROUND:
                self.p_base[k] = at
                continue
            b, idx = self.bodies[owner]
            if b.joint == 'free':
                self.p_tx[k], self.p_ty[k], self.p_th[k] = idx
                self.p_base[k] = 0.0
                self.p_r[k] = at - np.asarray(b.centre_of_mass)
            else:
                self.p_th[k] = idx[0]
                self.p_base[k] = b.hinge
                self.p_r[k] = at - np.asarray(b.hinge)
        self.p_jconst = np.zeros((npts, 2, self.n + 1))
        self.p_jconst[np.arange(npts), 0, self.p_tx] = 1.0
        self.p_jconst[np.arange(npts), 1, self.p_ty] = 1.0
        self.p_jconst = self.p_jconst[:, :, :self.n]
        self.p_eth = np.zeros((npts, self.n + 1))
        self.p_eth[np.arange(npts), self.p_th] = 1.0
        self.p_eth = self.p_eth[:, :self.n]
        self.com_points = np.array([self.point_index[h] for h in hidden], dtype=int)
        self.com_weights = np.array([[b.mass * g for g in spec.gravity] for b in spec.bodies])

        self.q0 = np.zeros(self.n)
        for b in spec.bodies:
            if b.joint == 'free':
                _, idx = self.bodies[b.name]
                self.q0[idx[0]], self.q0[idx[1]] = b.centre_of_mass

        def pairs(items):
            a = np.array([self.point_index[e.a] for e in items], dtype=int)
            b = np.array([self.point_index[e.b] for e in items], dtype=int)
            return a, b

        self.links = [e.name for e in spec.links]
        self.link_a, self.link_b = pairs(spec.links)
        self.link_len = self.lengths(self.q0[None], self.link_a, self.link_b)[0]

        # Force elements: one table, the laws in polode_ros.mechanics.elements.
        self.element_specs = list(spec.elements)
        self.elements = [e.name for e in spec.elements]
        self.element_kinds = [e.kind for e in spec.elements]
        ea, eb = pairs(spec.elements)
        # an element with an AXIS acts along that fixed direction: l = axis . (x_a - x_b)
        eaxis = np.array([getattr(e.law, 'AXIS', (0.0, 0.0)) for e in spec.elements],
                         float).reshape(-1, 2)
        pos0, _ = self.point_positions(self.q0[None])
        along = np.einsum('ek,ek->e', pos0[0, ea] - pos0[0, eb], eaxis)
        self.element_len0 = np.where(np.any(eaxis != 0.0, axis=1), along,
                                     self.lengths(self.q0[None], ea, eb)[0])
        # road tracks: the kernel subtracts a track's height from its elements' lengths
        self.roads = []
        for e in spec.elements:
            road = e.fields.get('road')
            if road is not None and road not in self.roads:
                self.roads.append(road)
        ew = np.array([self.roads.index(e.fields['road']) if e.fields.get('road') else -1
                       for e in spec.elements], dtype=int)
        ne = len(spec.elements)
        eparam = np.zeros((ne, MAX_PARAMS))
        eu = np.full(ne, -1, dtype=int)
        ez = np.zeros(ne, dtype=int)
        enz = np.zeros(ne, dtype=int)
        z0, self.state_labels = [], []
        for k, e in enumerate(spec.elements):
            row = e.law.parameters(e.fields, float(self.element_len0[k]))
            eparam[k, :len(row)] = row
            ez[k], enz[k] = len(z0), len(e.law.STATES)
            z0.extend(e.law.initial_states(e.fields))
            self.state_labels.extend(f'{e.name}.{s}' for s in e.law.STATES)
        self.dampers = [e.name for e in spec.dampers]
        self.damper_kinds = [e.kind for e in spec.dampers]     # damper, lagged_damper, ...
        uel = np.array([self.elements.index(d) for d in self.dampers], dtype=int)
        eu[uel] = np.arange(uel.size)
        self.springs = [e.name for e in spec.springs]
        self.spring_index = np.array([self.elements.index(s) for s in self.springs], int)
        self.spring_k = np.array([e.stiffness for e in spec.springs])
        # elements with a static load of their own (springs' preloads, tires' loads)
        self.preloaded = np.array([k for k, e in enumerate(spec.elements)
                                   if getattr(e.law, 'PRELOADED', False)], dtype=int)
        self.preloads = np.zeros(self.preloaded.size)
        self._spring_loads = np.array([list(self.preloaded).index(e)
                                       for e in self.spring_index], dtype=int)
        self.tires = [e.name for e in spec.elements if e.kind == 'tire']
        self.damper_a, self.damper_b = ea[uel], eb[uel]
        self.u_nominal = np.array([e.nominal for e in spec.dampers])
        self.u_min = np.array([e.bounds[0] for e in spec.dampers])
        self.u_max = np.array([e.bounds[1] for e in spec.dampers])
        self.z0 = np.array(z0, float)
        self.nz = self.z0.size
        self.nx = 2 * self.ni + self.nz
        self.forces = [f.name for f in spec.forces]
        self.force_dirs = np.array([f.direction for f in spec.forces], float).reshape(-1, 2)
        # forces at a point (the paper's y at G) and accelerations of the road frame (a_y)
        self.point_forces = [f.name for f in spec.forces if not f.frame]
        self.frame_forces = [f.name for f in spec.forces if f.frame]
        # load rows: (point, vector per unit magnitude, force); a frame acceleration a is
        # the d'Alembert force -m_b a at every body's centre of mass
        rows = []
        for k, f in enumerate(spec.forces):
            if f.frame:
                rows += [(c, -b.mass * np.asarray(f.direction), k)
                         for c, b in zip(self.com_points, spec.bodies)]
            else:
                rows.append((self.point_index[f.point], np.asarray(f.direction), k))
        self.force_points = np.array([r[0] for r in rows], int)
        self.load_vectors = np.array([r[1] for r in rows], float).reshape(-1, 2)
        self.load_forces = np.array([r[2] for r in rows], int)
        self.diagnostics_body = spec.diagnostics_body
        # physical range of each coordinate: a run that leaves it is stopped
        self.q_lo = np.full(self.n, -np.inf)
        self.q_hi = np.full(self.n, np.inf)
        for cname, (lo, hi) in spec.limits.items():
            self.q_lo[cidx[cname]], self.q_hi[cidx[cname]] = lo, hi
        _, self.diag_idx = self.bodies[spec.diagnostics_body]
        self.diag_com = self.point_index[f'__com_{spec.diagnostics_body}']

        self.model = Model(
            n=self.n, ind=self.ind, dep=self.dep, mass=self.mass_diag, base=self.p_base,
            r=self.p_r, tx=self.p_tx, ty=self.p_ty, th=self.p_th, la=self.link_a,
            lb=self.link_b, llen=self.link_len, com=self.com_points, comw=self.com_weights,
            fp=self.force_points, fdir=self.load_vectors, ff=self.load_forces,
            nf=len(spec.forces), ea=ea, eb=eb, eaxis=eaxis, ew=ew, nw=len(self.roads),
            ekind=np.array([KIND[k] for k in self.element_kinds], dtype=int), eparam=eparam,
            eu=eu, ez=ez, enz=enz, uel=uel, nz=self.nz)
        jac = self.constraint_jacobian(self.q0[None])[0]
        if self.dep.size:
            if np.linalg.matrix_rank(jac[:, self.dep]) < self.dep.size:
                raise ConfigError(spec.source, 'independent',
                                  'the dependent coordinates are not determined by the links '
                                  'at the given geometry (singular constraint Jacobian)')

    def state_at(self, qi, vi=None, z=None):
        """Return x = (q_i, q_dot_i, z): rates 0 and internal states at start by default."""
        qi = np.asarray(qi, float)
        vi = np.zeros(self.ni) if vi is None else np.asarray(vi, float)
        z = self.z0 if z is None else np.asarray(z, float)
        return np.concatenate([qi, vi, z])

    def dynamics(self):
        """Return the evaluator the controllers use (:class:`.dynamics.Dynamics`)."""
        from polode_ros.mechanics.dynamics import Dynamics
        return Dynamics(self)

    def state_names(self):
        """Return the state entries' names: independent coordinates, their rates, then z."""
        return (list(self.independent) + [c + '_dot' for c in self.independent]
                + list(self.state_labels))

    @property
    def spring_preload(self):
        """Return the springs' preloads (N, compression positive), in ``springs`` order."""
        return self.preloads[self._spring_loads]

    @property
    def n_inputs(self):
        """
        Return the size of the kernels' input vector.

        The external force magnitudes (``forces``), then the road heights (m) and their
        rates (m/s) under each track in ``roads``; a shorter vector means a flat road.
        """
        return len(self.forces) + 2 * len(self.roads)

    # ----------------------------------------------------------------------------- points
    def point_positions(self, q):
        """Global positions of all points, shape (B, P, 2), and their rotated offsets R r."""
        qe = np.concatenate([q, np.zeros_like(q[:, :1])], axis=1)
        th = qe[:, self.p_th]
        c, s = np.cos(th), np.sin(th)
        rx, ry = self.p_r[:, 0], self.p_r[:, 1]
        rot = np.stack([c * rx - s * ry, s * rx + c * ry], axis=-1)
        trans = np.stack([qe[:, self.p_tx], qe[:, self.p_ty]], axis=-1)
        return self.p_base + trans + rot, rot

    def point_jacobians(self, rot):
        """d(point position)/dq for all points, shape (B, P, 2, n), from ``R r``."""
        perp = np.stack([-rot[..., 1], rot[..., 0]], axis=-1)
        return self.p_jconst + perp[..., None] * self.p_eth[None, :, None, :]

    def lengths(self, q, a, b):
        """Distances between point sets ``a`` and ``b`` at ``q``, shape (B, E)."""
        pos, _ = self.point_positions(q)
        d = pos[:, a] - pos[:, b]
        return np.sqrt(np.sum(d * d, axis=-1))

    def distance_terms(self, pos, jp, a, b):
        """Return d = x_a - x_b, l = |d| and grad l (B, E, n) for element end points."""
        d = pos[:, a] - pos[:, b]
        jd = jp[:, a] - jp[:, b]
        length = np.sqrt(np.sum(d * d, axis=-1))
        grad = np.einsum('bei,bein->ben', d, jd) / length[..., None]
        return d, length, grad

    # ------------------------------------------------------------------------ constraints
    def constraint_values(self, q):
        """Gamma (eq. 42) for every rigid link, shape (B, m)."""
        return self._constraints(q)[0]

    def constraint_jacobian(self, q):
        """dGamma/dq, shape (B, m, n)."""
        return self._constraints(q)[1]

    def _constraints(self, q):
        q = np.atleast_2d(q)
        gam = np.zeros((q.shape[0], self.link_a.size), dtype=q.dtype)
        jac = np.zeros((q.shape[0], self.link_a.size, self.n), dtype=q.dtype)
        for k in range(q.shape[0]):
            kernel.constraints(self.model, kernel.as_row(q[k]), gam[k], jac[k])
        return gam, jac

    def length_residual(self, q):
        """Rigid-link length errors |x_a - x_b| - l in metres, shape (B, m)."""
        return self.lengths(q, self.link_a, self.link_b) - self.link_len

    def solve_dependent(self, qi, qd_guess):
        """
        Solve Gamma(q_i, q_d) = 0 for q_d by Newton's method from ``qd_guess`` (batched).

        Parameters
        ----------
        qi : ndarray, shape (B, ni)
            Independent coordinates.
        qd_guess : ndarray, shape (B, n - ni) or (n - ni,)
            Start of the iteration (the last solution along a trajectory).

        Returns
        -------
        ndarray, shape (B, n)
            The full coordinates.

        Raises
        ------
        ConstraintError
            If Newton's method does not converge (the links cannot be closed).

        """
        qi = np.atleast_2d(np.asarray(qi, float))
        guess = np.broadcast_to(np.asarray(qd_guess, float),
                                (qi.shape[0], self.dep.size))
        out = np.empty((qi.shape[0], self.n))
        for k in range(qi.shape[0]):
            out[k], ok = kernel.close_links(self.model, kernel.as_row(qi[k]),
                                            kernel.as_row(guess[k]), NEWTON_TOL)
            if not ok:
                raise ConstraintError('the rigid links cannot be closed at this state '
                                      f'(Newton did not converge in {NEWTON_MAX_ITER} '
                                      'iterations)')
        return out

    def dof(self, q, locked=()):
        """Degrees of freedom at ``q`` with the named dampers treated as rigid links."""
        return self.velocity_space(q, locked).shape[1]

    def velocity_space(self, q, locked=(), tol=1e-9):
        """Orthonormal basis (n, k) of admissible velocities with ``locked`` dampers rigid."""
        q = np.asarray(q, float).reshape(1, -1)
        rows = [self.constraint_jacobian(q)[0]]
        if locked:
            idx = [self.dampers.index(name) for name in locked]
            pos, rot = self.point_positions(q)
            jp = self.point_jacobians(rot)
            _, _, grad = self.distance_terms(pos, jp, self.damper_a[idx], self.damper_b[idx])
            rows.append(grad[0])
        jac = np.vstack(rows)
        _, sv, vt = np.linalg.svd(jac)
        rank = int(np.sum(sv > tol * max(1.0, sv[0] if sv.size else 1.0)))
        return vt[rank:].T


def resolve_preloads(mech, source=None, _seen=None, search=()):
    """
    Set the static loads of springs (preload, compression positive) and tires (load), N.

    ``auto`` takes the loads with which these elements hold the given geometry in static
    equilibrium (least squares on the reduced equations; refused where it is not determined
    or no load can do it); ``{from: other.yaml}`` copies that of the same-named element of
    another mechanism, so two models can share one value.  A relative ``from`` is looked up
    beside the file that names it, then in the folders ``search`` (the package's config:
    a model file copied elsewhere still finds the model it takes its loads from).
    """
    spec = mech.spec
    source = source or spec.source
    seen = set() if _seen is None else _seen
    pre = np.zeros(mech.preloaded.size)
    auto = []
    keys = [f'{es.law.SECTION}.{es.name}.{"load" if es.kind == "tire" else "preload"}'
            for es in (mech.element_specs[e] for e in mech.preloaded)]
    for k, e in enumerate(mech.preloaded):
        es = mech.element_specs[e]
        value = es.fields['preload']
        key = keys[k]
        if value == 'auto':
            auto.append(k)
        elif isinstance(value, dict):
            other_path = _preload_source(value['from'], source, search, key)
            if os.path.abspath(other_path) in seen:
                raise ConfigError(source, key + '.from', 'preload references form a cycle')
            seen.add(os.path.abspath(source))
            other = load_mechanism(other_path, _seen=seen, search=search)
            names = [other.elements[j] for j in other.preloaded]
            if es.name not in names:
                raise ConfigError(source, key + '.from', f'{other_path} has no spring or '
                                  f'tire {es.name!r}')
            pre[k] = other.preloads[names.index(es.name)]
        else:
            pre[k] = value
    set_preloads(mech, pre)
    if auto:
        q_gen, per_unit = _static_forces(mech, mech.preloaded[auto])
        sol, *_ = np.linalg.lstsq(per_unit, -q_gen, rcond=None)
        rank = np.linalg.matrix_rank(per_unit, tol=1e-9 * max(1.0, np.abs(per_unit).max()))
        if rank < len(auto):
            raise ConfigError(source, keys[auto[0]], 'auto is not determined by this '
                              'mechanism (its rigid links hold the geometry at any preload); '
                              'give a number or {from: file}')
        pre[auto] = sol
        resid = q_gen + per_unit @ sol
        if np.max(np.abs(resid)) > 1e-6 * max(1.0, np.max(np.abs(q_gen))):
            raise ConfigError(source, 'springs', 'no spring preload holds the given geometry '
                              f'in static equilibrium (residual {np.max(np.abs(resid)):.3g})')
        set_preloads(mech, pre)
    return mech


def set_preloads(mech, preload):
    """Give the preloaded elements (springs, tires) these loads (N): their parameters."""
    mech.preloads = np.asarray(preload, float).copy()
    for k, e in enumerate(mech.preloaded):
        es = mech.element_specs[e]
        row = es.law.parameters(es.fields, mech.element_len0[e], mech.preloads[k])
        mech.model.eparam[e, :len(row)] = row


def _static_forces(mech, auto):
    """
    Return the reduced static forces at the file's geometry, at rest.

    Those of gravity and every element as it stands, and per newton of load of each
    element (index) in ``auto``.
    """
    x = np.concatenate([mech.q0[mech.ind], np.zeros(mech.ni), mech.z0])
    phi, _, _, mass_r, grad_e, *_ = kernel.evaluate_one(
        mech.model, x, np.zeros(len(mech.forces)), mech.q0[mech.dep], 0, NEWTON_TOL)
    q_gen = mass_r @ phi[mech.ni:2 * mech.ni]
    # one newton more preload lowers the tension by 1: the force +grad(l)
    return q_gen, grad_e[auto].T


def damping_values(mech, spec, source, key, base=None):
    """Damping vector from nominal / max / min or a mapping over ``base`` (nominal)."""
    u = (mech.u_nominal if base is None else np.asarray(base, float)).copy()
    if spec is None or spec == 'nominal':
        return mech.u_nominal.copy() if base is None else u
    if spec == 'max':
        return mech.u_max.copy()
    if spec == 'min':
        return mech.u_min.copy()
    if not isinstance(spec, dict):
        raise ConfigError(source, key, f'expected nominal, max, min or a mapping, got {spec!r}')
    for name, value in spec.items():
        if name not in mech.dampers:
            raise ConfigError(source, f'{key}.{name}', f'unknown damper; the model has '
                              f'{mech.dampers}')
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(
                value) or value < 0:
            raise ConfigError(source, f'{key}.{name}', f'expected a damping >= 0, got {value!r}')
        u[mech.dampers.index(name)] = float(value)
    return u


def _preload_source(name, source, search, key):
    """Return the file a ``{from: name}`` preload names (see :func:`resolve_preloads`)."""
    if os.path.isabs(name):
        return name
    here = os.path.dirname(os.path.abspath(source))
    for folder in (here, *search):
        path = os.path.join(folder, name)
        if os.path.isfile(path):
            return path
    raise ConfigError(source, key + '.from', f'no {name} beside this file or in the '
                      "package's config (a relative path is read from the file's folder)")


def load_mechanism(path, _seen=None, search=()):
    """
    Load, validate and compile a mechanism YAML file, preloads resolved.

    ``search``: folders a relative ``{from: ...}`` preload is looked up in after the file's
    own (:func:`resolve_preloads`).
    """
    spec = load_mechanism_spec(path)
    return resolve_preloads(Mechanism(spec), _seen=_seen, search=search)
