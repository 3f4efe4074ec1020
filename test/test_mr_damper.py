# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""MR damper (modified Bouc-Wen): derivatives, the hysteresis loop, the lag, energy."""

from conftest import energy_residual
import numpy as np
from polode_ros.mechanics.elements import mr_damper
from polode_ros.models import load_model, resolve_config
from polode_ros.simulation import mr_scaling
from polode_ros.simulation.analysis import series
from polode_ros.simulation.excitation import SineForce
from polode_ros.simulation.simulate import ConstantDamping, simulate
import pytest

SET = mr_damper.load_set('spencer_1997', resolve_config(mr_damper.TABLE), 'test')
P = np.array(mr_damper.row(SET, 0.01))      # the source's damper, per volt, tau 10 ms
H = 1e-30


def _law(p, ldot, z):
    out = np.zeros(7, dtype=np.result_type(ldot, z))
    mr_damper.law(p, 0.0, ldot, 0.0, z, out)
    return out


def _rate(p, ldot, u, z):
    out = np.zeros((3, 7), dtype=np.result_type(ldot, u, z))
    mr_damper.rate(p, 0.0, ldot, u, z, out)
    return out


@pytest.mark.parametrize('seed', range(5))
def test_derivatives_are_those_of_a_complex_step(seed):
    rng = np.random.default_rng(seed)
    ldot, u = rng.normal(0.0, 0.2), rng.uniform(0.0, 2.25)
    z = np.array([rng.normal(0.0, 0.005), rng.normal(0.0, 0.01), rng.uniform(0.0, 2.25)])
    law, rate = _law(P, ldot, z), _rate(P, ldot, u, z)
    d_law = [_law(P, ldot + 1j * H, z)[0].imag / H, 0.0]
    d_rate = [_rate(P, ldot + 1j * H, u, z)[:, 0].imag / H,
              _rate(P, ldot, u + 1j * H, z)[:, 0].imag / H]
    for k in range(3):
        dz = np.zeros(3, complex)
        dz[k] = 1j * H
        d_law.append(_law(P, ldot, z + dz)[0].imag / H)
        d_rate.append(_rate(P, ldot, u, z + dz)[:, 0].imag / H)
    assert law[2] == pytest.approx(d_law[0], rel=1e-10)
    assert law[3] == 0.0 and law[1] == 0.0                   # u acts through the coil lag
    assert np.allclose(law[4:7], d_law[2:], rtol=1e-10, atol=1e-12)
    assert np.allclose(rate[:, 2], d_rate[0], rtol=1e-10, atol=1e-9)
    assert np.allclose(rate[:, 3], d_rate[1], rtol=1e-10, atol=1e-12)
    assert np.allclose(rate[:, 4:7], np.array(d_rate[2:]).T, rtol=1e-9, atol=1e-6)


def test_the_loop_is_hysteretic_and_stiffens_with_the_current():
    # Spencer et al. 1997, Fig. 6: at 0 V about +-0.4 kN, at 2.25 V about +-1.5 kN under a
    # 1.5 cm, 2.5 Hz stroke; the force leads the velocity near its reversals
    peaks = []
    for volts in (0.0, 1.0, 2.25):
        x, v, force = mr_scaling.cycle(P, volts, 0.015, 2.5)
        peaks.append(np.max(np.abs(force)))
        up = np.argmin(np.abs(v[x < 0]))                  # v = 0 at x = -X
        down = np.argmin(np.abs(v[x > 0]))                # v = 0 at x = +X
        # at rest at either end the force still resists the stroke just ended (hysteresis)
        assert force[x < 0][up] < -0.02 * peaks[-1]
        assert force[x > 0][down] > 0.02 * peaks[-1]
        # the force-velocity loop encloses an area (a single-valued F(v) would enclose none)
        area = abs(np.sum(0.5 * (force[1:] + force[:-1]) * np.diff(v)))
        assert area > 0.05 * peaks[-1] * np.max(np.abs(v))
        power = force * v
        assert 0 < np.mean(power < 0.0) < 0.2             # briefly gives power back
    assert 300.0 < peaks[0] < 600.0 and 1200.0 < peaks[2] < 1900.0
    assert peaks[0] < peaks[1] < peaks[2]


