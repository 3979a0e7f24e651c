"""Commands on a shell file: check (with its pictures) and hexmesh."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from hullcad.cli_support import (
    progress_bar,
    rule,
    with_progress,
)
from hullcad.commands.common import (
    JsonOpt,
    PlotOpt,
    app,
    console,
    figure,
    load,
    print_json,
    table,
)
from hullcad.formats import require_shape
from hullcad.network import Network
from hullcad.outputs import Output, output, plan


@app.command("check")
def check_cmd(
    file: Annotated[
        Path,
        typer.Argument(help="IGES, STEP or BREP file to check", readable=False, metavar="FILE"),
    ],
    network: Annotated[
        Path | None,
        typer.Option(help="the network it was made from (.hcn or .json)", readable=False),
    ] = None,
    gate: Annotated[str, typer.Option(help="strict or pdq", callback=rule("gate"))] = "strict",
    json_out: JsonOpt = False,
    plot_path: PlotOpt = None,
    lines_path: Annotated[
        Path | None,
        typer.Option(
            "--lines",
            help="picture (PNG, PDF, SVG): body plan, profile, half-breadth plan of the shell",
            readable=False,
        ),
    ] = None,
    curvature_path: Annotated[
        Path | None,
        typer.Option(
            "--curvature",
            help="picture (PNG, PDF, SVG): curvature combs on stations and waterlines",
            readable=False,
        ),
    ] = None,
) -> None:
    """Read a hull file back, sew it without healing and check gaps, G1 and topology.

    The design intent our IGES and STEP files carry says which faces they hold and which
    edges are chines, knuckles or corners; --network says it instead when given. Exit code
    0 when the gate passes, 4 when it fails, 2 for unreadable or damaged input.
    """
    from hullcad.check.file_check import inspect_file
    from hullcad.check.report import plot_inspection, print_report

    require_shape(file)
    outputs = plan(
        [
            figure("--plot", plot_path),
            figure("--lines", lines_path),
            figure("--curvature", curvature_path),
        ],
        [file, network],
    )
    inspection = inspect_file(file, load(network) if network is not None else None)
    report = inspection.report(gate)  # type: ignore[arg-type]
    with outputs.staged() as tmp:
        if plot_path is not None:
            plot_inspection(inspection, report, tmp[plot_path])
        if lines_path is not None or curvature_path is not None:
            _plot_lines(
                inspection,
                load(network) if network is not None else None,
                tmp[lines_path] if lines_path is not None else None,
                tmp[curvature_path] if curvature_path is not None else None,
                file.name,
            )
    if json_out:
        print_json(report.as_dict())
    else:
        print_report(report, console, title=f"{file}")
    if not report.passed:
        raise typer.Exit(4)


def _plot_lines(
    inspection: Any,
    network: Network | None,
    lines: Path | None,
    curvature: Path | None,
    name: str,
) -> None:
    """The lines plan and curvature combs of a checked shell (in mm)."""
    from hullcad.check.lines import plot_curvature, plot_lines
    from hullcad.check.shape import bspline_nets
    from hullcad.exchange.topology import shape_faces

    nets = bspline_nets(shape_faces(inspection.shell))
    mm = network.tolerances.mm_per_unit if network is not None else 1.0
    if lines is not None:
        plot_lines(nets, lines, network, mm, title=f"{name}: lines plan (mm)")
    if curvature is not None:
        plot_curvature(nets, curvature, network, mm)


@app.command("hexmesh")
def hexmesh_cmd(
    source: Annotated[
        Path,
        typer.Argument(
            help="network (.hcn/.json, converted first) or STEP/IGES/BREP file",
            readable=False,
            metavar="INPUT",
        ),
    ],
    size: Annotated[
        float,
        typer.Option(
            help="lattice spacing s in the input's model units (a network's UNITS, the length "
            "unit a STEP/IGES file declares): hexagons s across, sides s/sqrt(3)",
            callback=rule("size"),
        ),
    ],
    out: Annotated[
        Path,
        typer.Option("-o", "--output", help="VTU file (OBJ written beside)", readable=False),
    ],
    relax: Annotated[bool, typer.Option("--som", help="self-organise (Kohonen SOM)")] = False,
    json_out: JsonOpt = False,
    plot_path: PlotOpt = None,
) -> None:
    """Hexagonal (graphene-like) mesh of the hull's faces, conforming across shared edges.

    `seconds` is the meshing (and SOM) time; `before` holds the figures before the SOM (null
    without `--som`).
    """
    import time

    from hullcad.formats import NETWORK_SUFFIXES
    from hullcad.mesh import hexagonal, quality, som, write_obj, write_vtu
    from hullcad.mesh.source import load_shape
    from hullcad.mesh.write import obj_path

    require_shape(source, networks=True)
    vtu = output("-o", out, ("VTU",))
    obj = Output("-o (the OBJ beside it)", obj_path(out), "OBJ")
    outputs = plan([vtu, obj, figure("--plot", plot_path)], [source])
    if source.suffix.lower() in NETWORK_SUFFIXES:
        shape = load_shape(source, lambda network: with_progress(network))
    else:
        shape = load_shape(source)
    t0 = time.perf_counter()
    mesh = hexagonal(shape, size)
    meshed = time.perf_counter() - t0
    before = quality(mesh)
    if relax:
        with progress_bar("SOM", 1) as update:
            mesh = som(mesh, progress=lambda done, total: update(done / total))
    seconds = time.perf_counter() - t0
    after = quality(mesh) if relax else before
    with outputs.staged() as tmp:
        write_vtu(mesh, tmp[out])
        write_obj(mesh, tmp[obj.path])
        if plot_path is not None:
            from hullcad.mesh.plot import plot_mesh

            plot_mesh(
                mesh,
                tmp[plot_path],
                title=f"{source.name}: {after.cells} cells, {after.hexagon_share:.1%} of "
                f"interior hexagonal, edge CV {after.edge_cv:.1%}",
            )
    summary: dict[str, Any] = {**after.summary(), "seconds": round(seconds, 3)}
    summary["before"] = {**before.summary(), "seconds": round(meshed, 3)} if relax else None
    if json_out:
        print_json(summary)
    else:
        table(f"{source} -> {out}", {**after.as_dict(), "seconds": summary["seconds"]})
