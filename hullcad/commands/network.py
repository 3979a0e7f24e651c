"""Commands on a network itself: faces, plot, partition, and import from CAD curves."""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Annotated

import typer

from hullcad.cli_support import (
    rule,
)
from hullcad.commands.common import (
    FindOpt,
    JsonOpt,
    MethodOpt,
    NetworkArg,
    PlotOpt,
    TimeLimitOpt,
    TrianglesOpt,
    app,
    figure,
    load,
    print_json,
    table,
)
from hullcad.errors import NetworkWarning
from hullcad.network import faces_of
from hullcad.network.summary import faces_summary
from hullcad.outputs import FIGURES, output, plan
from hullcad.tolerance import TIME_LIMIT_S


@app.command()
def faces(
    network: NetworkArg, json_out: JsonOpt = False, find_intersections: FindOpt = False
) -> None:
    """Polycurves, nodes, edges, faces, removable edges and faces by side count."""
    summary = faces_summary(faces_of(load(network, find_intersections)))
    if json_out:
        print_json(summary)
    else:
        table(f"{network}", summary)


@app.command()
def plot(
    network: NetworkArg,
    out: Annotated[
        Path,
        typer.Option(
            "-o", "--output", help="picture to write (.png, .pdf or .svg)", readable=False
        ),
    ],
    find_intersections: FindOpt = False,
) -> None:
    """Draw the network: faces coloured, chines bold, a 3D view and a body plan."""
    from hullcad.plot import plot_layout

    outputs = plan([output("-o", out, FIGURES)], [network])
    found = faces_of(load(network, find_intersections))
    with outputs.staged() as tmp:
        plot_layout(found, None, tmp[out], title=f"{network.name}: {len(found)} faces")


@app.command("partition")
def partition_cmd(
    network: NetworkArg,
    method: MethodOpt = "exact",
    max_combs: Annotated[
        int, typer.Option(help="recursive: depth of combinations, 1 to 8", min=1, max=8)
    ] = 3,
    seed: Annotated[
        int | None, typer.Option(help="face order / GA seed", callback=rule("seed"))
    ] = None,
    time_limit: TimeLimitOpt = TIME_LIMIT_S,
    triangles: TrianglesOpt = "split",
    json_out: JsonOpt = False,
    plot_path: PlotOpt = None,
    find_intersections: FindOpt = False,
) -> None:
    """Partition the faces into four-sided regions and count the patches."""
    from hullcad.partition import partition

    outputs = plan([figure("--plot", plot_path)], [network])
    found = faces_of(load(network, find_intersections))
    result = partition(
        found,
        method,  # type: ignore[arg-type]
        max_combs=max_combs,
        seed=seed,  # type: ignore[arg-type]
        time_limit=time_limit,
        triangles=triangles,  # type: ignore[arg-type]
    )
    with outputs.staged() as tmp:
        if plot_path is not None:
            from hullcad.plot import plot_layout

            plot_layout(
                found,
                [sorted(r.faces) for r in result.regions],
                tmp[plot_path],
                title=f"{network.name}: {method}, {len(result.regions)} regions, "
                f"{result.patches} patches",
                outlines=[r.loop for r in result.regions],
            )
    if json_out:
        print_json(result.summary())
    else:
        table(f"{network} ({method})", result.summary())


@app.command("import")
def import_cmd(
    files: Annotated[
        list[Path],
        typer.Argument(
            help="IGES, STEP, 3DM or DXF files of curves (one network), or one offsets .csv"
        ),
    ],
    out: Annotated[
        Path,
        typer.Option("-o", "--output", help="network to write (.hcn or .json)", readable=False),
    ],
    units: Annotated[
        str | None, typer.Option(help="the network's unit, M, MM, FT or IN (default: the file's)")
    ] = None,
    source_units: Annotated[
        str | None, typer.Option(help="the unit of files that declare none (DXF, 3DM)")
    ] = None,
    tolerance: Annotated[
        float | None,
        typer.Option(help="crossing distance in the network's unit (default: 1e-5 of its size)"),
    ] = None,
    chine: Annotated[
        list[str] | None,
        typer.Option("--chine", help="curve or layer names that are chines, a glob (repeat)"),
    ] = None,
    json_out: JsonOpt = False,
) -> None:
    """Curves from IGES/STEP/3DM/DXF files, or an offsets table, to a network: crossings found
    and tagged, chines by name or layer."""
    from hullcad.importer import import_files
    from hullcad.network import write_network

    outputs = plan([output("-o", out, ("HCN", "JSON"))], files)
    imported = import_files(
        files,
        units=units.upper() if units else None,  # type: ignore[arg-type]
        source_units=source_units.upper() if source_units else None,  # type: ignore[arg-type]
        tolerance=tolerance,
        chines=tuple(chine or ()),
    )
    for warning in imported.warnings:
        warnings.warn(warning, NetworkWarning, stacklevel=1)
    names = ", ".join(str(f) for f in files)
    with outputs.staged() as tmp:
        write_network(imported.network, tmp[out], header=f"imported by hullcad import from {names}")
    summary = imported.summary()
    if json_out:
        print_json(summary)
    else:
        table(f"-> {out}", {k: v for k, v in summary.items() if k != "files"})
