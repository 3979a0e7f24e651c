"""One untrimmed B-spline surface per four-sided region, its sides the designer's curves.

A patch starts as the Coons patch of its four side curves (``GeomFill_BSplineCurves``,
Coons style), whose boundary iso-curves are exactly those curves, made compatible by degree
elevation and knot insertion. Its knots are refined and its interior poles fitted to the
curves inside the region (:mod:`fit`), the boundary poles held, until every interior point
lies within the tolerance.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from OCP.Geom import Geom_BSplineCurve, Geom_BSplineSurface
from OCP.GeomFill import GeomFill_BSplineCurves, GeomFill_CoonsStyle
from OCP.gp import gp_Pnt, gp_Pnt2d
from OCP.ShapeAnalysis import ShapeAnalysis_Surface
from scipy.spatial import cKDTree

from hullcad.network.faces import Faces
from hullcad.network.graph import CurveGraph
from hullcad.network.model import Network
from hullcad.partition.model import Partition, Region, TriangleMode
from hullcad.surface.bspline import from_net, to_net
from hullcad.surface.curves import SideCurves
from hullcad.surface.fit import TangentRows, fit_interior
from hullcad.surface.split import Quad, make_four, split_around_point

SideRef = tuple[int, int, int]  # polycurve, first point, last point
#: tangent-plane conditions between two nodes of a side
PLANE_SAMPLES = 8
#: curves crossing at less than about 6 degrees do not define a tangent plane
MIN_CROSSING_SINE = 0.1
#: samples per direction seeding the projection of points onto a patch
GRID = 40
#: knot spans a patch gets at least in each direction, so that its sides can meet their planes
MIN_SPANS = 4


@dataclass(frozen=True, eq=False)
class Patch:
    """A region's surface, its sides and how closely it meets the curves inside it."""

    name: str
    region: Region
    surface: Geom_BSplineSurface
    sides: tuple[SideRef, ...]
    interior: np.ndarray
    deviation: float


def side_ref(graph: CurveGraph, chain: tuple[int, ...]) -> SideRef:
    """A side as (polycurve, first point, last point) from its chain of darts."""
    a, b = graph.edges[chain[0] >> 1], graph.edges[chain[-1] >> 1]
    first = a.last if chain[0] & 1 else a.first
    last = b.first if chain[-1] & 1 else b.last
    return a.curve, first, last


def coons(curves: list[Geom_BSplineCurve]) -> Geom_BSplineSurface:
    """The Coons patch of four B-spline curves that meet end to end."""
    fill = GeomFill_BSplineCurves(*curves, GeomFill_CoonsStyle)
    return fill.Surface()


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


def project(surface: Geom_BSplineSurface, points: np.ndarray) -> tuple[np.ndarray, ...]:
    """Parameters (u, v) of each point's nearest point on the surface, and the distances.

    Seeded from the nearest of a grid of surface samples, then refined locally
    (``ShapeAnalysis_Surface.NextValueOfUV``): a global projection per point is far slower
    on surfaces with many poles."""
    if not len(points):
        return np.zeros(0), np.zeros(0), np.zeros(0)
    u0, u1, v0, v1 = surface.Bounds()
    gu, gv = np.meshgrid(np.linspace(u0, u1, GRID), np.linspace(v0, v1, GRID), indexing="ij")
    net = to_net(surface)
    samples = net.evaluate(gu.ravel(), gv.ravel())
    _, nearest = cKDTree(samples).query(points)
    analysis = ShapeAnalysis_Surface(surface)
    precision = 1e-9 * float(np.ptp(samples, axis=0).max() or 1.0)
    u, v = np.empty(len(points)), np.empty(len(points))
    for k, p in enumerate(points):
        seed = gp_Pnt2d(float(gu.ravel()[nearest[k]]), float(gv.ravel()[nearest[k]]))
        uv = analysis.NextValueOfUV(seed, gp_Pnt(*map(float, p)), precision, -1.0)
        u[k], v[k] = uv.X(), uv.Y()
    u, v = np.clip(u, u0, u1), np.clip(v, v0, v1)
    dist = np.linalg.norm(net.evaluate(u, v) - points, axis=1)
    return u, v, dist


def _refine(surface: Geom_BSplineSurface, u: np.ndarray, v: np.ndarray, bad: np.ndarray) -> bool:
    """Insert a knot in the middle of every span that holds a badly matched point."""
    added = False
    for direction, params in (("U", u[bad]), ("V", v[bad])):
        knots = surface.UKnots() if direction == "U" else surface.VKnots()
        values = np.array(list(knots))
        spans = np.unique(np.searchsorted(values, params, side="right") - 1)
        for s in spans[(spans >= 0) & (spans < len(values) - 1)]:
            mid = float((values[s] + values[s + 1]) / 2)
            if direction == "U":
                surface.InsertUKnot(mid, 1, 0.0)
            else:
                surface.InsertVKnot(mid, 1, 0.0)
            added = True
    return added


