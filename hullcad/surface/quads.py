"""A region's quads: its four sides as pieces of the side curves, and what its surface must
pass through (the network's points inside it and its curves between them).

A four-sided region is one quad; a region of three or more sides, split around a point
inside it (:mod:`split`), is several.
"""

from __future__ import annotations

import numpy as np

from hullcad.network.faces import Faces
from hullcad.network.graph import CurveGraph
from hullcad.partition.model import Region, TriangleMode
from hullcad.surface.continuity import SideKey
from hullcad.surface.curves import SideCurves
from hullcad.surface.param import CURVE_SAMPLES, region_data
from hullcad.surface.split import Quad, make_four, split_around_point

SideRef = tuple[int, int, int]  # polycurve, first point, last point


def side_ref(graph: CurveGraph, chain: tuple[int, ...]) -> SideRef:
    """A side as (polycurve, first point, last point) from its chain of darts."""
    a, b = graph.edges[chain[0] >> 1], graph.edges[chain[-1] >> 1]
    first = a.last if chain[0] & 1 else a.first
    last = b.first if chain[-1] & 1 else b.last
    return a.curve, first, last


def interior_points(faces: Faces, region: Region) -> np.ndarray:
    """Points of the network edges inside the region (the ones the merge removed)."""
    df = faces.dart_face
    inside = region.faces
    boundary_nodes = {faces.graph.tail(d) for d in region.loop}
    pts: list[np.ndarray] = []
    for e in faces.graph.edges:
        a, b = int(df[2 * e.id]), int(df[2 * e.id + 1])
        if a in inside and b in inside:
            keep = np.ones(len(e.points), dtype=bool)
            keep[0] = e.start not in boundary_nodes
            keep[-1] = e.end not in boundary_nodes
            pts.append(e.points[keep])
    if not pts:
        return np.zeros((0, 3))
    return np.unique(np.concatenate(pts), axis=0)


def curve_lines(
    faces: Faces, sides: SideCurves, region: Region, between: int = CURVE_SAMPLES
) -> list[np.ndarray]:
    """The interior curves' splines, one polyline per network edge inside the region: its
    points and ``between`` samples between each two."""
    df = faces.dart_face
    inside = region.faces
    out = []
    for e in faces.graph.edges:
        if int(df[2 * e.id]) in inside and int(df[2 * e.id + 1]) in inside:
            spline = sides.numpy_spline(e.curve, designed=True)
            t = sides.designed(e.curve).params[e.first : e.last + 1]
            f = np.arange(between + 1) / (between + 1)
            inner = (t[:-1, None] + f[None, :] * np.diff(t)[:, None]).ravel()
            out.append(spline(np.append(inner, t[-1])))
    return out


def curve_samples(
    faces: Faces, sides: SideCurves, region: Region, between: int = CURVE_SAMPLES
) -> np.ndarray:
    """Points of the interior curves' splines between their points (``between`` between
    each two): the designer's curves inside the region, not only their points."""
    return between_points(curve_lines(faces, sides, region, between), between)


def between_points(lines: list[np.ndarray], between: int) -> np.ndarray:
    """The samples of :func:`curve_lines` (made with ``between``) without the points."""
    out = [line[np.arange(len(line)) % (between + 1) != 0] for line in lines]
    return np.concatenate(out) if out else np.zeros((0, 3))


def side_key(sides: SideCurves, ref: SideRef) -> SideKey:
    """The key of a network side: its polycurve and the parameters of its end points."""
    params = sides.designed(ref[0]).params
    return SideKey(("curve", ref[0]), float(params[ref[1]]), float(params[ref[2]]))


def region_quads(
    sides: SideCurves, faces: Faces, region: Region, triangles: TriangleMode, name: str
) -> tuple[tuple[SideRef, ...], list[Quad]]:
    """A region's sides, and the quads its surface is made of: itself when four-sided."""
    refs = tuple(side_ref(faces.graph, chain) for chain in region.sides)
    curves = [sides.side(*ref) for ref in refs]
    keys = [side_key(sides, ref) for ref in refs]
    inner = interior_points(faces, region)
    lines = curve_lines(faces, sides, region)
    between = between_points(lines, CURVE_SAMPLES)
    n = len(curves)
    if n == 4:
        data = region_data(faces, sides, region)
        c, h = data.count, data.checked
        return refs, [
            Quad(
                tuple(curves),
                tuple(keys),
                data.points[:c],
                data.points[c:h],
                (data.u, data.v),
                data.points[h:],
            )
        ]
    if n < 3 or (n == 3 and triangles == "degenerate"):
        four, four_keys = make_four(curves, keys)
        return refs, [Quad(tuple(four), tuple(four_keys), inner, between)]
    return refs, split_around_point(curves, keys, inner, between, name, lines)
