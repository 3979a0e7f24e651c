"""Caps that close a half-hull shell into a solid: deck, transom, bow end and centre plane.

The open boundary of a half hull is one loop of free edges: some lie in the centre plane
y = 0 (keel, stem, stern), the others (sheer, transom) do not. Each of those is closed by
projecting it along y onto the centre plane: a cap between the edge and its projection. A
run of such edges lying in one plane gets one plane face bounded by the hull's very edges,
the two rulings at its ends and a straight centreline; otherwise each edge gets the ruled
face (``BRepFill::Face``) between it and its projection, so a sheer that rises is closed by
a deck flat athwartships at sheer height. The centre-plane cap is the plane face bounded by
the loop's centre-plane edges and the projections, the same edge objects the other caps use.
Caps and hull are sewn into one closed shell and made a solid whose volume is measured.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from OCP.BRep import BRep_Tool
from OCP.BRepAdaptor import BRepAdaptor_Curve
from OCP.BRepBuilderAPI import (
    BRepBuilderAPI_Copy,
    BRepBuilderAPI_MakeEdge,
    BRepBuilderAPI_MakeFace,
    BRepBuilderAPI_MakeSolid,
    BRepBuilderAPI_MakeVertex,
    BRepBuilderAPI_MakeWire,
)
from OCP.BRepFill import BRepFill
from OCP.BRepLib import BRepLib
from OCP.collections import IndexedMap_TopoDS_Shape_TopTools_ShapeMapHasher as ShapeMap
from OCP.Geom import Geom_BSplineCurve, Geom_TrimmedCurve
from OCP.GeomConvert import GeomConvert
from OCP.gp import gp_Pnt
from OCP.TopAbs import TopAbs_FORWARD, TopAbs_SHELL
from OCP.TopExp import TopExp
from OCP.TopoDS import TopoDS, TopoDS_Edge, TopoDS_Face, TopoDS_Shape, TopoDS_Vertex

from hullcad.errors import HullcadError
from hullcad.exchange.shell import SewResult, check_valid, mirror_y, sew, shell_volume
from hullcad.exchange.topology import as_topods, free_edges, shape_faces

#: points sampled along an edge to tell whether it lies in the centre plane
SAMPLES = 11
CENTRE_PLANE = "centre_plane"


class CloseError(HullcadError):
    """The shell's open boundary cannot be capped into a closed solid."""


@dataclass(frozen=True)
class Cap:
    """One cap face and what it closes (``deck``, ``bottom``, ``transom``, ``bow`` or
    ``centre_plane``)."""

    name: str
    face: TopoDS_Face


@dataclass(frozen=True)
class Closed:
    """A closed solid: the sewn closed shell, the solid, its face names and its checks."""

    sewn: SewResult
    solid: TopoDS_Shape
    names: list[str]
    caps: list[Cap]
    #: enclosed volume in model units cubed (positive: the solid is oriented outwards)
    volume: float
    valid: bool
    free: int

    @property
    def cap_counts(self) -> dict[str, int]:
        """Cap faces by name."""
        counts: dict[str, int] = {}
        for cap in self.caps:
            counts[cap.name] = counts.get(cap.name, 0) + 1
        return counts


@dataclass(frozen=True)
class _Step:
    """One free edge walked along the loop: ``start`` -> ``end`` in walking order."""

    edge: TopoDS_Edge
    start: TopoDS_Vertex
    end: TopoDS_Vertex


def _point(vertex: TopoDS_Vertex) -> np.ndarray:
    return np.array(BRep_Tool.Pnt_s(vertex).Coord())


def _samples(edge: TopoDS_Edge, n: int = SAMPLES) -> np.ndarray:
    curve = BRepAdaptor_Curve(edge)
    ts = np.linspace(curve.FirstParameter(), curve.LastParameter(), n)
    return np.array([curve.Value(float(t)).Coord() for t in ts])


class _Index:
    """Shapes to small integers (OCCT shapes have no Python hash)."""

    def __init__(self) -> None:
        self._map = ShapeMap()

    def __call__(self, shape: TopoDS_Shape) -> int:
        return self._map.Add(shape)


def boundary_loops(shell: TopoDS_Shape) -> list[list[_Step]]:
    """The free edges of ``shell`` chained into closed loops, each edge walked once."""
    edges = free_edges(shell)
    index = _Index()
    at: dict[int, list[int]] = {}
    vertices: dict[int, TopoDS_Vertex] = {}
    ends: list[tuple[TopoDS_Vertex, TopoDS_Vertex]] = []
    for i, edge in enumerate(edges):
        first, last = TopExp.FirstVertex_s(edge, True), TopExp.LastVertex_s(edge, True)
        ends.append((first, last))
        for v in (first, last):
            at.setdefault(index(v), []).append(i)
            vertices[index(v)] = v
    for key, uses in at.items():
        if len(uses) != 2:
            where = np.round(_point(vertices[key]), 4)
            raise CloseError(
                f"open boundary is not a simple loop: {len(uses)} free edges meet at {where}"
            )
    loops: list[list[_Step]] = []
    used = [False] * len(edges)
    for seed in range(len(edges)):
        if used[seed]:
            continue
        loop: list[_Step] = []
        i, start = seed, ends[seed][0]
        while not used[i]:
            used[i] = True
            first, last = ends[i]
            end = last if index(first) == index(start) else first
            loop.append(_Step(edges[i], start, end))
            start = end
            i = next(j for j in at[index(end)] if j != i)
        if index(loop[-1].end) != index(loop[0].start):
            raise CloseError("open boundary does not close into a loop")
        loops.append(loop)
    return loops


