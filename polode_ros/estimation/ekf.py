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
"""

ITERATIONS = 5

import numpy as np

from polode_ros.errors import ConstraintError
from polode_ros.estimation.kalman import KalmanFilter

ITERATIONS = 5


class ExtendedKalmanFilter(KalmanFilter):
    """The EKF (see the module); parameters as :class:`.kalman.KalmanFilter`."""

    def predict(self, u, forces, rates):
        """
        Predict over ``len(forces) - 1`` integrator steps with damping ``u``.

        ``forces`` (m + 1, nf) and ``rates`` (m, nf): the known forces at the step times
        and their rates.  Returns False (the estimate kept) where the mean's links could
        not close or it left the finite numbers.
        """
        model = self.model
        forces = np.atleast_2d(np.asarray(forces, float))
        dt = (forces.shape[0] - 1) * model.step
        try:
            phi, q_d = model.transition(self.x, u, forces[0], self.qd, dt)
            x, qd, ok = model.propagate(self.x, u, forces, rates, self.qd)
            # a mean whose links close (the engine's own check: a state it cannot close is
            # no car's) before the estimate is taken
            if ok:
                model.measure_model.dyn.evaluate(x[:model.nx], model.inputs(x, forces[-1]))
        except ConstraintError:
            ok = False
        if not (ok and self.accept(x, phi @ self.P @ phi.T + q_d)):
            self.failed_predictions += 1
            return False
        self.qd = qd
        self.u, self.force = np.array(u, float), forces[-1].copy()
        return True

    def update(self, sensor, z):
        """
        Correct the estimate with sensor ``sensor``'s reading ``z`` (its channels).

        Returns the :class:`.kalman.Innovation` (the first linearization's, which the gate
        judges); a rejected one leaves the estimate.
        """
        model = self.model
        z = np.asarray(z, float)
        r = model.noise(sensor)
        r_inv = np.linalg.inv(r) if np.all(np.diag(r) > 0) else None
        x0, qd = self.x.copy(), self.qd.copy()
        xi, verdict = x0, None
        for _ in range(ITERATIONS):
            try:
                zp = model.measure(xi, self.u, self.force, sensor, qd)
                hmat = model.measurement_jacobian(xi, self.u, self.force, sensor, qd)
            except ConstraintError:
                return self.refused(sensor, 'links cannot close at the estimate')
            s = hmat @ self.P @ hmat.T + r
            y = z - zp - hmat @ (x0 - xi)
            if verdict is None:
                verdict = self.judge(sensor, y, s)
                if not verdict.accepted:
                    return verdict
            gain = np.linalg.solve(s, hmat @ self.P).T           # P H^T S^-1 (S symmetric)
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
