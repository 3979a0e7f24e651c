"""Check a hull shell file as a receiving system reads it: topology, gaps, tangency and fit.

:func:`check_file` reads an IGES, STEP or BREP file with OCC in millimetres, sews its faces
without healing (``BRepBuilderAPI_Sewing`` at :data:`SEW_MM`) and measures what an
ISO/PAS 26183 style data-quality check looks at: free edges (on the open boundary, or gaps),
edges of three or more faces, the gap along shared edges, the angle between the two faces'
normals across them, tiny edges, narrow and degenerate faces, ``BRepCheck_Analyzer`` findings
and, given the network, how far the designer's points are from the faces.
:class:`CheckReport` holds the figures graded by a gate (:data:`GATES`).

BREP files have no unit: they are taken in the network's model unit when a network is given
(``convert`` writes them so), else in millimetres.
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, Literal

import numpy as np
from OCP.Bnd import Bnd_Box
from OCP.BRep import BRep_Tool
from OCP.BRepAdaptor import BRepAdaptor_Curve, BRepAdaptor_Curve2d, BRepAdaptor_Surface
from OCP.BRepBndLib import BRepBndLib
from OCP.BRepBuilderAPI import (
    BRepBuilderAPI_MakeFace,
    BRepBuilderAPI_MakeVertex,
    BRepBuilderAPI_Transform,
)
from OCP.BRepCheck import BRepCheck_Analyzer
from OCP.BRepExtrema import BRepExtrema_DistShapeShape
from OCP.BRepGProp import BRepGProp
from OCP.BRepLib import BRepLib
from OCP.BRepLProp import BRepLProp_SLProps
from OCP.collections import (
    IndexedDataMap_TopoDS_Shape_List_TopoDS_Shape_TopTools_ShapeMapHasher as EdgeFaceMap,
)
from OCP.collections import IndexedMap_TopoDS_Shape_TopTools_ShapeMapHasher as ShapeMap
from OCP.GCPnts import GCPnts_AbscissaPoint
from OCP.Geom import Geom_BSplineSurface, Geom_Curve
from OCP.GeomAPI import GeomAPI_ProjectPointOnCurve
from OCP.gp import gp_Ax2, gp_Dir, gp_Pnt, gp_Trsf
from OCP.GProp import GProp_GProps
from OCP.TopAbs import TopAbs_EDGE, TopAbs_FACE, TopAbs_REVERSED
from OCP.TopExp import TopExp
from OCP.TopoDS import TopoDS, TopoDS_Edge, TopoDS_Face, TopoDS_Iterator, TopoDS_Shape
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from hullcad.check.intent import SharpEdges, missing_faces
from hullcad.check.locate import RECHECK_MM, Locator
from hullcad.check.shape import shape_figures
from hullcad.exchange import faces_of, read_shape, sew
from hullcad.exchange.design import Design, read_design
from hullcad.exchange.read import BREP_SUFFIXES
from hullcad.network import Faces, Network, read_network
from hullcad.network import faces_of as network_faces
from hullcad.surface.bspline import SurfaceNet, to_net
from hullcad.surface.continuity import is_sharp
from hullcad.surface.curves import SideCurves
from hullcad.surface.patch import snapped
from hullcad.surface.project import project as project_points
from hullcad.threads import one_blas_thread
from hullcad.tolerance import ENVELOPE_MM, FIT_MM, G1_DEG, LEAN_MM, Tolerances

#: sewing tolerance (mm): faces closer than this along an edge are joined, nothing is healed
SEW_MM = 1e-3
#: with a network, a free edge this close to the open-boundary curves (the designer's) is on
#: the open boundary: patch sides are lean curves within LEAN_MM of them
BOUNDARY_MM = max(1e-3, 2.0 * LEAN_MM)
#: without a network, a free edge with another free edge this close alongside is a gap
ALONGSIDE_MM = 1.0
#: without a network, a shared edge whose normals turn by more than this (the median along
#: it, so that a local defect does not make a smooth edge a chine) is a chine or knuckle
SHARP_DEG = 20.0
#: with a network, a shell edge this close to (and along) a network edge lies on it
ON_NETWORK_MM = max(0.01, 2.0 * LEAN_MM)
#: with a network, a face this close to one of its points off the open boundary is part of
#: the designed surface (the fit tolerance); other faces (caps) meet it at a designed angle
TOUCH_MM = FIT_MM
#: edges shorter than this are tiny
TINY_MM = 0.01
#: faces with 2 * area / perimeter below this are narrow
NARROW_MM = 0.01
#: faces with less area than this (mm^2) are degenerate
ZERO_AREA_MM2 = 1e-4
#: samples per edge at least; one more per SAMPLE_STEP of the shell's diagonal, up to the max
EDGE_SAMPLES = 8
SAMPLE_STEP = 0.01
MAX_EDGE_SAMPLES = 200
#: grid of samples per face (each way) for choosing candidate faces near a network point
FACE_GRID = 10
#: a B-spline face whose area differs from its whole surface's by more than this share is
#: trimmed: network points are measured on the face itself, not on its surface
TRIMMED_SHARE = 1e-6
#: samples per curve in a :class:`CurveIndex`
CURVE_SAMPLES = 64
#: a shell edge lies along a network edge when their unit tangents agree this well
ALONG_COS = 0.9

Gate = Literal["strict", "pdq"]
#: (field, "<=" or "==", limit) per gate; a figure not measured (None: no network, no
#: design intent in the file; or absent from the values graded) is not graded
GATES: dict[str, tuple[tuple[str, str, float], ...]] = {
    "strict": (
        ("max_gap_mm", "<=", Tolerances.gap_mm),
        ("g1_smooth_max_deg", "<=", G1_DEG),
        ("free_edges_gaps", "==", 0),
        ("overused_edges", "==", 0),
        ("brepcheck_errors", "==", 0),
        ("missing_faces", "==", 0),
        ("network_max_mm", "<=", FIT_MM),
        # with a network (None, and not graded, without one)
        ("curve_max_mm", "<=", FIT_MM),
        ("envelope_mm", "<=", ENVELOPE_MM),
    ),
    "pdq": (
        ("max_gap_mm", "<=", 0.01),
        ("g1_smooth_max_deg", "<=", 3.0),
        ("tiny_edges", "==", 0),
        ("overused_edges", "==", 0),
        ("free_edges_gaps", "==", 0),
        ("missing_faces", "==", 0),
    ),
}

#: the report field that names what a gated count counts
DETAILS = {"missing_faces": "missing_face_names"}

EdgeKind = Literal["shared", "boundary", "gap", "overused"]


@dataclass(frozen=True)
class CheckReport:
    """The figures of one check (lengths in mm, angles in degrees) and the gate's verdict."""

    faces: int
    expected_faces: int | None
    missing_faces: int | None
    free_edges_open_boundary: int
    free_edges_gaps: int
    overused_edges: int
    max_gap_mm: float
    g1_smooth_max_deg: float
    g1_smooth_p95_deg: float
    g1_sharp_min_deg: float | None
    tiny_edges: int
    narrow_faces: int
    degenerate_patches: int
    brepcheck_errors: int
    network_max_mm: float | None
    network_rms_mm: float | None
    missing_face_names: tuple[str, ...]
    sharp_edges_from: str
    #: with a network: the designer's splines between their points, and the lines'
    #: envelope (:mod:`hullcad.check.shape`)
    curve_max_mm: float | None
    envelope_mm: float | None
    gate: str
    passed: bool

    @property
    def failures(self) -> list[str]:
        """The gate's criteria this shell fails, one readable line each."""
        return gate_failures(self.as_dict(), self.gate)

    def as_dict(self) -> dict[str, Any]:
        """The report's fields, in order."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def to_json(self) -> str:
        """The report as a JSON object."""
        return json.dumps(self.as_dict(), indent=2)


#: the report's keys, in order (the JSON object's too)
FIELDS: tuple[str, ...] = tuple(f.name for f in fields(CheckReport))


def gate_failures(values: dict[str, Any], gate: str) -> list[str]:
    """The criteria of ``gate`` that ``values`` fail, as ``"name = value (must be <= limit)"``."""
    if gate not in GATES:
        raise ValueError(f"gate must be one of {', '.join(GATES)}, not {gate!r}")
    out = []
    for name, op, limit in GATES[gate]:
        value = values.get(name)
        if value is None:  # not measured (absent: a report that does not measure it)
            continue
        ok = value <= limit if op == "<=" else value == limit
        if not ok:
            which = values.get(DETAILS.get(name, ""))
            named = f": {', '.join(which)}" if which else ""
            out.append(f"{name} = {value:.6g} (must be {op} {limit:g}){named}")
    return out


@dataclass(frozen=True, eq=False)
class EdgeFinding:
    """One edge of the sewn shell: points along it (mm), what it is, the faces using it, if
    shared the normal angle (degrees) at each point, and if a gap its size."""

    points: np.ndarray
    kind: EdgeKind
    faces: tuple[int, ...]
    angles: np.ndarray = field(default_factory=lambda: np.empty(0))
    #: for a gap, how far it is from where it should meet (mm)
    gap: float = 0.0

    @property
    def angle(self) -> float | None:
        """The worst normal angle along the edge, if measured."""
        return float(self.angles.max()) if len(self.angles) else None


@dataclass(frozen=True, eq=False)
class Inspection:
    """The sewn shell (mm), its measured figures and per-edge findings; graded by a gate."""

    path: str
    shell: TopoDS_Shape
    measures: dict[str, Any]
    edges: tuple[EdgeFinding, ...]

    def report(self, gate: Gate = "strict") -> CheckReport:
        """The figures graded by ``gate``."""
        failures = gate_failures(self.measures, gate)
        return CheckReport(**self.measures, gate=gate, passed=not failures)


@dataclass(frozen=True, eq=False)
class CurveIndex:
    """Curve pieces ``(curve, first, last)`` in mm, densely sampled in a k-d tree."""

    pieces: tuple[tuple[Geom_Curve, float, float], ...]
    owner: np.ndarray
    tree: cKDTree
    spacing: np.ndarray


def curve_index(pieces: Sequence[tuple[Geom_Curve, float, float]]) -> CurveIndex:
    """A nearest-curve index over ``pieces`` (at least one)."""
    samples, owner, spacing = [], [], []
    for k, (curve, a, b) in enumerate(pieces):
        pts = np.array([curve.Value(float(t)).Coord() for t in np.linspace(a, b, CURVE_SAMPLES)])
        samples.append(pts)
        owner.append(np.full(len(pts), k))
        spacing.append(float(np.linalg.norm(np.diff(pts, axis=0), axis=1).max()))
    return CurveIndex(
        tuple(pieces), np.concatenate(owner), cKDTree(np.vstack(samples)), np.array(spacing)
    )


def project(piece: tuple[Geom_Curve, float, float], point: np.ndarray) -> tuple[float, float]:
    """Distance from ``point`` to a curve piece and the parameter of the nearest point."""
    curve, a, b = piece
    p = gp_Pnt(*map(float, point))
    best = min((p.Distance(curve.Value(t)), t) for t in (a, b))
    proj = GeomAPI_ProjectPointOnCurve(p, curve, a, b)
    if proj.NbPoints() and proj.LowerDistance() < best[0]:
        best = (proj.LowerDistance(), proj.LowerDistanceParameter())
    return best


def nearest(index: CurveIndex, point: np.ndarray, exclude: int = -1) -> tuple[float, int, float]:
    """Distance to the nearest piece (other than ``exclude``), its index and parameter there.

    Pieces are candidates when their nearest sample is within the nearest sample distance
    plus both pieces' sample spacings; each candidate is projected on exactly.
    """
    k = min(len(index.owner), 4 * CURVE_SAMPLES)
    dists, rows = index.tree.query(point, k=k)
    dists, rows = np.atleast_1d(dists), np.atleast_1d(rows)
    near: dict[int, float] = {}
    for d, row in zip(dists, rows, strict=True):
        c = int(index.owner[row])
        if c != exclude and c not in near:
            near[c] = float(d)
    if not near:
        return np.inf, -1, 0.0
    first = min(near, key=near.__getitem__)
    reach = near[first] + index.spacing[first]
    best = (np.inf, -1, 0.0)
    for c, d in near.items():
        if d <= reach + index.spacing[c]:
            dist, t = project(index.pieces[c], point)
            if dist < best[0]:
                best = (dist, c, t)
    return best


@dataclass(frozen=True, eq=False)
class NetworkCurves:
    """A network in mm for the checks: its faces, edge and open-boundary curves, its points,
    and where the designed surface ends (its half's boundary, mirrored with it)."""

    faces: Faces
    edges: CurveIndex
    sharp: tuple[bool, ...]
    boundary: CurveIndex | None
    points: np.ndarray
    #: which of ``points`` lie off the half network's open boundary
    inner: np.ndarray
    #: which half each point belongs to: 0 the network's, 1 its mirror image
    half: np.ndarray
    rim: CurveIndex | None
    #: a point this close to the open boundary (mm) is on it: node points are only
    #: within the network's point tolerance of the snapped curves
    near_mm: float


def network_curves(network: Network) -> NetworkCurves:
    """The side curve of every network edge and of its open boundary, scaled to mm; which
    network points lie off the open boundary."""
    found = network_faces(network)
    graph = found.graph
    sides = SideCurves(snapped(graph), lean=0.0)
    mm = network.tolerances.mm_per_unit
    pieces = []
    for e in graph.edges:
        curve = sides.side(e.curve, e.first, e.last).Copy()
        curve.Scale(gp_Pnt(0.0, 0.0, 0.0), mm)
        pieces.append((curve, curve.FirstParameter(), curve.LastParameter()))
    on_boundary = sorted({d >> 1 for loop in found.boundaries for d in loop})
    boundary = curve_index([pieces[e] for e in on_boundary]) if on_boundary else None
    points = np.vstack([np.asarray(pc.points, float) for pc in network.polycurves]) * mm
    sharp = tuple(is_sharp(found, e.id) for e in graph.edges)
    near_mm = max(BOUNDARY_MM, network.tolerances.to_mm(network.tolerances.point))
    inner = ~on_curves(boundary, points, near_mm)
    half = np.zeros(len(points), int)
    index = curve_index(pieces)
    return NetworkCurves(found, index, sharp, boundary, points, inner, half, boundary, near_mm)


def mirrored(net: NetworkCurves) -> NetworkCurves:
    """The network with its mirror image in the centre plane y = 0, for a file holding both
    halves: the curves in the centre plane are then no longer on the open boundary."""
    plane = gp_Ax2(gp_Pnt(0.0, 0.0, 0.0), gp_Dir(0.0, 1.0, 0.0))

    def image(piece: tuple[Geom_Curve, float, float]) -> tuple[Geom_Curve, float, float]:
        curve = piece[0].Copy()
        curve.Mirror(plane)
        return curve, piece[1], piece[2]

    def both(pieces: Sequence[tuple[Geom_Curve, float, float]]) -> CurveIndex | None:
        return curve_index([*pieces, *map(image, pieces)]) if pieces else None

    def off_centre(index: CurveIndex) -> list[tuple[Geom_Curve, float, float]]:
        off = np.zeros(len(index.pieces), bool)
        np.logical_or.at(off, index.owner, np.abs(index.tree.data[:, 1]) > net.near_mm)
        return [p for p, keep in zip(index.pieces, off, strict=True) if keep]

    return NetworkCurves(
        net.faces,
        curve_index([*net.edges.pieces, *map(image, net.edges.pieces)]),
        net.sharp + net.sharp,
        both(off_centre(net.boundary)) if net.boundary is not None else None,
        np.vstack([net.points, net.points * np.array([1.0, -1.0, 1.0])]),
        np.concatenate([net.inner, net.inner]),
        np.concatenate([net.half, net.half + 1]),
        both(net.rim.pieces) if net.rim is not None else None,
        net.near_mm,
    )


def on_curves(index: CurveIndex | None, points: np.ndarray, within: float) -> np.ndarray:
    """Which points lie within ``within`` (mm) of the indexed curves."""
    on = np.zeros(len(points), bool)
    if index is None or not len(points):
        return on
    # a sample farther than the spacing plus the tolerance proves a point off the curves
    sampled = index.tree.query(points)[0]
    for i in np.flatnonzero(sampled <= index.spacing.max() + within):
        on[i] = nearest(index, points[i])[0] <= within
    return on


def _as_network(network: Network | str | os.PathLike[str] | None) -> Network | None:
    """``network`` itself, or read from its path."""
    if network is None or isinstance(network, Network):
        return network
    return read_network(Path(network))


def read_mm(path: str | os.PathLike[str], network: Network | None = None) -> TopoDS_Shape:
    """The shape of an IGES/STEP/BREP file in mm (BREP in the network's unit, else mm)."""
    if Path(path).suffix.lower() not in BREP_SUFFIXES:
        return read_shape(path, "MM")
    shape = read_shape(path)
    mm = network.tolerances.mm_per_unit if network is not None else 1.0
    if mm == 1.0:
        return shape
    trsf = gp_Trsf()
    trsf.SetScale(gp_Pnt(0.0, 0.0, 0.0), mm)
    return BRepBuilderAPI_Transform(shape, trsf, True).Shape()


def _edge_uses(shape: TopoDS_Shape, faces: list[TopoDS_Face]) -> list[tuple[TopoDS_Edge, list]]:
    """Each non-degenerate edge with the indices (into ``faces``) of the faces using it."""
    index = ShapeMap()
    for face in faces:
        index.Add(face)
    ancestors = EdgeFaceMap()
    TopExp.MapShapesAndAncestors_s(shape, TopAbs_EDGE, TopAbs_FACE, ancestors)
    out = []
    for i in range(1, ancestors.Extent() + 1):
        edge = TopoDS.Edge(ancestors.FindKey(i))
        if not BRep_Tool.Degenerated_s(edge):
            out.append((edge, [index.FindIndex(f) - 1 for f in ancestors.FindFromIndex(i)]))
    return out


def _diagonal(shape: TopoDS_Shape) -> float:
    """The diagonal of the shape's bounding box."""
    box = Bnd_Box()
    BRepBndLib.Add_s(shape, box)
    return box.CornerMin().Distance(box.CornerMax())


def _sample_count(edge: TopoDS_Edge, diagonal: float) -> int:
    """Samples for an edge: EDGE_SAMPLES, plus one per SAMPLE_STEP of the diagonal it runs."""
    length = GCPnts_AbscissaPoint.Length_s(BRepAdaptor_Curve(edge))
    extra = int(length / (SAMPLE_STEP * diagonal)) if diagonal > 0 else 0
    return min(EDGE_SAMPLES + extra, MAX_EDGE_SAMPLES)


def _edge_points(edge: TopoDS_Edge, n: int) -> np.ndarray:
    """``n`` points (n, 3) at even parameter steps along ``edge``, ends included."""
    curve = BRepAdaptor_Curve(edge)
    ts = np.linspace(curve.FirstParameter(), curve.LastParameter(), n)
    return np.array([curve.Value(float(t)).Coord() for t in ts])


def _face_normal(
    surface: BRepAdaptor_Surface, face: TopoDS_Face, u: float, v: float
) -> np.ndarray | None:
    """The face's outward (orientation-aware) unit normal at (u, v), or None if undefined."""
    props = BRepLProp_SLProps(surface, u, v, 1, 1e-9)
    if not props.IsNormalDefined():
        return None
    n = np.array(props.Normal().Coord())
    return -n if face.Orientation() == TopAbs_REVERSED else n


@dataclass(frozen=True)
class Across:
    """Gaps at samples along a shared edge, and normal angles at points between them."""

    gaps: np.ndarray
    angles: np.ndarray
    points: np.ndarray
    tangents: np.ndarray
    #: the edge curve's parameter at each angle's point
    params: np.ndarray


def across(edge: TopoDS_Edge, a: TopoDS_Face, b: TopoDS_Face, n: int) -> Across:
    """Distance of the edge's 3D curve to each face at its pcurves (n samples, ends included)
    and the angle between the faces' normals at the n - 1 points between samples."""
    curve = BRepAdaptor_Curve(edge)
    t0, t1 = curve.FirstParameter(), curve.LastParameter()
    ts = np.linspace(t0, t1, n)
    mids = 0.5 * (ts[1:] + ts[:-1])
    sides = [(BRepAdaptor_Curve2d(edge, f), BRepAdaptor_Surface(f), f) for f in (a, b)]
    gaps = []
    for t in ts:
        p = curve.Value(float(t))
        gaps.append(max(s.Value(*c2.Value(float(t)).Coord()).Distance(p) for c2, s, _ in sides))
    angles, points, tangents, params = [], [], [], []
    for t in mids:
        normals = [_face_normal(s, f, *c2.Value(float(t)).Coord()) for c2, s, f in sides]
        if normals[0] is None or normals[1] is None:
            continue
        cos = float(np.clip(normals[0] @ normals[1], -1.0, 1.0))
        angles.append(float(np.degrees(np.arccos(cos))))
        points.append(curve.Value(float(t)).Coord())
        tangents.append(curve.DN(float(t), 1).Coord())
        params.append(float(t))
    return Across(
        np.array(gaps),
        np.array(angles),
        np.array(points).reshape(-1, 3),
        np.array(tangents).reshape(-1, 3),
        np.array(params),
    )


def _on_sharp(net: NetworkCurves, point: np.ndarray, tangent: np.ndarray) -> bool:
    """Whether ``point`` lies on, and runs along, a network edge that is a chine or knuckle."""
    dist, e, t = nearest(net.edges, point)
    if e < 0 or dist > ON_NETWORK_MM or not net.sharp[e]:
        return False
    along = np.array(net.edges.pieces[e][0].DN(t, 1).Coord())
    norms = np.linalg.norm(along) * np.linalg.norm(tangent)
    return norms > 0 and abs(along @ tangent) / norms >= ALONG_COS


def _free_edge_finding(
    k: int, points: np.ndarray, free: CurveIndex, net: NetworkCurves | None
) -> tuple[bool, float]:
    """Whether free edge ``k`` (sampled at ``points``) is a gap, and its gap (mm) if so."""
    others = np.array([nearest(free, p, exclude=k)[0] for p in points])
    if net is None:
        inner = others[1:-1] if len(others) > 2 else others
        if np.all(inner <= ALONGSIDE_MM):
            return True, float(others[np.isfinite(others)].max(initial=0.0))
        return False, 0.0
    to_boundary = (
        np.array([nearest(net.boundary, p)[0] for p in points])
        if net.boundary is not None
        else np.full(len(points), np.inf)
    )
    if np.all(to_boundary <= BOUNDARY_MM):
        return False, 0.0
    gap = np.minimum(others, to_boundary)
    return True, float(gap[np.isfinite(gap)].max(initial=0.0))


def _edge_length(edge: TopoDS_Edge) -> float:
    """The edge's length (mm)."""
    return GCPnts_AbscissaPoint.Length_s(BRepAdaptor_Curve(edge))


def _face_flaws(face: TopoDS_Face) -> tuple[bool, bool]:
    """Whether a face is narrow (2 * area / perimeter < NARROW_MM) and whether degenerate."""
    area = _area(face)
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
        children = TopoDS_Iterator(s)
        ok = True
        while children.More() and ok:
            ok = analyzer.IsValid(children.Value())
            children.Next()
        count += ok
    return count


def _face_grid(face: TopoDS_Face) -> tuple[np.ndarray, float]:
    """FACE_GRID x FACE_GRID points on the face and the largest step between neighbours."""
    s = BRepAdaptor_Surface(face)
    us = np.linspace(s.FirstUParameter(), s.LastUParameter(), FACE_GRID)
    vs = np.linspace(s.FirstVParameter(), s.LastVParameter(), FACE_GRID)
    grid = np.array([[s.Value(float(u), float(v)).Coord() for v in vs] for u in us])
    steps = [np.linalg.norm(np.diff(grid, axis=axis), axis=2).max() for axis in (0, 1)]
    return grid.reshape(-1, 3), float(max(steps))


def network_distances(
    faces: list[TopoDS_Face], points: np.ndarray, group: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Distance (mm) of each point to the nearest face, located on the faces' surfaces, and
    per face and group whether a point of that ``group`` (-1: none) lies on it (TOUCH_MM).

    Every point is measured on every face that could be nearest (its nearest grid sample
    within the face's grid step of the best distance so far): on a polynomial B-spline face
    by vectorised local projection, which gives a point of the face, so the distance is
    never too small (points still farther than RECHECK_MM are then looked for globally); on
    any other face (a cap's plane within its outline, NURBS) by OCCT's extrema.
    """
    grids = [_face_grid(f) for f in faces]
    near = np.array([cKDTree(g).query(points)[0] for g, _ in grids]).reshape(len(faces), -1)
    steps = np.array([step for _, step in grids])
    nets = [_polynomial_net(f) for f in faces]
    best = np.full(len(points), np.inf)
    group = np.zeros(len(points), int) if group is None else group
    touched = np.zeros((len(faces), max(int(group.max(initial=-1)) + 1, 1)), bool)
    for k in np.argsort(near.min(axis=1)):
        todo = np.flatnonzero(near[k] - steps[k] <= best)
        if len(todo):
            net = nets[k]
            dist = (
                project_points(net, points[todo]).distance
                if net is not None
                else np.array([_face_distance(faces[k], p) for p in points[todo]])
            )
            best[todo] = np.minimum(best[todo], dist)
            on = todo[(dist <= TOUCH_MM) & (group[todo] >= 0)]
            touched[k, group[on]] = True
    locators: dict[int, Locator] = {}
    for i in np.flatnonzero(best > RECHECK_MM):
        for k in np.flatnonzero(near[:, i] - steps <= best[i]):
            if nets[k] is not None:  # the other faces' distances are exact already
                locator = locators.setdefault(int(k), Locator(BRep_Tool.Surface_s(faces[k])))
                best[i] = min(best[i], locator.distance(points[i]))
    return best, touched


def _polynomial_net(face: TopoDS_Face) -> SurfaceNet | None:
    """The pole net of a face that is a whole polynomial, non-periodic B-spline surface,
    which the vectorised projection takes; None for any other face (planes, NURBS,
    periodic, and trimmed faces, whose surface reaches beyond them)."""
    surface = BRep_Tool.Surface_s(face)
    if not isinstance(surface, Geom_BSplineSurface) or (
        surface.IsURational()
        or surface.IsVRational()
        or surface.IsUPeriodic()
        or surface.IsVPeriodic()
    ):
        return None
    u0, u1, v0, v1 = surface.Bounds()
    whole = _area(BRepBuilderAPI_MakeFace(surface, u0, u1, v0, v1, 1e-7).Face())
    if abs(_area(face) - whole) > TRIMMED_SHARE * whole:
        return None
    return to_net(surface)


def _area(face: TopoDS_Face) -> float:
    """The face's area (mm2)."""
    props = GProp_GProps()
    BRepGProp.SurfaceProperties_s(face, props)
    return abs(props.Mass())


def _face_distance(face: TopoDS_Face, point: np.ndarray) -> float:
    """Distance from ``point`` to the face itself, within its boundary (OCCT's extrema)."""
    vertex = BRepBuilderAPI_MakeVertex(gp_Pnt(*map(float, point))).Vertex()
    extrema = BRepExtrema_DistShapeShape(vertex, face)
    return float(extrema.Value()) if extrema.IsDone() else np.inf


def _holds_both_halves(shape: TopoDS_Shape, net: NetworkCurves) -> bool:
    """Whether the shell reaches across the centre plane as far as the half network spans
    it: a file with the mirror image too (``--mirror``)."""
    box = Bnd_Box()
    BRepBndLib.Add_s(shape, box)
    half_breadth = float(net.points[:, 1].max())
    return net.points[:, 1].min() >= -net.near_mm and -box.CornerMin().Y() > 0.5 * half_breadth


def _network_surface(
    count: int,
    shared: list[tuple[TopoDS_Edge, list[int], Across]],
    touched: np.ndarray,
    net: NetworkCurves,
) -> np.ndarray | None:
    """Which half of the network's surface each face belongs to (0, 1 its mirror image, -1
    neither: caps): a face a point of that half off its open boundary lies on, and the faces
    joined to it across edges off that boundary (a cut region's quads). None when no point
    lies on any face (then the network says nothing about the faces)."""
    if not touched.any():
        return None
    rows, cols = [], []
    for _, fs, acr in shared:
        inside = acr.points[1:-1] if len(acr.points) > 2 else acr.points
        if not on_curves(net.rim, inside, net.near_mm).all():
            rows.append(fs[0])
            cols.append(fs[1])
    joins = coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(count, count))
    _, component = connected_components(joins, directed=False)
    half = np.full(count, -1)
    for h in range(touched.shape[1] - 1, -1, -1):  # the network's own half wins a tie
        half[np.isin(component, component[touched[:, h]])] = h
    return half


def _g1(
    shared: list[tuple[TopoDS_Edge, list[int], Across]],
    net: NetworkCurves | None,
    half: np.ndarray | None = None,
    designed: SharpEdges | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Normal angles across smooth edges and across chines and knuckles. Within one half
    of the network's surface (``half``) the network says which edges are chines; where it
    meets its mirror image or other faces (caps) the corner is designed; between other
    faces an edge is sharp where its normals turn by more than SHARP_DEG along most of it.
    Without a network, the file's design intent (``designed``) says where edges are sharp."""
    smooth: list[float] = []
    sharp: list[float] = []
    for edge, fs, acr in shared:
        if net is None and designed is not None:
            on = designed.at(edge, _edge_piece(edge), acr.params)
            sharp.extend(acr.angles[on].tolist())
            smooth.extend(acr.angles[~on].tolist())
            continue
        a, b = half[fs] if half is not None else (0, 0)
        if a != b:
            sharp.extend(acr.angles.tolist())
            continue
        if net is None or a < 0:
            typical = float(np.median(acr.angles)) if len(acr.angles) else 0.0
            (sharp if typical > SHARP_DEG else smooth).extend(acr.angles.tolist())
            continue
        for angle, p, t in zip(acr.angles, acr.points, acr.tangents, strict=True):
            (sharp if _on_sharp(net, p, t) else smooth).append(float(angle))
    return np.array(smooth), np.array(sharp)


def _free_findings(
    free: list[tuple[TopoDS_Edge, list[int]]], diagonal: float, net: NetworkCurves | None
) -> list[EdgeFinding]:
    """Each free edge as open boundary or gap (sized)."""
    if not free:
        return []
    index = curve_index([_edge_piece(e) for e, _ in free])
    out = []
    for k, (edge, fs) in enumerate(free):
        pts = _edge_points(edge, _sample_count(edge, diagonal))
        is_gap, gap = _free_edge_finding(k, pts, index, net)
        kind: EdgeKind = "gap" if is_gap else "boundary"
        out.append(EdgeFinding(_edge_points(edge, 24), kind, tuple(fs), gap=gap))
    return out


@one_blas_thread
def inspect_shape(
    shape: TopoDS_Shape,
    network: Network | str | os.PathLike[str] | None = None,
    path: str = "<shape>",
    design: Design | None = None,
) -> Inspection:
    """Sew ``shape`` (in mm) without healing and measure it; ``network`` for the fit figures,
    ``design`` (the file's face names and intent) for the faces it must hold and, without
    a network, for which edges are sharp."""
    net_model = _as_network(network)
    net = network_curves(net_model) if net_model is not None else None
    sewn = sew(faces_of(shape), SEW_MM)
    faces = faces_of(sewn.shape)
    uses = _edge_uses(sewn.shape, faces)
    diagonal = _diagonal(sewn.shape)
    if net is not None and _holds_both_halves(sewn.shape, net):
        net = mirrored(net)
    shared: list[tuple[TopoDS_Edge, list[int], Across]] = []
    findings: list[EdgeFinding] = []
    free = [(e, fs) for e, fs in uses if len(fs) == 1]
    for edge, fs in uses:
        if len(fs) == 2 and fs[0] != fs[1]:
            acr = across(edge, faces[fs[0]], faces[fs[1]], _sample_count(edge, diagonal))
            shared.append((edge, fs, acr))
            findings.append(EdgeFinding(acr.points, "shared", tuple(fs), acr.angles))
        elif len(fs) > 2:
            findings.append(EdgeFinding(_edge_points(edge, 24), "overused", tuple(fs)))
    loose = _free_findings(free, diagonal, net)
    findings.extend(loose)
    gaps = [float(acr.gaps.max(initial=0.0)) for _, _, acr in shared]
    gaps += [f.gap for f in loose if f.kind == "gap"]
    gap_count = sum(f.kind == "gap" for f in loose)
    distances, half = None, None
    if net is not None:
        group = np.where(net.inner, net.half, -1)
        distances, touched = network_distances(faces, net.points, group)
        half = _network_surface(len(faces), shared, touched, net)
    intent = design.intent if design is not None else None
    designed = SharpEdges(intent) if intent is not None else None
    smooth, sharp = _g1(shared, net, half, designed)
    flaws = [_face_flaws(f) for f in faces]
    missing, lacking = (
        missing_faces(intent, design.names, len(faces_of(shape)))
        if intent is not None and design is not None
        else (None, [])
    )
    measures: dict[str, Any] = {
        "faces": len(faces),
        "expected_faces": len(intent.faces) if intent is not None else None,
        "missing_faces": missing,
        "free_edges_open_boundary": len(free) - gap_count,
        "free_edges_gaps": gap_count,
        "overused_edges": sewn.multiple,
        "max_gap_mm": max(gaps, default=0.0),
        "g1_smooth_max_deg": float(smooth.max()) if len(smooth) else 0.0,
        "g1_smooth_p95_deg": float(np.percentile(smooth, 95)) if len(smooth) else 0.0,
        "g1_sharp_min_deg": float(sharp.min()) if len(sharp) else None,
        "tiny_edges": sum(_edge_length(e) < TINY_MM for e, _ in uses),
        "narrow_faces": sum(narrow for narrow, _ in flaws),
        "degenerate_patches": sum(degenerate for _, degenerate in flaws),
        "brepcheck_errors": brepcheck_errors(sewn.shape),
        "network_max_mm": float(distances.max()) if distances is not None else None,
        "network_rms_mm": float(np.sqrt(np.mean(distances**2))) if distances is not None else None,
        "missing_face_names": tuple(lacking),
        "sharp_edges_from": "network" if net is not None else "file" if designed else "angle",
        "curve_max_mm": None,
        "envelope_mm": None,
    }
    if net_model is not None:
        both = net is not None and net.half.max(initial=0) > 0
        measures.update(shape_figures(faces, net_model, both_halves=both).measures())
    return Inspection(path, sewn.shape, measures, tuple(findings))


def _edge_piece(edge: TopoDS_Edge) -> tuple[Geom_Curve, float, float]:
    """The edge's 3D curve (located; built from a pcurve if missing) and parameter range."""
    curve = BRep_Tool.Curve_s(edge, 0.0, 0.0)
    if curve is None:
        BRepLib.BuildCurve3d_s(edge)
        curve = BRep_Tool.Curve_s(edge, 0.0, 0.0)
    adaptor = BRepAdaptor_Curve(edge)
    return curve, adaptor.FirstParameter(), adaptor.LastParameter()


def inspect_file(
    path: str | os.PathLike[str], network: Network | str | os.PathLike[str] | None = None
) -> Inspection:
    """Read ``path`` in mm and inspect it (with the face names and design intent an IGES or
    STEP file carries); raises ExchangeError for an unreadable file."""
    net_model = _as_network(network)
    if Path(path).suffix.lower() in BREP_SUFFIXES:
        return inspect_shape(read_mm(path, net_model), net_model, str(path))
    design = read_design(path)
    return inspect_shape(design.shape, net_model, str(path), design)


def check_file(
    path: str | os.PathLike[str],
    network: Network | str | os.PathLike[str] | None = None,
    gate: Gate = "strict",
) -> CheckReport:
    """Check an IGES/STEP/BREP hull file (against its network, if given) by ``gate``."""
    if gate not in GATES:
        raise ValueError(f"gate must be one of {', '.join(GATES)}, not {gate!r}")
    return inspect_file(path, network).report(gate)
