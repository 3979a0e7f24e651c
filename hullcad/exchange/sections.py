"""The curves ``slice`` takes off a hull shell, with OCCT: plane cuts, the free boundary and
knuckle lines, each as a :class:`Trace` (a run of OCCT edges, sampled), and their crossings
found exactly on the OCCT curves.

Cuts meet each face's surface with a plane x, y or z = c (``GeomAPI_IntSS``; the boolean
section, ``BRepAlgoAPI_Section``, takes seconds a plane on dense surfaces), kept inside the
face. The boundary is the
shell's free edges (one face), knuckle lines its edges between two faces whose normals differ
by more than a set angle along most of the edge. Edges are chained at shared end points (a
node where three or more meet ends the chains there).

Points: each edge is sampled by ``GCPnts_TangentialDeflection`` so that a chord is within
``chord`` of the curve and turns by at most ``angle`` from the next; crossings are roots of
``coordinate - c`` on the OCCT curve between two samples (Brent's method), so both curves of a
crossing get the same point, exact to the curves' own tolerance.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from OCP.BRep import BRep_Tool
from OCP.BRepAdaptor import BRepAdaptor_Curve, BRepAdaptor_Curve2d, BRepAdaptor_Surface
from OCP.BRepClass import BRepClass_FaceClassifier
from OCP.BRepLProp import BRepLProp_SLProps
from OCP.GCPnts import GCPnts_TangentialDeflection
from OCP.Geom import Geom_Plane
from OCP.GeomAdaptor import GeomAdaptor_Curve
from OCP.GeomAPI import GeomAPI_IntSS, GeomAPI_ProjectPointOnCurve
from OCP.gp import gp_Dir, gp_Pln, gp_Pnt
from OCP.ShapeAnalysis import ShapeAnalysis_Surface
from OCP.TopAbs import TopAbs_IN, TopAbs_ON, TopAbs_REVERSED
from OCP.TopoDS import TopoDS_Edge, TopoDS_Face, TopoDS_Shape
from scipy.optimize import brentq, minimize_scalar

from hullcad.exchange.read import quiet
from hullcad.exchange.topology import edge_faces, edges_of, shape_faces
from hullcad.network.graph import _cluster as cluster

AXES = "xyz"
#: marks the end of a run of edges that closes on itself (see :func:`chains`)
_CLOSED = None


@dataclass(frozen=True, eq=False)
class Piece:
    """One OCCT edge of a trace, run from parameter ``a`` to ``b`` (``a > b``: backwards)."""

    curve: Any
    a: float
    b: float
    #: exact end points where the piece was cut off its curve (at a face's edge), if it was
    start: np.ndarray | None = None
    end: np.ndarray | None = None

    def at(self, t: float) -> np.ndarray:
        return np.array(self.curve.Value(t).Coord())

    def ends(self) -> tuple[np.ndarray, np.ndarray]:
        p = self.start if self.start is not None else self.at(self.a)
        q = self.end if self.end is not None else self.at(self.b)
        return p, q

    def reversed(self) -> Piece:
        return Piece(self.curve, self.b, self.a, self.end, self.start)


@dataclass(frozen=True, eq=False)
class Trace:
    """A curve taken off the shell: what it is, its edges and its sampled points.

    ``kind`` is ``"cut"`` (``axis`` and ``level`` say which plane), ``"boundary"`` or
    ``"knuckle"``. ``points[k]`` lies on ``pieces[piece[k]]`` at parameter ``param[k]``.
    """

    kind: str
    pieces: tuple[Piece, ...]
    points: np.ndarray
    piece: np.ndarray
    param: np.ndarray
    axis: int = -1
    level: float = 0.0
    #: how far the curve may stray from the chord between two samples
    chord: float = 0.0

    @property
    def closed(self) -> bool:
        return bool(np.linalg.norm(self.points[0] - self.points[-1]) <= 1e-12)

    def roots(self, axis: int, level: float) -> list[np.ndarray]:
        """The points where the trace crosses the plane ``axis`` = ``level``, exact on its
        curves (a sample on the plane counts once). Between two samples on one side the curve
        strays at most ``chord`` from their chord, so where the chord comes that near the
        plane the curve may cross it twice unseen (a waterline grazing a buttock): there the
        curve's extreme point is found and, past the plane, both roots around it."""
        f = self.points[:, axis] - level
        out: list[np.ndarray] = [self.points[k] for k in np.flatnonzero(f == 0.0)]
        for k in np.flatnonzero(np.sign(f[1:]) * np.sign(f[:-1]) < 0):
            g, lo, hi = self._span(k, axis, level)
            if hi > lo and g(lo) * g(hi) < 0:
                out.append(self._root(g, lo, hi, k))
            else:  # the samples are not the curve's own (an exact end put in): on the chord
                w = f[k] / (f[k] - f[k + 1])
                out.append(self.points[k] + w * (self.points[k + 1] - self.points[k]))
        same_side = np.sign(f[1:]) * np.sign(f[:-1]) > 0
        near = np.minimum(np.abs(f[1:]), np.abs(f[:-1])) <= self.chord
        for k in np.flatnonzero(same_side & near):
            out.extend(self._grazing(k, axis, level, float(np.sign(f[k]))))
        return out

    def _span(self, k: int, axis: int, level: float) -> tuple[Any, float, float]:
        """``coordinate - level`` along the curve between samples ``k`` and ``k + 1``, and
        that stretch's parameter bounds: a segment runs on the piece of its far end (from that
        piece's start when the segment begins at the shared end of the piece before)."""
        piece = self.pieces[self.piece[k + 1]]
        same = self.piece[k] == self.piece[k + 1]
        t0, t1 = (self.param[k] if same else piece.a), self.param[k + 1]

        def g(t: float) -> float:
            return float(piece.curve.Value(t).Coord()[axis] - level)

        return g, float(min(t0, t1)), float(max(t0, t1))

    def _root(self, g: Any, lo: float, hi: float, k: int) -> np.ndarray:
        piece = self.pieces[self.piece[k + 1]]
        return piece.at(brentq(g, lo, hi, xtol=1e-14, rtol=1e-15))

    def _grazing(self, k: int, axis: int, level: float, side: float) -> list[np.ndarray]:
        """The two roots between samples ``k`` and ``k + 1`` (both on ``side`` of the plane)
        where the curve dips across it and back, else none."""
        g, lo, hi = self._span(k, axis, level)
        if not hi > lo or side * g(lo) <= 0 or side * g(hi) <= 0:
            return []
        best = minimize_scalar(
            lambda t: side * g(t),
            bounds=(lo, hi),
            method="bounded",
            options={"xatol": 1e-12 * (hi - lo)},
        )
        t = float(best.x)
        if not side * g(t) < 0:
            return []
        return [self._root(g, lo, t, k), self._root(g, t, hi, k)]


