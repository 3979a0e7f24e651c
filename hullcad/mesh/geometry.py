"""A shell's faces and edges as numpy: batched surface points and derivatives, edge curves.

Meshing evaluates surfaces at hundreds of thousands of parameters, so each face's surface
(any OCCT surface, converted to a B-spline when it is not one) is held as the surface
package's pole net (weights too, when rational) and evaluated and projected onto in batches
by its kernel.
Edges stay OCCT curves: there are few edge points and they must lie exactly on the edge.
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np
from OCP.BRep import BRep_Tool
from OCP.BRepAdaptor import BRepAdaptor_Curve
from OCP.collections import IndexedMap_TopoDS_Shape_TopTools_ShapeMapHasher as ShapeMap
from OCP.GCPnts import GCPnts_AbscissaPoint, GCPnts_UniformAbscissa
from OCP.Geom import Geom_BSplineSurface
from OCP.GeomConvert import GeomConvert
from OCP.TopAbs import TopAbs_REVERSED, TopAbs_VERTEX
from OCP.TopExp import TopExp
from OCP.TopoDS import TopoDS_Edge, TopoDS_Face, TopoDS_Shape

from hullcad.errors import HullcadError
from hullcad.exchange.topology import as_topods, edges_of, shape_faces
from hullcad.surface.bspline import to_net
from hullcad.surface.project import refine


class MeshError(HullcadError):
    """A shape that cannot be meshed, as one line naming the face or edge."""


class FaceSurface:
    """A face's surface for batched evaluation: points, first derivatives, projection (on
    the surface package's kernel and projection, rational surfaces included)."""

    def __init__(self, face: TopoDS_Face, index: int) -> None:
        self.index = index
        self.reversed = face.Orientation() == TopAbs_REVERSED
        surface = BRep_Tool.Surface_s(face)
        if not isinstance(surface, Geom_BSplineSurface):
            try:
                surface = GeomConvert.SurfaceToBSplineSurface_s(surface)
            except Exception as exc:  # OCCT raises Standard_Failure on what it cannot convert
                raise MeshError(f"face {index}: surface is not convertible ({exc})") from None
        else:
            surface = surface.Copy()
        if surface.IsUPeriodic():
            surface.SetUNotPeriodic()
        if surface.IsVPeriodic():
            surface.SetVNotPeriodic()
        self.net = to_net(surface)
        umin, umax, vmin, vmax = _uv_bounds(face)
        self.bounds = np.array([[umin, vmin], [umax, vmax]])

    def clamp(self, uv: np.ndarray) -> np.ndarray:
        """``uv`` clamped into the surface's parameter box."""
        return np.clip(uv, self.bounds[0], self.bounds[1])

    def points(self, uv: np.ndarray) -> np.ndarray:
        """Surface points (n, 3) at parameters (n, 2), clamped into the domain."""
        uv = self.clamp(np.asarray(uv, float).reshape(-1, 2))
        return self.net.evaluate(uv[:, 0], uv[:, 1])

    def evaluate(self, uv: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Points, d/du and d/dv (each (n, 3)) at ``uv`` (n, 2), clamped into the domain."""
        uv = self.clamp(np.asarray(uv, float).reshape(-1, 2))
        d = self.net.derivatives(uv[:, 0], uv[:, 1], 1)
        return d[0, 0], d[1, 0], d[0, 1]

    def grid(self, u: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Points, d/du and d/dv (each (len(u) * len(v), 3), u slowest) on the tensor grid
        of ``u`` and ``v``."""
        gu, gv = np.meshgrid(np.asarray(u, float), np.asarray(v, float), indexing="ij")
        return self.evaluate(np.stack([gu.ravel(), gv.ravel()], axis=1))

    def extended(self, uv: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """As :meth:`evaluate`, the surface continued beyond its box by its tangent planes
        (first-order, continuous), so steps may overshoot the boundary."""
        uv = np.asarray(uv, float).reshape(-1, 2)
        inner = self.clamp(uv)
        p, su, sv = self.evaluate(inner)
        out = uv - inner
        return p + su * out[:, :1] + sv * out[:, 1:], su, sv

    @functools.cached_property
    def area(self) -> float:
        """The surface's area, by the midpoint rule on a 96 x 96 parameter grid."""
        low, high = self.bounds
        cell = (high - low) / 96
        i, j = np.meshgrid(np.arange(96) + 0.5, np.arange(96) + 0.5, indexing="ij")
        _, su, sv = self.evaluate(low + np.stack([i.ravel(), j.ravel()], 1) * cell)
        return float(np.linalg.norm(np.cross(su, sv), axis=1).sum() * cell[0] * cell[1])

    def line_length(self, axis: int, through: np.ndarray | None = None) -> float:
        """Length on the surface of a parameter line along ``axis`` (0: u-line, 1: v-line):
        the one ``through`` given parameters, else the longest of three (both ends, middle)."""
        low, high = self.bounds
        starts = [through] if through is not None else [low + f * (high - low) for f in (0, 0.5, 1)]
        best = 0.0
        for at in starts:
            uv = np.repeat(np.asarray(at, float)[None], 33, axis=0)
            uv[:, axis] = np.linspace(low[axis], high[axis], 33)
            p = self.points(uv)
            best = max(best, float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum()))
        return best

    def normals(self, uv: np.ndarray) -> np.ndarray:
        """Unit normals (n, 3), outward as the face is oriented."""
        _, su, sv = self.evaluate(uv)
        n = np.cross(su, sv)
        n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
        return -n if self.reversed else n

    def project(self, uv: np.ndarray, targets: np.ndarray, iterations: int = 3) -> np.ndarray:
        """Parameters of the surface points nearest ``targets``, by at most ``iterations``
        Gauss-Newton steps from ``uv`` within the face's box."""
        uv = self.clamp(np.asarray(uv, float).reshape(-1, 2))
        (u0, v0), (u1, v1) = self.bounds
        box = (float(u0), float(u1), float(v0), float(v1))
        u, v = refine(self.net, np.asarray(targets, float), uv[:, 0], uv[:, 1], iterations, box)
        return np.stack([u, v], axis=1)


def tangent_step(su: np.ndarray, sv: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Parameter step (n, 2) whose image in the tangent plane is nearest ``d``: G^-1 J^T d.

    G is the first fundamental form; a tiny regularisation keeps degenerate points finite.
    """
    e = np.einsum("ij,ij->i", su, su)
    f = np.einsum("ij,ij->i", su, sv)
    g = np.einsum("ij,ij->i", sv, sv)
    a = np.einsum("ij,ij->i", su, d)
    b = np.einsum("ij,ij->i", sv, d)
    det = e * g - f * f
    det = np.where(det > 1e-14 * (e * g + 1e-300), det, 1e-14 * (e * g) + 1e-300)
    return np.stack([(g * a - f * b) / det, (e * b - f * a) / det], axis=1)


def _sequence(array: Any) -> np.ndarray:
    return np.array([array.Value(i) for i in range(array.Lower(), array.Upper() + 1)])


def _uv_bounds(face: TopoDS_Face) -> tuple[float, float, float, float]:
    from OCP.BRepTools import BRepTools

    return BRepTools.UVBounds_s(face)


class EdgeCurve:
    """A shell edge: its 3D curve, arc length, and the parameter curves on its faces."""

    def __init__(self, edge: TopoDS_Edge, index: int) -> None:
        self.index = index
        self.edge = edge
        self.degenerate = BRep_Tool.Degenerated_s(edge)
        self.first, self.last = BRep_Tool.Range_s(edge)
        self._curve = None if self.degenerate else BRepAdaptor_Curve(edge)
        self.length = 0.0 if self._curve is None else GCPnts_AbscissaPoint.Length_s(self._curve)

    def uniform(self, segments: int) -> np.ndarray:
        """``segments`` + 1 parameters spaced evenly by arc length, ends included."""
        if self._curve is None or segments < 1:
            return np.array([self.first, self.last])
        ua = GCPnts_UniformAbscissa(self._curve, segments + 1, self.first, self.last, 1e-9)
        if not ua.IsDone() or ua.NbPoints() != segments + 1:
            return np.linspace(self.first, self.last, segments + 1)
        return np.array([ua.Parameter(i) for i in range(1, segments + 2)])

    def points(self, t: np.ndarray) -> np.ndarray:
        """Points (n, 3) at parameters ``t``."""
        if self._curve is None:
            return np.repeat([BRep_Tool.Pnt_s(TopExp.FirstVertex_s(self.edge)).Coord()], len(t), 0)
        return np.array([self._curve.Value(float(x)).Coord() for x in t])

    def tangents(self, t: np.ndarray) -> np.ndarray:
        """First derivatives (n, 3) at parameters ``t`` (zero on a degenerate edge)."""
        if self._curve is None:
            return np.zeros((len(t), 3))
        return np.array([self._curve.DN(float(x), 1).Coord() for x in t])

    def uv(self, face: TopoDS_Face, t: np.ndarray, edge: TopoDS_Edge | None = None) -> np.ndarray:
        """Parameters (n, 2) on ``face`` of the edge points at ``t``; ``edge`` picks the oriented
        use of a seam edge."""
        pcurve = BRep_Tool.CurveOnSurface_s(edge if edge is not None else self.edge, face, 0.0, 0.0)
        if pcurve is None:
            raise MeshError(f"edge {self.index}: no parameter curve on face")
        return np.array([pcurve.Value(float(x)).Coord() for x in t])


class ShellGeometry:
    """Every face and edge of a shape, in :func:`shape_faces` / :func:`edges_of` order."""

    def __init__(self, shape: TopoDS_Shape) -> None:
        shape = as_topods(shape)
        self.shape = shape
        self.faces: list[TopoDS_Face] = shape_faces(shape)
        if not self.faces:
            raise MeshError("shape has no faces")
        self.surfaces = [FaceSurface(f, i) for i, f in enumerate(self.faces)]
        self.edges: list[TopoDS_Edge] = edges_of(shape)
        self.curves = [EdgeCurve(e, i) for i, e in enumerate(self.edges)]
        self._edge_map = ShapeMap()
        for e in self.edges:
            self._edge_map.Add(e)
        self.vertices = ShapeMap()
        TopExp.MapShapes_s(shape, TopAbs_VERTEX, self.vertices)
        #: the edges of each face, and the faces of each edge (indices)
        self.face_edges: list[list[int]] = []
        self.edge_faces: list[list[int]] = [[] for _ in self.edges]
        for f, face in enumerate(self.faces):
            own = sorted({self.edge_index(e) for e in edges_of(face)})
            self.face_edges.append(own)
            for e in own:
                self.edge_faces[e].append(f)

    def edge_index(self, edge: TopoDS_Edge) -> int:
        """Index of ``edge`` (any orientation) in :attr:`edges`."""
        return self._edge_map.FindIndex(edge) - 1

    def vertex_index(self, vertex: Any) -> int:
        return self.vertices.FindIndex(vertex) - 1

    def bbox_diagonal(self) -> float:
        """Diagonal of the shape's bounding box."""
        from hullcad.exchange.topology import diagonal

        return diagonal(self.shape)
