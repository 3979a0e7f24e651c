"""Faces from B-spline patches, sewn into a shell, and checks on the result.

:func:`sew` runs ``BRepBuilderAPI_Sewing`` and nothing more (no shape healing). It reports
free edges (one face) and over-used edges (three or more faces). In the default manifold
mode the sewing joins only two of the faces meeting on an edge and leaves the others with a
free edge lying on it, and reports no multiple edge, so over-used edges are also found
geometrically: coincident edges whose faces add up to three or more.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from networkx.utils import UnionFind
from OCP.BRep import BRep_Builder, BRep_Tool
from OCP.BRepAdaptor import BRepAdaptor_Curve
from OCP.BRepBuilderAPI import (
    BRepBuilderAPI_MakeFace,
    BRepBuilderAPI_MakeVertex,
    BRepBuilderAPI_Sewing,
    BRepBuilderAPI_Transform,
)
from OCP.BRepCheck import BRepCheck_Analyzer
from OCP.BRepExtrema import BRepExtrema_DistShapeShape
from OCP.BRepGProp import BRepGProp
from OCP.collections import IndexedMap_TopoDS_Shape_TopTools_ShapeMapHasher as ShapeMap
from OCP.Geom import Geom_BSplineSurface
from OCP.gp import gp_Ax2, gp_Dir, gp_Pnt, gp_Trsf
from OCP.GProp import GProp_GProps
from OCP.TopAbs import TopAbs_FACE, TopAbs_SHELL
from OCP.TopExp import TopExp
from OCP.TopoDS import TopoDS, TopoDS_Edge, TopoDS_Face, TopoDS_Shape, TopoDS_Shell
from scipy.spatial import cKDTree

from hullcad.exchange.read import ExchangeError
from hullcad.exchange.topology import (
    as_topods,
    edge_faces,
    free_edges,
    shape_faces,
    unwrapped,
)

if TYPE_CHECKING:
    import build123d


def faces_from_surfaces(
    surfaces: Sequence[Geom_BSplineSurface], tolerance: float
) -> list[TopoDS_Face]:
    """One face per surface, bounded by the surface's natural bounds."""
    faces = []
    for i, surface in enumerate(surfaces):
        maker = BRepBuilderAPI_MakeFace(surface, tolerance)
        if not maker.IsDone():
            raise ExchangeError(f"surface {i}", f"no face ({maker.Error().name})")
        faces.append(maker.Face())
    return faces


def _end_points(edge: TopoDS_Edge) -> tuple[np.ndarray, np.ndarray, gp_Pnt]:
    """The two end points of ``edge`` and the point at its middle parameter."""
    curve = BRepAdaptor_Curve(edge)
    a, b = curve.FirstParameter(), curve.LastParameter()
    p, q = (np.array(curve.Value(t).Coord()) for t in (a, b))
    return p, q, curve.Value(0.5 * (a + b))


def _distance(point: gp_Pnt, edge: TopoDS_Edge) -> float:
    """Distance from ``point`` to ``edge``."""
    vertex = BRepBuilderAPI_MakeVertex(point).Vertex()
    dist = BRepExtrema_DistShapeShape(vertex, edge)
    return dist.Value() if dist.IsDone() else float("inf")


def _edge_faces(shape: TopoDS_Shape) -> list[tuple[TopoDS_Edge, int]]:
    """Each non-degenerate edge with the number of face uses (a seam counts twice)."""
    return [(edge, len(users)) for edge, users in edge_faces(shape)]


def overused_edges(shape: TopoDS_Shape, tolerance: float) -> list[TopoDS_Edge]:
    """One edge per place where three or more faces meet on an edge.

    Counts edges shared by 3+ faces, and groups of coincident edges (same ends, middle on the
    other edge, within ``tolerance``) whose face uses add up to 3 or more.
    """
    uses = _edge_faces(shape)
    if not uses:
        return []
    ends = [_end_points(edge) for edge, _ in uses]
    forward = np.array([np.concatenate([p, q]) for p, q, _ in ends])
    backward = np.array([np.concatenate([q, p]) for p, q, _ in ends])
    tree = cKDTree(forward)
    groups = UnionFind(range(len(uses)))
    radius = 2.0 * tolerance
    for queried in (forward, backward):
        for i, near in enumerate(tree.query_ball_point(queried, radius)):
            for j in near:
                if j == i or groups[i] == groups[j]:
                    continue
                edge_tol = BRep_Tool.Tolerance_s(uses[i][0]) + BRep_Tool.Tolerance_s(uses[j][0])
                if _distance(ends[i][2], uses[j][0]) <= radius + edge_tol:
                    groups.union(i, j)
    total: dict[int, int] = {}
    first: dict[int, int] = {}
    for i, (_, n) in enumerate(uses):
        r = groups[i]
        total[r] = total.get(r, 0) + n
        first.setdefault(r, i)
    return [uses[first[r]][0] for r, n in total.items() if n >= 3]


