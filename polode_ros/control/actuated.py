# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
A controller on a plant whose dampers are actuators: a lag, or MR dampers behind a driver.

The controller keeps the ideal model (``half_car_dass_tires``); the plant is the same
mechanism with other damper laws (``lagged_damper``, ``mr_damper``), so its state has more
internal states.  :func:`project_state` gives the controller the plant's state in its own
model's layout (the coordinates and rates, and the internal states both models have), as the
controller node reads the plant's JointState.  :class:`DrivenPolicy` is the offline loop of
the three nodes: the controller's damping command, then, for MR dampers, the driver's coil
currents from the dampers' measured elongation rates (:func:`damper_rates`).
"""

import numpy as np

from polode_ros.control.mr_driver import MRDriver
from polode_ros.mechanics.dynamics import Dynamics, report


def project_state(src, dst, x):
    """
    Return the state ``x`` of mechanism ``src`` in the layout of mechanism ``dst``.

    The same independent coordinates and rates; each of ``dst``'s internal states from the
    ``src`` state of its label, or its start value where ``src`` has none (a damper law
    without that state).
    """
    x = np.asarray(x, float)
    z = np.array(dst.z0, float)
    labels = list(src.state_labels)
    for k, label in enumerate(dst.state_labels):
        if label in labels:
            z[k] = x[2 * src.ni + labels.index(label)]
    return np.concatenate([x[:2 * src.ni], z])


def damper_rates(mech, q, qdot):
    """Return the elongation rate of each of ``mech``'s dampers (m/s) at full coordinates."""
    rows = [mech.elements.index(d) for d in mech.dampers]
    rep = report(mech, q, qdot, np.zeros(len(mech.dampers)), mech.state_at(mech.q0[mech.ind]),
                 np.zeros(len(mech.forces)))
    return rep.rates[0, rows]


class DrivenPolicy:
    """
    The offline loop of controller (and driver) on an actuated plant.

    A policy for :func:`polode_ros.simulation.simulate.simulate` on ``plant``: at each
    control instant the controller decides on the projected state; with an ``MRDriver``
    the command goes through it (the elongation rates from the plant's state, the period
    ``period``) and the policy returns coil currents.

    Parameters
    ----------
    ctl : Controller
        On the ideal model.
    plant : Mechanism
        The plant's model.
    driver : MRDriver, optional
        For a plant with MR dampers.
    period : float
        The control period, s (the driver's observer step).

    """

    wants_force = True
    wants_full_state = True

    def __init__(self, ctl, plant, driver=None, period=0.005):
        self.ctl = ctl
        self.plant = plant
        self.driver = driver
        self.period = float(period)
        self.dyn = Dynamics(plant)
        self.nf = len(ctl.mech.forces)
        self.log = []

    def __call__(self, t, x, force, full=None):
        """
        Return the plant's command (damping, or currents) for state ``x`` at ``t``.

        ``full``: the full coordinates and rates (q, qdot) the driver's rates come from, as
        plant_sim publishes them; solved from ``x`` where not given.
        """
        cmd = self.ctl.step(t, project_state(self.plant, self.ctl.mech, x),
                            np.asarray(force)[:self.nf])
        if self.driver is None:
            self.log.append((t, cmd, None))
            return cmd.u
        if full is None:
            ev = self.dyn.evaluate(x, force)
            full = ev.q[0], ev.qdot[0]
        out = self.driver.step(cmd.u, damper_rates(self.plant, *full), self.period)
        if self.ctl.actuator is not None:
            self.ctl.actuator.measure(out.expected_damping)
        self.log.append((t, cmd, out))
        return out.current


def driven_policy(ctl, plant, period, compensate=True):
    """Return the :class:`DrivenPolicy` for ``plant``, through an MR driver on MR dampers."""
    mr = 'mr_damper' in plant.damper_kinds
    driver = MRDriver(plant, compensate_lag=compensate) if mr else None
    return DrivenPolicy(ctl, plant, driver, period)
