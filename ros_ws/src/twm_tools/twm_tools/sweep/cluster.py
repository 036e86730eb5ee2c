"""The runs of a sweep as Dask tasks, on an embedded LocalCluster or on the cluster of a running scheduler.

Each run is one task (key ``twm-run-<id>``) calling :func:`twm_tools.sweep.runs.execute` on a worker. A run
is CPU-bound Python that holds the GIL, so the local cluster has one worker process per usable core, one
thread each. A task whose worker dies (killed, crashed) is given to another worker by the scheduler, up to
``distributed.scheduler.allowed-failures`` times; after that the run is recorded as failed with the
``KilledWorker`` error. The same code drives a cluster started elsewhere (``dask scheduler``, ``dask worker
ADDRESS --nthreads 1``): its workers need twm-emu installed as here, and find the operating-point maps in
their own map cache (``twm maps``; one missing is built on first use, which takes minutes).
"""

from __future__ import annotations

import contextlib
import logging
import os
import signal

from distributed import Client, LocalCluster, as_completed

from twm_tools.sweep.runs import execute, failed


def dask_setup(worker):
    """Preload of the local cluster's workers: Ctrl-C in a terminal reaches the whole process group, and the
    sweep's own process handles it (it stops the cluster), so its workers ignore SIGINT."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def usable_cores() -> int:
    return len(os.sched_getaffinity(0))


@contextlib.contextmanager
def connect(scheduler=None, workers=None):
    """A Client of the scheduler at ``scheduler`` (an address), else of a new LocalCluster of ``workers``
    processes (default :func:`usable_cores`) with one thread each; closed (the cluster stopped) on exit.
    Raises ConnectionError when there is no scheduler at that address."""
    if scheduler:
        try:
            client = Client(scheduler)
        except (OSError, ValueError) as exc:
            raise ConnectionError(f"no Dask scheduler at {scheduler!r}: {exc}") from None
        with client:
            yield client
        return
    with LocalCluster(n_workers=workers or usable_cores(), threads_per_worker=1, processes=True,
                      dashboard_address=None, silence_logs=logging.ERROR, preload=[__name__]) as local:
        with Client(local) as client:
            yield client


def describe(client) -> str:
    """The cluster of ``client`` in words: its workers and threads."""
    workers = client.scheduler_info(n_workers=-1)["workers"].values()
    return f"{len(workers)} workers, {sum(w['nthreads'] for w in workers)} threads"


def results(client, runs, keep_bags=False):
    """Submit a task per run of ``runs``; yield (run, its result) as each completes, in that order. A task
    that raised (the run itself never does: a worker died too often) gives a failed result."""
    futures = client.map(execute, runs, keep_bags=keep_bags, key=[f"twm-run-{run.id}" for run in runs])
    by_key = {future.key: run for future, run in zip(futures, runs, strict=True)}
    for future in as_completed(futures):
        run = by_key[future.key]
        try:
            result = future.result()
        except Exception as exc:  # noqa: BLE001 - recorded as the run's error; the sweep goes on
            result = failed(run.id, exc)
        future.release()
        yield run, result
