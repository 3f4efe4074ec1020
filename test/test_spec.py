# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Mechanism files: valid ones load, bad ones are refused naming file, key and reason."""

import copy
import os

from conftest import CONFIG
from polode_ros.errors import ConfigError
from polode_ros.mechanics.mechanism import Mechanism, resolve_preloads
from polode_ros.mechanics.spec import load_mechanism_spec, parse_mechanism
import pytest
import yaml


def _raw(name):
    with open(os.path.join(CONFIG, name), encoding='utf-8') as stream:
        return yaml.safe_load(stream)


def test_paper_models_load_with_paper_names():
    dass = load_mechanism_spec(os.path.join(CONFIG, 'half_car_dass.yaml'))
    mdss = load_mechanism_spec(os.path.join(CONFIG, 'half_car_mdss.yaml'))
    assert [d.name for d in dass.dampers] == ['u_L', 'u_R']
    assert [d.name for d in mdss.dampers] == ['u_L1', 'u_R1', 'u_L2', 'u_R2']
    coords = [c for b in dass.bodies for c in b.coordinates]
    assert coords == ['x_G', 'y_G', 'phi', 'chi', 'psi']
    assert dass.independent == ('phi',)
    assert mdss.independent == ('x_G', 'y_G', 'phi')
    for spec in (dass, mdss):
        for d in spec.dampers:
            assert d.bounds == (1000.0, 50000.0) and d.nominal == 3593.0


@pytest.mark.parametrize('mutate, key, reason', [
    (lambda d: d['links'][0].update(between=['M_L', 'nowhere']), 'links.MN_L.between',
     'unknown point'),
    (lambda d: d['dampers'][0].update(bounds=[60000.0, 50000.0]), 'dampers.u_L.bounds',
     'greater than u_max'),
    (lambda d: d['dampers'][0].update(bounds=[-1.0, 50000.0]), 'dampers.u_L.bounds', '>= 0'),
    (lambda d: d['bodies']['vehicle'].update(mass=-878.76), 'bodies.vehicle.mass',
     'positive'),
    (lambda d: d['bodies']['tire_L'].update(inertia=0.0), 'bodies.tire_L.inertia',
     'positive'),
    (lambda d: d.update(independent=['phi', 'chi']), 'independent', 'rigid links'),
    (lambda d: d.update(independent=['theta']), 'independent', 'unknown coordinate'),
    (lambda d: d['points'].update(X={'body': 'chassis', 'at': [0.0, 0.0]}), 'points.X.body',
     'unknown body'),
    (lambda d: d['springs'][0].update(stiffness='stiff'), 'springs.spring_L.stiffness',
     'expected a number'),
    (lambda d: d['points']['G'].update(at=[0.0, float('nan')]), 'points.G.at[1]', 'finite'),
    (lambda d: d['links'][0].update(length=0.1), 'links.MN_L.length', 'unknown key'),
    (lambda d: d['springs'][0].update(stifness=1.0), 'springs.spring_L.stifness',
     'unknown key'),
    (lambda d: d['bodies']['vehicle'].update(Mass=1.0), 'bodies.vehicle.Mass', 'unknown key'),
    (lambda d: d.update(dampres=[]), 'dampres', 'unknown key'),
    (lambda d: d['points']['G'].update(body='nowhere'), 'points.G.body', 'unknown body'),
])
def test_bad_values_are_refused_with_key_and_reason(mutate, key, reason):
    data = copy.deepcopy(_raw('half_car_dass.yaml'))
    mutate(data)
    with pytest.raises(ConfigError) as err:
        parse_mechanism(data, 'bad.yaml')
    assert err.value.key == key
    assert reason in err.value.reason
    assert str(err.value).startswith('bad.yaml: ' + key)
    assert '\n' not in str(err.value)


def test_malformed_and_missing_files(tmp_path):
    bad = tmp_path / 'broken.yaml'
    bad.write_text('bodies: [unclosed\n')
    with pytest.raises(ConfigError, match='malformed YAML'):
        load_mechanism_spec(bad)
    with pytest.raises(ConfigError, match='no such file'):
        load_mechanism_spec(tmp_path / 'absent.yaml')


def test_auto_preload_refused_where_rigid_links_hold_any_preload():
    # The DASS arms hold the body at any preload: 'auto' has no unique answer there.
    data = copy.deepcopy(_raw('half_car_dass.yaml'))
    for s in data['springs']:
        s['preload'] = 'auto'
    with pytest.raises(ConfigError, match='not determined'):
        resolve_preloads(Mechanism(parse_mechanism(data, os.path.join(CONFIG, 'x.yaml'))))


def test_dass_shares_the_mdss_preload(dass, mdss):
    assert dass.springs == mdss.springs
    assert dass.spring_preload == pytest.approx(mdss.spring_preload, rel=1e-14)
    assert mdss.spring_preload[0] > 0     # compression: the springs carry the body


def test_a_variant_takes_its_bases_sections_and_gives_its_own(tmp_path):
    variant = tmp_path / 'soft.yaml'
    variant.write_text(f"name: soft\nbase: {os.path.join(CONFIG, 'half_car_dass.yaml')}\n"
                       'dampers:\n  - {name: u_L, between: [B_L, P_L], nominal: 100.0, '
                       'bounds: [0.0, 500.0]}\n  - {name: u_R, between: [B_R, P_R], '
                       'nominal: 100.0, bounds: [0.0, 500.0]}\n')
    spec = load_mechanism_spec(str(variant))
    base = load_mechanism_spec(os.path.join(CONFIG, 'half_car_dass.yaml'))
    assert spec.name == 'soft' and [d.nominal for d in spec.dampers] == [100.0, 100.0]
    assert [b.mass for b in spec.bodies] == [b.mass for b in base.bodies]
    assert len(spec.springs) == len(base.springs) == 2


def test_a_variant_elsewhere_reads_its_bases_mr_table_and_a_copy_says_where(tmp_path):
    # issue 34.7: an MR damper's parameter table lies beside the file its entry is written
    # in; a variant in another folder inherits the base's dampers and found no table
    mr = os.path.join(CONFIG, 'half_car_dass_tires_mr.yaml')
    variant = tmp_path / 'stiff_stops.yaml'
    variant.write_text(f'name: stiff_stops\nbase: {mr}\nlimits: {{phi: [-0.4, 0.4]}}\n')
    spec = load_mechanism_spec(str(variant))
    assert [d.kind for d in spec.dampers] == ['mr_damper', 'mr_damper']
    # a copy of the whole file has its own dampers section: the refusal names the table,
    # where it was looked for, and what to do, on one line
    copy_path = tmp_path / 'copy.yaml'
    copy_path.write_text(open(mr, encoding='utf-8').read().replace(
        'base: half_car_dass_tires', f"base: {os.path.join(CONFIG, 'half_car_dass_tires')}"))
    with pytest.raises(ConfigError) as err:
        load_mechanism_spec(str(copy_path))
    text = str(err.value)
    assert '\n' not in text and 'mr_dampers.yaml' in text and str(tmp_path) in text
    assert 'copy' in text


def test_a_base_cycle_is_refused(tmp_path):
    (tmp_path / 'a.yaml').write_text('name: a\nbase: b.yaml\n')
    (tmp_path / 'b.yaml').write_text('name: b\nbase: a.yaml\n')
    with pytest.raises(ConfigError, match='its own base'):
        load_mechanism_spec(str(tmp_path / 'a.yaml'))
