# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The controller base: window, bounds, and the fallback for whatever goes wrong."""

import numpy as np
from polode_ros.control.base import Controller, FallbackRequest
from polode_ros.errors import ConfigError
import pytest


class Scripted(Controller):
    """Return whatever it is told to, or raise it."""

    name = 'scripted'

    def __init__(self, mech, answer, **kwargs):
        super().__init__(mech, **kwargs)
        self.answer = answer

    def decide(self, t, x, force):
        """Return the scripted demand (or raise it)."""
        if isinstance(self.answer, Exception):
            raise self.answer
        return np.array(self.answer, float), {}


def test_demands_are_clipped_and_failures_give_the_fallback_with_a_reason(dass):
    x = dass.state_at(dass.q0[dass.ind], [0.1])
    kw = {'u_min': [1e3, 1e3], 'u_max': [5e4, 5e4], 'fallback': [2e3, 2e3]}
    cmd = Scripted(dass, [0.0, 1e9], **kw).step(0.0, x, [0.0])
    assert np.array_equal(cmd.u, [1e3, 5e4]) and list(cmd.saturated) == [True, True]
    for answer, why in (([np.nan, 1.0], 'non-finite demand'),
                        (FallbackRequest('no authority'), 'no authority'),
                        (ZeroDivisionError('boom'), 'ZeroDivisionError: boom')):
        cmd = Scripted(dass, answer, **kw).step(0.0, x, [0.0])
        assert cmd.fallback == why and np.array_equal(cmd.u, [2e3, 2e3])
    cmd = Scripted(dass, [3e3, 3e3], **kw).step(0.0, x * np.nan, [0.0])
    assert cmd.fallback == 'non-finite input'


def test_outside_the_window_the_pre_damping_and_inactive(dass):
    ctl = Scripted(dass, [3e3, 3e3], window=[1.0, 2.0], pre_damping=[4e3, 4e3])
    x = dass.state_at(dass.q0[dass.ind])
    assert not ctl.step(0.5, x, [0.0]).active
    assert np.array_equal(ctl.step(0.5, x, [0.0]).u, [4e3, 4e3])
    assert np.array_equal(ctl.step(1.5, x, [0.0]).u, [3e3, 3e3])


def test_bad_bounds_are_refused(dass):
    with pytest.raises(ConfigError, match='bounds'):
        Scripted(dass, [0, 0], u_min=[5.0, 5.0], u_max=[1.0, 1.0])
    with pytest.raises(ConfigError, match='fallback'):
        Scripted(dass, [0, 0], fallback=[-1.0, 1.0])
