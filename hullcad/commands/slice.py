"""Commands on a hull surface: slice it into a lines plan, repatch it."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any

import typer

from hullcad.cli_support import rule
from hullcad.commands.common import (
    MethodOpt,
    app,
    print_json,
    table,
)
from hullcad.network import faces_of
from hullcad.tolerance import HULL_SEW_SHARE, SLICE_KNUCKLE_DEG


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
        callback=rule("sew_tolerance"),
    ),
]


def _hull(surface: Path, units: str | None, sew: float = HULL_SEW_SHARE) -> Any:
    from hullcad.exchange.hull import load_hull

    if units is not None and units not in ("M", "MM"):
        raise typer.BadParameter(f"{units!r} is not M or MM", param_hint="--units")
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
    knuckle_angle: KnuckleOpt = SLICE_KNUCKLE_DEG,
    units: UnitsOpt = None,
    sew_tolerance: SewOpt = HULL_SEW_SHARE,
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
    table(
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
    knuckle_angle: KnuckleOpt = SLICE_KNUCKLE_DEG,
    units: UnitsOpt = None,
    sew_tolerance: SewOpt = HULL_SEW_SHARE,
    method: MethodOpt = "exact",
    json_out: Annotated[bool, typer.Option("--json", help="print the figures as JSON")] = False,
) -> None:
    """Slice a hull surface, convert the lines plan to four-sided patches and report the
    distance of the result from the surface (max and RMS, mm, both ways), faces and poles."""
    from hullcad.convert import write
    from hullcad.repatch import repatch

    at = {"st": station_at, "wl": waterline_at, "bt": buttock_at}
    hull, planes = _sliced(surface, units, sew_tolerance, (stations, waterlines, buttocks), at)
    result = repatch(hull, planes, knuckle_angle, method=method)
    write(result.conversion, iges=output, step=step)
    if report is not None:
        from hullcad.atomic import write_text

        write_text(report, json.dumps(result.report, indent=2) + "\n")
    if json_out:
        print_json(result.report)
    else:
        table(f"{surface} -> {output}", result.report)
