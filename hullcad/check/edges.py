"""The sewn shell's edges: samples along them, gaps and normal angles across shared
edges, free edges as open boundary or gaps, and which angles are smooth (G1) or sharp."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np
from OCP.BRep import BRep_Tool
from OCP.BRepAdaptor import BRepAdaptor_Curve, BRepAdaptor_Curve2d, BRepAdaptor_Surface
from OCP.BRepLib import BRepLib
from OCP.BRepLProp import BRepLProp_SLProps
from OCP.BRepTools import BRepTools
from OCP.GCPnts import GCPnts_AbscissaPoint
from OCP.Geom import Geom_Curve
from OCP.GeomAdaptor import GeomAdaptor_Curve
from OCP.TopAbs import TopAbs_REVERSED
from OCP.TopoDS import TopoDS_Edge, TopoDS_Face
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from hullcad.check.curve_index import CurveIndex, curve_index, nearest, on_curves
from hullcad.check.design_curves import NetworkCurves
from hullcad.check.figures import SingularNode, singular_nodes
from hullcad.check.intent import SharpEdges
from hullcad.tolerance import (
    ALONGSIDE_MM,
    BOUNDARY_MM,
    G1_DEG,
    ON_NETWORK_MM,
    SHARP_DEG,
    SINGULAR_REACH,
)

#: samples per edge at least; one more per SAMPLE_STEP of the shell's diagonal, up to the max
EDGE_SAMPLES = 8
SAMPLE_STEP = 0.01
MAX_EDGE_SAMPLES = 200
#: a shell edge lies along a network edge when their unit tangents agree this well
ALONG_COS = 0.9
#: an edge's end is a face's corner within this share of the face's parameter box
CORNER_SHARE = 1e-7


EdgeKind = Literal["shared", "boundary", "gap", "overused"]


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


def sample_count(edge: TopoDS_Edge, diagonal: float) -> int:
    """Samples for an edge: EDGE_SAMPLES, plus one per SAMPLE_STEP of the diagonal it runs."""
    length = GCPnts_AbscissaPoint.Length_s(BRepAdaptor_Curve(edge))
    extra = int(length / (SAMPLE_STEP * diagonal)) if diagonal > 0 else 0
    return min(EDGE_SAMPLES + extra, MAX_EDGE_SAMPLES)


def edge_points(edge: TopoDS_Edge, n: int) -> np.ndarray:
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
    #: the edge's ends where both faces have a corner and their normals differ by more
    #: than G1_DEG (no tangent plane there, see SingularNode), reaching SINGULAR_REACH of
    #: the edge's length
    singular: tuple[SingularNode, ...] = ()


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
        angle = _angle(sides, float(t))
        if angle is None:
            continue
        angles.append(angle)
        points.append(curve.Value(float(t)).Coord())
        tangents.append(curve.DN(float(t), 1).Coord())
        params.append(float(t))
    reach = SINGULAR_REACH * edge_length(edge)
    singular = []
    for t in (t0, t1):
        angle = _angle(sides, t) if all(_at_corner(c2, f, t) for c2, _, f in sides) else None
        if angle is not None and angle > G1_DEG:
            singular.append(SingularNode.at(curve.Value(t).Coord(), angle, reach))
    return Across(
        np.array(gaps),
        np.array(angles),
        np.array(points).reshape(-1, 3),
        np.array(tangents).reshape(-1, 3),
        np.array(params),
        tuple(singular),
    )


def _angle(
    sides: list[tuple[BRepAdaptor_Curve2d, BRepAdaptor_Surface, TopoDS_Face]], t: float
) -> float | None:
    """The angle (degrees) between the two faces' outward normals at edge parameter ``t``,
    or None where either is undefined."""
    normals = [_face_normal(s, f, *c2.Value(t).Coord()) for c2, s, f in sides]
    if normals[0] is None or normals[1] is None:
        return None
    return float(np.degrees(np.arccos(np.clip(normals[0] @ normals[1], -1.0, 1.0))))


def _at_corner(pcurve: BRepAdaptor_Curve2d, face: TopoDS_Face, t: float) -> bool:
    """Whether the edge's point at ``t`` is a corner of the face's parameter box."""
    u0, u1, v0, v1 = BRepTools.UVBounds_s(face)
    u, v = pcurve.Value(t).Coord()
    near = CORNER_SHARE * max(u1 - u0, v1 - v0)
    return min(abs(u - u0), abs(u - u1)) <= near and min(abs(v - v0), abs(v - v1)) <= near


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


def edge_length(edge: TopoDS_Edge) -> float:
    """The edge's length (mm)."""
    return GCPnts_AbscissaPoint.Length_s(BRepAdaptor_Curve(edge))


