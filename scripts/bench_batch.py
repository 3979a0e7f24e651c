"""Benchmark: a design series through ``hullcad batch``: the serial loop, 1 and 2 Dask workers.

Writes ``--count`` networks of one family (scripts/make_series.py's generator), then runs
the same task on them three ways, each into a fresh OUTDIR: the serial loop in this process
(the baseline), a LocalCluster of 1 worker and one of 2. Per run: wall time (with and
without the cluster's start-up), hulls per minute, the tasks' own time (inside each hull's
process) and the overhead per task: workers x wall minus the tasks' own time, over the
hulls (what a worker spends on anything but hulls: scheduling, forking, moving rows, idling
at the end); from Dask's task stream, that overhead without the idle end: the gap between
a worker's tasks (``gap_ms``) and a task's time beyond its hull's own (``wrap_ms``: fork,
wait, row back), and their share of the median task. Also the fork of an empty task alone.
Table and bench-results/batch.json.

Usage: ``python scripts/bench_batch.py [--count 200] [--family hard_chine] [--seed 0]``.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from benchout import print_table, save
from make_series import write_series

from hullcad.batch import HullOptions, make_jobs
from hullcad.batch.isolate import run_forked
from hullcad.batch.jobs import Job
from hullcad.batch.run import client, on_dask, serially
from hullcad.batch.task import preload

ROOT = Path(__file__).resolve().parent.parent
#: hulls a full run converts
FULL = 200
FORKS = 50


def noop() -> int:
    return 0


def fork_cost_ms() -> float:
    """Mean milliseconds of :func:`run_forked` on a function that does nothing, from a
    process with the pipeline imported (as a worker has it)."""
    preload()
    t0 = time.perf_counter()
    for _ in range(FORKS):
        run_forked(noop)
    return 1000.0 * (time.perf_counter() - t0) / FORKS


def timed_run(jobs: Sequence[Job], workers: int | None) -> dict[str, Any]:
    """One run: serial (``workers`` None) or on a LocalCluster of ``workers``."""
    t0 = time.perf_counter()
    stream: list[dict[str, Any]] = []
    if workers is None:
        rows = [row for _, row in serially(jobs)]
        started = t0
    else:
        from distributed import get_task_stream

        with client(workers) as connected:
            connected.wait_for_workers(workers)
            connected.run(preload)
            started = time.perf_counter()
            with get_task_stream(connected) as tasks:
                rows = [row for _, row in on_dask(jobs, connected)]
            stream = tasks.data
    end = time.perf_counter()
    wall, startup = end - t0, started - t0
    own = [float(r["seconds"]) for r in rows]
    lanes = workers or 1
    overhead = (lanes * (end - started) - sum(own)) / len(rows)
    median = statistics.median(own)
    gap, wrap = between_tasks(stream, rows) if stream else (0.0, overhead)
    return {
        "run": "serial" if workers is None else f"{workers} worker{'s' * (workers > 1)}",
        "hulls": len(rows),
        "wall_s": round(wall, 2),
        "startup_s": round(startup, 2),
        "hulls_per_min": round(60.0 * len(rows) / wall, 2),
        "task_sum_s": round(sum(own), 2),
        "task_median_s": round(median, 3),
        "overhead_per_task_s": round(overhead, 3),
        "overhead_share": round(overhead / median, 4),
        "gap_ms": round(1000 * gap, 1),
        "wrap_ms": round(1000 * wrap, 1),
        "scheduling_share": round((gap + wrap) / median, 4),
        "statuses": ",".join(sorted({r["status"] for r in rows})),
        "task_s": {
            "min": round(min(own), 3),
            "p10": round(float(np.percentile(own, 10)), 3),
            "median": round(median, 3),
            "p90": round(float(np.percentile(own, 90)), 3),
            "max": round(max(own), 3),
            "mean": round(statistics.fmean(own), 3),
        },
        "peak_mb_max": max(float(r["peak_mb"]) for r in rows),
    }


def between_tasks(
    stream: list[dict[str, Any]], rows: Sequence[dict[str, Any]]
) -> tuple[float, float]:
    """From Dask's task stream: the median idle time of a worker between the end of one task
    and the start of its next (the scheduler's round trip), and the mean time a task ran
    beyond the hull's own work (fork, waiting on the child, the row back)."""
    spans: dict[str, list[tuple[float, float]]] = {}
    for record in stream:
        for part in record["startstops"]:
            if part["action"] == "compute":
                spans.setdefault(record["worker"], []).append((part["start"], part["stop"]))
    gaps = [  # the median: a gap is at the clock's resolution, sometimes just below zero
        b[0] - a[1]
        for runs in spans.values()
        for a, b in zip(sorted(runs)[:-1], sorted(runs)[1:], strict=True)
    ]
    computed = sum(stop - start for runs in spans.values() for start, stop in runs)
    own = sum(float(r["seconds"]) for r in rows)
    return (statistics.median(gaps) if gaps else 0.0), (computed - own) / len(rows)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=FULL)
    parser.add_argument("--family", default="hard_chine")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=ROOT / "bench-results" / "batch.json")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="bench-batch-") as tmp:
        t0 = time.perf_counter()
        inputs = write_series(Path(tmp) / "series", args.family, args.count, args.seed)
        generated = time.perf_counter() - t0
        fork_ms = fork_cost_ms()
        runs = []
        for workers in (None, 1, 2):
            out = Path(tmp) / f"out-{workers or 'serial'}"
            jobs = make_jobs(inputs, out, HullOptions())
            runs.append(timed_run(jobs, workers))
            print(runs[-1]["run"], "done", file=sys.stderr)
    serial = runs[0]["hulls_per_min"]
    for run in runs:
        run["vs_serial"] = round(run["hulls_per_min"] / serial, 3)
    keys = [k for k in runs[0] if k != "task_s"]
    print_table(f"batch: {args.count} {args.family} hulls", keys, runs)
    for run in runs:
        print(run["run"], "task seconds:", run["task_s"])
    print(
        f"fork and collect of an empty task: {fork_ms:.1f} ms; series written in {generated:.1f} s"
    )
    save(
        args.out,
        {
            "family": args.family,
            "count": args.count,
            "seed": args.seed,
            "full_run": args.count >= FULL,
            "series_seconds": round(generated, 2),
            "fork_ms": round(fork_ms, 2),
            "runs": runs,
        },
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
