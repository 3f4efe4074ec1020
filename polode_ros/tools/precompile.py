# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
``precompile``: compile the numerical kernels once, into numba's on-disk cache.

The plant's integrator and the controller's linearization and Riccati steps are compiled
with numba (``cache=True``).  Compiling them takes about half a minute; loading them from the
cache a fraction of a second.  ``scripts/setup_env.sh`` and the package's install step (so
``colcon build``) run this module, so the first ``ros2 run`` loads instead of compiling.  The
cache sits beside the installed sources (``__pycache__``); where that folder cannot be
written numba uses the user's cache folder instead (``NUMBA_CACHE_DIR`` or
``~/.cache/numba``).  A node that finds the cache cold says so in one log line before it
compiles (:func:`cached`).

Usage::

    python -m polode_ros.tools.precompile [--quiet]
"""

import argparse
import sys
import threading
import time


def dispatchers():
    """Every compiled (numba) function of the package, by ``module.name``, but inlined ones."""
    from numba.core.registry import CPUDispatcher
    from polode_ros.control import mr_driver, riccati
    from polode_ros.mechanics import dynamics, kernel
    found = {}
    for module in (kernel, dynamics, riccati, mr_driver):
        for name, obj in vars(module).items():
            # helpers inlined into their callers are never compiled on their own
            if (isinstance(obj, CPUDispatcher)
                    and obj.targetoptions.get('inline', 'never') != 'always'):
                found[f'{module.__name__}.{name}'] = obj
    return found


def _has_cache(dispatcher):
    """Whether numba's cache holds a compiled version of ``dispatcher`` for its source."""
    try:
        return bool(dispatcher._cache._cache_file._load_index())
    except Exception:   # noqa: BLE001 - numba internals: unknown means not cached
        return False


def node_kernels():
    """
    Return the ``module.name`` keys of the kernels the nodes run: all of them.

    The element report (``kernel.report_one``) among them since the MR loop: plant_sim with
    MR dampers and mr_damper_driver evaluate it every period.
    """
    return list(dispatchers())


def cached(names=None):
    """
    Whether the kernels the nodes run are in the cache (a start loads, not compiles).

    Parameters
    ----------
    names : sequence of str, optional
        ``module.name`` keys of :func:`dispatchers` to check; those of the nodes
        (:func:`node_kernels`) by default.

    """
    found = dispatchers()
    return all(_has_cache(found[n]) for n in (names or node_kernels()))


def compile_all(log=None):
    """
    Run every path the nodes compile: plant blocks and each controller's step.

    ``log(text)`` is told of each part as it starts (the set-up's progress lines).

    Returns
    -------
    list of str
        The functions that are compiled and cached afterwards.

    """
    import numpy as np
    from polode_ros.control.factory import build_controller
    from polode_ros.models import load_model
    from polode_ros.simulation.excitation import SineForce
    from polode_ros.simulation.simulate import Plant
    say = log or (lambda text: None)
    start = time.perf_counter()
    for part, (model, hold) in enumerate((('half_car_dass', []),
                                          ('half_car_mdss', ['x_G', 'y_G']))):
        say(f'[{part + 1}/3] {model}: the plant ({time.perf_counter() - start:.0f} s so far)')
        mech = load_model(model)
        force = SineForce(1, 0, 2000.0, 0.7)
        plant = Plant(mech, 0.02, 0.001, force, 0.005)
        plant.advance(mech.u_nominal)
        plant.full_state()
        mech.solve_dependent(mech.q0[mech.ind][None], mech.q0[mech.dep])
        x = mech.state_at(mech.q0[mech.ind], np.full(mech.ni, 0.05))
        specs = [{'type': 'lqr', 'riccati': r, 'reference_hold': hold,
                  'q_weights': {'phi': 1e4, 'phi_dot': 400.0}, 'step_budget': budget}
                 for r, budget in (('care_warm', 0.0), ('care_warm', 1.0), ('care', 0.0),
                                   ('finite', 0.0))]
        specs += [{'type': 'skyhook'}, {'type': 'clipped_lqr', 'q_weights': {'phi': 1.0}},
                  {'type': 'passive'}]
        for spec in specs:
            name = ' '.join(str(spec[k]) for k in ('type', 'riccati') if k in spec)
            say(f'[{part + 1}/3] {model}: {name} ({time.perf_counter() - start:.0f} s so far)')
            ctl = build_controller(mech, spec)
            for k in range(3):
                ctl.step(0.005 * k, x * (1 + 0.1 * k), np.array([100.0]))
    # the MR loop: the element report (plant_sim's damper forces, the driver's rates) and the
    # driver's inverse model and observer
    from polode_ros.control.actuated import damper_rates
    from polode_ros.control.mr_driver import equivalent_damping, MRDriver
    from polode_ros.mechanics.dynamics import report
    say(f'[3/3] half_car_dass_tires_mr: the MR plant and driver '
        f'({time.perf_counter() - start:.0f} s so far)')
    mech = load_model('half_car_dass_tires_mr')
    q, qdot = mech.q0, np.full(mech.n, 0.01)
    x = mech.state_at(mech.q0[mech.ind], np.full(mech.ni, 0.01))
    report(mech, q, qdot, mech.u_nominal, x, np.zeros(mech.n_inputs))
    equivalent_damping(mech, x, damper_rates(mech, q, qdot))
    MRDriver(mech).step(np.full(len(mech.dampers), 1e4), np.full(len(mech.dampers), 0.1),
                        0.005)
    return sorted(n for n, d in dispatchers().items() if _has_cache(d))


def main(argv=None):
    """Entry point: compile into the cache, print what and how long."""
    parser = argparse.ArgumentParser(prog='precompile', description=__doc__.split('\n')[1])
    parser.add_argument('--quiet', action='store_true', help='print nothing on success')
    args = parser.parse_args(argv)
    start = time.perf_counter()
    warm = cached()

    last = [start, 'starting']

    def log(text):
        last[:] = [time.perf_counter(), text.split(' (')[0]]
        if not warm and not args.quiet:
            print(f'precompile: {text}', file=sys.stderr, flush=True)
    # one part (the DASS plant's kernels) compiles for two minutes: a line every 30 s says
    # it is still at it, so the set-up is never silent for a minute
    beat = threading.Event()

    def heartbeat():
        while not beat.wait(30.0):
            if not warm and not args.quiet and time.perf_counter() - last[0] >= 29.0:
                print(f'precompile: {last[1]}: still compiling '
                      f'({time.perf_counter() - start:.0f} s so far)', file=sys.stderr,
                      flush=True)
    threading.Thread(target=heartbeat, daemon=True).start()
    try:
        done = compile_all(log)
    except Exception as err:   # noqa: BLE001 - an install step: one line, never a traceback
        print(f'precompile: error: {type(err).__name__}: {err}', file=sys.stderr)
        return 1
    finally:
        beat.set()
    if not args.quiet:
        state = 'already cached' if warm else 'compiled'
        print(f'precompile: {len(done)} kernels {state} in {time.perf_counter() - start:.1f} s')
    return 0


if __name__ == '__main__':
    sys.exit(main())
