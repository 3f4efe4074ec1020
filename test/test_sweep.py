# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The sweep runner on Dask: a small sweep, a rerun that skips, a killed worker."""

import os
import signal
import threading
import time

from polode_ros.studies.sweep import case_hash, cases, done_hashes, load_spec, read_table
from polode_ros.studies.sweep import run_sweep, sensitivity, summarize
import pytest

pytest.importorskip('distributed')


def test_cases_have_stable_distinct_hashes_and_samples_are_seeded():
    path, spec = load_spec('sweep_test')
    all_cases = cases(spec, path)
    assert len(all_cases) == 2 * 3 * 2
    assert len({c['hash'] for c in all_cases}) == len(all_cases)
    assert [c['hash'] for c in cases(spec, path)] == [c['hash'] for c in all_cases]
    assert case_hash({'a': 1, 'b': [1.0, 2]}) == case_hash({'b': [1, 2.0], 'a': 1.0})
    # what the cases share is in the hash: shorter runs are other cases
    assert not {c['hash'] for c in cases(spec, path, quick=True)} & {
        c['hash'] for c in all_cases}
    lhs = dict(spec, plan={'kind': 'lhs', 'n': 6, 'seed': 3})
    drawn = cases(lhs, path)
    assert [c['hash'] for c in cases(lhs, path)] == [c['hash'] for c in drawn]
    assert [c['hash'] for c in cases(dict(lhs, plan={'kind': 'lhs', 'n': 6, 'seed': 4}),
                                     path)] != [c['hash'] for c in drawn]
    # every controller runs each draw: the same road and car for each
    by_draw = {}
    for c in drawn:
        by_draw.setdefault(c['draw'], []).append(c)
    for group in by_draw.values():
        assert sorted(c['controller'] for c in group) == sorted(spec['controllers'])
        assert len({(c['scenario_name'], c['mass_scale']) for c in group}) == 1


@pytest.mark.parametrize('change, key', [({'plan': {'kind': 'lhs'}}, 'plan.n'),
                                         ({'plan': {'kind': 'grid'}}, 'plan.kind'),
                                         ({'paper': 'nobody'}, 'paper'),
                                         ({'parameters': {'wheelbase': [1]}}, 'parameters')])
def test_a_bad_spec_is_refused_with_its_key(tmp_path, change, key):
    import yaml
    from polode_ros.errors import ConfigError
    path, spec = load_spec('sweep_test')
    bad = tmp_path / 'bad.yaml'
    bad.write_text(yaml.safe_dump(dict(spec, **change)), encoding='utf-8')
    with pytest.raises(ConfigError, match=key.replace('.', r'\.')):
        load_spec(str(bad))


def _road(**change):
    return [dict({'roads': {'class': ['C'], 'speed_kmh': [50], 'seed': [1]},
                  'duration': 1.0}, **change)]


# the sweep keys of docs/studies.md, each broken once (issue 34: these ran, or failed in a
# worker with a message naming no key): a one-line refusal naming the key, before any case runs
@pytest.mark.parametrize('change, key', [
    ({'bogus_key': 1}, 'bogus_key: not a key of this file'),
    ({'controllers': {'sky': {'type': 'skyhook', 'c_skyy': 3000.0}}},
     'controllers.sky.c_skyy: not a key of a skyhook controller'),
    ({'controllers': {'x': {'type': 'pid'}}}, 'controllers.x.type'),
    ({'scenarios': _road(duration=0)}, r'scenarios\[0\].duration: must be positive'),
    ({'scenarios': _road(duration=-1.0)}, r'scenarios\[0\].duration: must be positive'),
    ({'scenarios': _road(durration=1.0)}, r'scenarios\[0\].durration'),
    ({'scenarios': [{'roads': {'class': ['Z'], 'speed_kmh': [50], 'seed': [1]}}]},
     'roads.class'),
    ({'scenarios': [{'roads': {'class': ['C'], 'speed_kmh': [-5], 'seed': [1]}}]},
     'roads.speed_kmh'),
    ({'scenarios': []}, 'scenarios: empty'),
    ({'scenarios': ['no such scenario']}, 'no track scenario'),
    ({'step': 'fast'}, "step: expected a number, got 'fast'"),
    ({'control_period': 0.0}, 'control_period: must be positive'),
    ({'settle': float('nan')}, 'settle: must be finite'),
    ({'parameters': {'mass_scale': []}}, 'parameters.mass_scale: expected a list')])
def test_every_bad_key_or_value_is_refused_before_a_case_runs(tmp_path, change, key):
    import yaml
    from polode_ros.errors import ConfigError
    path, spec = load_spec('sweep_test')
    bad = tmp_path / 'bad.yaml'
    bad.write_text(yaml.safe_dump(dict(spec, **change)), encoding='utf-8')
    with pytest.raises(ConfigError, match=key):
        load_spec(str(bad))


