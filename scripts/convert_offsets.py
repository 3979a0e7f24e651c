#!/usr/bin/env python3
"""Turn the Series 60 (Cb = 0.70) table of offsets into a hullcad ``.hcn`` curve network.

Reads ``fixtures/real/series60_cb070.txt`` (13 stations x 8 waterlines of half-breadths as a
fraction of B/2; its header gives the source and the row/column layout) and writes
``fixtures/series60_cb070.hcn``:

* one station curve per row (x = const), from the keel, or from the point where it leaves the
  centre plane, up to the sheer;
* one waterline curve per column (z = const), aft to fore; the top one is named SHEER;
* KEEL (y = 0, z = 0), STERN (x = 0, y = 0) and STEM (x = Lpp, y = 0), which carry the points
  where the table's half-breadth is 0.

Every point shared by two curves is written on both, with the same coordinates, and tagged
``X=`` on both. Usage: ``python scripts/convert_offsets.py [--input PATH] [--output PATH]``.
"""

from __future__ import annotations

import argparse
import math
from collections import defaultdict
from dataclasses import dataclass, field
from itertools import pairwise
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_INPUT = ROOT / "fixtures" / "real" / "series60_cb070.txt"
DEFAULT_OUTPUT = ROOT / "fixtures" / "series60_cb070.hcn"

LPP = 100.0  # chosen scale: length between perpendiculars, m
BEAM = LPP / 7.0  # Series 60 Cb = 0.70 parent proportion L/B = 7.0
DRAUGHT = BEAM / 2.5  # Series 60 parent proportion B/T = 2.5
TOLERANCE = 0.0005  # m
DECIMALS = 6

# Layout of the table (see the fixture's header): rows are stations in units of Lpp/10 from the
# aft perpendicular, columns are waterlines in units of T/4 above the base line.
STATIONS = (0.0, 0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 9.5, 10.0)
WATERLINES = (0.0, 0.3, 1.0, 2.0, 3.0, 4.0, 5.3, 6.6)

Point = tuple[float, float, float]


@dataclass
class Curve:
    """A polycurve under construction: a name and its points in order."""

    name: str
    points: list[Point] = field(default_factory=list)

    def add(self, point: Point) -> None:
        if self.points and self.points[-1] == point:
            return  # never write a zero-length step
        self.points.append(point)


def read_table(path: Path) -> list[list[float]]:
    """The half-breadth fractions, one list per station; '#' lines are comments."""
    rows: list[list[float]] = []
    for raw in path.read_text(encoding="utf-8").splitlines():
        text = raw.split("#", 1)[0].strip()
        if text:
            rows.append([float(token) for token in text.split()])
    if len(rows) != len(STATIONS) or any(len(row) != len(WATERLINES) for row in rows):
        raise ValueError(f"{path}: expected {len(STATIONS)} rows of {len(WATERLINES)} numbers")
    return rows


def station_name(station: float) -> str:
    return f"ST{station:g}"


def waterline_name(index: int) -> str:
    return "SHEER" if index == len(WATERLINES) - 1 else f"WL{WATERLINES[index]:g}"


def point(station: float, waterline: float, fraction: float) -> Point:
    """Metres, rounded once so that every curve through a point gets identical numbers."""
    x = station * LPP / 10.0
    y = fraction * BEAM / 2.0
    z = waterline * DRAUGHT / 4.0
    return (round(x, DECIMALS), round(y, DECIMALS), round(z, DECIMALS))


def first_off_centre(row: list[float]) -> int:
    """Index of the first waterline where the station has left the centre plane."""
    for j, value in enumerate(row):
        if value > 0.0:
            return j
    raise ValueError("a station with zero half-breadth at every waterline")


def build_curves(table: list[list[float]]) -> list[Curve]:
    """Stations, waterlines, keel, stern and stem through the table's points."""
    last = len(STATIONS) - 1
    for i in (0, last):
        if table[i][0] != 0.0:
            raise ValueError("the end stations must have zero half-breadth at the base line")
    for i in range(1, last):
        if min(table[i]) <= 0.0:
            raise ValueError(f"station {STATIONS[i]:g} touches the centre plane")

    # Where the end stations leave the centre plane: below that, the AP and FP lie on the
    # stern and stem profiles, which then carry the zero half-breadth points.
    aft_start = first_off_centre(table[0])
    fore_start = first_off_centre(table[last])
    for i, start in ((0, aft_start), (last, fore_start)):
        if min(table[i][start:]) <= 0.0:
            raise ValueError(f"station {STATIONS[i]:g} returns to the centre plane")

    stern = Curve("STERN")  # from the keel upward
    for j in range(aft_start):
        stern.add(point(STATIONS[0], WATERLINES[j], 0.0))
    stem = Curve("STEM")  # from the keel upward
    for j in range(fore_start):
        stem.add(point(STATIONS[last], WATERLINES[j], 0.0))

    keel = Curve("KEEL")  # aft to fore
    for station in STATIONS:
        keel.add(point(station, WATERLINES[0], 0.0))

    stations: list[Curve] = []
    for i, station in enumerate(STATIONS):
        curve = Curve(station_name(station))
        start = first_off_centre(table[i])
        base = WATERLINES[0] if start == 0 else WATERLINES[start - 1]
        curve.add(point(station, base, 0.0))  # on the keel, stern or stem
        for j in range(start, len(WATERLINES)):
            curve.add(point(station, WATERLINES[j], table[i][j]))
        stations.append(curve)

    waterlines: list[Curve] = []
    for j, waterline in enumerate(WATERLINES):
        curve = Curve(waterline_name(j))
        for i, station in enumerate(STATIONS):
            curve.add(point(station, waterline, table[i][j]))
        waterlines.append(curve)

    return [keel, stern, stem, *stations, *waterlines]


