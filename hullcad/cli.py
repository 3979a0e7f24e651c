"""The ``hullcad`` command line: a thin layer over the pipeline's functions.

Every :class:`~hullcad.errors.HullcadError` becomes one line on stderr and exit code 2.
"""

from __future__ import annotations

import json
import sys
from importlib import resources
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.table import Table

from hullcad.errors import HullcadError
from hullcad.network import Faces, Network, faces_of, read_network
from hullcad.network.summary import faces_summary

app = typer.Typer(
    add_completion=False,
    pretty_exceptions_enable=False,
    no_args_is_help=True,
    help="Hull curve networks to four-sided B-spline patches, IGES and STEP.",
)
console = Console()

NetworkArg = Annotated[Path, typer.Argument(help="network file (.hcn or .json)")]
FindOpt = Annotated[
    bool, typer.Option("--find-intersections", help="find untagged crossings geometrically")
]


def load(path: Path, find_intersections: bool = False) -> Network:
    """Read a network, completing untagged crossings when asked."""
    network = read_network(path)
    if find_intersections:
        from hullcad.network.intersect import find_intersections as complete

        network = complete(network)
    return network


def default_hull() -> Path:
    """The hull shipped inside the package (the Type A fixture)."""
    return Path(str(resources.files("hullcad") / "data" / "type_a.hcn"))


def _print_json(data: dict[str, Any]) -> None:
    sys.stdout.write(json.dumps(data, indent=2) + "\n")


def _table(title: str, rows: dict[str, Any]) -> None:
    table = Table(title=title, show_header=False)
    for key, value in rows.items():
        table.add_row(key, str(value))
    console.print(table)


@app.command()
def faces(
    network: NetworkArg,
    json_out: Annotated[bool, typer.Option("--json")] = False,
    find_intersections: FindOpt = False,
) -> None:
    """Polycurves, nodes, edges, faces, removable edges and faces by side count."""
    summary = faces_summary(faces_of(load(network, find_intersections)))
    if json_out:
        _print_json(summary)
    else:
        _table(f"{network}", summary)


@app.command()
def plot(
    network: NetworkArg,
    output: Annotated[Path, typer.Option("-o", "--output", help="PNG to write")],
    find_intersections: FindOpt = False,
) -> None:
    """Draw the network: faces coloured, chines bold, a 3D view and a body plan."""
    from hullcad.plot import plot_layout

    found = faces_of(load(network, find_intersections))
    plot_layout(found, None, output, title=f"{network.name}: {len(found)} faces")


@app.command("partition")
def partition_cmd(
    network: NetworkArg,
    method: Annotated[str, typer.Option(help="split, recursive, ga, joint or exact")] = "exact",
    max_combs: Annotated[int, typer.Option(help="recursive: depth of combinations")] = 3,
    seed: Annotated[int | None, typer.Option(help="face order / GA seed")] = None,
    time_limit: Annotated[float, typer.Option(help="exact: seconds")] = 30.0,
    triangles: Annotated[str, typer.Option(help="split or degenerate")] = "split",
    json_out: Annotated[bool, typer.Option("--json")] = False,
    plot_path: Annotated[Path | None, typer.Option("--plot", help="PNG of the regions")] = None,
    find_intersections: FindOpt = False,
) -> None:
    """Partition the faces into four-sided regions and count the patches."""
    from hullcad.partition import METHODS, partition

    if method not in METHODS:
        raise typer.BadParameter(
            f"{method!r} is not one of {', '.join(METHODS)}", param_hint="--method"
        )
    if triangles not in ("split", "degenerate"):
        raise typer.BadParameter(f"{triangles!r}: split or degenerate", param_hint="--triangles")
    found = faces_of(load(network, find_intersections))
    result = partition(
        found,
        method,
        max_combs=max_combs,
        seed=seed,  # type: ignore[arg-type]
        time_limit=time_limit,
        triangles=triangles,
    )  # type: ignore[arg-type]
    if plot_path is not None:
        from hullcad.plot import plot_layout

        plot_layout(
            found,
            [sorted(r.faces) for r in result.regions],
            plot_path,
            title=f"{network.name}: {method}, {len(result.regions)} regions, "
            f"{result.patches} patches",
            outlines=[r.loop for r in result.regions],
        )
    if json_out:
        _print_json(result.summary())
    else:
        _table(f"{network} ({method})", result.summary())


