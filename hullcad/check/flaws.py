"""The shell's faces: narrow and degenerate ones, BRepCheck findings, and the
distance of network points to the faces."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from OCP.BRep import BRep_Tool
from OCP.BRepAdaptor import BRepAdaptor_Surface
from OCP.BRepBuilderAPI import (
    BRepBuilderAPI_MakeFace,
    BRepBuilderAPI_MakeVertex,
)
from OCP.BRepCheck import BRepCheck_Analyzer
from OCP.BRepExtrema import BRepExtrema_DistShapeShape
from OCP.BRepGProp import BRepGProp
from OCP.collections import IndexedMap_TopoDS_Shape_TopTools_ShapeMapHasher as ShapeMap
from OCP.Geom import Geom_BSplineSurface
from OCP.gp import gp_Pnt
from OCP.GProp import GProp_GProps
from OCP.TopAbs import TopAbs_EDGE
from OCP.TopExp import TopExp
from OCP.TopoDS import TopoDS, TopoDS_Face, TopoDS_Shape
from scipy.spatial import cKDTree

from hullcad.check.locate import RECHECK_MM, Locator
from hullcad.exchange.topology import children, face_area
from hullcad.surface.bspline import SurfaceNet, to_net
from hullcad.surface.project import project as project_points
from hullcad.tolerance import FIT_MM, NARROW_MM, ZERO_AREA_MM2

#: with a network, a face this close to one of its points off the open boundary is part of
#: the designed surface (the fit tolerance); other faces (caps) meet it at a designed angle
TOUCH_MM = FIT_MM
#: grid of samples per face (each way) for choosing candidate faces near a network point
FACE_GRID = 10
#: a B-spline face whose area differs from its whole surface's by more than this share is
#: trimmed: network points are measured on the face itself, not on its surface
TRIMMED_SHARE = 1e-6


def face_flaws(face: TopoDS_Face) -> tuple[bool, bool]:
    """Whether a face is narrow (2 * area / perimeter < NARROW_MM) and whether degenerate."""
    area = face_area(face)
    props = GProp_GProps()
    BRepGProp.LinearProperties_s(face, props)
    perimeter = props.Mass()
    narrow = perimeter <= 0 or 2.0 * area / perimeter < NARROW_MM
    edges = ShapeMap()
    TopExp.MapShapes_s(face, TopAbs_EDGE, edges)
    collapsed = any(
        BRep_Tool.Degenerated_s(TopoDS.Edge(edges.FindKey(i))) for i in range(1, edges.Extent() + 1)
    )
    return narrow, collapsed or area < ZERO_AREA_MM2


def brepcheck_errors(shape: TopoDS_Shape) -> int:
    """Sub-shapes (the shape too) that ``BRepCheck_Analyzer`` finds invalid in themselves,
    that is invalid while all their direct sub-shapes are valid."""
    analyzer = BRepCheck_Analyzer(shape)
    if analyzer.IsValid():
        return 0
    subs = ShapeMap()
    TopExp.MapShapes_s(shape, subs)
    shapes = [subs.FindKey(i) for i in range(1, subs.Extent() + 1)]
    if not subs.Contains(shape):
        shapes.append(shape)
    count = 0
    for s in shapes:
        if analyzer.IsValid(s):
            continue
        count += all(analyzer.IsValid(c) for c in children(s))
    return count


def _face_grid(face: TopoDS_Face) -> tuple[np.ndarray, float]:
    """FACE_GRID x FACE_GRID points on the face and the largest step between neighbours."""
    s = BRepAdaptor_Surface(face)
    us = np.linspace(s.FirstUParameter(), s.LastUParameter(), FACE_GRID)
    vs = np.linspace(s.FirstVParameter(), s.LastVParameter(), FACE_GRID)
    grid = np.array([[s.Value(float(u), float(v)).Coord() for v in vs] for u in us])
    steps = [np.linalg.norm(np.diff(grid, axis=axis), axis=2).max() for axis in (0, 1)]
    return grid.reshape(-1, 3), float(max(steps))


@dataclass(frozen=True, eq=False)
class Nearest:
    """Each point's distance to the nearest face and that face (-1: none), and per face and
    group whether a point of the group lies on it."""

    distance: np.ndarray
    face: np.ndarray
    touched: np.ndarray


def network_distances(
    faces: Sequence[TopoDS_Face],
    points: np.ndarray,
    group: np.ndarray | None = None,
    recheck: float = RECHECK_MM,
    touch: float = TOUCH_MM,
) -> Nearest:
    """Distance of each point to the nearest face, located on the faces' surfaces, and per
    face and group whether a point of that ``group`` (-1: none) lies on it (within
    ``touch``). Lengths in the faces' units (``recheck`` and ``touch`` in mm by default).

    Every point is measured on every face that could be nearest (its nearest grid sample
    within the face's grid step of the best distance so far): on a whole B-spline face
    (NURBS too) by vectorised local projection, which gives a point of the face, so the
    distance is never too small (points still farther than ``recheck`` are then looked for
    globally); on any other face (a cap's plane within its outline) by OCCT's extrema.
    """
    grids = [_face_grid(f) for f in faces]
    near = np.array([cKDTree(g).query(points)[0] for g, _ in grids]).reshape(len(faces), -1)
    steps = np.array([step for _, step in grids])
    nets = [_whole_net(f) for f in faces]
    best = np.full(len(points), np.inf)
    owner = np.full(len(points), -1)
    group = np.zeros(len(points), int) if group is None else group
    touched = np.zeros((len(faces), max(int(group.max(initial=-1)) + 1, 1)), bool)
    for k in np.argsort(near.min(axis=1)):
        todo = np.flatnonzero(near[k] - steps[k] <= best)
        if len(todo):
            net = nets[k]
            dist = (
                project_points(net, points[todo]).distance
                if net is not None
                else np.array([face_distance(faces[k], p) for p in points[todo]])
            )
            better = dist < best[todo]
            best[todo[better]] = dist[better]
            owner[todo[better]] = k
            on = todo[(dist <= touch) & (group[todo] >= 0)]
            touched[k, group[on]] = True
    locators: dict[int, Locator] = {}
    for i in np.flatnonzero(best > recheck):
        for k in np.flatnonzero(near[:, i] - steps <= best[i]):
            if nets[k] is not None:  # the other faces' distances are exact already
                locator = locators.setdefault(int(k), Locator(BRep_Tool.Surface_s(faces[k])))
                dist = locator.distance(points[i])
                if dist < best[i]:
                    best[i], owner[i] = dist, k
    return Nearest(best, owner, touched)


def _whole_net(face: TopoDS_Face) -> SurfaceNet | None:
    """The pole net of a face that is a whole non-periodic B-spline surface (rational or
    not), which the vectorised projection takes; None for any other face (planes,
    periodic, and trimmed faces, whose surface reaches beyond them)."""
    surface = BRep_Tool.Surface_s(face)
    if not isinstance(surface, Geom_BSplineSurface) or (
        surface.IsUPeriodic() or surface.IsVPeriodic()
    ):
        return None
    u0, u1, v0, v1 = surface.Bounds()
    whole = face_area(BRepBuilderAPI_MakeFace(surface, u0, u1, v0, v1, 1e-7).Face())
    if abs(face_area(face) - whole) > TRIMMED_SHARE * whole:
        return None
    return to_net(surface)


def face_distance(face: TopoDS_Face, point: np.ndarray) -> float:
    """Distance from ``point`` to the face itself, within its boundary (OCCT's extrema)."""
    vertex = BRepBuilderAPI_MakeVertex(gp_Pnt(*map(float, point))).Vertex()
    extrema = BRepExtrema_DistShapeShape(vertex, face)
    return float(extrema.Value()) if extrema.IsDone() else np.inf