def crossing_tags(curves: list[Curve]) -> dict[Point, set[str]]:
    """For every point, the names of all curves that pass through it."""
    owners: dict[Point, set[str]] = defaultdict(set)
    for curve in curves:
        for p in curve.points:
            owners[p].add(curve.name)
    return owners


def check(curves: list[Curve], owners: dict[Point, set[str]]) -> None:
    """Ordered, non-degenerate curves, and no two distinct points closer than the tolerance."""
    for curve in curves:
        for a, b in pairwise(curve.points):
            if math.dist(a, b) <= TOLERANCE:
                raise ValueError(f"{curve.name}: consecutive points {a} and {b} coincide")
    nodes = sorted(owners)
    for k, a in enumerate(nodes):
        for b in nodes[k + 1 :]:
            if b[0] - a[0] > TOLERANCE:
                break
            if math.dist(a, b) <= TOLERANCE:
                raise ValueError(f"distinct points {a} and {b} are within the tolerance")


def count_faces(curves: list[Curve], owners: dict[Point, set[str]]) -> tuple[int, int, int]:
    """Vertices, edges and faces of the network as one disc (Euler: V - E + F = 1)."""
    vertices = {p for p, names in owners.items() if len(names) > 1}
    edges = 0
    for curve in curves:
        nodes = [p for p in curve.points if p in vertices]
        if curve.points[0] not in vertices or curve.points[-1] not in vertices:
            raise ValueError(f"{curve.name} has a free end")
        edges += len(nodes) - 1
    return len(vertices), edges, 1 - len(vertices) + edges


def header(faces: int, vertices: int, edges: int) -> str:
    s, w = len(STATIONS), len(WATERLINES)
    return f"""\
Series 60 single-screw merchant form, Cb = 0.70, built from its table of offsets by
scripts/convert_offsets.py from fixtures/real/series60_cb070.txt (source: GitHub
nediry/ship-hydrostatics_2, s60_cb70.txt; see that file's header for provenance and layout).
Scale: Lpp = {LPP:g} m, B = Lpp/7 = {BEAM:.6f} m, T = B/2.5 = {DRAUGHT:.6f} m (the Series 60
parent proportions; the table is non-dimensional). x from the AP forward, y to port, z up from
the base line. Half hull, y >= 0.
Curves: {s} stations ST0..ST10 (x = const); {w - 1} waterlines WL0..WL5.3 and the top
waterline of the table, z = 1.65 T, used as the deck edge SHEER (the table gives no sheer, so
it is flat); KEEL (y = 0, z = 0, AP to FP); STERN (x = 0, y = 0, base line up to 0.75 T, where
ST0 leaves the centre plane); STEM (x = Lpp, y = 0, base line up to T, where ST10 leaves it).
WL0 is the flat-of-bottom edge at z = 0; each station ST0.5..ST9.5 starts on KEEL and runs
across the flat bottom to WL0 and then up. Above 0.75 T aft and above T forward the table
stops at the AP and FP, so ST0 and ST10 are open edges there (no overhang data).
Expected faces: {faces}. There are {s - 1} bays between consecutive stations. Each bay has
one flat-bottom face between KEEL and WL0 (the end bays are triangles: KEEL, WL0 and ST0.5 or
ST9.5 meet at the AP or FP foot), and {w - 1} side faces between the {w} waterlines WL0..SHEER
(in the end bays the aft or fore side of a face is a piece of STERN/STEM below the point where
ST0/ST10 begins, and of ST0/ST10 above it). So ({s} - 1) + ({s} - 1) * ({w} - 1) =
{s - 1} + {(s - 1) * (w - 1)} = {(s - 1) * w}. Euler check on the written network, as one
disc: V = {vertices}, E = {edges}, F = 1 - V + E = {faces}.
"""


def format_hcn(curves: list[Curve], owners: dict[Point, set[str]], text: str) -> str:
    lines = [f"# {line}".rstrip() for line in text.splitlines()]
    lines += ["HULLCAD NETWORK 1", "UNITS M", f"TOLERANCE {TOLERANCE:g}"]
    for curve in curves:
        lines.append(f"POLYCURVE {curve.name}")
        for p in curve.points:
            fields = [f"{v:.{DECIMALS}f}" for v in p]
            others = sorted(owners[p] - {curve.name})
            if others:
                fields.append("X=" + ",".join(others))
            lines.append("  " + " ".join(fields))
        lines.append("END")
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--input", type=Path, default=DEFAULT_INPUT)
    parser.add_argument("--output", type=Path, default=DEFAULT_OUTPUT)
    args = parser.parse_args()

    curves = build_curves(read_table(args.input))
    owners = crossing_tags(curves)
    check(curves, owners)
    vertices, edges, faces = count_faces(curves, owners)
    expected = (len(STATIONS) - 1) * len(WATERLINES)
    if faces != expected:
        raise ValueError(f"Euler count gives {faces} faces, the grid count {expected}")

    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(format_hcn(curves, owners, header(faces, vertices, edges)))
    points = sum(len(curve.points) for curve in curves)
    print(f"wrote {len(curves)} polycurves, {points} points to {args.output}")
    print(f"expected faces: {faces} (V = {vertices}, E = {edges})")


if __name__ == "__main__":
    main()
