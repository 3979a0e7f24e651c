"""The batch command: many hulls on Dask."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer

from hullcad.batch.jobs import DEFAULT_MEMORY_MB, DEFAULT_TIMEOUT_S
from hullcad.cli_support import (
    one_line,
    rule,
)
from hullcad.commands.common import (
    FindOpt,
    FitLimitsOpt,
    FitTolOpt,
    MaxPolesOpt,
    MethodOpt,
    TimeLimitOpt,
    app,
    console,
)
from hullcad.outputs import Output, plan
from hullcad.tolerance import FIT_MM, REGION_POLES, TIME_LIMIT_S


@app.command("batch")
def batch_cmd(
    inputs: Annotated[
        list[Path], typer.Argument(help="network files, folders of them, or manifests (CSV/JSON)")
    ],
    outdir: Annotated[Path, typer.Option("-o", "--outdir", help="folder for the hulls' files")],
    check: Annotated[bool, typer.Option(help="read IGES and STEP back and grade them")] = True,
    gate: Annotated[str, typer.Option(help="strict or pdq", callback=rule("gate"))] = "strict",
    close: Annotated[bool, typer.Option(help="cap each hull into a solid")] = False,
    mirror: Annotated[bool, typer.Option(help="add the starboard half")] = False,
    method: MethodOpt = "exact",
    time_limit: TimeLimitOpt = TIME_LIMIT_S,
    plots: Annotated[bool, typer.Option(help="each hull's layout picture")] = True,
    workers: Annotated[
        int | None,
        typer.Option(help="local cluster: worker processes (default: one per core)", min=1),
    ] = None,
    scheduler: Annotated[
        str | None, typer.Option(help="an existing Dask scheduler, e.g. tcp://host:8786")
    ] = None,
    timeout: Annotated[
        float, typer.Option(help="seconds a hull may take", callback=rule("timeout"))
    ] = DEFAULT_TIMEOUT_S,
    memory_limit: Annotated[
        float,
        typer.Option(
            help="peak resident MB a hull's process may reach", callback=rule("memory_mb")
        ),
    ] = DEFAULT_MEMORY_MB,
    find_intersections: FindOpt = False,
    fit_tol_mm: FitTolOpt = FIT_MM,
    max_poles: MaxPolesOpt = REGION_POLES,
    fit_limits: FitLimitsOpt = True,
) -> None:
    """Convert and check many hulls on Dask; summary.csv, summary.json and summary.html in
    OUTDIR. Hulls done before with the same input and options are skipped.

    Exit code 0 when all passed, 4 when any failed the gate or a limit, 2 when any could not
    be read or converted.
    """
    from hullcad.batch import HullOptions, Limits, make_jobs, run_batch
    from hullcad.batch.rows import ERROR, UNREADABLE, tally

    options = HullOptions(
        method=method,
        time_limit=time_limit,
        mirror=mirror,
        close=close,
        check=check,
        gate=gate,
        find_intersections=find_intersections,
        plots=plots,
        fit_tol_mm=fit_tol_mm,
        max_poles=max_poles,
        fit_limits=fit_limits,
    )
    # the folder is made when missing; checked first like any output (not a file, writable)
    plan([Output("-o", outdir / "summary.json", "JSON", make_folder=True)])
    jobs = make_jobs(inputs, outdir, options, Limits(timeout_s=timeout, memory_mb=memory_limit))
    result = run_batch(jobs, outdir, workers=workers, scheduler=scheduler)
    for row in result.rows:
        if row["status"] in (UNREADABLE, ERROR):
            sys.stderr.write(f"hullcad: {one_line(row['error'])}\n")
    console.print(
        f"{len(result.rows)} hulls ({result.converted} converted, {result.skipped} done before): "
        f"{tally(result.rows)}; summary in {outdir / 'summary.csv'}"
    )
    if result.exit_code:
        raise typer.Exit(result.exit_code)
