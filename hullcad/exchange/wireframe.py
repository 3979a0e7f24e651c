"""Designer's curves from CAD files, exact until sampled: the pieces every wireframe reader
hands on, the one sampling rule, and the IGES and STEP readers (through OCCT).

A :class:`WireCurve` is one curve as its file gives it (an IGES entity, a STEP wire or edge, a
Rhino curve, a DXF entity): its name and layer and its pieces in order, each a polyline or an
exact OCCT curve. :func:`sample` turns it into points:

* every chord between consecutive samples lies within ``sag`` of the curve and turns the
  tangent by at most ``SAMPLE_TURN_DEG`` (``GCPnts_TangentialDeflection``);
* the ends of every piece and the C0 knots of B-splines (breaks) are samples;
* a break where the tangent turns by more than ``KNUCKLE_DEG`` is a knuckle, and so is a
  joint of two pieces; a polyline's vertices are its samples, never knuckles;
* samples closer than ``gap`` to the one kept before are dropped (breaks are kept).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np
from OCP.BRepAdaptor import BRepAdaptor_Curve
from OCP.BRepTools import BRepTools_WireExplorer
from OCP.collections import IndexedMap_TopoDS_Shape_TopTools_ShapeMapHasher
from OCP.GCPnts import GCPnts_TangentialDeflection
from OCP.Geom import Geom_BSplineCurve, Geom_Curve
from OCP.GeomAbs import GeomAbs_BSplineCurve, GeomAbs_Line
from OCP.GeomAdaptor import GeomAdaptor_Curve
from OCP.gp import gp_Pnt
from OCP.TopAbs import TopAbs_EDGE, TopAbs_REVERSED, TopAbs_WIRE
from OCP.TopExp import TopExp_Explorer
from OCP.TopoDS import TopoDS, TopoDS_Edge, TopoDS_Shape

from hullcad.surface.curves import _double_array, _int_array, _pnt_array, from_numpy
from hullcad.tolerance import KNUCKLE_DEG, SAMPLE_TURN_DEG

#: the IGES curve entities read: circular arc, composite curve, conic arc, copious data,
#: line, parametric spline, rational B-spline curve
IGES_CURVES = (100, 102, 104, 106, 110, 112, 126)
#: OCCT refuses deflections below twice its confusion distance (1e-7)
MIN_SAG = 2e-7
#: IGES entities that structure a file (associativities, properties, colour, transforms,
#: views): not counted as left out
IGES_STRUCTURE = (124, 314, 402, 406, 410)


@dataclass(frozen=True)
class Piece:
    """One piece of a curve: an exact OCCT curve over ``[first, last]``, or a polyline."""

    curve: Geom_Curve | None = None
    first: float = 0.0
    last: float = 0.0
    polyline: np.ndarray | None = None

    def adaptor(self) -> GeomAdaptor_Curve:
        return GeomAdaptor_Curve(self.curve, self.first, self.last)


@dataclass(frozen=True)
class WireCurve:
    """A curve of a CAD file: its name and layer as the file gives them ('' if none), its
    pieces in order along it, and where it is in the file."""

    name: str
    layer: str
    pieces: tuple[Piece, ...]
    where: str = ""


@dataclass(frozen=True)
class Wireframe:
    """The curves of one file, in the file's own unit, and the millimetres in that unit
    (None when the file declares none)."""

    source: str
    curves: tuple[WireCurve, ...]
    file_mm: float | None
    skipped: dict[str, int] = field(default_factory=dict)


def polyline(points: np.ndarray) -> Piece:
    """A polyline piece through ``points`` (n, 3)."""
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    return Piece(polyline=pts)


def scaled(piece: Piece, factor: float) -> Piece:
    """The piece scaled about the origin (to millimetres)."""
    if piece.polyline is not None:
        return Piece(polyline=piece.polyline * factor)
    copy = piece.curve.Copy()
    copy.Scale(gp_Pnt(0.0, 0.0, 0.0), factor)
    return Piece(copy, piece.first, piece.last)


def bspline(
    poles: np.ndarray,
    weights: np.ndarray | None,
    knots: np.ndarray,
    multiplicities: np.ndarray,
    degree: int,
) -> Geom_BSplineCurve:
    """An OCCT B-spline (rational if ``weights``) from numpy arrays."""
    if weights is None:
        return from_numpy(poles, knots, multiplicities, degree)
    return Geom_BSplineCurve(
        _pnt_array(np.asarray(poles, dtype=float).reshape(-1, 3)),
        _double_array(weights),
        _double_array(knots),
        _int_array(multiplicities),
        int(degree),
    )


def flat_knots(flat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distinct knots and their multiplicities from a flat knot vector."""
    flat = np.asarray(flat, dtype=float)
    starts = np.r_[True, np.diff(flat) > 1e-12 * max(1.0, float(np.ptp(flat)))]
    index = np.flatnonzero(starts)
    return flat[index], np.diff(np.r_[index, len(flat)])


