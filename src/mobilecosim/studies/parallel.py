"""Tasks of a study on a Dask distributed cluster: a LocalCluster of single-threaded worker processes on the
local cores (default), or an existing scheduler. Used by the steady study and the sensitivity study."""

from __future__ import annotations

import logging
import os
from typing import Any, Callable, Sequence


def worker_count(workers: int | None) -> int:
    """Local worker processes of a study: ``workers`` when given (> 0), else the number of cores (at least 1)."""
    return workers or os.cpu_count() or 1


def run_on_cluster(fn: Callable, jobs: Sequence[tuple[str, tuple]], on_result: Callable[[Any], None], *,
                   workers: int | None = None, scheduler: str | None = None) -> None:
    """Run ``fn(*args)`` for every ``(key, args)`` of ``jobs`` on a cluster and call ``on_result`` with each
    result as it completes (in completion order). ``workers``: local worker processes (default: the cores);
    ``scheduler``: address of a running Dask scheduler (then no local cluster is started). The keys name the
    Dask tasks (unique per job)."""
    from dask.distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler:
        client = Client(scheduler)
    else:
        cluster = LocalCluster(n_workers=worker_count(workers), threads_per_worker=1, processes=True, dashboard_address=None,
                               silence_logs=logging.ERROR)
        client = Client(cluster)
    try:
        futs = [client.submit(fn, *args, key=key, pure=False) for key, args in jobs]
        for fut in as_completed(futs):
            on_result(fut.result())
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