def _projected_curve(edge: TopoDS_Edge) -> Geom_BSplineCurve:
    """The edge's curve as a B-spline over the edge's range, with every pole moved to y = 0.

    Setting y to zero is an affine map, so the B-spline is exactly the projection."""
    adaptor = BRepAdaptor_Curve(edge)
    a, b = adaptor.FirstParameter(), adaptor.LastParameter()
    curve = BRep_Tool.Curve_s(edge, a, b)  # located: this overload applies the location
    spline = GeomConvert.CurveToBSplineCurve_s(Geom_TrimmedCurve(curve, a, b))
    for i in range(1, spline.NbPoles() + 1):
        p = spline.Pole(i)
        spline.SetPole(i, gp_Pnt(p.X(), 0.0, p.Z()))
    return spline


class _Capper:
    """Builds the caps of one loop, sharing projected vertices, rulings and centrelines."""

    def __init__(self, tolerance: float, z_mid: float, x_mid: float) -> None:
        self.tolerance = tolerance
        self.z_mid, self.x_mid = z_mid, x_mid
        self.index = _Index()
        self.projected: dict[int, TopoDS_Vertex] = {}
        self.rulings: dict[int, TopoDS_Edge] = {}

    def on_centre(self, points: np.ndarray) -> bool:
        return bool(np.abs(points[:, 1]).max() <= self.tolerance)

    def project(self, vertex: TopoDS_Vertex) -> TopoDS_Vertex:
        """The vertex on the centre plane below ``vertex`` (itself when it is on it)."""
        key = self.index(vertex)
        if key not in self.projected:
            x, y, z = _point(vertex)
            self.projected[key] = (
                vertex
                if abs(y) <= self.tolerance
                else BRepBuilderAPI_MakeVertex(gp_Pnt(x, 0.0, z)).Vertex()
            )
        return self.projected[key]

    def ruling(self, vertex: TopoDS_Vertex) -> TopoDS_Edge | None:
        """The straight edge from ``vertex`` to its projection, None when they coincide."""
        below = self.project(vertex)
        if below.IsSame(vertex):
            return None
        key = self.index(vertex)
        if key not in self.rulings:
            self.rulings[key] = BRepBuilderAPI_MakeEdge(vertex, below).Edge()
        return self.rulings[key]

    def role(self, step: _Step) -> str:
        """What the cap below ``step`` closes, from the direction of its chord in x-z."""
        p, q = _point(step.start), _point(step.end)
        middle = _samples(step.edge, 3)[1]
        if abs(q[0] - p[0]) >= abs(q[2] - p[2]):
            return "deck" if middle[2] >= self.z_mid else "bottom"
        return "transom" if middle[0] <= self.x_mid else "bow"

    def plane_cap(self, run: Sequence[_Step]) -> tuple[list[TopoDS_Face], list[TopoDS_Edge]]:
        """One plane face under ``run`` if it and its closure lie in a plane, else nothing."""
        start, end = self.project(run[0].start), self.project(run[-1].end)
        if start.IsSame(end):
            return [], []
        centreline = BRepBuilderAPI_MakeEdge(start, end).Edge()
        wire = BRepBuilderAPI_MakeWire()
        for edge in (
            *(s.edge for s in run),
            self.ruling(run[-1].end),
            centreline,
            self.ruling(run[0].start),
        ):
            if edge is not None:
                wire.Add(edge)
        if not wire.IsDone():
            return [], []
        face = BRepBuilderAPI_MakeFace(wire.Wire(), True)
        if not face.IsDone():
            return [], []
        return [face.Face()], [centreline]

    def ruled_caps(self, run: Sequence[_Step]) -> tuple[list[TopoDS_Face], list[TopoDS_Edge]]:
        """Per edge, the ruled face between it and its projection on the centre plane."""
        faces, centreline = [], []
        for step in run:
            forward = TopoDS.Edge(step.edge.Oriented(TopAbs_FORWARD))
            first = TopExp.FirstVertex_s(forward)
            last = TopExp.LastVertex_s(forward)
            below = BRepBuilderAPI_MakeEdge(
                _projected_curve(forward), self.project(first), self.project(last)
            )
            if not below.IsDone():  # the edge runs athwartships: its projection is a point
                continue
            faces.append(BRepFill.Face_s(forward, below.Edge()))
            centreline.append(below.Edge())
        return faces, centreline

    def caps(self, loop: Sequence[_Step], centre_plane: bool) -> list[Cap]:
        """The caps of one loop: runs off the centre plane, then the centre plane itself."""
        centre = [self.on_centre(_samples(s.edge)) for s in loop]
        if all(centre):
            raise CloseError("the open boundary lies in the centre plane: nothing to close")
        # start the walk where a run begins: after a centre-plane edge, or where the role
        # changes, so that no run is cut in two where the loop closes
        roles = [None if c else self.role(s) for s, c in zip(loop, centre, strict=True)]
        shift = next((i for i in range(len(loop)) if roles[i - 1] != roles[i]), 0)
        loop, centre = list(loop[shift:]) + list(loop[:shift]), centre[shift:] + centre[:shift]
        roles = roles[shift:] + roles[:shift]
        caps: list[Cap] = []
        plane_edges: list[TopoDS_Edge] = []
        i = 0
        while i < len(loop):
            if centre[i]:
                plane_edges.append(loop[i].edge)
                i += 1
                continue
            name, j = roles[i], i
            while j < len(loop) and roles[j] == name:
                j += 1
            run = loop[i:j]
            faces, centreline = self.plane_cap(run)
            if not faces:
                faces, centreline = self.ruled_caps(run)
            caps += [Cap(str(name), f) for f in faces]
            plane_edges += centreline
            i = j
        if centre_plane:
            caps.append(Cap(CENTRE_PLANE, self.centre_face(plane_edges)))
        return caps

    def centre_face(self, edges: Sequence[TopoDS_Edge]) -> TopoDS_Face:
        """The plane face in y = 0 bounded by ``edges`` (in walking order)."""
        wire = BRepBuilderAPI_MakeWire()
        for edge in edges:
            wire.Add(edge)
            if not wire.IsDone():
                raise CloseError(f"centre-plane boundary breaks ({wire.Error().name})")
        face = BRepBuilderAPI_MakeFace(wire.Wire(), True)
        if not face.IsDone():
            raise CloseError(f"no centre-plane cap ({face.Error().name})")
        return face.Face()