def _tangent_rows(
    surface: Geom_BSplineSurface, planes: SidePlanes, on_surface: float
) -> TangentRows:
    """Conditions for the tangent planes whose points lie on this surface's boundary (not at
    a corner), with the parameter step that points inwards there."""
    u, v, dist = project(surface, planes.points)
    u0, u1, v0, v1 = surface.Bounds()
    hu, hv = 1e-4 * (u1 - u0), 1e-4 * (v1 - v0)
    at = {
        "u0": np.abs(u - u0) < 10 * hu,
        "u1": np.abs(u - u1) < 10 * hu,
        "v0": np.abs(v - v0) < 10 * hv,
        "v1": np.abs(v - v1) < 10 * hv,
    }
    on_u = (at["u0"] | at["u1"]) & ~(at["v0"] | at["v1"])
    on_v = (at["v0"] | at["v1"]) & ~(at["u0"] | at["u1"])
    keep = (dist < on_surface) & (on_u | on_v)
    du = np.where(on_u, np.where(at["u0"], hu, -hu), 0.0)
    dv = np.where(on_v, np.where(at["v0"], hv, -hv), 0.0)
    u = np.where(at["u0"], u0, np.where(at["u1"], u1, u))
    v = np.where(at["v0"], v0, np.where(at["v1"], v1, v))
    return TangentRows(u[keep], v[keep], du[keep], dv[keep], planes.normals[keep])


def _at_least(surface: Geom_BSplineSurface, spans: int) -> None:
    """Split the longest knot spans until each direction has ``spans`` (room to fit in)."""
    for direction in ("U", "V"):
        while True:
            values = np.array(list(surface.UKnots() if direction == "U" else surface.VKnots()))
            if len(values) - 1 >= spans:
                break
            k = int(np.argmax(np.diff(values)))
            mid = float((values[k] + values[k + 1]) / 2)
            if direction == "U":
                surface.InsertUKnot(mid, 1, 0.0)
            else:
                surface.InsertVKnot(mid, 1, 0.0)


def fit_patch(
    curves: list[Geom_BSplineCurve],
    interior: np.ndarray,
    tolerance: float,
    planes: SidePlanes | None = None,
    fairness: float = 1e-3,
    rounds: int = 6,
) -> tuple[Geom_BSplineSurface, float]:
    """The patch through its four side curves, near its interior points, and (where given)
    in the network's tangent planes along its sides."""
    surface = coons(curves)
    if not len(interior) and planes is None:
        return surface, 0.0
    _at_least(surface, MIN_SPANS)
    u, v, dist = project(surface, interior)
    for _ in range(rounds):
        rows = _tangent_rows(surface, planes, 1e-3 * tolerance) if planes else None
        net = fit_interior(to_net(surface), interior, u, v, fairness, rows)
        surface = from_net(net)
        u, v, dist = project(surface, interior)
        bad = dist > tolerance
        if not bad.any() or not _refine(surface, u, v, bad):
            break
        u, v, _ = project(surface, interior)
    return surface, float(dist.max()) if len(dist) else 0.0


@dataclass(frozen=True)
class SidePlanes:
    """Points along a region's sides and the normal of the tangent plane there."""

    points: np.ndarray
    normals: np.ndarray


def side_planes(faces: Faces, sides: SideCurves, region: Region) -> SidePlanes:
    """The tangent plane the network gives along each side: the side curve's tangent and the
    tangent of a curve crossing it into the region (its one-sided tangent, so a chine stays
    sharp), at every node of the side, blended in between. Neighbours across a smooth side
    get the same planes, since the crossing curves are smooth there."""
    g = faces.graph
    pts, normals = [], []
    for chain in region.sides:
        curve = g.edges[chain[0] >> 1].curve
        spline = sides.spline(curve).spline
        # each node of the side with the dart leaving it along the side (the last: arriving)
        stops = [(d, d) for d in chain] + [(chain[-1] ^ 1, chain[-1])]
        found = []
        for dart, _along in stops:
            n = _node_normal(faces, sides, region, dart)
            if n is not None:
                found.append((_param(sides, g, dart), n))
        for (ta, na), (tb, nb) in zip(found[:-1], found[1:], strict=True):
            nb = nb if na @ nb >= 0 else -nb
            for f in np.linspace(0.0, 1.0, PLANE_SAMPLES, endpoint=False):
                blend = (1 - f) * na + f * nb
                point = spline.Value(ta + f * (tb - ta))
                pts.append((point.X(), point.Y(), point.Z()))
                normals.append(blend / np.linalg.norm(blend))
    if not pts:
        return SidePlanes(np.zeros((0, 3)), np.zeros((0, 3)))
    return SidePlanes(np.array(pts), np.array(normals))