def _breaks(piece: Piece) -> list[float]:
    """Parameters of the piece's ends and of its C0 knots, in order."""
    ts = [piece.first, piece.last]
    curve = piece.curve
    if isinstance(curve, Geom_BSplineCurve) and curve.Degree() > 1:
        for i in range(1, curve.NbKnots() + 1):
            u = curve.Knot(i)
            if piece.first < u < piece.last and curve.Multiplicity(i) >= curve.Degree():
                ts.append(u)
    return sorted(set(ts))


def _tangent(adaptor: GeomAdaptor_Curve, t: float, side: int) -> np.ndarray:
    """Unit tangent at ``t`` from one side (-1 before, +1 after) of a possible break."""
    span = adaptor.LastParameter() - adaptor.FirstParameter()
    h = 1e-7 * span
    a = adaptor.Value(t - h if side < 0 else t).XYZ()
    b = adaptor.Value(t if side < 0 else t + h).XYZ()
    v = np.array(b.Subtracted(a).Coord())
    n = float(np.linalg.norm(v))
    return v / n if n > 0 else v


def _turn(a: np.ndarray, b: np.ndarray) -> float:
    """Angle between two unit tangents, degrees."""
    return math.degrees(math.acos(max(-1.0, min(1.0, float(np.dot(a, b))))))


def _exact(piece: Piece, sag: float, gap: float) -> tuple[list[np.ndarray], list[bool], bool]:
    """Samples of an exact piece, which of them are knuckles, and whether it is straight."""
    adaptor = piece.adaptor()
    degree_one = adaptor.GetType() == GeomAbs_Line or (
        adaptor.GetType() == GeomAbs_BSplineCurve and adaptor.BSpline().Degree() == 1
    )
    breaks = _breaks(piece)
    points: list[np.ndarray] = []
    knuckles: list[bool] = []
    for k, (t0, t1) in enumerate(zip(breaks[:-1], breaks[1:], strict=True)):
        if t1 - t0 <= 0:
            continue
        if degree_one and adaptor.GetType() == GeomAbs_BSplineCurve:
            span = _degree_one_vertices(adaptor.BSpline(), t0, t1)
        else:
            sampler = GCPnts_TangentialDeflection(
                GeomAdaptor_Curve(piece.curve, t0, t1),
                t0,
                t1,
                math.radians(SAMPLE_TURN_DEG),
                max(sag, MIN_SAG),
                2,
                1e-9,
                gap,
            )
            span = [sampler.Parameter(i) for i in range(1, sampler.NbPoints() + 1)]
        ts = sorted(set(span) | {t0, t1})
        start = 0 if k == 0 else 1
        if k > 0 and not degree_one:
            turn = _turn(_tangent(adaptor, t0, -1), _tangent(adaptor, t0, +1))
            knuckles[-1] = turn > KNUCKLE_DEG
        for t in ts[start:]:
            points.append(np.array(adaptor.Value(t).Coord()))
            knuckles.append(False)
    return points, knuckles, degree_one


def _degree_one_vertices(curve: Geom_BSplineCurve, t0: float, t1: float) -> list[float]:
    """The knots of a degree-1 B-spline within ``[t0, t1]``: its polyline's vertices."""
    return [curve.Knot(i) for i in range(1, curve.NbKnots() + 1) if t0 <= curve.Knot(i) <= t1]


def sample(curve: WireCurve, sag: float, gap: float) -> tuple[np.ndarray, tuple[bool, ...]]:
    """Points along ``curve`` by the rule of this module, and which of them are knuckles."""
    points: list[np.ndarray] = []
    knuckles: list[bool] = []
    fixed: list[bool] = []  # breaks, never dropped
    last_dir: np.ndarray | None = None
    for piece in curve.pieces:
        if piece.polyline is not None:
            pts = list(piece.polyline)
            kn = [False] * len(pts)
        else:
            pts, kn, _ = _exact(piece, sag, gap)
        if not pts:
            continue
        fx = [False] * len(pts)
        fx[0] = fx[-1] = True
        for i, k in enumerate(kn):
            fx[i] = fx[i] or k
        if points and np.linalg.norm(pts[0] - points[-1]) <= gap:
            first_dir = _direction(pts, 0)
            if last_dir is not None and first_dir is not None:
                knuckles[-1] = knuckles[-1] or _turn(last_dir, first_dir) > KNUCKLE_DEG
            fixed[-1] = True
            pts, kn, fx = pts[1:], kn[1:], fx[1:]
        points += pts
        knuckles += kn
        fixed += fx
        last_dir = _direction(points, len(points) - 1, backward=True)
    return _spaced(np.array(points).reshape(-1, 3), knuckles, fixed, gap)


