"""The ``hullcad`` command line: a thin layer over the pipeline's functions.

Every command checks its outputs before computing (:mod:`hullcad.outputs`: formats by
extension, folders, aliases of the inputs) and writes them all or none. Errors are one line on
stderr: exit 2 for bad input, options or outputs (see :func:`hullcad.cli_support.run_app`).
"""

from __future__ import annotations

import json
import signal
import sys
import warnings
from collections.abc import Sequence
from importlib import resources
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.table import Table

from hullcad import __version__
from hullcad.batch.jobs import DEFAULT_MEMORY_MB, DEFAULT_TIMEOUT_S
from hullcad.cli_support import (
    non_negative,
    one_line,
    one_of,
    positive,
    progress_bar,
    run_app,
    with_progress,
)
from hullcad.errors import NetworkWarning
from hullcad.formats import require_shape
from hullcad.network import Network, faces_of, read_network
from hullcad.network.summary import faces_summary
from hullcad.outputs import FIGURES, Output, OutputError, output, plan

app = typer.Typer(
    add_completion=False,
    pretty_exceptions_enable=False,
    no_args_is_help=True,
    rich_markup_mode="markdown",
    help="Hull curve networks to four-sided B-spline patches, IGES and STEP.",
)
console = Console()

#: path options are checked by hullcad itself (one line, naming the file), not by click
NetworkArg = Annotated[
    Path, typer.Argument(help="network file (.hcn or .json)", readable=False, metavar="NETWORK")
]
FindOpt = Annotated[
    bool, typer.Option("--find-intersections", help="find untagged crossings geometrically")
]
JsonOpt = Annotated[bool, typer.Option("--json", help="print the figures as JSON on stdout")]
PlotOpt = Annotated[
    Path | None,
    typer.Option("--plot", help="picture to write (.png, .pdf or .svg)", readable=False),
]
MethodOpt = Annotated[
    str,
    typer.Option(
        help="split, recursive, ga, joint or exact",
        callback=one_of("split", "recursive", "ga", "joint", "exact"),
    ),
]
TimeLimitOpt = Annotated[float, typer.Option(help="exact: seconds", callback=positive)]
TrianglesOpt = Annotated[
    str, typer.Option(help="split or degenerate", callback=one_of("split", "degenerate"))
]


def _version(value: bool) -> None:
    if value:
        sys.stdout.write(f"hullcad {__version__}\n")
        raise typer.Exit()


@app.callback()
def _main(
    version: Annotated[
        bool,
        typer.Option(
            "--version", callback=_version, is_eager=True, help="print the version and exit"
        ),
    ] = False,
) -> None:
    """Hull curve networks to four-sided B-spline patches, IGES and STEP."""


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


def _figure(option: str, path: Path | None) -> Output | None:
    return None if path is None else output(option, path, FIGURES)


def _print_json(data: dict[str, Any]) -> None:
    from hullcad.finite import dumps

    sys.stdout.write(dumps(data) + "\n")


def _table(title: str, rows: dict[str, Any]) -> None:
    table = Table(title=title, show_header=False)
    for key, value in rows.items():
        table.add_row(key, str(value))
    console.print(table)


@app.command()
def faces(
    network: NetworkArg, json_out: JsonOpt = False, find_intersections: FindOpt = False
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
        int | None, typer.Option(help="face order / GA seed", callback=non_negative)
    ] = None,
    time_limit: TimeLimitOpt = 30.0,
    triangles: TrianglesOpt = "split",
    json_out: JsonOpt = False,
    plot_path: PlotOpt = None,
    find_intersections: FindOpt = False,
) -> None:
    """Partition the faces into four-sided regions and count the patches."""
    from hullcad.partition import partition

    outputs = plan([_figure("--plot", plot_path)], [network])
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
        _print_json(result.summary())
    else:
        _table(f"{network} ({method})", result.summary())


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
    time_limit: TimeLimitOpt = 30.0,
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
            iges=_staged(tmp, files["IGES"]),
            step=_staged(tmp, files["STEP"]),
            brep=_staged(tmp, files["BREP"]),
            report=_staged(tmp, report),
            ap242=ap242,
            parts=parts,
        )
    summary = {k: v for k, v in result.report.items() if k != "per_patch"}
    _table(f"{network} -> {out}", summary)
    _exit_on_gate(network, result.report)