def _node_normal(faces: Faces, sides: SideCurves, region: Region, dart: int) -> np.ndarray | None:
    """The tangent plane's normal at a dart's tail: side tangent x crossing tangent.

    Where the surface is smooth the crossing curve is chosen among all curves through the
    node (the most nearly square one), so both neighbours of the side get the same plane.
    Where it breaks (a chine, or a crossing curve with a knuckle there) only curves running
    into this region count, with their one-sided tangent, so the crease stays sharp.
    """
    g = faces.graph
    df = faces.dart_face
    node, curve = g.tail(dart), g.edges[dart >> 1].curve
    crossing = [c for c in faces.rotation[node] if g.edges[c >> 1].curve != curve]
    sharp = g.edges[dart >> 1].chine or any(
        g.edges[c >> 1].curve in g.knuckles[node] for c in crossing
    )
    if sharp:
        crossing = [c for c in crossing if df[c] in region.faces or df[c ^ 1] in region.faces]
    t_side = _tangent(sides, g, dart)
    best, size = None, MIN_CROSSING_SINE  # nearly tangent curves give no plane
    for c in crossing:
        n = np.cross(t_side, _tangent(sides, g, c))
        if np.linalg.norm(n) > size:
            best, size = n, float(np.linalg.norm(n))
    return None if best is None else best / size


def _param(sides: SideCurves, g: CurveGraph, dart: int) -> float:
    """The spline parameter of a dart's tail on its polycurve."""
    e = g.edges[dart >> 1]
    return float(sides.spline(e.curve).params[e.last if dart & 1 else e.first])


def _tangent(sides: SideCurves, g: CurveGraph, dart: int) -> np.ndarray:
    """The one-sided unit tangent of a dart's curve at its tail, in the dart's direction."""
    e = g.edges[dart >> 1]
    cs = sides.spline(e.curve)
    t = _param(sides, g, dart)
    step = 1e-6 * float(cs.params[-1]) * (-1.0 if dart & 1 else 1.0)
    a, b = cs.spline.Value(t), cs.spline.Value(t + step)
    vec = np.array([b.X() - a.X(), b.Y() - a.Y(), b.Z() - a.Z()])
    return vec / (np.linalg.norm(vec) or 1.0)


def snapped(graph: CurveGraph) -> Network:
    """The network with every node point moved onto its node, so that side curves meeting at
    a corner meet exactly (points tagged within TOLERANCE are otherwise only that close)."""
    curves = []
    for ci, curve in enumerate(graph.network.polycurves):
        points = np.array(curve.points)
        for e in graph.curve_edges[ci]:
            edge = graph.edges[e]
            points[edge.first] = graph.nodes[edge.start]
            points[edge.last] = graph.nodes[edge.end]
        curves.append(replace(curve, points=points))
    return replace(graph.network, polycurves=tuple(curves))


def region_quads(
    sides: SideCurves, faces: Faces, region: Region, triangles: TriangleMode
) -> tuple[tuple[SideRef, ...], list[Quad]]:
    """A region's sides, and the quads its surface is made of: itself when four-sided."""
    refs = tuple(side_ref(faces.graph, chain) for chain in region.sides)
    curves = [sides.side(*ref) for ref in refs]
    inner = interior_points(faces, region)
    n = len(curves)
    if n == 4:
        return refs, [Quad(tuple(curves), inner)]
    if n < 3 or (n == 3 and triangles == "degenerate"):
        return refs, [Quad(tuple(make_four(curves)), inner)]
    return refs, split_around_point(curves, inner)


def build_patches(partition: Partition, faces: Faces, tolerance: float) -> list[Patch]:
    """The patches of a layout, every side built once and shared by its neighbours."""
    sides = SideCurves(snapped(faces.graph))
    out = []
    for k, region in enumerate(partition.regions):
        refs, quads = region_quads(sides, faces, region, partition.triangles)
        planes = side_planes(faces, sides, region)
        for j, quad in enumerate(quads):
            surface, deviation = fit_patch(list(quad.curves), quad.interior, tolerance, planes)
            name = f"region_{k}" if len(quads) == 1 else f"region_{k}_{j}"
            out.append(Patch(name, region, surface, refs, quad.interior, deviation))
    return out
