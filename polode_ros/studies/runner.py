# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The package's one runner of many simulation cases: Dask distributed, local by default.

Every study that runs more than one case (``study sweep``, ``study track``, ``study
actuator``) hands its cases to :func:`run`.  With no scheduler address it starts a
``LocalCluster``: one worker process per core, one thread each, BLAS pinned to one thread
(small dense algebra is slower multithreaded), the numba kernels loaded from the source
tree's cache that ``precompile`` filled (every worker shares it, none compiles).  With an
address (``tcp://HOST:8786``) it submits to a cluster the user started with ``dask
scheduler`` and ``dask worker``.  ``workers=0`` runs the cases on one worker thread of this
process (no process start: the tests, a debugger).

Cases go in batches, one task each, large enough that the scheduler is not the bottleneck
(a few ms of scheduler and transfer per task here, against 0.5-3 s per case); a task
whose worker dies is retried on another.  The caller sees each finished batch as it lands
(``on_batch``: the sweep writes its Parquet part there), so an interrupted run keeps what
finished.
"""

import contextlib
import os
import time

BLAS_ENV = {'OPENBLAS_NUM_THREADS': '1', 'OMP_NUM_THREADS': '1', 'MKL_NUM_THREADS': '1'}
MAX_BATCH = 8             # cases per task at most (a killed worker loses at most this many)
RETRIES = 2               # a task whose worker died runs again, this many times at most
WORKER_CONFIG = {'distributed.worker.profile.enabled': False}
# the same for the workers of a cluster started by hand (dask worker ...)
WORKER_ENV = {'DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED': 'False', **BLAS_ENV}


def default_batch(n_cases, workers):
    """
    Return the cases per task: about eight tasks per worker, at most ``MAX_BATCH``.

    Many tasks per worker keep the end of a sweep balanced (a worker left with the last
    task while the others wait costs at most one task); ``MAX_BATCH`` cases of 1-3 s make a
    task of seconds against the scheduler's milliseconds.
    """
    return max(1, min(MAX_BATCH, n_cases // (8 * max(1, workers))))


def batches(items, size):
    """Split ``items`` into lists of ``size`` (the last may be shorter)."""
    return [items[k:k + size] for k in range(0, len(items), size)]


def run_batch(func, batch, settings):
    """One task: ``func(case, settings)`` for each case of ``batch``, BLAS on one thread."""
    for var, value in BLAS_ENV.items():
        os.environ.setdefault(var, value)
    return [func(case, settings) for case in batch]


@contextlib.contextmanager
def client(scheduler=None, workers=None):
    """
    Yield a Dask client: to ``scheduler``, or to a LocalCluster started for the run.

    ``workers``: the LocalCluster's processes (the core count by default); 0 runs one
    worker thread in this process.
    """
    import logging

    import dask
    from dask.distributed import Client, LocalCluster
    if workers is not None and workers < 0:
        raise ValueError(f'workers: expected 0 (this process) or more, got {workers}')
    cluster = None
    # the workers' statistical profiler samples the running case's stack every 10 ms: 7 %
    # of a case's time here (33.2 and 33.8 s against 35.7 and 36.7 s for sweep_example on
    # one worker); the dashboard's profile page is what it is for, the runner needs none
    with dask.config.set(WORKER_CONFIG):
        if scheduler is None:
            # the workers' own log lines (a heartbeat racing the scheduler's close at the
            # end) are not the user's; a case's error reaches the caller as the task's
            quiet = logging.CRITICAL
            if workers == 0:
                cluster = LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                       dashboard_address=':0', silence_logs=quiet)
            else:
                cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1,
                                       threads_per_worker=1, processes=True,
                                       dashboard_address=':0', env=dict(BLAS_ENV),
                                       silence_logs=quiet)
        dask_client = Client(cluster if cluster is not None else scheduler)
        try:
            yield dask_client
        finally:
            dask_client.close()
            if cluster is not None:
                cluster.close()


def _result(future, batch, label):
    """Return a task's results; a task's failure as one line (a PolodeError as it came)."""
    from polode_ros.errors import PolodeError, TaskError
    try:
        return future.result()
    except PolodeError:
        raise
    except Exception as err:  # noqa: B902 -- whatever a worker raised, said in one line
        root = err
        while root.__cause__ is not None or root.__context__ is not None:
            root = root.__cause__ or root.__context__     # what the worker itself raised
        what = f'{type(root).__name__}: {root}'.strip().splitlines()[0]
        hint = ''
        if isinstance(root, ImportError) and 'polode_ros' in str(root):
            hint = ('; the cluster cannot import polode_ros (its scheduler unpickles the '
                    'tasks, its workers run them): start both with the package on their '
                    'PYTHONPATH (PYTHONPATH=/path/to/polode_ros dask scheduler, ... dask '
                    'worker ...) or with its colcon install sourced')
        elif type(err).__name__ == 'KilledWorker':
            hint = f'; its worker died {RETRIES + 1} times (memory?): the cases written stay'
        raise TaskError(f'a task of {len(batch)} {label}s failed: {what}{hint}') from None


def worker_count(dask_client):
    """Return how many worker threads the client's cluster has now (at least 1)."""
    info = dask_client.scheduler_info()
    return max(1, sum(int(w.get('nthreads', 1)) for w in info['workers'].values()))


def run(func, cases, settings, scheduler=None, workers=None, batch=None, on_batch=None,
        progress=True, label='case', describe=None):
    """
    Run ``func(case, settings)`` for every case on Dask; return the results in case order.

    Parameters
    ----------
    func : callable
        A module-level function (the workers import it by name).
    cases : list
        The cases; each goes to ``func`` as it is.
    settings : dict
        What every case shares (sent to the workers once per task).
    scheduler : str, optional
        A running cluster's address; none starts a LocalCluster (:func:`client`).
    workers : int, optional
        The LocalCluster's processes (the core count by default; 0: in this process).
    batch : int, optional
        Cases per task (:func:`default_batch` by default).
    on_batch : callable, optional
        ``on_batch(cases, results)`` in this process as each task finishes.
    progress : bool
        Print the task count and the dashboard's address, and show a progress bar.
    label : str
        What a case is called on the progress bar.
    describe : callable, optional
        ``describe(case)``: the progress bar's text for a finished case.

    Returns
    -------
    results : list
        ``func``'s results, in the order of ``cases``.
    info : dict
        ``tasks``, ``batch_size``, ``workers``, ``dashboard``, ``scheduler`` and ``wall_s``.

    """
    from dask.distributed import as_completed
    start = time.perf_counter()
    results = [None] * len(cases)
    if progress and scheduler is not None:
        print(f'connecting to the Dask scheduler at {scheduler}', flush=True)
    with client(scheduler, workers) as dask_client:
        n_workers = worker_count(dask_client)
        size = batch or default_batch(len(cases), n_workers)
        index = batches(list(range(len(cases))), size)
        info = {'tasks': len(index), 'batch_size': size, 'workers': n_workers,
                'dashboard': dask_client.dashboard_link,
                'scheduler': dask_client.scheduler.address}
        bar = None
        if progress:
            from tqdm import tqdm
            print(f'{len(cases)} {label}s in {len(index)} tasks on {n_workers} workers; '
                  f'dashboard {dask_client.dashboard_link}', flush=True)
            bar = tqdm(total=len(cases), unit=label, disable=None)
        futures = dask_client.map(run_batch, [func] * len(index),
                                  [[cases[i] for i in ks] for ks in index],
                                  settings=settings, pure=False, retries=RETRIES)
        where = {f.key: ks for f, ks in zip(futures, index)}
        try:
            for future in as_completed(futures):
                ks = where[future.key]
                out = _result(future, [cases[i] for i in ks], label)
                for i, value in zip(ks, out):
                    results[i] = value
                if on_batch is not None:
                    on_batch([cases[i] for i in ks], out)
                if bar is not None:
                    bar.update(len(ks))
                    if describe is not None:
                        bar.set_postfix_str(describe(cases[ks[-1]]))
        finally:
            if bar is not None:
                bar.close()
    info['wall_s'] = time.perf_counter() - start
    return results, info