def _single_shell(shape: TopoDS_Shape) -> TopoDS_Shape:
    """``shape`` as a ``TopoDS_Shell`` when it is one, or a compound of just one shell."""
    shape = unwrapped(shape)
    if shape.ShapeType() == TopAbs_FACE:  # sewing one face gives the face: make it a shell
        shell = TopoDS_Shell()
        builder = BRep_Builder()
        builder.MakeShell(shell)
        builder.Add(shell, shape)
        return shell
    return TopoDS.Shell(shape) if shape.ShapeType() == TopAbs_SHELL else shape


@dataclass(frozen=True)
class SewResult:
    """A sewn shape, its free and over-used edge counts, and input face -> output face."""

    shape: TopoDS_Shape
    free: int
    multiple: int
    faces: dict[int, TopoDS_Face]

    @property
    def is_shell(self) -> bool:
        """Whether the faces came together as one shell."""
        return self.shape.ShapeType() == TopAbs_SHELL

    def face_names(self, names: Sequence[str]) -> list[str]:
        """Names given per input face, in the sewn shape's :func:`shape_faces` order ("" if
        lost)."""
        if self.faces and max(self.faces) >= len(names):
            raise ValueError("one name per input face is needed")
        sewn = ShapeMap()
        source: dict[int, int] = {}
        for i, face in self.faces.items():
            source.setdefault(sewn.Add(face), i)
        return [
            names[source[k]] if (k := sewn.FindIndex(f)) else "" for f in shape_faces(self.shape)
        ]


def sew(faces: Sequence[TopoDS_Face], tolerance: float, *, non_manifold: bool = False) -> SewResult:
    """Sew ``faces`` with ``BRepBuilderAPI_Sewing`` at ``tolerance``, nothing else."""
    sewing = BRepBuilderAPI_Sewing(tolerance)
    sewing.SetNonManifoldMode(non_manifold)
    for face in faces:
        sewing.Add(face)
    sewing.Perform()
    shape = _single_shell(sewing.SewedShape())
    present = ShapeMap()
    TopExp.MapShapes_s(shape, TopAbs_FACE, present)
    mapping: dict[int, TopoDS_Face] = {}
    for i, face in enumerate(faces):
        out = sewing.Modified(face)
        if not out.IsNull() and out.ShapeType() == TopAbs_FACE and present.Contains(out):
            mapping[i] = TopoDS.Face(out)
    multiple = max(sewing.NbMultipleEdges(), len(overused_edges(shape, tolerance)))
    return SewResult(shape, len(free_edges(shape)), multiple, mapping)


def mirror_y(shape: TopoDS_Shape) -> TopoDS_Shape:
    """A copy of ``shape`` mirrored in the plane y = 0 (port half -> starboard half)."""
    trsf = gp_Trsf()
    trsf.SetMirror(gp_Ax2(gp_Pnt(0.0, 0.0, 0.0), gp_Dir(0.0, 1.0, 0.0)))
    return BRepBuilderAPI_Transform(as_topods(shape), trsf, True).Shape()


#: relative error of :func:`shell_volume`'s adaptive integration (the default, fixed-order
#: one is off by 5e-4 on B-spline hulls; 1e-7 costs half a second on a hull)
VOLUME_EPS = 1e-7


def shell_volume(shape: TopoDS_Shape) -> float:
    """Volume enclosed by ``shape`` (``BRepGProp``, adaptive to :data:`VOLUME_EPS`); signed
    by orientation, closed shells only."""
    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(as_topods(shape), props, VOLUME_EPS)
    return props.Mass()


def check_valid(shape: TopoDS_Shape) -> bool:
    """Whether ``BRepCheck_Analyzer`` finds ``shape`` valid."""
    return BRepCheck_Analyzer(as_topods(shape)).IsValid()


def build123d_shell(shape: TopoDS_Shape) -> build123d.Shell:
    """The build123d ``Shell`` wrapping a sewn ``TopoDS_Shell``."""
    import build123d

    return build123d.Shell(TopoDS.Shell(as_topods(shape)))
