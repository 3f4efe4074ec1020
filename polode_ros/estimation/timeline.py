# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The estimator in time: inputs by their stamps, readings at theirs, a late one rewound.

A :class:`Timeline` holds a filter at its own time, the stamp of the newest reading it
took. Known inputs (the damping the plant applies, the external forces and their rates)
hold from their stamps until the next: the damping as it is, a force along its rate
(first-order hold, F(t) = F_k + rate (t - t_k): a node that hears the force once a period
gives the rate from its last two values; the offline chain gives one per integrator step,
the plant's own table). A reading stamped at or after the filter's time is taken there: the
filter predicts to the stamp (one prediction per stretch of constant damping) and corrects.
A reading stamped earlier -- a sensor with a longer latency than another's -- is taken
where it belongs: the filter goes back to its snapshot before the first later reading,
takes the late one and then the later ones again, as robot_localization re-filters its
history. Only a reading older than ``horizon`` is refused (counted as out of order).
:meth:`Timeline.estimate` predicts a copy to a given time and leaves the filter where it
was, so the readings still on their way are taken at their own times when they arrive.
"""

from dataclasses import dataclass

import numpy as np


@dataclass
class _Input:
    stamp_ns: int
    u: np.ndarray
    force: np.ndarray
    rate: np.ndarray


class Timeline:
    """
    A filter in time (see the module).

    Parameters
    ----------
    filt : kalman.KalmanFilter
        The filter, at ``t0_ns``.
    step_ns : int
        The integrator's step (the plant's), ns; stamps are on its grid.
    t0_ns : int
        The filter's start.
    horizon_ns : int
        How far back a late reading is still taken, ns.

    """

    def __init__(self, filt, step_ns, t0_ns=0, horizon_ns=50_000_000):
        self.filt = filt
        self.step_ns = int(step_ns)
        self.t_ns = int(t0_ns)
        self.horizon_ns = int(horizon_ns)
        nf = len(filt.model.mech.forces)
        self.inputs = [_Input(self.t_ns, filt.u.copy(), np.zeros(nf), np.zeros(nf))]
        self.history = []           # (stamp, time before, snapshot before, sensor, values)
        self.out_of_order = 0
        self.rewinds = 0
        self.input_rewinds = 0

    # ------------------------------------------------------------------- inputs
    def set_input(self, stamp_ns, u=None, force=None, rate=None):
        """Hold damping ``u`` and forces ``force`` (along their ``rate``) from ``stamp_ns``."""
        last = self.inputs[-1]
        stamp_ns = int(stamp_ns)
        base = last if stamp_ns >= last.stamp_ns else self._held(stamp_ns)
        if force is None:
            # the forces go on along their rate: a damping stamped with the force's own
            # stamp (lockstep: every period) once replaced the entry with the rate set to 0,
            # and the forces were held flat over each period (44.6 N short by its end at
            # the paper's 2000 N, 0.71 Hz), which doubled the roll's error
            force = base.force + base.rate * (stamp_ns - base.stamp_ns) * 1e-9
            rate = base.rate if rate is None else rate
        entry = _Input(stamp_ns, base.u if u is None else np.array(u, float),
                       np.array(force, float),
                       np.zeros_like(last.rate) if rate is None else np.array(rate, float))
        # a damping that changed re-takes the readings after it; a force does not: its hold
        # is first order, so a late one differs from the slope the filter followed by
        # F'' T^2 (1 N at the paper's 2000 N, 0.71 Hz, over a 5 ms period), and re-taking a
        # period of readings at each force of a node gone behind kept it behind (936
        # re-takes in 20 s of the realtime loop, NIS 21 against 1)
        same = np.array_equal(entry.u, base.u)
        if entry.stamp_ns >= last.stamp_ns:
            if entry.stamp_ns == last.stamp_ns:
                self.inputs[-1] = entry
            else:
                self.inputs.append(entry)
        else:
            k = next(i for i, e in enumerate(self.inputs) if e.stamp_ns >= entry.stamp_ns)
            self.inputs.insert(k, entry)
        keep = self.t_ns - self.horizon_ns
        while len(self.inputs) > 1 and self.inputs[1].stamp_ns <= keep:
            self.inputs.pop(0)
        if stamp_ns < self.t_ns and not same:
            self._refilter(stamp_ns)

    def _refilter(self, stamp_ns):
        """
        Take the readings after ``stamp_ns`` again: an input stamped there came after them.

        The filter predicted them with the input held before (a node hears the damping the
        plant applied on another topic than the readings, and its executor serves the
        readings first when both wait): it goes back to its snapshot before the first of
        them and takes them again under the input as it was (``input_rewinds``).  One older
        than the horizon changes the inputs' table only.
        """
        if stamp_ns < self.t_ns - self.horizon_ns:
            return
        redo = self._undo_after(stamp_ns)
        if redo:
            self.input_rewinds += 1
        for stamp, _, _, name, vals in redo:
            self._take(stamp, name, vals)

    def _undo_after(self, stamp_ns):
        """Put the filter back before its first reading stamped after ``stamp_ns``; those."""
        later = [k for k, h in enumerate(self.history) if h[0] > stamp_ns]
        if not later:
            return []
        first = later[0]
        _, before, snap, *_ = self.history[first]
        redo = self.history[first:]
        del self.history[first:]
        self.filt.restore(snap)
        self.t_ns = before
        return redo

    def _held(self, t_ns):
        held = self.inputs[0]
        for e in self.inputs:
            if e.stamp_ns <= t_ns:
                held = e
            else:
                break
        return held

    def _predict(self, a_ns, b_ns):
        """Predict the filter from ``a_ns`` to ``b_ns``, a prediction per damping held."""
        if b_ns - a_ns < self.step_ns:
            return True
        times = np.arange(a_ns, b_ns + 1, self.step_ns)
        inputs = self.inputs
        # the entry held at each step time (the last stamped at or before it): by bisection,
        # and the steps grouped where the damping changes, which is all _held per step gave
        stamps = [e.stamp_ns for e in inputs]
        idx = np.maximum(np.searchsorted(stamps, times, side='right') - 1, 0)
        cuts = [k for k in range(1, times.size) if idx[k] != idx[k - 1]
                and not np.array_equal(inputs[idx[k]].u, inputs[idx[k - 1]].u)]
        start, ok = 0, True
        for end in cuts + [times.size - 1]:
            if end > start:
                seg = [inputs[i] for i in idx[start:end + 1]]
                force = np.array([h.force for h in seg])
                rate = np.array([h.rate for h in seg])
                dt = (times[start:end + 1] - np.array([h.stamp_ns for h in seg]))[:, None]
                ok = self.filt.predict(seg[0].u, force + rate * dt * 1e-9, rate[:-1]) and ok
            start = end
        return ok

    # ------------------------------------------------------------------- readings
    def take(self, stamp_ns, sensor, values):
        """
        Take ``sensor``'s reading ``values`` stamped ``stamp_ns``; return its Innovation.

        A reading older than the filter's time is rewound in (see the module); one older
        than the horizon is refused, counted in ``out_of_order``.
        """
        stamp_ns = int(stamp_ns)
        if stamp_ns < self.t_ns:
            if stamp_ns < self.t_ns - self.horizon_ns:
                self.out_of_order += 1
                return self.filt.refused(sensor, 'stamp out of order')
            return self._rewind(stamp_ns, sensor, values)
        return self._take(stamp_ns, sensor, values)

    def _take(self, stamp_ns, sensor, values):
        before, snap = self.t_ns, self.filt.snapshot()
        self._predict(self.t_ns, stamp_ns)
        self.t_ns = stamp_ns
        verdict = self.filt.update(sensor, values)
        self.history.append((stamp_ns, before, snap, sensor, np.array(values, float)))
        keep = self.t_ns - self.horizon_ns
        while self.history and self.history[0][0] < keep:
            self.history.pop(0)
        return verdict

    def _rewind(self, stamp_ns, sensor, values):
        redo = self._undo_after(stamp_ns)
        if not redo:            # at the filter's own time: no later reading to undo
            return self._take(max(stamp_ns, self.t_ns), sensor, values)
        self.rewinds += 1
        verdict = self._take(stamp_ns, sensor, values)
        for stamp, _, _, name, vals in redo:
            self._take(stamp, name, vals)
        return verdict

    # ------------------------------------------------------------------- output
    def estimate(self, t_ns):
        """
        Return the estimate and its covariance predicted to ``t_ns`` (the filter stays).

        Returns
        -------
        x, P : ndarray
            The augmented estimate and covariance.
        ok : bool
            Whether the prediction succeeded.

        """
        snap = self.filt.snapshot()
        self.filt.looking_ahead = True
        try:
            ok = self._predict(self.t_ns, max(int(t_ns), self.t_ns))
            x, p = self.filt.x.copy(), self.filt.P.copy()
        finally:
            self.filt.looking_ahead = False
            self.filt.restore(snap)
        return x, p, ok
