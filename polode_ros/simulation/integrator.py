# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
A linearly implicit integrator that stays stable from 0 to 1e8 N s/m of damping.

ROS2, the two-stage Rosenbrock-W method of Verwer, Spee, Blom and Hundsdorfer (SIAM J. Sci.
Comput. 20, 1999), with gamma = 1 + 1/sqrt(2).  It is L-stable and second order for *any*
matrix W, so W need only carry the stiff part of the Jacobian.  With the reduced element
gradients G = dl/dq_i and each element's C = dT/dl_dot from its law (u for a damper), that
part is (``kernel.stiff_jacobian``)

- ``d(qddot_i)/d(qdot_i) = -M_r^-1 G^T C G``, always;
- the internal states' block dz_dot/dz with their couplings (an actuator lag of a few
  milliseconds is stiff at a millisecond step), always; and
- ``d(qddot_i)/d(q_i) = -M_r^-1 G^T C H`` with H = (d^2 l / dq_i^2) qdot_i, the change of
  the stroke velocities with position, added when some element is stiff on this step
  (gamma h C_e G_e M_r^-1 G_e^T > STIFF).  Without it a damper at 1e8 N s/m loses accuracy
  (1.3 % of the roll amplitude over 6 s at 1 ms, against 0.03 % with it).

A damper at 1e8 N s/m then behaves as a rigid link (its stroke velocity is annihilated each
step) instead of blowing the step up, as explicit Runge-Kutta would.

scipy's ``solve_ivp`` (Radau, BDF) is the reference in the tests; it is not used here
because a fixed-step, one-factorization-per-step method is what a real-time plant and a
lockstep simulation need (a fixed cost per period, no step rejection).
"""

import math

import numpy as np

from polode_ros.errors import ConstraintError
from polode_ros.mechanics import kernel

GAMMA = 1.0 + 1.0 / math.sqrt(2.0)
STIFF = 10.0    # gamma h u G M^-1 G^T above which the position coupling enters W


class Ros2Integrator:
    """
    Fixed-step ROS2 for ``xdot = Phi(x) + Theta(x) u + y(x, t)``.

    Parameters
    ----------
    dynamics : polode_ros.mechanics.dynamics.Dynamics
    step : float
        Step size h, s.
    force : callable
        ``force(t) -> ndarray (nf,)``, the external force magnitudes.
    force_rate : callable, optional
        ``force_rate(t) -> ndarray (nf,)``, their time derivative (for the non-autonomous
        term of the method); a central difference of ``force`` by default.

    """

    def __init__(self, dynamics, step, force, force_rate=None):
        if not step > 0.0:
            raise ValueError(f'step must be positive, got {step!r}')
        self.dyn = dynamics
        self.h = float(step)
        self.force = force
        self.force_rate = force_rate or self._central_rate
        self.stiff = STIFF
        self._ni = dynamics.mech.ni

    def _central_rate(self, t):
        d = 1e-6
        return (np.asarray(self.force(t + d)) - np.asarray(self.force(t - d))) / (2 * d)

    def step(self, x, t, u):
        """
        Advance one step from ``(t, x)`` with damping ``u`` held constant.

        Returns
        -------
        ndarray, shape (nx,)
            The state at ``t + h``.

        Raises
        ------
        ConstraintError
            If the rigid links cannot be closed during the step or at its end.

        """
        return self.advance(np.asarray(x, float), np.asarray(u, float),
                            np.asarray(self.force(t), float),
                            np.asarray(self.force(t + self.h), float),
                            np.asarray(self.force_rate(t), float), t)

    def advance(self, x, u, f0, f1, rate0, t=float('nan')):
        """
        :meth:`step` with the forces at t and t + h and the rate at t given (float arrays).

        ``t`` only names the time in an error message.
        """
        dyn = self.dyn
        x_new, qd, ok = kernel.ros2_step(dyn.model, x, u, f0, f1, rate0, self.h, GAMMA,
                                         dyn.qd_last, dyn.tol, self.stiff)
        if not ok:
            raise ConstraintError(f'the rigid links cannot be closed at t = {t:.6g} s '
                                  '(singular or unreachable configuration)')
        dyn.qd_last = qd
        try:        # the end state too: a step may carry the linkage past its toggle
            dyn.evaluate(x_new, f1)
        except ConstraintError:
            raise ConstraintError(f'the rigid links cannot be closed at the end of the step '
                                  f'from t = {t:.6g} s (past a toggle)') from None
        return x_new
