"""Grouping of the steady study's tasks into Dask jobs (issue 12): every task once, in order, at most
TASKS_PER_JOB_MAX per job, and at least JOBS_PER_WORKER_MIN jobs per worker while there are enough tasks."""

from mobilecosim.studies.steady_map import JOBS_PER_WORKER_MIN, TASKS_PER_JOB_MAX, job_batches
from mobilecosim.studies.tasks import Task


def _tasks(n):
    return [Task(float(i), 10.0, 1500.0) for i in range(n)]


def test_every_task_once_in_order():
    for n in (0, 1, 7, 100, 3801):
        t = _tasks(n)
        b = job_batches(t, 2)
        assert [x for g in b for x in g] == t
        assert all(1 <= len(g) <= TASKS_PER_JOB_MAX for g in b)


def test_small_studies_spread_over_the_workers():
    assert len(job_batches(_tasks(10), 2)) == 10  # one task per job
    assert len(job_batches(_tasks(357), 2)) >= JOBS_PER_WORKER_MIN * 2
    assert max(len(g) for g in job_batches(_tasks(3801), 2)) == TASKS_PER_JOB_MAX
