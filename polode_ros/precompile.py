# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
``precompile``: compile the numerical kernels once, into numba's on-disk cache.

The plant's integrator and the controller's linearization and Riccati steps are compiled
with numba (``cache=True``).  Compiling them takes about three minutes on one core (under two
on two, :func:`compile_parallel`); loading them from the cache a fraction of a second.
``scripts/setup_env.sh`` and the package's install step (so ``colcon build``) run this
module, so the first ``ros2 run`` loads instead of compiling.  The cache sits beside the
installed sources (``__pycache__``); where that folder cannot be written numba uses the
user's cache folder instead (``NUMBA_CACHE_DIR`` or ``~/.cache/numba``).  A node that finds
the cache cold says so in one log line before it compiles (:func:`cached`).

It compiles in two worker processes side by side, both cores of a 2-core machine
(:data:`PARTS`: the engine in real and in complex numbers side by side, then the solvers,
the plants, the controllers, the sensors and the MR loop as cores come free);
``--jobs 1`` compiles in this process.  ``--defer sensors,mr`` leaves those parts to one
background process at the lowest priority, started once the others are done: the main
job's closed loop (the DASS) runs without them, and starts that much sooner.

Usage::

    python -m polode_ros.precompile [--quiet] [--jobs N] [--defer PART,...]
"""

import argparse
import os
import subprocess
import sys
import threading
import time


def dispatchers():
    """Every compiled (numba) function of the package, by ``module.name``, but inlined ones."""
    from numba.core.registry import CPUDispatcher
    from polode_ros.control import mr_driver, riccati
    from polode_ros.mechanics import dynamics, kernel
    from polode_ros.simulation import sensor_kernel
    found = {}
    for module in (kernel, dynamics, riccati, mr_driver, sensor_kernel):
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


def _controller_specs(hold):
    specs = [{'type': 'lqr', 'riccati': r, 'reference_hold': hold,
              'q_weights': {'phi': 1e4, 'phi_dot': 400.0}, 'step_budget': budget}
             for r, budget in (('care_warm', 0.0), ('care_warm', 1.0), ('care', 0.0),
                               ('finite', 0.0))]
    return specs + [{'type': 'skyhook'}, {'type': 'clipped_lqr', 'q_weights': {'phi': 1.0}},
                    {'type': 'passive'}]


MODELS = (('half_car_dass', []), ('half_car_mdss', ['x_G', 'y_G']))


def _engine_point():
    import numpy as np
    from polode_ros.models import load_model
    mech = load_model('half_car_dass')
    x = mech.state_at(mech.q0[mech.ind], np.full(mech.ni, 0.05))
    return mech, x, np.zeros(mech.model.nf), np.ascontiguousarray(mech.q0[mech.dep])


def compile_engine(say):
    """Compile the reduced dynamics (A.1) at one state, in real numbers."""
    from polode_ros.mechanics import kernel
    say('engine: the reduced dynamics')
    mech, x, force, qd = _engine_point()
    kernel.evaluate_one(mech.model, x, force, qd, 0, 1e-12)


def compile_engine_complex(say):
    """Compile the reduced dynamics in complex numbers (the complex-step derivatives)."""
    from polode_ros.mechanics import kernel
    say('engine_complex: the reduced dynamics in complex numbers (complex-step derivatives)')
    mech, x, force, qd = _engine_point()
    kernel.evaluate_one(mech.model, x.astype(complex), force.astype(complex),
                        qd.astype(complex), 2, 0.0)


def compile_solvers(say):
    """Compile the Riccati solvers and the feedback law on a small stabilizable system."""
    import numpy as np
    from polode_ros.control import riccati
    say('solvers: the Riccati equation and the feedback')
    rng = np.random.default_rng(0)
    a = rng.normal(size=(6, 6)) - 3.0 * np.eye(6)
    b, q, r = rng.normal(size=(6, 2)), np.eye(6), np.eye(2)
    s, _ = riccati.care_warm(a, b, q, r, None)
    riccati.care_warm(a, b, q, r, s)
    riccati.warm_only(a, b, q, np.linalg.inv(r), s)
    riccati.feedback(a, b, np.linalg.inv(r), s, np.zeros(6), np.zeros(6), np.zeros(2))


def compile_plants(say):
    """Compile the plants' paths: the DASS and MDSS integrators."""
    from polode_ros.models import load_model
    from polode_ros.simulation.excitation import SineForce
    from polode_ros.simulation.simulate import Plant
    for model, _ in MODELS:
        say(f'plants: {model}')
        mech = load_model(model)
        plant = Plant(mech, 0.02, 0.001, SineForce(1, 0, 2000.0, 0.7), 0.005)
        plant.advance(mech.u_nominal)
        plant.full_state()
        mech.solve_dependent(mech.q0[mech.ind][None], mech.q0[mech.dep])