def network_halves(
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


@dataclass(frozen=True)
class Angles:
    """Normal angles across smooth edges and across chines and knuckles (degrees), and
    the singular nodes on smooth edges (their reach left out of the smooth angles)."""

    smooth: np.ndarray
    sharp: np.ndarray
    singular: tuple[SingularNode, ...]


def g1_angles(
    shared: list[tuple[TopoDS_Edge, list[int], Across]],
    net: NetworkCurves | None,
    half: np.ndarray | None = None,
    designed: SharpEdges | None = None,
) -> Angles:
    """Normal angles across smooth edges and across chines and knuckles. Within one half
    of the network's surface (``half``) the network says which edges are chines; where it
    meets its mirror image or other faces (caps) the corner is designed; between other
    faces an edge is sharp where its normals turn by more than SHARP_DEG along most of it.
    Without a network, the file's design intent (``designed``) says where edges are sharp."""
    smooth: list[np.ndarray] = []
    sharp: list[np.ndarray] = []
    singular: list[SingularNode] = []
    for edge, fs, acr in shared:
        on = _sharp_samples(edge, fs, acr, net, half, designed)
        loose = np.zeros(len(on), dtype=bool)
        for node in acr.singular:
            off = np.linalg.norm(acr.points - node.point_mm, axis=1)
            if not len(on) or on[np.argmin(off)]:
                continue  # on a chine or knuckle: a corner by design
            if net is not None:
                node = replace(node, reach_mm=_network_reach(net, acr.points[np.argmin(off)]))
            loose |= off < node.reach_mm
            singular.append(node)
        smooth.append(acr.angles[~on & ~loose])
        sharp.append(acr.angles[on])
    return Angles(
        np.concatenate([np.empty(0), *smooth]),
        np.concatenate([np.empty(0), *sharp]),
        singular_nodes(singular),
    )


def _network_reach(net: NetworkCurves, point: np.ndarray) -> float:
    """SINGULAR_REACH of the network edge that ``point`` (next to a singular node) lies on:
    the reach the conversion lets its patches turn within (mm)."""
    _, e, _ = nearest(net.edges, point)
    curve, first, last = net.edges.pieces[e]
    return round(
        SINGULAR_REACH * GCPnts_AbscissaPoint.Length_s(GeomAdaptor_Curve(curve, first, last)), 3
    )


def _sharp_samples(
    edge: TopoDS_Edge,
    fs: list[int],
    acr: Across,
    net: NetworkCurves | None,
    half: np.ndarray | None,
    designed: SharpEdges | None,
) -> np.ndarray:
    """Which of a shared edge's angle samples are on a chine or knuckle (see g1_angles)."""
    if net is None and designed is not None:
        return np.asarray(designed.at(edge, edge_piece(edge), acr.params), dtype=bool)
    a, b = half[fs] if half is not None else (0, 0)
    if a != b:
        return np.ones(len(acr.angles), dtype=bool)
    if net is None or a < 0:
        typical = float(np.median(acr.angles)) if len(acr.angles) else 0.0
        return np.full(len(acr.angles), typical > SHARP_DEG)
    return np.array(
        [_on_sharp(net, p, t) for p, t in zip(acr.points, acr.tangents, strict=True)], dtype=bool
    ).reshape(-1)


def free_findings(
    free: list[tuple[TopoDS_Edge, list[int]]], diagonal: float, net: NetworkCurves | None
) -> list[EdgeFinding]:
    """Each free edge as open boundary or gap (sized)."""
    if not free:
        return []
    index = curve_index([edge_piece(e) for e, _ in free])
    out = []
    for k, (edge, fs) in enumerate(free):
        pts = edge_points(edge, sample_count(edge, diagonal))
        is_gap, gap = _free_edge_finding(k, pts, index, net)
        kind: EdgeKind = "gap" if is_gap else "boundary"
        out.append(EdgeFinding(edge_points(edge, 24), kind, tuple(fs), gap=gap))
    return out


def edge_piece(edge: TopoDS_Edge) -> tuple[Geom_Curve, float, float]:
    """The edge's 3D curve (located; built from a pcurve if missing) and parameter range."""
    curve = BRep_Tool.Curve_s(edge, 0.0, 0.0)
    if curve is None:
        BRepLib.BuildCurve3d_s(edge)
        curve = BRep_Tool.Curve_s(edge, 0.0, 0.0)
    adaptor = BRepAdaptor_Curve(edge)
    return curve, adaptor.FirstParameter(), adaptor.LastParameter()