def test_the_sensitivity_fit_recovers_a_known_effect_with_the_road_held():
    import numpy as np
    import pandas as pd
    rng = np.random.default_rng(0)
    n = 60
    scen = rng.choice(['road a', 'road b', 'road c'], n)
    mass = rng.choice([0.85, 1.0, 1.15], n)
    tau = rng.choice([0.0, 0.01, 0.02], n)
    level = pd.Series(scen).map({'road a': 1.0, 'road b': 3.0, 'road c': 0.5}).to_numpy()
    # +30 % from the lightest to the heaviest car, -10 % over the lag range, per road
    y = level * np.exp(np.log(1.3) * (mass - 0.85) / 0.3 + np.log(0.9) * tau / 0.02)
    df = pd.DataFrame({'scenario': scen, 'mass_scale': mass, 'actuator_tau_s': tau,
                       'roll RMS': y})
    effects, r2 = sensitivity(df, 'roll RMS', [('mass_scale', 'mass'),
                                               ('actuator_tau_s', 'tau')])
    assert abs(effects['mass'] - 0.3) < 1e-9 and abs(effects['tau'] + 0.1) < 1e-9
    assert r2 > 1 - 1e-9


def test_a_sweep_on_a_local_cluster_then_a_rerun_skips_every_case(tmp_path):
    first = run_sweep('sweep_test', str(tmp_path), workers=2, progress=False)
    df = read_table(str(tmp_path))
    assert first['written'] == len(df) == 12 and df['hash'].is_unique
    assert df['worker'].nunique() >= 1 and (df['roll_rms_rad'] > 0).all()
    assert (df['failure'] == '').all() and (df['simulated_s'] > 0.99).all()
    again = run_sweep('sweep_test', str(tmp_path), workers=1, progress=False)
    assert again['skipped'] == 12 and again['written'] == 0
    assert len(read_table(str(tmp_path))) == 12
    # the mass scale reaches the plant: the same road gives another roll with another body
    passive = df[df['controller'] == 'passive max'].pivot_table(
        index='scenario', columns='mass_scale', values='roll_rms_rad')
    assert (abs(passive[1.1] / passive[0.9] - 1.0) > 1e-3).all()
    text = summarize(str(tmp_path))
    assert 'Roll RMS relative to passive max' in text
    for name in ('table.md', 'box.png', 'tornado.png'):
        assert (tmp_path / name).exists(), name


def test_a_worker_killed_mid_sweep_loses_no_case_and_runs_none_twice(tmp_path):
    from dask.distributed import LocalCluster
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                           dashboard_address=':0')
    try:
        result = {}
        thread = threading.Thread(target=lambda: result.update(run_sweep(
            'sweep_test', str(tmp_path), scheduler=cluster.scheduler_address, batch=1,
            progress=False)))
        thread.start()
        table = tmp_path / 'results.parquet'
        end = time.monotonic() + 300
        while time.monotonic() < end and not (table.exists() and any(table.iterdir())):
            time.sleep(0.05)
        nanny = next(iter(cluster.workers.values()))
        os.kill(nanny.process.pid, signal.SIGKILL)          # a worker dies mid-sweep
        thread.join(timeout=600)
        assert not thread.is_alive()
        df = read_table(str(tmp_path))
        assert len(df) == 12 and df['hash'].is_unique
        path, spec = load_spec('sweep_test')
        assert done_hashes(str(table)) == {c['hash'] for c in cases(spec, path)}
    finally:
        cluster.close()


def test_a_variant_scales_the_body_moves_the_mounts_and_is_again_at_rest():
    import numpy as np
    from polode_ros.mechanics.dynamics import Dynamics
    from polode_ros.models import load_model, load_variant
    base = load_model('half_car_dass_tires')
    var = load_variant('half_car_dass_tires', None, 'test', mass_scale=1.15,
                       mount_b=(-0.53, 1.0))
    body = base.spec.diagnostics_body if hasattr(base.spec, 'diagnostics_body') else None
    b0 = {b.name: b for b in base.spec.bodies}
    b1 = {b.name: b for b in var.spec.bodies}
    scaled = [n for n in b0 if b1[n].mass != b0[n].mass]
    assert len(scaled) == 1 and (body is None or scaled == [body])
    assert b1[scaled[0]].mass == pytest.approx(1.15 * b0[scaled[0]].mass, rel=1e-12)
    assert b1[scaled[0]].inertia == pytest.approx(1.15 * b0[scaled[0]].inertia, rel=1e-12)
    assert tuple(var.spec.points['B_L'].at) == (-0.53, 1.0)
    assert tuple(var.spec.points['B_R'].at) == (0.53, 1.0)
    # the springs' preloads are resolved again: the heavier car is at rest where it stands
    dyn = Dynamics(var)
    x0 = dyn.initial_state()
    assert np.max(np.abs(dyn.f(x0, var.u_nominal, np.zeros(var.n_inputs)))) < 1e-9
