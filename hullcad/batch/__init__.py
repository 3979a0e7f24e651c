"""Many hulls at once: each one read, converted, written and checked as one Dask task.

:func:`make_jobs` turns inputs (files, folders, manifests) into jobs, :func:`run_batch`
runs those not done yet (on a local cluster, an existing scheduler, or serially) and writes
the summary; :func:`~hullcad.batch.task.run_task` is the task.
"""

from hullcad.batch.jobs import BatchError, HullOptions, Job, Limits, make_jobs
from hullcad.batch.run import BatchResult, run_batch
from hullcad.batch.task import run_task

__all__ = [
    "BatchError",
    "BatchResult",
    "Job",
    "Limits",
    "HullOptions",
    "make_jobs",
    "run_batch",
    "run_task",
]
