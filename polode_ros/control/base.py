# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
What every damping controller shares: bounds, the safety net, the command record.

A controller maps (t, x, force) to damping coefficients.  Whatever happens inside it, the
command that leaves :meth:`Controller.step` is finite and inside [u_min, u_max] for every
damper, and a fallback is reported with its reason, never silent.
"""

from dataclasses import dataclass, field
import time

import numpy as np

from polode_ros.errors import ConfigError, ConstraintError


@dataclass
class Command:
    """
    One control decision.

    Attributes
    ----------
    u : ndarray (nd,)
        Damping coefficients, N s/m: finite and inside the bounds.
    active : bool
        False outside the control window (the pre-control damping is applied).
    fallback : str or None
        Why the fallback damping was used, or None.
    saturated : ndarray of bool (nd,)
        Dampers whose demand was clipped to a bound.
    solve_time : float
        Wall time of the decision, s.
    info : dict
        Controller-specific figures (e.g. which Riccati path ran).

    """

    u: np.ndarray
    active: bool = True
    fallback: str = None
    saturated: np.ndarray = None
    solve_time: float = 0.0
    info: dict = field(default_factory=dict)


class Controller:
    """
    Base class: bounds, fallback and the guarantees on every command.

    Parameters
    ----------
    mech : Mechanism
        The model the controller uses (the plant's own description).
    u_min, u_max : array_like, optional
        Bounds per damper (N s/m); the model's by default.
    fallback : array_like, optional
        Safe damping used when a decision cannot be made; nominal (within the bounds) by
        default.
    window : (float, float), optional
        Time window in which the controller acts; ``pre_damping`` is applied outside it.
    pre_damping : array_like, optional
        Damping outside the window; the fallback by default.

    """

    name = 'controller'
    actuator = None           # an ActuatorLag (polode_ros.control.actuator), or ideal

    def __init__(self, mech, u_min=None, u_max=None, fallback=None, window=None,
                 pre_damping=None):
        self.mech = mech
        nd = len(mech.dampers)
        self.u_min = np.array(mech.u_min if u_min is None else u_min, float).reshape(nd)
        self.u_max = np.array(mech.u_max if u_max is None else u_max, float).reshape(nd)
        if not (np.all(np.isfinite(self.u_min)) and np.all(np.isfinite(self.u_max))):
            raise ConfigError('controller', 'bounds', 'must be finite')
        if np.any(self.u_min < 0) or np.any(self.u_min > self.u_max):
            raise ConfigError('controller', 'bounds', 'need 0 <= u_min <= u_max per damper')
        fb = np.clip(mech.u_nominal, self.u_min, self.u_max) if fallback is None else fallback
        self.fallback = np.array(fb, float).reshape(nd)
        if not np.all(np.isfinite(self.fallback)) or np.any(self.fallback < 0):
            raise ConfigError('controller', 'fallback', 'must be finite and >= 0')
        if window is None:
            window = (-np.inf, np.inf)
        self.window = (float(window[0]), float(window[1]))
        self.pre_damping = (self.fallback.copy() if pre_damping is None
                            else np.array(pre_damping, float).reshape(nd))
        if np.any(self.pre_damping < self.u_min) or np.any(self.pre_damping > self.u_max):
            raise ConfigError('controller', 'pre_damping', 'must lie inside the bounds')
        self.fallback_count = 0
        self.commands = 0
        self.u_last = self.pre_damping.copy()

    def decide(self, t, x, force):
        """Controller-specific decision: return (u, info) or raise to request the fallback."""
        raise NotImplementedError

    def reset(self):
        """Forget internal state (warm starts, last command, the actuator's estimate)."""
        if self.actuator is not None:
            self.actuator.reset(self.pre_damping)

    def u_lin(self):
        """
        Return the damping acting now, which a decision linearizes about, N s/m.

        The last command for an ideal actuator; behind a lag, the applied damping: measured
        (:meth:`ActuatorLag.measure`) or estimated from the commands sent.
        """
        if self.actuator is not None:
            return self.actuator.current()
        return self.u_last

    def carry_over(self, old):
        """
        Take over what ``old`` (the controller this one replaces) has learnt of the run.

        The last command, clipped into this controller's bounds; subclasses add their warm
        starts.  Used when parameters change at run time.
        """
        if type(old) is type(self) and old.mech is self.mech:
            self.u_last = np.clip(old.u_last, self.u_min, self.u_max)
            if self.actuator is not None and old.actuator is not None:
                self.actuator.applied = old.actuator.applied

    def step(self, t, x, force):
        """
        Return the :class:`Command` for state ``x`` at time ``t``.

        The result is always finite and within bounds; any exception inside
        :meth:`decide`, a non-finite input or output gives the fallback, with its reason.
        Behind an actuator lag with compensation, ``u`` is the command that lands the
        applied damping on the decision (``info['wanted']``) at the period's end; the
        fallback and the pre-control damping are sent as they are.
        """
        start = self.t_step_start = time.perf_counter()
        cmd = self._step(t, x, force)
        if self.actuator is not None:
            cmd.info['wanted'] = cmd.u
            cmd.u = self.actuator.command(cmd.u, cmd.active and not cmd.fallback)
        cmd.solve_time = time.perf_counter() - start
        self.u_last = cmd.u
        return cmd

    def _step(self, t, x, force):
        self.commands += 1
        x = np.asarray(x, float)
        force = np.asarray(force, float)
        if not (self.window[0] <= t < self.window[1]):
            return Command(self.pre_damping.copy(), active=False,
                           saturated=np.zeros(self.u_min.size, bool))
        reason = None
        info = {}
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(force))):
            reason = 'non-finite input'
        else:
            try:
                demand, info = self.decide(t, x, force)
                if not np.all(np.isfinite(demand)):
                    reason = 'non-finite demand'
            except FallbackRequest as req:
                reason = str(req)
            except (ConstraintError, ArithmeticError, ValueError, np.linalg.LinAlgError) as err:
                reason = f'{type(err).__name__}: {err}'
        if reason is not None:
            self.fallback_count += 1
            u = np.clip(self.fallback, self.u_min, self.u_max)
            return Command(u, fallback=reason, saturated=np.zeros(u.size, bool), info=info)
        u = np.clip(demand, self.u_min, self.u_max)
        saturated = (demand < self.u_min) | (demand > self.u_max)
        return Command(u, saturated=saturated, info=info)

    def policy(self, log=None):
        """
        Adapter for :func:`polode_ros.simulation.simulate.simulate`.

        The controller is given the force magnitudes the plant applies at each instant (the
        paper's known y, and a manoeuvre's a_y as an accelerometer gives it), as the ROS
        controller receives them from the plant; not the road under the wheels (a car has
        no sensor for it), which its model then takes as flat.

        Parameters
        ----------
        log : list, optional
            Receives (t, Command) for every decision.

        """
        nf = len(self.mech.forces)

        def policy(t, x, force):
            cmd = self.step(t, x, np.asarray(force)[:nf])
            if log is not None:
                log.append((t, cmd))
            return cmd.u
        policy.wants_force = True
        return policy


class FallbackRequest(Exception):
    """Raised inside :meth:`Controller.decide` to ask for the fallback with a reason."""