def compile_mr(say):
    """
    Compile the MR loop: the element report and the driver's inverse model and observer.

    plant_sim reports its damper forces and the driver its rates through the element report.
    """
    import numpy as np
    from polode_ros.control.actuated import damper_rates
    from polode_ros.control.mr_driver import equivalent_damping, MRDriver
    from polode_ros.mechanics.dynamics import report
    from polode_ros.models import load_model
    say('mr: half_car_dass_tires_mr, the MR plant and driver')
    mech = load_model('half_car_dass_tires_mr')
    q, qdot = mech.q0, np.full(mech.n, 0.01)
    x = mech.state_at(mech.q0[mech.ind], np.full(mech.ni, 0.01))
    report(mech, q, qdot, mech.u_nominal, x, np.zeros(mech.n_inputs))
    equivalent_damping(mech, x, damper_rates(mech, q, qdot))
    MRDriver(mech).step(np.full(len(mech.dampers), 1e4), np.full(len(mech.dampers), 0.1),
                        0.005)


def compile_sensors(say):
    """
    Compile the sensors' h(x) and its Jacobian, and the estimator's road columns.

    plant_sim samples its sensors through them, the state estimator linearizes with them.
    """
    import numpy as np
    from polode_ros.estimation.augmented import AugmentedModel
    from polode_ros.models import load_model
    from polode_ros.simulation.sensors import load_sensors
    say('sensors: half_car_dass_tires, every sensor kind and its Jacobian')
    mech = load_model('half_car_dass_tires')
    model = AugmentedModel(mech, load_sensors(mech, 'sensors_unsprung'), 0.001)
    xa, _ = model.prior(mech.dynamics().initial_state())
    force, qd = np.zeros(len(mech.forces)), mech.q0[mech.dep]
    a = model.jacobian(xa, mech.u_nominal, force, qd)
    for sensor in model.sensors:
        model.measure(xa, mech.u_nominal, force, sensor, qd)
        model.measurement_jacobian(xa, mech.u_nominal, force, sensor, qd)
        model.measurement_jacobian(xa, mech.u_nominal, force, sensor, qd, a=a)   # chain rule


def compile_controllers(say):
    """Each controller's step (every Riccati variant) on the DASS and the MDSS."""
    import numpy as np
    from polode_ros.control.factory import build_controller
    from polode_ros.models import load_model
    for model, hold in MODELS:
        mech = load_model(model)
        x = mech.state_at(mech.q0[mech.ind], np.full(mech.ni, 0.05))
        for spec in _controller_specs(hold):
            name = ' '.join(str(spec[k]) for k in ('type', 'riccati') if k in spec)
            say(f'controllers: {model} {name}')
            ctl = build_controller(mech, spec)
            for k in range(3):
                ctl.step(0.005 * k, x * (1 + 0.1 * k), np.array([100.0]))


# the work in seven parts, each a worker's, and what each must find in the cache first: the
# engine (the reduced dynamics every path calls) in real and in complex numbers side by side
# (two specializations that share no compile), then the solvers, the plants, the controllers,
# the sensors and the MR loop, in that order of priority (what the main job runs first; the
# sensors and the MR loop may be left to the background: ``--defer``).  TYPICAL_S: what each
# took from an empty cache on this project's 2-core machine with two workers (precompile's
# own lines, 2026-12-21); the progress lines say what remains against it.
PARTS = {'engine': compile_engine, 'engine_complex': compile_engine_complex,
         'solvers': compile_solvers, 'plants': compile_plants,
         'controllers': compile_controllers, 'sensors': compile_sensors, 'mr': compile_mr}