def _with_progress(network: Network, **options: Any) -> Any:
    """Run the conversion with a rich progress bar over its stages."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from hullcad.convert import STAGES, convert

    err = Console(stderr=True)
    with Progress(
        TextColumn("{task.description:<10}"),
        BarColumn(),
        TimeElapsedColumn(),
        console=err,
        transient=True,
        disable=not err.is_terminal,  # in a pipe it would leave a blank line behind
    ) as bar:
        task = bar.add_task("faces", total=len(STAGES))

        def stage(name: str) -> None:
            bar.update(task, description=name, completed=STAGES.index(name))

        result = convert(network, stage=stage, **options)
        bar.update(task, completed=len(STAGES))
    return result


@app.command("convert")
def convert_cmd(
    network: NetworkArg,
    output: Annotated[Path, typer.Option("-o", "--output", help="IGES file to write")],
    step: Annotated[Path | None, typer.Option(help="STEP file to write as well")] = None,
    brep: Annotated[Path | None, typer.Option(help="BREP file (for debugging)")] = None,
    method: Annotated[str, typer.Option(help="partition method")] = "exact",
    time_limit: Annotated[float, typer.Option(help="exact: seconds")] = 30.0,
    triangles: Annotated[str, typer.Option(help="split or degenerate")] = "split",
    report: Annotated[Path | None, typer.Option(help="JSON report to write")] = None,
    mirror: Annotated[bool, typer.Option(help="add the starboard half")] = False,
    close: Annotated[
        bool, typer.Option(help="cap deck, transom and centre plane: a solid, volume reported")
    ] = False,
    ap242: Annotated[bool, typer.Option("--ap242", help="STEP AP242 instead of AP214")] = False,
    find_intersections: FindOpt = False,
    fit_tol_mm: Annotated[
        float, typer.Option(help="every network point and curve sample within this (mm)")
    ] = 0.5,
    max_poles: Annotated[int, typer.Option(help="poles one patch may have at most")] = 4000,
    fit_limits: Annotated[
        bool,
        typer.Option(
            help="exact: a region whose patch misses --fit-tol-mm within --max-poles (or "
            "folds) is not one patch; the layout is solved again without it"
        ),
    ] = True,
) -> None:
    """Network to four-sided B-spline patches, sewn into a shell, written as IGES/STEP."""
    from hullcad.convert import write
    from hullcad.partition import METHODS

    if method not in METHODS:
        raise typer.BadParameter(
            f"{method!r} is not one of {', '.join(METHODS)}", param_hint="--method"
        )
    result = _with_progress(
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
    write(result, iges=output, step=step, brep=brep, report=report, ap242=ap242)
    summary = {k: v for k, v in result.report.items() if k != "per_patch"}
    _table(f"{network} -> {output}", summary)


def run_demo(out: Path) -> dict[str, Any]:
    """The main job on the embedded default hull: faces, layout, IGES, STEP, report and
    pictures in ``out``."""
    from hullcad.atomic import write_text
    from hullcad.convert import write
    from hullcad.plot import plot_layout

    network = read_network(default_hull())
    found: Faces = faces_of(network)
    out.mkdir(parents=True, exist_ok=True)
    write_text(out / "faces.json", json.dumps(faces_summary(found), indent=2) + "\n")
    plot_layout(found, None, out / "network.png", title=f"default hull: {len(found)} faces")
    result = _with_progress(network)
    layout = result.partition
    plot_layout(
        found,
        [sorted(r.faces) for r in layout.regions],
        out / "layout.png",
        title=f"exact: {len(layout.regions)} regions, {layout.patches} patches",
        outlines=[r.loop for r in layout.regions],
    )
    write(result, iges=out / "hull.igs", step=out / "hull.stp", report=out / "report.json")
    return {k: v for k, v in result.report.items() if k != "per_patch"}


@app.command()
def demo(
    out: Annotated[Path, typer.Option("-o", "--out", help="folder to write")] = Path(
        "hullcad-demo"
    ),
) -> None:
    """Run the pipeline on the embedded default hull into ./hullcad-demo/."""
    summary = run_demo(out)
    _table(f"default hull -> {out}/", summary)


@app.command("check")
def check_cmd(
    file: Annotated[Path, typer.Argument(help="IGES, STEP or BREP file to check")],
    network: Annotated[
        Path | None, typer.Option(help="the network it was made from (.hcn or .json)")
    ] = None,
    gate: Annotated[str, typer.Option(help="strict or pdq")] = "strict",
    json_out: Annotated[bool, typer.Option("--json")] = False,
    plot_path: Annotated[Path | None, typer.Option("--plot", help="PNG of the shell")] = None,
    lines_path: Annotated[
        Path | None,
        typer.Option("--lines", help="PNG: body plan, profile, half-breadth plan of the shell"),
    ] = None,
    curvature_path: Annotated[
        Path | None,
        typer.Option("--curvature", help="PNG: curvature combs on stations and waterlines"),
    ] = None,
) -> None:
    """Read a hull file back, sew it without healing and check gaps, G1 and topology.

    Exit code 0 when the gate passes, 4 when it fails, 2 for unreadable input.
    """
    from hullcad.check.report import plot_inspection, print_report
    from hullcad.check.shell import GATES, inspect_file

    if gate not in GATES:
        raise typer.BadParameter(f"{gate!r} is not one of {', '.join(GATES)}", param_hint="--gate")
    inspection = inspect_file(file, load(network) if network is not None else None)
    report = inspection.report(gate)  # type: ignore[arg-type]
    if plot_path is not None:
        plot_inspection(inspection, report, plot_path)
    if lines_path is not None or curvature_path is not None:
        _plot_lines(
            inspection,
            load(network) if network is not None else None,
            lines_path,
            curvature_path,
            file.name,
        )
    if json_out:
        _print_json(report.as_dict())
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
    from hullcad.exchange import faces_of as shape_faces

    nets = bspline_nets(shape_faces(inspection.shell))
    mm = network.tolerances.mm_per_unit if network is not None else 1.0
    if lines is not None:
        plot_lines(nets, lines, network, mm, title=f"{name}: lines plan (mm)")
    if curvature is not None:
        plot_curvature(nets, curvature, network, mm)


@app.command("hexmesh")
def hexmesh_cmd(
    source: Annotated[
        Path, typer.Argument(help="network (.hcn/.json, converted first) or STEP/IGES/BREP file")
    ],
    size: Annotated[
        float,
        typer.Option(
            help="lattice spacing s in the input's model units (a network's UNITS, the length "
            "unit a STEP/IGES file declares): hexagons s across, sides s/sqrt(3)"
        ),
    ],
    output: Annotated[Path, typer.Option("-o", "--output", help="VTU file (OBJ written beside)")],
    relax: Annotated[bool, typer.Option("--som", help="self-organise (Kohonen SOM)")] = False,
    json_out: Annotated[bool, typer.Option("--json")] = False,
    plot_path: Annotated[Path | None, typer.Option("--plot", help="PNG of the mesh")] = None,
) -> None:
    """Hexagonal (graphene-like) mesh of the hull's faces, conforming across shared edges.

    ``seconds`` is the meshing (and SOM) time; ``before`` holds the figures before the SOM
    (null without --som).
    """
    import time

    from hullcad.mesh import MeshError, hexagonal, quality, som, write_obj, write_vtu
    from hullcad.mesh.source import NETWORK_SUFFIXES, load_shape
    from hullcad.mesh.write import obj_path

    if output.suffix.lower() != ".vtu":
        raise MeshError(f"{output}: the output must be a .vtu file")
    if source.suffix.lower() in NETWORK_SUFFIXES:
        shape = load_shape(source, lambda network: _with_progress(network))
    else:
        shape = load_shape(source)
    t0 = time.perf_counter()
    mesh = hexagonal(shape, size)
    meshed = time.perf_counter() - t0
    before = quality(mesh)
    if relax:
        mesh = som(mesh)
    seconds = time.perf_counter() - t0
    after = quality(mesh) if relax else before
    write_vtu(mesh, output)
    write_obj(mesh, obj_path(output))
    if plot_path is not None:
        from hullcad.mesh.plot import plot_mesh

        plot_mesh(
            mesh,
            plot_path,
            title=f"{source.name}: {after.cells} cells, {after.hexagon_share:.1%} of interior "
            f"hexagonal, edge CV {after.edge_cv:.1%}",
        )
    summary: dict[str, Any] = {**after.summary(), "seconds": round(seconds, 3)}
    summary["before"] = {**before.summary(), "seconds": round(meshed, 3)} if relax else None
    if json_out:
        _print_json(summary)
    else:
        _table(f"{source} -> {output}", {**after.as_dict(), "seconds": summary["seconds"]})


def main() -> None:
    """Entry point: run the app, turning hullcad errors into one line and exit code 2."""
    try:
        app()
    except HullcadError as exc:
        sys.stderr.write(f"hullcad: {exc}\n")
        sys.exit(2)