def sampled(pieces: list[Piece], angle: float, chord: float) -> tuple[np.ndarray, ...]:
    """Points along ``pieces`` (shared ends once), each point's piece and parameter; a run
    ending in the closed mark returns to its first point exactly."""
    closed = bool(pieces) and pieces[-1] is _CLOSED
    pieces = [p for p in pieces if p is not _CLOSED]
    pts, owner, params = [], [], []
    for k, piece in enumerate(pieces):
        lo, hi = sorted((piece.a, piece.b))
        with quiet():
            gc = GCPnts_TangentialDeflection(piece.curve, lo, hi, angle, chord, 2, 1e-12)
        t = np.array([gc.Parameter(i) for i in range(1, gc.NbPoints() + 1)])
        if len(t) < 2:
            t = np.array([lo, hi])
        t = np.clip(t, lo, hi)
        if piece.a > piece.b:
            t = t[::-1]
        p = np.array([piece.curve.Value(float(v)).Coord() for v in t])
        first, last = piece.ends()
        p[0], p[-1] = first, last
        start = 1 if pts else 0
        pts.append(p[start:])
        owner.append(np.full(len(t) - start, k))
        params.append(t[start:])
    points = np.concatenate(pts)
    if closed:
        points[-1] = points[0]
    return points, np.concatenate(owner), np.concatenate(params)