AFTER = {'engine': (), 'engine_complex': (), 'solvers': (),
         'plants': ('engine', 'engine_complex'),
         'controllers': ('engine', 'engine_complex', 'solvers'),
         'mr': ('engine', 'engine_complex'), 'sensors': ('engine', 'engine_complex')}
TYPICAL_S = {'engine': 40.0, 'engine_complex': 40.0, 'solvers': 43.0, 'plants': 52.0,
             'controllers': 37.0, 'mr': 13.0, 'sensors': 22.0}


def compile_all(log=None, parts=tuple(PARTS)):
    """
    Run every path the nodes compile: plant blocks and each controller's step.

    ``log(text)`` is told of each part as it starts (the set-up's progress lines); ``parts``
    selects among :data:`PARTS` (all by default, one after the other, in this process).

    Returns
    -------
    list of str
        The functions that are compiled and cached afterwards.

    """
    say = log or (lambda text: None)
    for part in parts:
        PARTS[part](say)
    return cached_kernels()


def cached_kernels():
    """Return the ``module.name`` keys of the kernels the cache holds."""
    return sorted(n for n, d in dispatchers().items() if _has_cache(d))


def _this_module(*args):
    """Return (command, environment) that run this module on the same sources."""
    import polode_ros
    root = os.path.dirname(os.path.dirname(os.path.abspath(polode_ros.__file__)))
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [root] + [p for p in os.environ.get('PYTHONPATH', '').split(os.pathsep) if p]))
    return [sys.executable, '-m', 'polode_ros.precompile', *args], env


def _worker(part):
    """Start a worker: this module on the same sources, one part."""
    command, env = _this_module('--part', part)
    return subprocess.Popen(command, env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True, bufsize=1)


def compile_parallel(jobs, say, parts=tuple(PARTS)):
    """
    Compile ``parts`` of :data:`PARTS` in up to ``jobs`` workers, each after its :data:`AFTER`.

    Where several are ready, in :data:`PARTS`' order (its :data:`AFTER` among ``parts``
    only: the others are taken as cached).
    Each worker's progress lines reach ``say``; every 30 s a line gives what is compiling and
    about how long remains: :data:`TYPICAL_S` scaled by how much slower than typical the
    parts done so far were (this machine's speed moved by a factor of two between runs).
    The cache's writes are locked (:mod:`polode_ros.mechanics.jit`),
    so two workers may both compile a function they share.  Returns the failed parts (a part
    after a failed one still runs: it compiles what it misses itself).
    """
    start = time.perf_counter()
    queue = [p for p in PARTS if p in parts]
    done = set(PARTS) - set(queue)      # not asked for: cached already, or not needed
    running, failed, lines = {}, [], []
    lock = threading.Lock()

    def pump(stream):
        for line in stream:
            with lock:
                lines.append(line.rstrip())
    threads = []
    next_beat = start + 30.0
    took_typical = [0.0, 0.0]           # the finished parts' time, and their typical time
    while queue or running:
        ready = [p for p in queue if set(AFTER[p]) <= done]
        for part in ready[:max(jobs - len(running), 0)]:
            queue.remove(part)
            proc = _worker(part)
            running[part] = (proc, time.perf_counter())
            threads.append(threading.Thread(target=pump, args=(proc.stderr,), daemon=True))
            threads[-1].start()
        time.sleep(0.1)
        with lock:
            for line in lines:
                say(line.removeprefix('precompile: '))
            lines.clear()
        for part, (proc, began) in list(running.items()):
            if proc.poll() is not None:
                del running[part]
                done.add(part)
                if proc.returncode:
                    failed.append(part)
                took = time.perf_counter() - began
                took_typical[0] += took
                took_typical[1] += TYPICAL_S[part]
                say(f'{part}: {"failed" if proc.returncode else "done"} in {took:.0f} s')
        now = time.perf_counter()
        if now >= next_beat and running:
            next_beat = now + 30.0
            slow = max(took_typical[0] / took_typical[1], 1.0) if took_typical[1] else 1.0
            left = (max(slow * TYPICAL_S[p] - (now - began) for p, (_, began) in running.items())
                    + slow * max([TYPICAL_S[p] for p in queue], default=0.0))
            waiting = f'; then {" and ".join(queue)}' if queue else ''
            say(f'compiling {" and ".join(running)}{waiting}: about {max(left, 10.0):.0f} s '
                'left on a 2-core machine')
    for thread in threads:
        thread.join()
    return failed


