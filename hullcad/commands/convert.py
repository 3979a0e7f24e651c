"""Commands that convert: convert (and its outputs), demo."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from hullcad.cli_support import (
    with_progress,
)
from hullcad.commands.common import (
    FindOpt,
    FitLimitsOpt,
    FitTolOpt,
    MaxPolesOpt,
    MethodOpt,
    NetworkArg,
    TimeLimitOpt,
    TrianglesOpt,
    app,
    default_hull,
    exit_on_gate,
    load,
    staged,
    table,
)
from hullcad.outputs import OutputError, output, plan
from hullcad.tolerance import FIT_MM, REGION_POLES, TIME_LIMIT_S


def _convert_outputs(
    network: Path, out: Path, step: Path | None, brep: Path | None, report: Path | None
) -> tuple[dict[str, Path | None], Any]:
    """Which file gets which format: ``-o`` by its extension, the others by their option."""
    main = output("-o", out, ("IGES", "STEP", "BREP"))
    extra = {
        "STEP": None if step is None else output("--step", step, ("STEP",)),
        "BREP": None if brep is None else output("--brep", brep, ("BREP",)),
    }
    if extra.get(main.format) is not None:
        clash = extra[main.format]
        raise OutputError(out, f"-o and {clash.option} both write {main.format}: give one")  # type: ignore[union-attr]
    reported = None if report is None else output("--report", report, ("JSON",))
    files = {"IGES": None, "STEP": step, "BREP": brep, main.format: out}
    return files, plan([main, extra["STEP"], extra["BREP"], reported], [network])


@app.command("convert")
def convert_cmd(
    network: NetworkArg,
    out: Annotated[
        Path,
        typer.Option(
            "-o",
            "--output",
            help="file to write: IGES (.igs, .iges), or STEP (.stp, .step) or BREP (.brep) "
            "by its extension",
            readable=False,
        ),
    ],
    step: Annotated[
        Path | None, typer.Option(help="STEP file to write as well", readable=False)
    ] = None,
    brep: Annotated[
        Path | None, typer.Option(help="BREP file (for debugging)", readable=False)
    ] = None,
    method: MethodOpt = "exact",
    time_limit: TimeLimitOpt = TIME_LIMIT_S,
    triangles: TrianglesOpt = "split",
    report: Annotated[
        Path | None, typer.Option(help="JSON report to write", readable=False)
    ] = None,
    mirror: Annotated[bool, typer.Option(help="add the starboard half")] = False,
    close: Annotated[
        bool, typer.Option(help="cap deck, transom and centre plane: a solid, volume reported")
    ] = False,
    ap242: Annotated[bool, typer.Option("--ap242", help="STEP AP242 instead of AP214")] = False,
    parts: Annotated[
        bool,
        typer.Option(
            "--parts",
            help="STEP: one named part per patch (shown by build123d, gmsh, CAD trees); "
            "the patches then share no edges in the file",
        ),
    ] = False,
    find_intersections: FindOpt = False,
    fit_tol_mm: FitTolOpt = FIT_MM,
    max_poles: MaxPolesOpt = REGION_POLES,
    fit_limits: FitLimitsOpt = True,
) -> None:
    """Network to four-sided B-spline patches, sewn into a shell, written as IGES/STEP."""
    from hullcad.convert import write

    files, outputs = _convert_outputs(network, out, step, brep, report)
    result = with_progress(
        load(network, find_intersections),
        method=method,
        time_limit=time_limit,
        triangles=triangles,
        mirror=mirror,
        close=close,
        fit_tol_mm=fit_tol_mm,
        max_poles=max_poles,
        fit_limits=fit_limits,
    )
    with outputs.staged() as tmp:
        write(
            result,
            iges=staged(tmp, files["IGES"]),
            step=staged(tmp, files["STEP"]),
            brep=staged(tmp, files["BREP"]),
            report=staged(tmp, report),
            ap242=ap242,
            parts=parts,
        )
    summary = {k: v for k, v in result.report.items() if k != "per_patch"}
    table(f"{network} -> {out}", summary)
    exit_on_gate(network, result.report)


@app.command()
def demo(
    out: Annotated[
        Path, typer.Option("-o", "--out", help="folder to write", readable=False)
    ] = Path("hullcad-demo"),
) -> None:
    """Run the pipeline on the embedded default hull into ./hullcad-demo/."""
    from hullcad.demo import run_demo

    summary = run_demo(out, default_hull())
    table(f"default hull -> {out}/", summary)
    exit_on_gate(default_hull(), summary)