def trace_of(
    pieces: list[Piece], kind: str, angle: float, chord: float, axis: int = -1, level: float = 0.0
) -> Trace:
    points, owner, params = sampled(pieces, angle, chord)
    kept = tuple(p for p in pieces if p is not _CLOSED)
    return Trace(kind, kept, points, owner, params, axis, level, chord)


def chains(edges: list[TopoDS_Edge], tolerance: float) -> list[list[Piece]]:
    """Edges joined end to end into runs (see :func:`link`)."""
    items = []
    for edge in edges:
        if BRep_Tool.Degenerated_s(edge):
            continue
        curve = BRepAdaptor_Curve(edge)
        items.append(Piece(curve, curve.FirstParameter(), curve.LastParameter()))
    return link(items, tolerance)


def link(items: list[Piece], tolerance: float) -> list[list[Piece]]:
    """Pieces joined end to end into runs; a run ends where other than two pieces meet. A
    run that comes back to its start ends with the closed mark."""
    curves, ends = [], []
    for piece in items:
        p, q = piece.ends()
        if (
            np.linalg.norm(p - q) <= tolerance
            and _length(piece.curve, piece.a, piece.b) <= 2 * tolerance
        ):
            continue  # a sliver
        curves.append(piece)
        ends.extend([p, q])
    if not curves:
        return []
    labels = cluster(np.array(ends), tolerance)
    m = len(curves)
    node_edges: dict[int, list[int]] = {}
    for e in range(m):
        for end in (0, 1):
            node_edges.setdefault(int(labels[2 * e + end]), []).append(2 * e + end)
    used = np.zeros(m, dtype=bool)
    runs: list[list[Piece]] = []

    def walk(start_end: int) -> list[Piece]:
        run: list[Piece] = []
        end = start_end
        first = labels[start_end]
        while True:
            e = end >> 1
            used[e] = True
            run.append(curves[e] if end & 1 == 0 else curves[e].reversed())
            far = labels[end ^ 1]
            nxt = [x for x in node_edges[int(far)] if not used[x >> 1]]
            if len(node_edges[int(far)]) != 2 or not nxt:
                if far == first and len(node_edges[int(far)]) == 2:
                    run.append(_CLOSED)
                return run
            end = nxt[0]

    # open runs start at nodes of one, three or more edges; what is left are closed loops
    for _, ends_here in sorted(node_edges.items()):
        if len(ends_here) == 2:
            continue
        for end in ends_here:
            if not used[end >> 1]:
                runs.append(walk(end))
    for e in range(m):
        if not used[e]:
            runs.append(walk(2 * e))
    return runs


def _length(curve: BRepAdaptor_Curve, a: float, b: float) -> float:
    t = np.linspace(a, b, 9)
    p = np.array([curve.Value(float(v)).Coord() for v in t])
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())