def _background(parts):
    """Start one niced process that compiles ``parts`` after this one ends; its log's path."""
    import tempfile
    command, env = _this_module('--parts', ','.join(parts))
    path = os.path.join(tempfile.gettempdir(), f'polode_precompile_{os.getpid()}.log')
    with open(path, 'w', encoding='utf-8') as log:
        subprocess.Popen(command, env=env, stdout=log, stderr=subprocess.STDOUT,
                         stdin=subprocess.DEVNULL, start_new_session=True,
                         preexec_fn=lambda: os.nice(19))
    return path


def main(argv=None):
    """Entry point: compile into the cache, print what and how long."""
    parser = argparse.ArgumentParser(prog='precompile', description=__doc__.split('\n')[1])
    parser.add_argument('--quiet', action='store_true', help='print nothing on success')
    parser.add_argument('--jobs', type=int, default=min(2, os.cpu_count() or 1),
                        help='worker processes (default: 2 where the machine has 2 cores)')
    parser.add_argument('--defer', default='', metavar='PART,...',
                        help='parts compiled afterwards, in one background process at the '
                             f'lowest priority ({", ".join(PARTS)}); a node that needs one '
                             'before it is done compiles what it misses itself')
    parser.add_argument('--part', choices=sorted(PARTS), help=argparse.SUPPRESS)
    parser.add_argument('--parts', help=argparse.SUPPRESS)     # the background's
    args = parser.parse_args(argv)
    defer = [p for p in args.defer.split(',') if p]
    unknown = [p for p in defer if p not in PARTS]
    if unknown:
        parser.error(f'--defer: no part {unknown[0]!r} (the parts: {", ".join(PARTS)})')
    start = time.perf_counter()
    warm = cached()

    def log(text):
        if not warm and not args.quiet:
            print(f'precompile: {text} ({time.perf_counter() - start:.0f} s so far)',
                  file=sys.stderr, flush=True)
    first = [p for p in PARTS if p not in defer]
    try:
        if args.part or args.parts:     # one worker of compile_parallel, or the background
            compile_all(lambda text: print(f'precompile: {text}', file=sys.stderr,
                                           flush=True),
                        parts=[args.part] if args.part else args.parts.split(','))
            return 0
        done = None
        if not warm and args.jobs > 1:
            failed = compile_parallel(args.jobs, log, first)
            if failed:
                raise RuntimeError(f'the {" and ".join(failed)} worker failed')
            # the workers' cache is read, not run again in this process
            done = cached_kernels()
            if len(done) < len(dispatchers()) and not defer:
                done = None
        if done is None:        # in this process: compiles what is missing, loads the rest
            done = compile_all(None if not warm and args.jobs > 1 else log,
                               parts=PARTS if warm else first)
    except Exception as err:   # noqa: BLE001 - an install step: one line, never a traceback
        print(f'precompile: error: {type(err).__name__}: {err}', file=sys.stderr)
        return 1
    later = ''
    if defer and not warm:
        path = _background(defer)
        later = (f'; {" and ".join(defer)} compile in the background at the lowest priority '
                 f'(log: {path})')
    if not args.quiet:
        state = 'already cached' if warm else 'compiled'
        print(f'precompile: {len(done)} kernels {state} in {time.perf_counter() - start:.1f} s'
              + later, file=sys.stderr if later else sys.stdout, flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