def _direction(points: list[np.ndarray], i: int, backward: bool = False) -> np.ndarray | None:
    """Unit chord direction leaving point ``i`` (arriving at it when ``backward``)."""
    j = i - 1 if backward else i + 1
    if not 0 <= j < len(points):
        return None
    v = points[i] - points[j] if backward else points[j] - points[i]
    n = float(np.linalg.norm(v))
    return v / n if n > 0 else None


def _spaced(
    points: np.ndarray, knuckles: list[bool], fixed: list[bool], gap: float
) -> tuple[np.ndarray, tuple[bool, ...]]:
    """Drop samples within ``gap`` of the one kept before; a break replaces a plain sample."""
    keep: list[int] = []
    for i in range(len(points)):
        if keep and np.linalg.norm(points[i] - points[keep[-1]]) <= gap:
            if fixed[i] and not fixed[keep[-1]] and len(keep) > 1:
                keep[-1] = i
            elif fixed[i] and i == len(points) - 1:
                keep[-1] = i  # the end of the curve wins
            continue
        keep.append(i)
    return points[keep], tuple(bool(knuckles[i]) for i in keep)


def _edge_piece(edge: TopoDS_Edge) -> Piece:
    """The edge's curve, over its range, in its orientation."""
    adaptor = BRepAdaptor_Curve(edge)
    curve = adaptor.Curve().Curve()
    trsf = adaptor.Trsf()
    curve = curve.Transformed(trsf) if trsf.Form() != 0 else curve
    first, last = adaptor.FirstParameter(), adaptor.LastParameter()
    if edge.Orientation() == TopAbs_REVERSED:
        reversed_curve = curve.Reversed()
        return Piece(reversed_curve, curve.ReversedParameter(last), curve.ReversedParameter(first))
    return Piece(curve, first, last)


def shape_curves(shape: TopoDS_Shape) -> Iterator[tuple[TopoDS_Shape, tuple[Piece, ...]]]:
    """The curves of a shape: each wire (its edges in order), then each edge outside any wire."""
    in_wires = IndexedMap_TopoDS_Shape_TopTools_ShapeMapHasher()
    wires = TopExp_Explorer(shape, TopAbs_WIRE)
    while wires.More():
        wire = TopoDS.Wire(wires.Current())
        pieces = []
        edges = BRepTools_WireExplorer(wire)
        while edges.More():
            in_wires.Add(edges.Current())
            pieces.append(_edge_piece(TopoDS.Edge(edges.Current())))
            edges.Next()
        if pieces:
            yield wire, tuple(pieces)
        wires.Next()
    edges = TopExp_Explorer(shape, TopAbs_EDGE)
    while edges.More():
        edge = TopoDS.Edge(edges.Current())
        if not in_wires.Contains(edge):
            yield edge, (_edge_piece(edge),)
        edges.Next()


def no_curves(kind: str, skipped: dict[str, int]) -> str:
    found = ", ".join(f"{n} x {k}" for k, n in sorted(skipped.items())) or "nothing"
    return (
        f"no curves in this {kind} file (found {found}); hullcad import reads curves: "
        "for a hull surface use hullcad slice"
    )


def rough_points(curve: WireCurve, per_piece: int = 33) -> np.ndarray:
    """A few points of every piece (its polyline, or even parameter steps): for extents."""
    out = []
    for piece in curve.pieces:
        if piece.polyline is not None:
            out.append(piece.polyline)
            continue
        ts = np.linspace(piece.first, piece.last, per_piece)
        out.append(np.array([piece.curve.Value(float(t)).Coord() for t in ts]))
    return np.vstack(out) if out else np.zeros((0, 3))


def in_units(curve: WireCurve, factor: float) -> WireCurve:
    """The curve with every length multiplied by ``factor`` (to the network's unit)."""
    if factor == 1.0:
        return curve
    return WireCurve(
        curve.name, curve.layer, tuple(scaled(p, factor) for p in curve.pieces), curve.where
    )