def test_the_applied_current_follows_the_command_with_the_coil_lag():
    mech = load_model('half_car_dass_tires_mr')
    traj = simulate(mech, 0.05, 5e-4, SineForce(mech.n_inputs, 0, 0.0, 1.0),
                    ConstantDamping(np.array([1.0, 1.0])))
    assert traj.failure is None
    k = mech.state_labels.index('u_L.i')
    i = traj.x[:, 2 * mech.ni + k]
    tau = 0.01
    for t in (0.005, 0.01, 0.03):
        want = 1.0 - np.exp(-t / tau)
        assert i[np.argmin(np.abs(traj.t - t))] == pytest.approx(want, rel=5e-3)


def _run(mech, step, duration=1.5):
    return energy_residual(simulate(mech, duration, step,
                                    SineForce(mech.n_inputs, 0, 2000.0, 1.2),
                                    ConstantDamping(np.array([0.6, 1.4]))))


def test_energy_balance_with_mr_dampers():
    # kinetic + stored (springs, tires, the dampers' inner springs) + gravity change = work
    # of the force - dissipation, hysteresis included, to the integrator's order.  The stiff
    # Bouc-Wen variable reduces the order at these steps: the residual falls 2.4, 2.6, 2.9
    # times per halving from 2 ms to 0.25 ms (measured), on its way to the second order's 4
    mech = load_model('half_car_dass_tires_mr')
    coarse, lost = _run(mech, 1e-3)
    fine, _ = _run(mech, 5e-4)
    assert lost > 100.0
    assert coarse < 0.002 * lost
    assert fine < coarse / 2.2


def test_the_track_figures_count_the_power_an_mr_damper_gives_back():
    from polode_ros.mechanics.dynamics import report
    from polode_ros.simulation.metrics import track_metrics
    rows = {}
    for name in ('half_car_dass_tires', 'half_car_dass_tires_mr'):
        mech = load_model(name)
        u = np.zeros(2) if name.endswith('_mr') else mech.u_nominal     # MR: off-state
        traj = simulate(mech, 3.0, 1e-3, SineForce(mech.n_inputs, 0, 2000.0, 1.2),
                        ConstantDamping(u))
        s = series(traj)
        rep = report(mech, s['q'], s['qdot'], traj.u, traj.x, traj.force)
        rows[name] = track_metrics(traj, s, rep, settle=0.5)
    ideal, mr = rows['half_car_dass_tires'], rows['half_car_dass_tires_mr']
    assert ideal['u_L.power_back_s'] == 0.0 and ideal['u_L.power_back_J'] == 0.0
    assert 0.0 < mr['u_L.power_back_s'] < 0.5 and mr['u_L.power_back_J'] > 0.0
    assert mr['u_L.power_back_J'] < 0.05 * mr['u_L.dissipated_J']


@pytest.mark.parametrize('phase', [0.0, 0.42])
def test_mr_plant_survives_bang_bang_currents(phase):
    # issue 34: coil currents switched 2 A / 0 A (0.4 s / 0.3 s), as SH-ADD and groundhook
    # send them, into the MR car at its roll resonance (2 kN at 1.68 Hz), 14 s, at the
    # step a plant with MR dampers defaults to; 1 and 0.5 ms left the range after a wheel
    # lift-off in 12 and 5 of 60 such runs (mr_damper.STEP), 0.25 ms in none
    from polode_ros.params.settings import PLANT, resolve
    mech = load_model('half_car_dass_tires_mr')
    step = resolve(PLANT, {'model': 'half_car_dass_tires_mr'})['step']
    assert step == mr_damper.STEP

    def policy(t, x):
        return np.full(2, 2.0 if (t + phase) % 0.7 < 0.4 else 0.0)
    traj = simulate(mech, 14.0, step, SineForce(mech.n_inputs, 0, 2000.0, 1.68), policy,
                    control_period=5e-3, stop_on_failure=True, record_every=20)
    assert traj.failure is None
    assert np.all(np.isfinite(traj.x))