class Cutter:
    """Plane cuts of a shell, face by face: each face's surface meets the plane
    (``GeomAPI_IntSS``), and the curves are kept where they lie inside the face (cut at the
    points where the face's edges cross the plane, the middle of each part classified)."""

    def __init__(self, shape: TopoDS_Shape, tolerance: float, chord: float) -> None:
        self.tolerance = tolerance
        self.faces = shape_faces(shape)
        self.surfaces = [BRep_Tool.Surface_s(f) for f in self.faces]
        self.analysis = [ShapeAnalysis_Surface(s) for s in self.surfaces]
        self.edges: list[list[Trace]] = []
        for face in self.faces:
            runs = [[Piece(c, a, b)] for c, a, b in _face_edges(face)]  # noqa: E501
            self.edges.append([trace_of(r, "edge", np.radians(5.0), chord) for r in runs])

    def cut(self, axis: int, level: float) -> list[list[Piece]]:
        normal = [0.0, 0.0, 0.0]
        normal[axis] = 1.0
        origin = [0.0, 0.0, 0.0]
        origin[axis] = level
        plane = Geom_Plane(gp_Pln(gp_Pnt(*origin), gp_Dir(*normal)))
        items: list[Piece] = []
        for k, surface in enumerate(self.surfaces):
            with quiet():
                inter = GeomAPI_IntSS(surface, plane, 1e-7)
            if not inter.IsDone():
                continue
            crossings = [p for e in self.edges[k] for p in e.roots(axis, level)]
            for i in range(1, inter.NbLines() + 1):
                items.extend(self._inside(k, inter.Line(i), crossings))
        return link(items, self.tolerance)

    def _inside(self, k: int, curve: Any, crossings: list[np.ndarray]) -> list:
        a, b = curve.FirstParameter(), curve.LastParameter()
        params, at = [], {}
        for p in crossings:
            proj = GeomAPI_ProjectPointOnCurve(gp_Pnt(*map(float, p)), curve)
            if proj.NbPoints() and proj.LowerDistance() <= 10 * self.tolerance:
                t = proj.LowerDistanceParameter()
                params.append(t)
                at[t] = p
        if not (np.isfinite(a) and np.isfinite(b)):
            if len(params) < 2:
                return []
            a, b = min(params), max(params)
        cuts = sorted({a, b, *[t for t in params if a < t < b]})
        out = []
        adaptor = GeomAdaptor_Curve(curve)
        for t0, t1 in zip(cuts[:-1], cuts[1:], strict=True):
            if t1 - t0 <= 1e-12 * max(1.0, abs(t1)):
                continue
            mid = curve.Value(0.5 * (t0 + t1))
            uv = self.analysis[k].ValueOfUV(mid, self.tolerance)
            state = BRepClass_FaceClassifier(self.faces[k], uv, 1e-9).State()
            if state in (TopAbs_IN, TopAbs_ON):
                out.append(Piece(adaptor, t0, t1, at.get(t0), at.get(t1)))
        return out


def _face_edges(face: TopoDS_Face) -> list[tuple[Any, float, float]]:
    out = []
    for edge in edges_of(face):
        if BRep_Tool.Degenerated_s(edge):
            continue
        curve = BRepAdaptor_Curve(edge)
        out.append((curve, curve.FirstParameter(), curve.LastParameter()))
    return out


def boundary_edges(shape: TopoDS_Shape) -> list[TopoDS_Edge]:
    """The shell's free edges (used by one face)."""
    return [edge for edge, faces in edge_faces(shape) if len(faces) == 1]


def knuckle_edges(shape: TopoDS_Shape, angle_deg: float) -> list[TopoDS_Edge]:
    """Edges between two faces whose normals differ by more than ``angle_deg`` along most of
    the edge (the median of nine points)."""
    out = []
    for edge, faces in edge_faces(shape):
        if len(faces) != 2 or faces[0].IsSame(faces[1]):
            continue  # a free edge, or a seam of one face
        angles = [_dihedral(edge, faces, t) for t in np.linspace(0.1, 0.9, 9)]
        if float(np.median(angles)) > angle_deg:
            out.append(edge)
    return out


def _dihedral(edge: TopoDS_Edge, faces: list, fraction: float) -> float:
    """Angle (degrees) between the two faces' outward normals at a point of ``edge``."""
    normals = []
    for face in faces:
        curve2d = BRepAdaptor_Curve2d(edge, face)
        a, b = curve2d.FirstParameter(), curve2d.LastParameter()
        uv = curve2d.Value(a + fraction * (b - a))
        props = BRepLProp_SLProps(BRepAdaptor_Surface(face), uv.X(), uv.Y(), 1, 1e-9)
        if not props.IsNormalDefined():
            return 0.0
        n = np.array(props.Normal().Coord())
        if face.Orientation() == TopAbs_REVERSED:
            n = -n
        normals.append(n)
    cos = float(np.clip(normals[0] @ normals[1], -1.0, 1.0))
    return float(np.degrees(np.arccos(cos)))


def edge_runs(
    shape: TopoDS_Shape, kind: str, angle_deg: float, tolerance: float
) -> list[list[Piece]]:
    """Runs of the boundary (``kind="boundary"``) or knuckle (``"knuckle"``) edges."""
    edges = boundary_edges(shape) if kind == "boundary" else knuckle_edges(shape, angle_deg)
    return chains(edges, tolerance)
