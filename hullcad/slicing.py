"""``hullcad slice``: a hull surface cut into a lines plan (a curve network).

Stations (x = c), waterlines (z = c) and buttocks (y = c) at even spacing inside the hull's
extent (``n`` planes split it into ``n + 1`` equal gaps) or at given positions; the shell's
free boundary as ``PROFILE`` (in the centre plane), ``SHEER``, ``TRANSOM``, ``STEM`` or
``EDGE`` pieces; its knuckle lines (faces meeting at more than ``knuckle_deg``) as chines.
Every crossing is one point, found on the OCCT curves, tagged on both curves.

Points along a curve (the rule, its figures in :mod:`hullcad.tolerance`): a chord between
consecutive points is within ``SLICE_CHORD_SHARE`` x the hull's length of the curve and turns
by at most ``SAMPLE_TURN_DEG`` from the next (``GCPnts_TangentialDeflection``); every crossing,
end and knuckle is a point; samples closer than ``SLICE_GAP_SHARE`` x the length to a
crossing along the curve are dropped.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from hullcad.errors import HullcadError
from hullcad.exchange.hull import HullSurface
from hullcad.exchange.sections import AXES, Cutter, Trace, edge_runs, trace_of
from hullcad.network.crossings import closest_on_polyline
from hullcad.network.model import Network
from hullcad.network.slice import (
    Line,
    Meeting,
    boundary_cuts,
    boundary_name,
    lines_plan,
    loop_start,
    turning_angles,
)
from hullcad.tolerance import (
    DEFAULT_RELATIVE_TOLERANCE,
    HULL_SEW_SHARE,
    SAMPLE_TURN_DEG,
    SLICE_CHORD_SHARE,
    SLICE_GAP_SHARE,
    SLICE_KNUCKLE_DEG,
)

#: (family, axis) of the cuts, in the order their crossings are found
CUTS = (("ST", 0), ("WL", 2), ("BT", 1))


class SliceError(HullcadError):
    """The surface cannot be sliced as asked, as one line naming the file."""


@dataclass(frozen=True)
class Planes:
    """Where the cuts go: positions of the stations (x), waterlines (z) and buttocks (y)."""

    stations: tuple[float, ...] = ()
    waterlines: tuple[float, ...] = ()
    buttocks: tuple[float, ...] = ()

    def of(self, family: str) -> tuple[float, ...]:
        return {"ST": self.stations, "WL": self.waterlines, "BT": self.buttocks}[family]


def even(low: float, high: float, count: int) -> tuple[float, ...]:
    """``count`` planes splitting [low, high] into ``count + 1`` equal gaps."""
    if count < 0:
        raise ValueError("a plane count cannot be negative")
    return tuple(float(low + (high - low) * k / (count + 1)) for k in range(1, count + 1))


def even_planes(hull: HullSurface, stations: int, waterlines: int, buttocks: int) -> Planes:
    """Evenly spaced planes inside the hull's bounding box (buttocks from y = 0 out)."""
    low, high = hull.bounds
    return Planes(
        even(low[0], high[0], stations),
        even(low[2], high[2], waterlines),
        even(0.0, high[1], buttocks),
    )


def slice_hull(
    hull: HullSurface, planes: Planes, knuckle_deg: float = SLICE_KNUCKLE_DEG
) -> Network:
    """The lines plan of ``hull``: cuts at ``planes``, boundary, knuckle lines, crossings."""
    low, high = hull.bounds
    length = max(hull.length, 1e-300)
    diagonal = hull.diagonal
    sew_tol = hull.sewing or HULL_SEW_SHARE * diagonal
    chord = SLICE_CHORD_SHARE * length
    angle = np.radians(SAMPLE_TURN_DEG)
    for family, _ in CUTS:
        for c in planes.of(family):
            if not np.isfinite(c):
                raise SliceError(f"{hull.source}: plane position {c} is not a number")
    lines: list[Line] = []
    traces: list[Trace] = []
    edge_kinds: list[str] = []

    boundary = [trace_of(run, "boundary", angle, chord) for run in _runs(hull, "boundary")]
    if not boundary:
        raise SliceError(f"{hull.source}: the surface has no free boundary (a closed shape)")
    for trace in boundary:
        for piece in _boundary_pieces(trace, sew_tol, knuckle_deg):
            pts = piece.points
            in_centre = bool(np.all(np.abs(pts[:, 1]) <= sew_tol))
            corners = np.flatnonzero(turning_angles(pts) > knuckle_deg)
            name = boundary_name(pts, in_centre, low, high)
            lines.append(Line(name, pts, knuckles=tuple(int(k) for k in corners)))
            traces.append(piece)
            edge_kinds.append("boundary")
    for run in edge_runs(hull.shape, "knuckle", knuckle_deg, sew_tol):
        trace = trace_of(run, "knuckle", angle, chord)
        lines.append(Line("CH", trace.points, chine=True))
        traces.append(trace)
        edge_kinds.append("knuckle")
    edges = len(traces)
    boundary_points = np.concatenate([t.points for t in traces[:edges]])
    cutter = Cutter(hull.shape, sew_tol, chord)
    for family, axis in CUTS:
        for number, c in enumerate(planes.of(family), start=1):
            for run in cutter.cut(axis, c):
                trace = trace_of(run, "cut", angle, chord, axis, c)
                if _on_edges(trace.points, boundary_points, sew_tol):
                    continue  # the plane runs along an edge already taken
                if _sliver(trace.points, traces[:edges], SLICE_GAP_SHARE * length):
                    continue  # the plane grazes an edge: a sliver, not a line of the plan
                lines.append(Line(family, trace.points, number=number))
                traces.append(trace)
    if len(traces) == edges:
        raise SliceError(f"{hull.source}: no plane cuts the surface")
    meetings = _meetings(traces, edges, 4.0 * chord + 10.0 * sew_tol, sew_tol)
    return lines_plan(
        lines,
        meetings,
        tolerance=DEFAULT_RELATIVE_TOLERANCE * diagonal,
        gap=SLICE_GAP_SHARE * length,
        units=hull.units,
        source=hull.source,
    )