def caps_of(shell: TopoDS_Shape, tolerance: float, *, centre_plane: bool = True) -> list[Cap]:
    """Cap faces closing the open boundary of a half-hull ``shell`` (port side, y >= 0).

    ``tolerance``: how far from y = 0 an edge may stray and still lie in the centre plane.
    Without ``centre_plane`` the centre-plane cap is left out (the mirrored half closes it).
    """
    shell = as_topods(shell)
    loops = boundary_loops(shell)
    if not loops:
        raise CloseError("the shell has no open boundary to close")
    points = np.concatenate([_samples(s.edge) for loop in loops for s in loop])
    low, high = points.min(axis=0), points.max(axis=0)
    if low[1] < -tolerance:
        raise CloseError("the open boundary reaches y < 0: closing needs a port half (y >= 0)")
    capper = _Capper(tolerance, 0.5 * (low[2] + high[2]), 0.5 * (low[0] + high[0]))
    return [cap for loop in loops for cap in capper.caps(loop, centre_plane)]


def starboard(name: str) -> str:
    """The name of the mirror image of a port face."""
    return f"{name}_stbd"


def close(
    shell: TopoDS_Shape, names: Sequence[str], tolerance: float, *, mirror: bool = False
) -> Closed:
    """Close the half-hull ``shell`` (faces named by ``names``) into a solid.

    With ``mirror`` the starboard half (hull and caps mirrored in y = 0, names from
    :func:`starboard`) closes the centre plane instead of a cap.
    """
    shell = BRepBuilderAPI_Copy(as_topods(shell)).Shape()  # the caps add pcurves to its edges
    caps = caps_of(shell, tolerance, centre_plane=not mirror)
    faces = shape_faces(shell) + [c.face for c in caps]
    labels = list(names) + [c.name for c in caps]
    if len(labels) != len(faces):
        raise ValueError(f"{len(names)} names for {len(faces) - len(caps)} faces")
    if mirror:
        faces += [f for face in faces for f in shape_faces(mirror_y(face))]
        labels += [starboard(n) for n in labels]
    sewn = sew(faces, tolerance)
    if sewn.shape.ShapeType() != TopAbs_SHELL:
        raise CloseError("hull and caps do not sew into one shell")
    maker = BRepBuilderAPI_MakeSolid(TopoDS.Shell(sewn.shape))
    if not maker.IsDone():
        raise CloseError("no solid from the closed shell")
    solid = maker.Solid()
    BRepLib.OrientClosedSolid_s(solid)
    return Closed(
        sewn=sewn,
        solid=solid,
        names=_names_on(solid, sewn, labels),
        caps=caps,
        volume=shell_volume(solid),
        valid=check_valid(solid),
        free=len(free_edges(solid)),
    )


def _names_on(solid: TopoDS_Shape, sewn: SewResult, labels: Sequence[str]) -> list[str]:
    """``labels`` (per sewn input face) in :func:`shape_faces` order of ``solid``."""
    index = ShapeMap()
    for face in shape_faces(sewn.shape):
        index.Add(face)
    names = sewn.face_names(labels)
    return [names[k - 1] if (k := index.FindIndex(f)) else "" for f in shape_faces(solid)]
