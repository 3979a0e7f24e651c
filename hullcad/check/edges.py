"""The sewn shell's edges: samples along them, gaps and normal angles across shared
edges, free edges as open boundary or gaps, and which angles are smooth (G1) or sharp."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from OCP.BRep import BRep_Tool
from OCP.BRepAdaptor import BRepAdaptor_Curve, BRepAdaptor_Curve2d, BRepAdaptor_Surface
from OCP.BRepLib import BRepLib
from OCP.BRepLProp import BRepLProp_SLProps
from OCP.GCPnts import GCPnts_AbscissaPoint
from OCP.Geom import Geom_Curve
from OCP.TopAbs import TopAbs_REVERSED
from OCP.TopoDS import TopoDS_Edge, TopoDS_Face
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from hullcad.check.curve_index import CurveIndex, curve_index, nearest, on_curves
from hullcad.check.design_curves import NetworkCurves
from hullcad.check.intent import SharpEdges
from hullcad.tolerance import ALONGSIDE_MM, BOUNDARY_MM, ON_NETWORK_MM, SHARP_DEG

#: samples per edge at least; one more per SAMPLE_STEP of the shell's diagonal, up to the max
EDGE_SAMPLES = 8
SAMPLE_STEP = 0.01
MAX_EDGE_SAMPLES = 200
#: a shell edge lies along a network edge when their unit tangents agree this well
ALONG_COS = 0.9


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


def g1_angles(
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
            on = designed.at(edge, edge_piece(edge), acr.params)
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
