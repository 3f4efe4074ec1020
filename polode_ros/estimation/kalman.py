# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
What the extended and the unscented filter share: the estimate, time, gating, innovations.

A filter keeps the augmented estimate ``x`` (:mod:`.augmented`), its covariance ``P``, the
engine's dependent coordinates at the estimate and the inputs last applied (damping, known
forces).  :meth:`KalmanFilter.update` gates each measurement by its normalized innovation
squared, NIS = y^T S^-1 y, against the chi-square quantile of its channel count at
``gate`` (0.999 by default: a consistent filter rejects one good sample in a thousand);
a rejected sample leaves the estimate as it was and is returned with its reason.
"""

from dataclasses import dataclass

import numpy as np
from scipy.stats import chi2

_QUANTILES = {}                 # (gate, channels) -> the chi-square quantile


@dataclass
class Innovation:
    """One measurement's innovation: y = z - z_pred, its covariance S, NIS, the verdict."""

    sensor: str
    y: np.ndarray
    s: np.ndarray
    nis: float
    accepted: bool
    reason: str = ''


class KalmanFilter:
    """
    The state of a filter on an :class:`.augmented.AugmentedModel` (see the module).

    Parameters
    ----------
    model : AugmentedModel
    x0, p0 : ndarray
        Augmented start and covariance (:meth:`.augmented.AugmentedModel.prior`).
    gate : float
        Probability of the NIS gate (chi-square quantile); 1 switches gating off.

    """

    def __init__(self, model, x0, p0, gate=0.999):
        self.model = model
        self.x = np.array(x0, float)
        self.P = np.array(p0, float)
        mech = model.mech
        self.u = mech.u_nominal.copy()
        self.force = np.zeros(len(mech.forces))
        dyn = model.measure_model.dyn
        dyn.evaluate(self.x[:model.nx], model.inputs(self.x, self.force))
        self.qd = dyn.qd_last.copy()
        self.gate = float(gate)
        self.failed_predictions = 0
        self.looking_ahead = False      # predicting a copy that is put back (an estimate)

    def threshold(self, dof):
        """Return the NIS above which a sample of ``dof`` channels is rejected."""
        if self.gate >= 1.0:
            return np.inf
        key = (self.gate, dof)
        if key not in _QUANTILES:          # scipy's ppf costs 0.3 ms a call
            _QUANTILES[key] = float(chi2.ppf(self.gate, dof))
        return _QUANTILES[key]

    def judge(self, sensor, y, s, s_inv=None):
        """
        Return the :class:`Innovation` of ``y`` with covariance ``s`` and its verdict.

        ``s_inv``: S^-1 where the caller has it (the EKF's gain takes it too).
        """
        try:
            nis = float(y @ (np.linalg.solve(s, y) if s_inv is None else s_inv @ y))
        except np.linalg.LinAlgError:
            return Innovation(sensor, y, s, np.inf, False, 'singular innovation covariance')
        if not np.isfinite(nis):
            return Innovation(sensor, y, s, nis, False, 'non-finite innovation')
        if nis > self.threshold(y.size):
            return Innovation(sensor, y, s, nis, False, 'outlier (NIS gate)')
        return Innovation(sensor, y, s, nis, True)

    def refused(self, sensor, reason):
        """Return the :class:`Innovation` of a reading refused before its NIS (``reason``)."""
        return Innovation(sensor, np.zeros(0), np.zeros((0, 0)), np.nan, False, reason)

    def close_links(self):
        """
        Solve the dependent coordinates at the estimate (after an update moved it).

        The next prediction starts its Newton steps from them: from those of the estimate
        before the update they would jump, which the integrator takes for a linkage that
        left its assembly branch.  Returns False where the links cannot close there.
        """
        from polode_ros.mechanics import kernel
        model = self.model
        dyn = model.measure_model.dyn
        mech = model.mech
        # the engine's Newton solve alone (what Dynamics.evaluate runs before the dynamics:
        # the same iterations from the same start, a tenth of its cost)
        q, ok = kernel.close_links(mech.model, self.x[:mech.ni].copy(), self.qd, dyn.tol)
        if not (ok and np.isfinite(q).all()):
            return False
        self.qd = q[mech.dep].copy()
        dyn.qd_last = self.qd.copy()
        return True

    def accept(self, x, p):
        """Take a new estimate where it is finite; return whether it was."""
        if not (np.isfinite(x).all() and np.isfinite(p).all()):
            return False
        self.x, self.P = x, 0.5 * (p + p.T)
        return True

    def snapshot(self):
        """Return what :meth:`restore` needs to put the filter back where it is now."""
        return (self.x.copy(), self.P.copy(), self.qd.copy(), self.u.copy(), self.force.copy(),
                self.failed_predictions)

    def restore(self, snap):
        """Put the filter back to a :meth:`snapshot`."""
        self.x, self.P, self.qd, self.u, self.force, self.failed_predictions = (
            snap[0].copy(), snap[1].copy(), snap[2].copy(), snap[3].copy(), snap[4].copy(),
            snap[5])

    def nees(self, x_true):
        """Return the NEES of the model's state part against the true state ``x_true``."""
        nx = self.model.nx
        e = self.x[:nx] - np.asarray(x_true, float)[:nx]
        return float(e @ np.linalg.solve(self.P[:nx, :nx], e))