def _exit_on_gate(source: Path, report: dict[str, Any]) -> None:
    """Exit 4, each failing figure on a line of stderr, when the result fails its gate."""
    failures = report["gate_failures"]
    if failures:
        for line in failures:
            sys.stderr.write(f"hullcad: {source}: fails the {report['gate']} gate: {line}\n")
        raise typer.Exit(4)


def _staged(tmp: dict[Path, Path], path: Path | None) -> Path | None:
    return None if path is None else tmp[path]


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
        _print_json(summary)
    else:
        _table(f"-> {out}", {k: v for k, v in summary.items() if k != "files"})


@app.command()
def demo(
    out: Annotated[
        Path, typer.Option("-o", "--out", help="folder to write", readable=False)
    ] = Path("hullcad-demo"),
) -> None:
    """Run the pipeline on the embedded default hull into ./hullcad-demo/."""
    from hullcad.demo import run_demo

    summary = run_demo(out, default_hull())
    _table(f"default hull -> {out}/", summary)
    _exit_on_gate(default_hull(), summary)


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
    gate: Annotated[
        str, typer.Option(help="strict or pdq", callback=one_of("strict", "pdq"))
    ] = "strict",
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
    from hullcad.check.report import plot_inspection, print_report
    from hullcad.check.shell import inspect_file

    require_shape(file)
    outputs = plan(
        [
            _figure("--plot", plot_path),
            _figure("--lines", lines_path),
            _figure("--curvature", curvature_path),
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
            callback=positive,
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

    from hullcad.mesh import hexagonal, quality, som, write_obj, write_vtu
    from hullcad.mesh.source import NETWORK_SUFFIXES, load_shape
    from hullcad.mesh.write import obj_path

    require_shape(source, networks=True)
    vtu = output("-o", out, ("VTU",))
    obj = Output("-o (the OBJ beside it)", obj_path(out), "OBJ")
    outputs = plan([vtu, obj, _figure("--plot", plot_path)], [source])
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
        _print_json(summary)
    else:
        _table(f"{source} -> {out}", {**after.as_dict(), "seconds": summary["seconds"]})


def run(args: Sequence[str] | None = None) -> int:
    """The command line on ``args``; its exit code (errors printed as one line)."""
    return run_app(app, args)


def _terminated(signum: int, frame: object) -> None:
    raise SystemExit(128 + signum)  # unwinds, so that no temporary output is left behind


@app.command("batch")
def batch_cmd(
    inputs: Annotated[
        list[Path], typer.Argument(help="network files, folders of them, or manifests (CSV/JSON)")
    ],
    outdir: Annotated[Path, typer.Option("-o", "--outdir", help="folder for the hulls' files")],
    check: Annotated[bool, typer.Option(help="read IGES and STEP back and grade them")] = True,
    gate: Annotated[
        str, typer.Option(help="strict or pdq", callback=one_of("strict", "pdq"))
    ] = "strict",
    close: Annotated[bool, typer.Option(help="cap each hull into a solid")] = False,
    mirror: Annotated[bool, typer.Option(help="add the starboard half")] = False,
    method: MethodOpt = "exact",
    time_limit: TimeLimitOpt = 30.0,
    plots: Annotated[bool, typer.Option(help="each hull's layout picture")] = True,
    workers: Annotated[
        int | None,
        typer.Option(help="local cluster: worker processes (default: one per core)", min=1),
    ] = None,
    scheduler: Annotated[
        str | None, typer.Option(help="an existing Dask scheduler, e.g. tcp://host:8786")
    ] = None,
    timeout: Annotated[
        float, typer.Option(help="seconds a hull may take", callback=positive)
    ] = DEFAULT_TIMEOUT_S,
    memory_limit: Annotated[
        float, typer.Option(help="peak resident MB a hull's process may reach", callback=positive)
    ] = DEFAULT_MEMORY_MB,
    find_intersections: FindOpt = False,
) -> None:
    """Convert and check many hulls on Dask; summary.csv, summary.json and summary.html in
    OUTDIR. Hulls done before with the same input and options are skipped.

    Exit code 0 when all passed, 4 when any failed the gate or a limit, 2 when any could not
    be read or converted.
    """
    from hullcad.batch import Limits, Options, make_jobs, run_batch
    from hullcad.batch.rows import ERROR, UNREADABLE, tally

    options = Options(
        method=method,
        time_limit=time_limit,
        mirror=mirror,
        close=close,
        check=check,
        gate=gate,
        find_intersections=find_intersections,
        plots=plots,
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


def _positions(text: str | None, option: str) -> tuple[float, ...] | None:
    """Comma-separated plane positions, or None."""
    if text is None:
        return None
    try:
        return tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise typer.BadParameter(f"{text!r} is not a list of numbers", param_hint=option) from None


def _planes(
    hull: Any, stations: int, waterlines: int, buttocks: int, at: dict[str, str | None]
) -> Any:
    """Even planes, replaced by the positions given for a family."""
    from hullcad.slicing import Planes, even_planes

    for name, count in (("--stations", stations), ("--waterlines", waterlines)):
        if count < 0:
            raise typer.BadParameter("cannot be negative", param_hint=name)
    if buttocks < 0:
        raise typer.BadParameter("cannot be negative", param_hint="--buttocks")
    even = even_planes(hull, stations, waterlines, buttocks)
    return Planes(
        _positions(at["st"], "--station-at") or even.stations,
        _positions(at["wl"], "--waterline-at") or even.waterlines,
        _positions(at["bt"], "--buttock-at") or even.buttocks,
    )


SurfaceArg = Annotated[
    Path, typer.Argument(help="hull surface: IGES, STEP, BREP or Rhino 3DM (one face or many)")
]
StationsOpt = Annotated[int, typer.Option(help="stations (x), evenly spaced")]
WaterlinesOpt = Annotated[int, typer.Option(help="waterlines (z), evenly spaced")]
ButtocksOpt = Annotated[int, typer.Option(help="buttocks (y), evenly spaced")]
StationAt = Annotated[str | None, typer.Option(help="station positions x1,x2,...")]
WaterlineAt = Annotated[str | None, typer.Option(help="waterline positions z1,z2,...")]
ButtockAt = Annotated[str | None, typer.Option(help="buttock positions y1,y2,...")]
KnuckleOpt = Annotated[
    float, typer.Option(help="faces meeting at more than this are a chine (degrees)")
]
UnitsOpt = Annotated[str | None, typer.Option(help="M or MM (default: the file's)")]
SewOpt = Annotated[
    float,
    typer.Option(
        "--sew-tolerance",
        help="sew the faces across gaps up to this fraction of the bounding box's diagonal",
    ),
]


def _hull(surface: Path, units: str | None, sew: float = 1e-4) -> Any:
    from hullcad.exchange.hull import load_hull

    if units is not None and units not in ("M", "MM"):
        raise typer.BadParameter(f"{units!r} is not M or MM", param_hint="--units")
    if not 0.0 < sew < 0.1:
        raise typer.BadParameter(f"{sew} is not in (0, 0.1)", param_hint="--sew-tolerance")
    return load_hull(surface, units, sew)  # type: ignore[arg-type]


def _sliced(
    surface: Path,
    units: str | None,
    sew: float,
    counts: tuple[int, int, int],
    at: dict[str, str | None],
) -> tuple[Any, Any]:
    """The hull surface of a file and the planes to cut it at."""
    hull = _hull(surface, units, sew)
    return hull, _planes(hull, *counts, at)


@app.command("slice")
def slice_cmd(
    surface: SurfaceArg,
    output: Annotated[Path, typer.Option("-o", "--output", help="network file to write")],
    stations: StationsOpt = 21,
    waterlines: WaterlinesOpt = 7,
    buttocks: ButtocksOpt = 3,
    station_at: StationAt = None,
    waterline_at: WaterlineAt = None,
    buttock_at: ButtockAt = None,
    knuckle_angle: KnuckleOpt = 10.0,
    units: UnitsOpt = None,
    sew_tolerance: SewOpt = 1e-4,
) -> None:
    """Cut a hull surface into a lines plan: stations, waterlines, buttocks, its boundary
    (profile, sheer, transom, stem) and knuckle lines (chines), every crossing tagged."""
    from hullcad.network.io import write_network
    from hullcad.slicing import describe, slice_hull

    at = {"st": station_at, "wl": waterline_at, "bt": buttock_at}
    hull, planes = _sliced(surface, units, sew_tolerance, (stations, waterlines, buttocks), at)
    network = slice_hull(hull, planes, knuckle_angle)
    found = faces_of(network)
    header = f"sliced from {surface.name} by hullcad slice: {describe(planes)}"
    write_network(network, output, header)
    _table(
        f"{surface} -> {output}",
        {
            "faces in": hull.faces_in,
            "polycurves": len(network.polycurves),
            "points": network.point_count,
            "faces": len(found),
            "units": network.units,
        },
    )


@app.command("repatch")
def repatch_cmd(
    surface: SurfaceArg,
    output: Annotated[Path, typer.Option("-o", "--output", help="IGES file to write")],
    step: Annotated[Path | None, typer.Option(help="STEP file to write as well")] = None,
    report: Annotated[Path | None, typer.Option(help="JSON report to write")] = None,
    stations: StationsOpt = 21,
    waterlines: WaterlinesOpt = 7,
    buttocks: ButtocksOpt = 3,
    station_at: StationAt = None,
    waterline_at: WaterlineAt = None,
    buttock_at: ButtockAt = None,
    knuckle_angle: KnuckleOpt = 10.0,
    units: UnitsOpt = None,
    sew_tolerance: SewOpt = 1e-4,
    method: Annotated[str, typer.Option(help="partition method")] = "exact",
    json_out: Annotated[bool, typer.Option("--json", help="print the figures as JSON")] = False,
) -> None:
    """Slice a hull surface, convert the lines plan to four-sided patches and report the
    distance of the result from the surface (max and RMS, mm, both ways), faces and poles."""
    from hullcad.convert import write
    from hullcad.partition import METHODS
    from hullcad.repatch import repatch

    if method not in METHODS:
        raise typer.BadParameter(
            f"{method!r} is not one of {', '.join(METHODS)}", param_hint="--method"
        )
    at = {"st": station_at, "wl": waterline_at, "bt": buttock_at}
    hull, planes = _sliced(surface, units, sew_tolerance, (stations, waterlines, buttocks), at)
    result = repatch(hull, planes, knuckle_angle, method=method)
    write(result.conversion, iges=output, step=step)
    if report is not None:
        from hullcad.atomic import write_text

        write_text(report, json.dumps(result.report, indent=2) + "\n")
    if json_out:
        _print_json(result.report)
    else:
        _table(f"{surface} -> {output}", result.report)


def main() -> None:
    """Entry point: run the app; errors become one line on stderr and exit code 2. SIGTERM
    ends it as Ctrl-C does, cleaning up."""
    signal.signal(signal.SIGTERM, _terminated)
    sys.exit(run())
