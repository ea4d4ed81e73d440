"""Tasks of a study on a Dask distributed cluster: a LocalCluster of single-threaded worker processes on the
local cores (default), or an existing scheduler. Used by the steady study, the sensitivity study and the cycle study.

Shutting a local cluster down makes its processes log errors that are no result of the study (a worker's heartbeat
meets the closing scheduler: ``CommClosedError`` with a traceback); distributed's loggers are silenced for the
shutdown only, in the workers and here, so that the user's terminal shows what the study reports and nothing else.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager, suppress
from typing import Any

SHUTDOWN_LOGGERS = ("distributed", "tornado", "asyncio")
"""Loggers (with their children) silenced while a local cluster shuts down."""
SCHEDULER_HTTP_ADDRESS = "127.0.0.1:0"
"""Where a local cluster's scheduler serves its HTTP routes (the dashboard is off): this host only, any free port."""


def _shutdown_loggers() -> list[logging.Logger]:
    names = [
        n for n in logging.root.manager.loggerDict if any(n == p or n.startswith(p + ".") for p in SHUTDOWN_LOGGERS)
    ]
    return [logging.getLogger(n) for n in sorted(set(names) | set(SHUTDOWN_LOGGERS))]


def quiet_worker_shutdown() -> None:
    """Run on each worker of a local cluster just before it is closed: its shutdown messages are not shown."""
    for lg in _shutdown_loggers():
        lg.setLevel(logging.CRITICAL + 1)


@contextmanager
def quiet_shutdown() -> Iterator[None]:
    """Silence distributed's (and tornado's, asyncio's) loggers in this process for the block; levels restored."""
    loggers = _shutdown_loggers()
    saved = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.CRITICAL + 1)
    try:
        yield
    finally:
        for lg, level in zip(loggers, saved):
            lg.setLevel(level)


def worker_count(workers: int | None) -> int:
    """Local worker processes of a study: ``workers`` when given (> 0), else the number of cores (at least 1)."""
    return workers or os.cpu_count() or 1


def run_on_cluster(
    fn: Callable,
    jobs: Sequence[tuple[str, tuple]],
    on_result: Callable[[Any], None],
    *,
    workers: int | None = None,
    scheduler: str | None = None,
) -> None:
    """Run ``fn(*args)`` for every ``(key, args)`` of ``jobs`` on a cluster and call ``on_result`` with each
    result as it completes (in completion order). ``workers``: local worker processes (default: the cores);
    ``scheduler``: address of a running Dask scheduler (then no local cluster is started). The keys name the
    Dask tasks (unique per job)."""
    from dask.distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler:
        client = Client(scheduler)
    else:
        n = worker_count(workers)
        # no dashboard; the scheduler's small HTTP server on a free local port (its default, 8787, is taken
        # whenever another cluster runs on the machine, and distributed then warns on the terminal)
        cluster = LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            scheduler_kwargs={"dashboard_address": SCHEDULER_HTTP_ADDRESS},
            silence_logs=logging.ERROR,
        )
        client = Client(cluster)
    try:
        futs = [client.submit(fn, *args, key=key, pure=False) for key, args in jobs]
        for fut in as_completed(futs):
            on_result(fut.result())
    finally:
        if cluster is None:
            client.close()  # someone else's scheduler and workers: they stay as they are
        else:
            with quiet_shutdown():
                with suppress(Exception):  # a worker already gone has nothing left to say
                    client.run(quiet_worker_shutdown)
                client.close()
                cluster.close()
