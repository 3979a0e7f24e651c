"""One hull's task: read -> convert -> write IGES/STEP -> check (read back) -> a summary row.

:func:`run_task` is what Dask runs (and the serial loop too): it forks a child for
:func:`process`, so OCC state never outlives the hull and the limits hold. The child writes
the hull's files into its folder, each atomically, and last ``row.json``: a hull whose
``row.json`` has its job's key and whose files are all there is done (:func:`done_row`).
"""

from __future__ import annotations

import importlib
import json
import resource
import shutil
import time
from dataclasses import fields
from pathlib import Path
from typing import Any

from hullcad.atomic import write_text
from hullcad.batch.isolate import exception_line, is_out_of_memory, run_forked
from hullcad.batch.jobs import Job
from hullcad.batch.rows import (
    CONVERTED,
    ERROR,
    FAILED,
    FINAL,
    MEMORY,
    PASSED,
    TIMEOUT,
    UNREADABLE,
    Row,
    new_row,
)
from hullcad.errors import HullcadError
from hullcad.options import LayoutOptions

#: the file that marks a hull done: its row, its key and the files it wrote
ROW_FILE = "row.json"
#: what a hull's child runs, imported once in the worker so that every child inherits it
PIPELINE = (
    "hullcad.network",
    "hullcad.network.intersect",
    "hullcad.convert",
    "hullcad.check.file_check",
    "hullcad.plot",
)


class ReadError(HullcadError):
    """The input is not a network (the reader's one line)."""


def files(job: Job) -> dict[str, Path]:
    """The files a converted hull leaves in its folder, by kind."""
    folder, name = Path(job.folder), job.name
    return {
        "iges": folder / f"{name}.igs",
        "step": folder / f"{name}.stp",
        "report": folder / f"{name}.report.json",
        "layout": folder / f"{name}.layout.png",
    }


def done_row(job: Job) -> Row | None:
    """The row of a hull already done under the same key (its files all there), else None."""
    try:
        body = json.loads((Path(job.folder) / ROW_FILE).read_text(encoding="utf-8"))
        row, written = body["row"], body["files"]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    if row.get("key") != job.key or row.get("status") not in FINAL:
        return None
    if not all((Path(job.folder) / f).is_file() for f in written):
        return None
    return {**row, "input": job.input, "cached": True}


def preload() -> None:
    """Import what a hull's child runs, once per worker (a no-op after the first time)."""
    for module in PIPELINE:
        importlib.import_module(module)


def run_task(job: Job) -> Row:
    """The hull's row, from a forked child under the job's limits; a child stopped at a
    limit, or dead, gives a row saying so (and no ``row.json``: it is tried again)."""
    preload()
    limits = job.limits
    outcome = run_forked(process, job, timeout_s=limits.timeout_s, memory_mb=limits.memory_mb)
    if outcome.value is not None:
        return outcome.value
    status = {"timeout": TIMEOUT, "memory": MEMORY}.get(outcome.failure or "", ERROR)
    return new_row(
        input=job.input,
        name=job.name,
        status=status,
        seconds=round(outcome.seconds, 3),
        peak_mb=round(outcome.peak_mb, 1),
        error=outcome.message,
        cached=False,
        key=job.key,
    )


def process(job: Job) -> Row:
    """Convert, write and check one hull in this process; write its files and ``row.json``."""
    start = time.perf_counter()
    folder = Path(job.folder)
    shutil.rmtree(folder, ignore_errors=True)  # a hull's folder holds one run's files only
    folder.mkdir(parents=True, exist_ok=True)
    try:
        values, written = _convert(job)
    except ReadError as exc:
        values, written = {"status": UNREADABLE, "error": str(exc)}, []
    except HullcadError as exc:
        values, written = {"status": ERROR, "error": str(exc)}, []
    except Exception as exc:
        if is_out_of_memory(exc):
            raise
        values, written = {"status": ERROR, "error": exception_line(exc)}, []
    row = new_row(
        input=job.input,
        name=job.name,
        **values,
        seconds=round(time.perf_counter() - start, 3),
        peak_mb=round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1),
        cached=False,
        key=job.key,
    )
    body = {"row": row, "files": [p.name for p in written]}
    write_text(folder / ROW_FILE, json.dumps(body, indent=2) + "\n")
    return row


def _read(job: Job) -> Any:
    """The job's network (crossings completed if asked); reader errors as :class:`ReadError`."""
    from hullcad.network import read_network

    try:
        network = read_network(job.path)
        if job.options.find_intersections:
            from hullcad.network.intersect import find_intersections

            network = find_intersections(network)
    except HullcadError as exc:
        raise ReadError(str(exc)) from None
    return network


def _convert(job: Job) -> tuple[dict[str, Any], list[Path]]:
    """The row's figures and the files written, for a hull that reads."""
    from hullcad.convert import convert, write

    opts = job.options
    network = _read(job)
    layout = {f.name: getattr(opts, f.name) for f in fields(LayoutOptions)}
    conversion = convert(network, mirror=opts.mirror, close=opts.close, **layout)
    out = files(job)
    write(conversion, iges=out["iges"], step=out["step"], report=out["report"])
    written = [out["iges"], out["step"], out["report"]]
    if opts.plots:
        _plot(conversion, out["layout"], job.name)
        written.append(out["layout"])
    report = conversion.report
    values: dict[str, Any] = {
        "status": CONVERTED,
        "faces": report["faces"],
        "regions": report["regions"],
        "patches": report["patches"],
        "poles": sum(u * v for u, v in (p["poles"] for p in report["per_patch"])),
        "max_gap_mm": report["max_gap_mm"],
        "g1_smooth_max_deg": report["g1_smooth_max_deg"],
        "network_max_mm": report["network_max_mm"],
        "network_rms_mm": report["network_rms_mm"],
        "surface_max_mm": report.get("surface_max_mm"),
        "surface_rms_mm": report.get("surface_rms_mm"),
        "volume_m3": report.get("volume_m3"),
    }
    if opts.check:
        values.update(_check(network, out, opts.gate))
    return values, written


def _check(network: Any, out: dict[str, Path], gate: str) -> dict[str, Any]:
    """Read STEP and IGES back and grade them: the worse figure of the two, every failure."""
    from hullcad.check.file_check import inspect_file

    figures: dict[str, list[float]] = {
        "max_gap_mm": [],
        "gaps": [],
        "g1_smooth_max_deg": [],
        "network_max_mm": [],
        "network_rms_mm": [],
    }
    failures = []
    for kind, label in (("step", "STEP"), ("iges", "IGES")):
        try:
            report = inspect_file(out[kind], network).report(gate)  # type: ignore[arg-type]
        except HullcadError as exc:
            failures.append(f"{label}: not read back: {exc}")
            continue
        measured = report.as_dict()
        measured["gaps"] = report.free_edges_gaps
        for name, values in figures.items():
            if measured[name] is not None:
                values.append(measured[name])
        failures += [f"{label}: {f}" for f in report.failures]
    return {
        **{name: max(values) for name, values in figures.items() if values},
        "status": FAILED if failures else PASSED,
        "error": "; ".join(failures) or None,
    }


def _plot(conversion: Any, path: Path, name: str) -> None:
    """The hull's layout picture: its regions coloured and outlined."""
    from hullcad.plot import plot_layout

    layout = conversion.partition
    plot_layout(
        conversion.faces,
        [sorted(r.faces) for r in layout.regions],
        path,
        title=f"{name}: {layout.method}, {len(layout.regions)} regions, {layout.patches} patches",
        outlines=[r.loop for r in layout.regions],
    )
