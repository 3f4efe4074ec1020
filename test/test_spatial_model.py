# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""3D body models as data: the shared element laws, auto preloads, refused input."""

import numpy as np
from polode_ros.errors import ConfigError
from polode_ros.mechanics import elements
from polode_ros.mechanics.spatial import spatial_dynamics as dyn
from polode_ros.mechanics.spatial.spatial_model import parse_body
from polode_ros.models import load_body3d
import pytest
import yaml


def test_the_hexapod_uses_the_planar_engines_element_laws_and_stands_at_rest():
    m = load_body3d('spatial_hexapod')
    assert len(m.dampers) == 6 and m.n_elements == 9
    assert {k.__name__ for k in m.kinds} == {elements.TYPES['spring'].__name__,
                                             elements.TYPES['damper'].__name__}
    phi, theta = dyn.evaluate(m, dyn.initial_state(m))
    # the auto preloads carry the weight: no acceleration at the reference pose
    assert np.max(np.abs(phi)) < 1e-9
    assert theta.shape == (13, 6) and np.max(np.abs(theta)) == 0.0   # at rest: no stroke
    # the three springs hang it: tensions (negative preloads) whose vertical parts are m g
    pre = m.params[:3, 2] - m.params[:3, 0] * m.params[:3, 1]
    up = np.array([(a - (m.x_g0 + r))[2] / np.linalg.norm(a - (m.x_g0 + r))
                   for r, a in zip(m.rho[:3], m.anchor[:3])])
    assert np.all(pre < 0.0)
    assert np.isclose(-(pre * up).sum(), m.mass * 9.81, rtol=1e-9)


def test_a_lagged_damper_keeps_its_state_in_the_body_state():
    data = yaml.safe_load(open(__import__('polode_ros.models', fromlist=['x'])
                               .resolve_config('spatial_hexapod'), encoding='utf-8'))
    data['dampers'][0] = dict(data['dampers'][0], type='lagged_damper', time_constant=0.01)
    m = parse_body(data, 'lagged')
    assert m.n_states == 14 and m.z0.size == 1
    x = dyn.initial_state(m)
    phi, theta = dyn.evaluate(m, x)
    assert np.isclose(theta[13, 0], 1.0 / 0.01)       # c_dot = (u - c) / tau


@pytest.mark.parametrize('change, key', [
    (lambda d: d['body'].update(inertia=[1.0, -1.0, 1.0]), 'body.inertia'),
    (lambda d: d['points']['P1'].update(body='wheel'), 'points.P1.body'),
    (lambda d: d['dampers'][0].update(between=['B1', 'B2']), 'dampers[0].between'),
    (lambda d: d['springs'][0].update(stiffness=-1.0), 'springs[0].stiffness'),
    (lambda d: d.pop('body'), 'body')])
def test_bad_models_are_refused_with_their_key(change, key):
    from polode_ros.models import resolve_config
    with open(resolve_config('spatial_hexapod'), encoding='utf-8') as stream:
        data = yaml.safe_load(stream)
    change(data)
    with pytest.raises(ConfigError, match=key.replace('[', r'\[').replace(']', r'\]')):
        parse_body(data, 'bad.yaml')


@pytest.mark.parametrize('name', ['spatial_car_body_8', 'spatial_hexapod'])
def test_the_car_body_and_the_hexapod_stand_stably(name):
    m = load_body3d(name)
    assert np.max(np.abs(dyn.evaluate(m, dyn.initial_state(m))[0])) < 1e-9
    hess = dyn.potential_hessian(m)
    assert np.allclose(hess, hess.T) and np.min(np.linalg.eigvalsh(hess)) > 0.0


def test_the_static_stiffness_of_a_body_on_three_orthogonal_springs_is_theirs():
    # G at the origin, springs of k along x, y and z from G itself: K = diag(k, 2k, 3k, 0..)
    data = {'gravity': [0.0, 0.0, 0.0],
            'body': {'mass': 1.0, 'inertia': [1.0, 1.0, 1.0], 'centre_of_mass': [0, 0, 0]},
            'points': {'G': {'body': 'body', 'at': [0.0, 0.0, 0.0]},
                       'X': {'body': 'ground', 'at': [1.0, 0.0, 0.0]},
                       'Y': {'body': 'ground', 'at': [0.0, 1.0, 0.0]},
                       'Z': {'body': 'ground', 'at': [0.0, 0.0, 1.0]}},
            'springs': [{'name': f'k{a}', 'between': ['G', a], 'stiffness': s}
                        for a, s in (('X', 100.0), ('Y', 200.0), ('Z', 300.0))]}
    hess = dyn.potential_hessian(parse_body(data, 'three springs'))
    assert np.allclose(hess, np.diag([100.0, 200.0, 300.0, 0.0, 0.0, 0.0]), atol=1e-4)


def test_study_stability_takes_a_3d_model():
    import json
    import os
    import subprocess
    import sys
    from conftest import ROOT
    env = dict(os.environ, PYTHONPATH=ROOT, OPENBLAS_NUM_THREADS='1')
    out = subprocess.run([sys.executable, '-m', 'polode_ros.study', 'stability',
                          'spatial_car_body_8', '--json'], capture_output=True, text=True,
                         env=env, timeout=300)
    assert out.returncode == 0, out.stderr
    res = json.loads(out.stdout)
    assert res['stable'] and len(res['eigenvalues']) == 6
    assert np.isclose(sum(v for k, v in res['spring_preload_N'].items() if k.startswith('k_')),
                      1400.0 * 9.81 * np.sqrt(0.5 ** 2 + 0.0375 ** 2) / 0.5, rtol=1e-6)
