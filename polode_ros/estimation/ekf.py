# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The extended Kalman filter on the model file the plant and the controller load.

Prediction: the mean by the plant's own integrator (:meth:`.augmented.AugmentedModel.propagate`),
the covariance by P = Phi P Phi^T + Q_d with Phi = expm(A dt) of the engine's complex-step
Jacobian.  Update: H by central differences of the measurement function, the gain
K = P H^T S^-1, and the covariance in Joseph form, P = (I - K H) P (I - K H)^T + K R K^T,
which stays symmetric and positive semi-definite in floating point.

Iterated where the measurement is not linear over the step: after an update the reading is
predicted again at the new estimate, and where it misses the linear prediction by more
than a tenth of its noise (in R's metric) the update is taken again linearized there
(Gauss-Newton, the iterated EKF: x_i+1 = x + K_i (z - h(x_i) - H_i (x - x_i)), at most
``ITERATIONS``).  The DASS's accelerometer is: d a_x / d phi is 45 m/s^2/rad at rest and 12
at 0.05 rad, so an estimator that starts at rest on a car rolling 50 mrad took 0.46 m/s^2
of linearization error into the accelerometer's bias and refused every IMU reading after
it; iterated, it follows the car from its second reading on.

Held linearizations (``hold`` s, 0 by default: every prediction and update linearizes
afresh, the textbook EKF): A and each sensor's H are taken again only once they are
``hold`` old, and the transitions of A are kept per prediction length.  The mean and each
predicted reading stay exact (the plant's integrator, the compiled h); only the covariance's
linear maps are held, and an update whose linear prediction misses (the iteration's test
above) linearizes afresh at once.  A linearization costs most of a step (on the DASS with
tires: A and its Van Loan exponential 0.7 ms, an accelerometer's H 0.47 ms, against the
mean's 0.14 ms an integrator step), so a node at sensor rates holds them over a control
period (``config/ros_estimator.yaml``).  The held maps belong to the filter's state: a
snapshot keeps them, so a replay linearizes where the first pass did.
"""

import numpy as np

from polode_ros.errors import ConstraintError
from polode_ros.estimation.kalman import KalmanFilter

ITERATIONS = 5


class ExtendedKalmanFilter(KalmanFilter):
    """
    The EKF (see the module); parameters as :class:`.kalman.KalmanFilter`, and ``hold``.

    Parameters
    ----------
    hold : float
        How long A and each sensor's H are reused, s (0: linearize at every use).

    """

    def __init__(self, model, x0, p0, gate=0.999, hold=0.0, scheduled=False):
        super().__init__(model, x0, p0, gate)
        self.hold_steps = max(int(round(float(hold) / model.step)), 0)
        self.scheduled = bool(scheduled)    # relinearize() keeps them; readings at 2 holds
        self.steps = 0                  # integrator steps predicted since the start
        self.held_a = None              # (steps, A, {steps of a prediction: (Phi, Q_d)})
        self.held_h = {}                # sensor -> (steps, H)
        self.linearized = 0             # A or H taken afresh (a bench's count)

    def _fresh(self, held):
        """
        Whether a held linearization is missing or as old as ``hold`` (always at 0).

        While ``looking_ahead`` (an estimate predicted on a copy, :meth:`.timeline.Timeline.
        estimate`) a held one is used at any age: the copy is put back after, so a fresh
        linearization there was thrown away and taken again by the next reading (the node
        linearized A 700 times a second for the 200 its hold of 5 ms asks).
        """
        if held is not None and self.looking_ahead:
            return False
        hold = self.hold_steps * (2 if self.scheduled else 1)
        return held is None or hold == 0 or self.steps - held[0] >= hold

    def _dynamics_jacobian(self, xi, x0, qd):
        """
        Return A for an accelerometer's H at ``xi``: the held one within its hold.

        At an iteration's point (``xi`` not ``x0``) the held one too, at any age but with
        ``hold`` 0: the iteration is for the reading's own curvature (the accelerometer's
        gravity term turning with the roll), which the chain rule's H_x and G take at
        ``xi``; A's change over the step is of second order.  A fresh one at x0 is held for
        the next prediction too.
        """
        held = self.held_a
        if held is not None and self.hold_steps and (xi is not x0 or not self._fresh(held)):
            return held[1]
        a = self.model.jacobian(xi, self.u, self.force, qd)
        self.linearized += 1
        if xi is x0:
            self.held_a = (self.steps, a, {})
        return a

    def relinearize(self, steps=5, u=None):
        """
        Take A, its transitions over 1 to ``steps`` steps and every sensor's H afresh, now.

        At the estimate and the damping ``u`` (the filter's own by default): the damping
        the coming readings are taken under.  A node that estimates once a period calls it
        once that damping is known (``scheduled``): the readings of the next period then
        find them held and linearize nothing, so what each costs is off the path from a
        reading to a command.  Returns False (the held ones kept) where the links cannot
        close at the estimate.
        """
        model = self.model
        u = self.u if u is None else np.asarray(u, float)
        try:
            a = model.jacobian(self.x, u, self.force, self.qd)
            held_h = {name: (self.steps, model.measurement_jacobian(
                self.x, u, self.force, name, self.qd, a=a)) for name in model.sensors}
        except ConstraintError:
            return False
        finally:
            model.measure_model.dyn.qd_last = self.qd.copy()
        self.held_a, self.held_h = (self.steps, a, {}), held_h
        self.linearized += 1 + len(held_h)
        self._transition(u, self.force, steps)
        return True

    def _transition(self, u, force, m):
        """Return (Phi, Q_d) over ``m`` steps from the held A or a fresh one."""
        model = self.model
        if self._fresh(self.held_a):
            self.held_a = (self.steps, model.jacobian(self.x, u, force, self.qd), {})
            self.linearized += 1
        maps = self.held_a[2]
        if 1 not in maps:
            maps[1] = model.discretize(self.held_a[1], model.step)
        if m not in maps:
            # over m steps of the held (linear, time-invariant) A: Phi_m = Phi_1 Phi_m-1 and
            # Q_d,m = Phi_1 Q_d,m-1 Phi_1^T + Q_d,1, exactly what expm(A m dt) and Van Loan's
            # integral give, for two small products instead of an exponential
            k = max(j for j in maps if j < m)
            phi1, q1 = maps[1]
            phi, q_d = maps[k]
            for j in range(k + 1, m + 1):
                phi, q_d = phi1 @ phi, phi1 @ q_d @ phi1.T + q1
                maps[j] = (phi, 0.5 * (q_d + q_d.T))
        return maps[m]

    def snapshot(self):
        """Return the estimate's snapshot with the held linearizations and the time."""
        return super().snapshot(), self.steps, self.held_a, dict(self.held_h)

    def restore(self, snap):
        """Put the filter back to a :meth:`snapshot`."""
        super().restore(snap[0])
        self.steps, self.held_a, self.held_h = snap[1], snap[2], dict(snap[3])
        if self.held_a is not None:
            self.held_a = (self.held_a[0], self.held_a[1], dict(self.held_a[2]))

    def predict(self, u, forces, rates):
        """
        Predict over ``len(forces) - 1`` integrator steps with damping ``u``.

        ``forces`` (m + 1, nf) and ``rates`` (m, nf): the known forces at the step times
        and their rates.  Returns False (the estimate kept) where the mean's links could
        not close or it left the finite numbers.
        """
        model = self.model
        forces = np.atleast_2d(np.asarray(forces, float))
        m = forces.shape[0] - 1
        try:
            phi, q_d = self._transition(u, forces[0], m)
            # ok: the engine closed the links at every step (a state it cannot close is no
            # car's), the last with qd, where the next Newton solve starts
            x, qd, ok = model.propagate(self.x, u, forces, rates, self.qd)
            model.measure_model.dyn.qd_last = np.array(qd, float)
        except ConstraintError:
            ok = False
        if not (ok and self.accept(x, phi @ self.P @ phi.T + q_d)):
            self.failed_predictions += 1
            return False
        self.qd = qd
        self.u, self.force = np.array(u, float), forces[-1].copy()
        self.steps += m
        return True

    def update(self, sensor, z):
        """
        Correct the estimate with sensor ``sensor``'s reading ``z`` (its channels).

        Returns the :class:`.kalman.Innovation` (the first linearization's, which the gate
        judges); a rejected one leaves the estimate.
        """
        model = self.model
        z = np.asarray(z, float)
        r, r_inv = model.noise_and_inverse(sensor)
        x0, qd = self.x.copy(), self.qd.copy()
        xi, verdict = x0, None
        for _ in range(ITERATIONS):
            try:
                zp = model.measure(xi, self.u, self.force, sensor, qd)
                held = self.held_h.get(sensor)
                if xi is x0 and not self._fresh(held):
                    hmat = held[1]
                else:
                    a = (self._dynamics_jacobian(xi, x0, qd) if model.accelerometer(sensor)
                         else None)
                    hmat = model.measurement_jacobian(xi, self.u, self.force, sensor, qd, a=a)
                    self.linearized += 1
                    if xi is x0:
                        self.held_h[sensor] = (self.steps, hmat)
            except ConstraintError:
                return self.refused(sensor, 'links cannot close at the estimate')
            hp = hmat @ self.P
            s = hp @ hmat.T + r
            y = z - zp - hmat @ (x0 - xi)
            try:
                # one inverse of the small S for the gate and the gain (two solves cost
                # 2 x 9 us of a reading's 250 in numpy's call overhead)
                s_inv = np.linalg.inv(s)
            except np.linalg.LinAlgError:
                return self.refused(sensor, 'singular innovation covariance')
            if verdict is None:
                verdict = self.judge(sensor, y, s, s_inv)
                if not verdict.accepted:
                    return verdict
            gain = (s_inv @ hp).T                   # P H^T S^-1 (P and S symmetric)
            x_new = x0 + gain @ y
            if r_inv is None:
                break
            # linear enough? the reading at the new estimate against its linear prediction
            try:
                miss = (model.measure(x_new, self.u, self.force, sensor, qd)
                        - (zp + hmat @ (x_new - xi)))
            except ConstraintError:
                break
            if miss @ r_inv @ miss < 0.01:
                break
            xi = x_new
        ikh = np.eye(model.n) - gain @ hmat
        before = self.snapshot()
        if not self.accept(x_new, ikh @ self.P @ ikh.T + gain @ r @ gain.T):
            verdict.accepted, verdict.reason = False, 'non-finite update'
        elif not self.close_links():
            self.restore(before)
            verdict.accepted, verdict.reason = False, 'links cannot close at the update'
        return verdict
