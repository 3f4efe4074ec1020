# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Baselines a user would pick instead of the paper's controller, with the same interface.

- :class:`Passive` -- constant damping (c0, or u_max on every damper).
- :class:`Skyhook` -- roll skyhook: each damper produces, where it can, the force of a
  damper c_sky between the body and an inertial "sky" acting against the roll rate; on-off
  (u_max where it helps, u_min elsewhere) or continuous (the matching coefficient, clipped).
- :class:`ClippedLQR` -- the classic semi-active benchmark: one constant-gain active LQR
  designed on the linearization at rest with damper *forces* as inputs, its force demand
  realized by the damper where the force is dissipative and clipped to the bounds.
- :class:`Groundhook`, :class:`ADD`, :class:`SkyhookADD` -- the two-state laws of the
  semi-active literature, per damper from the motion of its two mounts (road holding,
  comfort, and their mix).
"""

import numpy as np

from polode_ros.control.base import Controller, FallbackRequest
from polode_ros.control.riccati import care
from polode_ros.control.slqr import weight_matrix
from polode_ros.errors import ConfigError
from polode_ros.mechanics.diagnostics import linearize


class Passive(Controller):
    """Constant damping ``u`` (clipped to the bounds)."""

    name = 'passive'

    def __init__(self, mech, u, **kwargs):
        super().__init__(mech, **kwargs)
        self.u = np.array(u, float).reshape(len(mech.dampers))

    def decide(self, t, x, force):
        """Return the constant damping."""
        return self.u.copy(), {}


class _StrokeModel(Controller):
    """Shared: stroke velocities and their roll lever arms from the model at x."""

    def __init__(self, mech, **kwargs):
        super().__init__(mech, **kwargs)
        if 'phi' not in mech.independent:
            raise ConfigError('controller', 'model', 'needs an independent roll angle phi')
        self.k_phi = mech.independent.index('phi')
        self.dyn = mech.dynamics()

    def strokes(self, x, force):
        """Stroke velocities ldot (nd,) and reduced gradients G_r (nd, ni) at x."""
        ev = self.dyn.evaluate(x, force)
        return ev.ldot[0], ev.damper_grad_r[0]


class Skyhook(_StrokeModel):
    """
    Roll skyhook, on-off or continuous.

    The desired generalized roll moment is -c_sky * phi_dot.  Damper j exerts the axial
    force f_j = -u_j ldot_j, whose roll moment is f_j dl_j/dphi; it can help when
    ldot_j * phi_dot * dl_j/dphi > 0 (the desired force is dissipative).

    Parameters
    ----------
    mech : Mechanism
        The model.
    c_sky : float
        Skyhook roll damping, N m s/rad, shared evenly by the controllable dampers.
    mode : {'on_off', 'continuous'}
        Switching law.
    **kwargs
        See :class:`Controller`.

    """

    name = 'skyhook'

    def __init__(self, mech, c_sky=2.0e4, mode='on_off', **kwargs):
        super().__init__(mech, **kwargs)
        if mode not in ('on_off', 'continuous'):
            raise ConfigError('controller', 'mode', 'expected on_off or continuous')
        self.mode = mode
        self.c_sky = float(c_sky)
        self.name = f'skyhook_{mode}'
        self.ctrl = np.flatnonzero(self.u_max > self.u_min)

    def decide(self, t, x, force):
        """Switch each controllable damper by the skyhook condition."""
        ldot, grad = self.strokes(x, force)
        rate = x[self.mech.ni + self.k_phi]
        lever = grad[:, self.k_phi]
        u = self.u_min.copy()
        helps = ldot * rate * lever > 0.0
        if self.mode == 'on_off':
            u[helps] = self.u_max[helps]
        else:
            n = max(self.ctrl.size, 1)
            # f_j* with f_j* lever_j summing to -c_sky rate: f_j* = -c_sky rate / (n lever_j)
            with np.errstate(divide='ignore', invalid='ignore'):
                want = self.c_sky * rate / (n * lever * ldot)
            u[helps] = want[helps]
        u[self.u_max <= self.u_min] = self.u_min[self.u_max <= self.u_min]
        return np.nan_to_num(u, nan=0.0, posinf=1e300), {}


class ClippedLQR(_StrokeModel):
    """
    Clipped-optimal control: a constant active LQR, realized by the dampers.

    The LQR is designed once on the linearization at rest without damping from the
    controlled dampers (their whole force is the LQR's input; held dampers keep theirs),
    with the axial damper forces as inputs (B_f = [0; M_r^-1 G_r^T] per newton), weights
    ``q_weights`` and ``r_force`` (on the force scaled by a reference force).  At run
    time the force demand f* = -K (x - x_0) is produced where it is dissipative
    (f*_j ldot_j < 0): u_j = -f*_j / ldot_j, clipped; elsewhere u_min.

    Parameters
    ----------
    mech : Mechanism
        The model.
    q_weights : dict
        State weights by name (as for the successive LQR).
    r_force : float
        Weight on (force / force_scale)^2.
    force_scale : float
        Reference force, N (u_max times a stroke speed of 0.1 m/s by default).
    **kwargs
        See :class:`Controller`.

    """

    name = 'clipped_lqr'

    def __init__(self, mech, q_weights, r_force=1.0, force_scale=None, **kwargs):
        super().__init__(mech, **kwargs)
        self.ctrl = np.flatnonzero(self.u_max > self.u_min)
        x0 = self.dyn.initial_state()
        held = np.where(self.u_max > self.u_min, 0.0, self.u_min)   # held dampers stay
        a_mat, _, _ = linearize(mech, x0, held)
        ev = self.dyn.evaluate(x0, np.zeros(len(mech.forces)))
        grad = ev.damper_grad_r[0][self.ctrl]
        minv = np.linalg.inv(ev.mass_r[0])
        b_f = np.vstack([np.zeros((mech.ni, self.ctrl.size)), minv @ grad.T])
        if force_scale:
            scale = float(force_scale)
        else:
            scale = float(np.max(self.u_max[self.ctrl])) * 0.1
        self.scale = scale
        q = weight_matrix(mech, q_weights)
        s = care(a_mat, b_f * scale, q, np.eye(self.ctrl.size) * float(r_force))
        self.gain = (b_f * scale).T @ s / float(r_force) * scale
        self.x0 = x0

    def decide(self, t, x, force):
        """Realize the constant-gain force demand where it is dissipative."""
        ldot, _ = self.strokes(x, force)
        want = -self.gain @ (x - self.x0)
        u = self.u_min.copy()
        ld = ldot[self.ctrl]
        if not np.all(np.isfinite(ld)):
            raise FallbackRequest('non-finite stroke velocity')
        dissipative = want * ld < 0.0
        with np.errstate(divide='ignore', invalid='ignore'):
            coeff = -want / ld
        u_c = self.u_min[self.ctrl].copy()
        u_c[dissipative] = coeff[dissipative]
        u[self.ctrl] = u_c
        return np.nan_to_num(u, nan=0.0, posinf=1e300), {}


class _MountModel(Controller):
    """
    Shared: each damper's stroke velocity and the motion of its two mounts at x.

    A damper acts between a point on the diagnostics body (the car body, "sprung") and a
    point on another body (the wheel carrier, "unsprung").  The mounts' velocities come
    from the model at x; their accelerations from the change of those velocities since the
    last call (what a controller without accelerometers computes; a lag of half a period).
    """

    def __init__(self, mech, **kwargs):
        super().__init__(mech, **kwargs)
        self.dyn = mech.dynamics()
        body = mech.diagnostics_body
        owner = {p.name: p.body for p in mech.spec.points.values()}
        ends = []
        for name in mech.dampers:
            es = mech.element_specs[mech.elements.index(name)]
            if owner[es.a] == body and owner[es.b] != body:
                ends.append((mech.point_index[es.a], mech.point_index[es.b], 1.0))
            elif owner[es.b] == body and owner[es.a] != body:
                ends.append((mech.point_index[es.b], mech.point_index[es.a], -1.0))
            else:
                raise ConfigError('controller', 'model', f'damper {name} does not join the '
                                  f'body {body} to another body')
        self.sprung = np.array([e[0] for e in ends])
        self.unsprung = np.array([e[1] for e in ends])
        self.ctrl = np.flatnonzero(self.u_max > self.u_min)
        self.reset()

    def reset(self):
        """Forget the last mount velocities."""
        super().reset()
        self._last = None

    def mounts(self, t, x, force):
        """
        Return (ldot, e, v_s, v_u, a_s) per damper at x.

        e (nd, 2) is the unit vector from the unsprung to the sprung mount, v_s, v_u their
        velocities and a_s the sprung mount's acceleration (zero at the first call).
        """
        ev = self.dyn.evaluate(x, force)
        q, qdot = ev.q, ev.qdot
        pos, rot = self.mech.point_positions(q)
        jp = self.mech.point_jacobians(rot)[0]
        vel = np.einsum('pin,n->pi', jp, qdot[0])
        d = pos[0, self.sprung] - pos[0, self.unsprung]
        e = d / np.linalg.norm(d, axis=1)[:, None]
        v_s, v_u = vel[self.sprung], vel[self.unsprung]
        ldot = np.einsum('ji,ji->j', e, v_s - v_u)
        a_s = np.zeros_like(v_s)
        if self._last is not None and t > self._last[0]:
            a_s = (v_s - self._last[1]) / (t - self._last[0])
        self._last = (t, v_s)
        return ldot, e, v_s, v_u, a_s

    def switch(self, on):
        """Return u_max where ``on`` (per damper), u_min elsewhere; held dampers held."""
        u = self.u_min.copy()
        on = np.asarray(on, bool)
        u[on] = self.u_max[on]
        return u


class Groundhook(_MountModel):
    """
    Groundhook, on-off (Valasek, Novak, Sika and Vaculin, Vehicle System Dynamics 28, 1997).

    The damper is stiff where its force on the wheel opposes the wheel's absolute motion
    (a damper to the ground, "hooked" to it): with the tension T = u l_dot pulling the
    wheel mount toward the body mount, that is l_dot (e . v_u) < 0.  Good for road holding,
    poor for comfort.
    """

    name = 'groundhook'

    def decide(self, t, x, force):
        """Switch each damper by the groundhook condition."""
        ldot, e, _, v_u, _ = self.mounts(t, x, force)
        return self.switch(ldot * np.einsum('ji,ji->j', e, v_u) < 0.0), {}


class ADD(_MountModel):
    """
    Acceleration-driven damper (ADD), on-off.

    Savaresi, Silani and Bittanti, ASME J. Dyn. Syst. Meas. Control 127, 2005.  u_max
    where the body's acceleration along the strut and the stroke velocity have the same
    sign, z_ddot_s (z_dot_s - z_dot_u) > 0, u_min elsewhere: the optimal two-state law for
    comfort (the body acceleration) of the quarter car.
    """

    name = 'add'

    def decide(self, t, x, force):
        """Switch each damper by the ADD condition."""
        ldot, e, _, _, a_s = self.mounts(t, x, force)
        return self.switch(np.einsum('ji,ji->j', e, a_s) * ldot > 0.0), {}


class SkyhookADD(_MountModel):
    """
    Mixed skyhook-ADD (SH-ADD), on-off.

    Savaresi and Spelta, IEEE Trans. Control Syst. Technol. 15, 2007.  Per damper, with
    z_dot_s and z_ddot_s the body mount's velocity and acceleration along the strut: where
    z_ddot_s^2 <= alpha^2 z_dot_s^2 (low frequency) the skyhook condition
    z_dot_s l_dot > 0, elsewhere the ADD condition z_ddot_s l_dot > 0; u_max where it holds.
    ``alpha`` (rad/s) is the crossover between the two, the frequency where the two laws'
    filtering meet (Savaresi and Spelta take the sprung-unsprung invariant point; 2 pi 2 Hz
    by default here).
    """

    name = 'sh_add'

    def __init__(self, mech, alpha=2.0 * np.pi * 2.0, **kwargs):
        super().__init__(mech, **kwargs)
        if not alpha > 0:
            raise ConfigError('controller', 'alpha', 'must be positive')
        self.alpha = float(alpha)

    def decide(self, t, x, force):
        """Switch each damper by the mixed condition."""
        ldot, e, v_s, _, a_s = self.mounts(t, x, force)
        zd = np.einsum('ji,ji->j', e, v_s)
        zdd = np.einsum('ji,ji->j', e, a_s)
        sky = zdd * zdd <= self.alpha ** 2 * zd * zd
        on = np.where(sky, zd * ldot > 0.0, zdd * ldot > 0.0)
        return self.switch(on), {}