def _runs(hull: HullSurface, kind: str) -> list:
    return edge_runs(hull.shape, kind, 0.0, hull.sewing or HULL_SEW_SHARE * hull.diagonal)


def _sub(trace: Trace, a: int, b: int) -> Trace:
    return replace(
        trace,
        points=trace.points[a : b + 1],
        piece=trace.piece[a : b + 1],
        param=trace.param[a : b + 1],
    )


def _boundary_pieces(trace: Trace, centre_tol: float, knuckle_deg: float) -> list[Trace]:
    """A boundary run cut where it enters or leaves the centre plane and at sharp corners."""
    if trace.closed:
        start = loop_start(trace.points, centre_tol, knuckle_deg)
        if start:
            n = len(trace.points) - 1
            order = np.r_[np.arange(start, n), np.arange(0, start + 1)]
            trace = replace(
                trace,
                points=trace.points[order],
                piece=trace.piece[order],
                param=trace.param[order],
            )
    cuts = [0, *boundary_cuts(trace.points, centre_tol, knuckle_deg), len(trace.points) - 1]
    return [_sub(trace, a, b) for a, b in zip(cuts[:-1], cuts[1:], strict=True) if b > a]


def _on_edges(points: np.ndarray, edge_points: np.ndarray, tol: float) -> bool:
    """Whether a cut's points all lie on edge curves already taken (a plane along an edge)."""
    from scipy.spatial import cKDTree

    dist, _ = cKDTree(edge_points).query(points)
    return bool(np.all(dist <= 10 * tol)) and len(points) > 2


def _sliver(points: np.ndarray, edges: Sequence[Trace], gap: float) -> bool:
    """Whether a cut is shorter than ``gap`` with both ends on edge curves already taken: a
    plane grazing an edge (a buttock crossing a chine at a slant leaves a few millimetres
    of cut beside it), which would bound a face of no area with that edge."""
    if float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum()) >= gap:
        return False
    return all(
        min(closest_on_polyline(end, e.points)[0] for e in edges) <= gap for end in points[[0, -1]]
    )


def _nearest(
    point: np.ndarray, candidates: Sequence[int], traces: list[Trace]
) -> tuple[int, float]:
    best, best_d = -1, np.inf
    for k in candidates:
        d, _, _ = closest_on_polyline(point, traces[k].points)
        if d < best_d:
            best, best_d = k, d
    return best, best_d


def _meetings(traces: list[Trace], edges: int, bound: float, sew_tol: float) -> list[Meeting]:
    """Where the curves meet: the ends of boundary pieces and knuckle lines on each other,
    every cut's crossings with the edges and with the cuts of the other families."""
    out: list[Meeting] = []
    by_plane: dict[tuple[int, float], list[int]] = {}
    for k in range(edges, len(traces)):
        by_plane.setdefault((traces[k].axis, traces[k].level), []).append(k)
    # ends of edge curves on edge curves
    for k in range(edges):
        for end in (traces[k].points[0], traces[k].points[-1]):
            for j in range(edges):
                if j == k:
                    continue
                d, _, _ = closest_on_polyline(end, traces[j].points)
                if d <= 4 * sew_tol:
                    out.append(Meeting(k, j, end))
    # edges against every plane; cuts against the planes of later families
    axis_order = [axis for _, axis in CUTS]
    for k, trace in enumerate(traces):
        for (axis, level), partners in by_plane.items():
            if k >= edges and axis_order.index(axis) <= axis_order.index(trace.axis):
                continue  # a cut meets only the planes of later families
            for root in trace.roots(axis, level):
                j, d = _nearest(root, partners, traces)
                if j >= 0 and d <= bound:
                    out.append(Meeting(k, j, root))
    # a cut ending on an edge where no root was found (tangent there): meet at its end
    marked = [[m.point for m in out if k in (m.a, m.b)] for k in range(len(traces))]
    for k in range(edges, len(traces)):
        if traces[k].closed:
            continue
        for end in (traces[k].points[0], traces[k].points[-1]):
            if any(np.linalg.norm(p - end) <= bound for p in marked[k]):
                continue
            j, d = _nearest(end, range(edges), traces)
            if j >= 0 and d <= bound:
                out.append(Meeting(k, j, end))
    return out


def describe(planes: Planes) -> str:
    """One line: how many planes of each family, for headers."""
    return ", ".join(f"{len(planes.of(f))} {AXES[a]}-planes ({f})" for f, a in CUTS)
