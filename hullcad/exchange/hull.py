"""A hull surface from a file, as ``slice`` cuts it and as exported shells are measured
against it: its faces sewn into a shell, the port half (y >= 0), in model units.

:func:`load_hull` reads IGES, STEP, BREP or Rhino 3DM; :class:`HullSurface` keeps the sewn
shape and answers :meth:`HullSurface.distance` for many points at once (a k-d tree over a
fine tessellation gives each point its nearest face and a start, then a local projection on
that face's surface, accepted where it falls inside the face's trim).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np
from OCP.Bnd import Bnd_Box
from OCP.BRep import BRep_Tool
from OCP.BRepAlgoAPI import BRepAlgoAPI_Common
from OCP.BRepBndLib import BRepBndLib
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeVertex
from OCP.BRepClass import BRepClass_FaceClassifier
from OCP.BRepExtrema import BRepExtrema_DistShapeShape
from OCP.BRepMesh import BRepMesh_IncrementalMesh
from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox
from OCP.GeomAdaptor import GeomAdaptor_Surface
from OCP.gp import gp_Pnt, gp_Pnt2d
from OCP.IGESControl import IGESControl_Reader
from OCP.ShapeAnalysis import ShapeAnalysis_Surface
from OCP.STEPControl import STEPControl_Reader
from OCP.TopAbs import TopAbs_IN, TopAbs_ON
from OCP.TopLoc import TopLoc_Location
from OCP.TopoDS import TopoDS_Face, TopoDS_Shape
from scipy.spatial import cKDTree

from hullcad.exchange.read import (
    BREP_SUFFIXES,
    IGES_SUFFIXES,
    STEP_SUFFIXES,
    ExchangeError,
    quiet,
    read_shape,
    step_file_mm,
)
from hullcad.exchange.shell import mirror_y, sew
from hullcad.exchange.topology import shape_faces
from hullcad.tolerance import HULL_SEW_SHARE, Unit

RHINO_SUFFIXES = (".3dm",)
SURFACE_SUFFIXES = IGES_SUFFIXES + STEP_SUFFIXES + BREP_SUFFIXES + RHINO_SUFFIXES
#: the tessellation behind :meth:`HullSurface.distance`, as a fraction of the diagonal
MESH_RELATIVE = 2e-3


@dataclass(frozen=True, eq=False)
class HullSurface:
    """The sewn port half of a hull surface, in model units, and what it was made of."""

    shape: TopoDS_Shape
    units: Unit
    source: str = "<shape>"
    #: faces and B-spline poles of the file, before the half was taken
    faces_in: int = 0
    poles_in: int = 0
    #: the tolerance the faces were sewn at (model units): gaps up to it are closed
    sewing: float = 0.0
    _finder: list[_Finder] = field(default_factory=list, repr=False)

    @cached_property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper corners of the shape's bounding box."""
        return bounding_box(self.shape)

    @property
    def length(self) -> float:
        """Extent along x (aft to fore)."""
        low, high = self.bounds
        return float(high[0] - low[0])

    @property
    def diagonal(self) -> float:
        low, high = self.bounds
        return float(np.linalg.norm(high - low))

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Distance from each of ``points`` (n, 3) to the surface, in model units."""
        if not self._finder:
            self._finder.append(_Finder(self.shape, MESH_RELATIVE * self.diagonal))
        return self._finder[0].distance(np.asarray(points, dtype=float).reshape(-1, 3))

    def sample(self, spacing: float) -> np.ndarray:
        """Points of the surface about ``spacing`` apart (tessellation nodes), for measuring."""
        return tessellation_nodes(self.shape, spacing)[0]


def bounding_box(shape: TopoDS_Shape) -> tuple[np.ndarray, np.ndarray]:
    """The tight box of the surfaces themselves (not of their control polygons)."""
    box = Bnd_Box()
    BRepBndLib.AddOptimal_s(shape, box, False, False)
    return np.array(box.CornerMin().Coord()), np.array(box.CornerMax().Coord())


def poles_of(shape: TopoDS_Shape) -> int:
    """B-spline poles of the faces' surfaces (a face of another kind counts 0)."""
    total = 0
    for face in shape_faces(shape):
        adaptor = GeomAdaptor_Surface(BRep_Tool.Surface_s(face))
        if adaptor.GetType().name == "GeomAbs_BSplineSurface":
            bs = adaptor.BSpline()
            total += bs.NbUPoles() * bs.NbVPoles()
        elif adaptor.GetType().name == "GeomAbs_BezierSurface":
            bz = adaptor.Bezier()
            total += bz.NbUPoles() * bz.NbVPoles()
    return total


def file_units(path: str | os.PathLike[str]) -> Unit:
    """The model units to slice a file in: its own if metres or millimetres, else metres."""
    p = Path(path)
    suffix = p.suffix.lower()
    mm: float | None = None
    with quiet():
        if suffix in IGES_SUFFIXES:
            reader = IGESControl_Reader()
            if reader.ReadFile(str(p)).name == "IFSelect_RetDone":
                mm = reader.IGESModel().GlobalSection().UnitValue()
        elif suffix in STEP_SUFFIXES:
            step = STEPControl_Reader()
            if step.ReadFile(str(p)).name == "IFSelect_RetDone":
                mm = step_file_mm(step)
    return "MM" if mm is not None and abs(mm - 1.0) < 1e-9 else "M"


def load_hull(
    path: str | os.PathLike[str], units: Unit | None = None, sew_relative: float = HULL_SEW_SHARE
) -> HullSurface:
    """The hull surface in a ``.igs/.iges/.stp/.step/.brep/.3dm`` file, sewn, port half.

    ``units`` scales the model (default: the file's own unit if metres or millimetres, else
    metres; BREP files have none and are taken as they are, in ``units`` or metres).
    """
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in SURFACE_SUFFIXES:
        raise ExchangeError(
            p,
            f"unknown surface file type {suffix or '(none)'}: slice reads "
            + ", ".join(SURFACE_SUFFIXES),
        )
    if suffix in RHINO_SUFFIXES:
        from hullcad.exchange.rhino import read_3dm

        shape, model_units = read_3dm(p, units)
    elif suffix in BREP_SUFFIXES:
        shape, model_units = read_shape(p), units or "M"
    else:
        if not p.is_file():
            raise ExchangeError(p, "no such file")
        model_units = units or file_units(p)
        shape = read_shape(p, model_units)
    return hull_of(shape, model_units, str(p), sew_relative)


def hull_of(
    shape: TopoDS_Shape, units: Unit, source: str = "<shape>", sew_relative: float = HULL_SEW_SHARE
) -> HullSurface:
    """A :class:`HullSurface` from faces in memory: sewn at ``sew_relative`` times the
    bounding box's diagonal, the port half taken."""
    faces = shape_faces(shape)
    if not faces:
        raise ExchangeError(source, "no faces")
    poles = poles_of(shape)
    low, high = bounding_box(shape)
    diagonal = float(np.linalg.norm(high - low))
    if not np.isfinite(diagonal) or diagonal <= 0:
        raise ExchangeError(source, "the faces have no extent")
    if not (np.isfinite(sew_relative) and 0.0 < sew_relative < 0.1):
        raise ExchangeError(source, f"sewing tolerance {sew_relative} is not in (0, 0.1)")
    tol = sew_relative * diagonal
    sewn = sew(faces, tol).shape
    half = port_half(sewn, tol, source)
    return HullSurface(half, units, source, len(faces), poles, tol)


def port_half(shape: TopoDS_Shape, tolerance: float, source: str) -> TopoDS_Shape:
    """The part of ``shape`` at y >= 0; a starboard half is mirrored to port."""
    low, high = bounding_box(shape)
    if low[1] >= -tolerance:
        return shape
    if high[1] <= tolerance:
        return mirror_y(shape)
    size = high - low
    margin = 0.1 * float(np.linalg.norm(size)) + 1.0
    box = BRepPrimAPI_MakeBox(
        gp_Pnt(low[0] - margin, 0.0, low[2] - margin),
        gp_Pnt(high[0] + margin, high[1] + margin, high[2] + margin),
    ).Shape()
    with quiet():
        common = BRepAlgoAPI_Common(shape, box)
    if not common.IsDone() or not shape_faces(common.Shape()):
        raise ExchangeError(source, "cannot cut the hull at the centre plane y = 0")
    return sew(shape_faces(common.Shape()), tolerance).shape


def tessellation_nodes(
    shape: TopoDS_Shape, deflection: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Nodes of a tessellation of ``shape`` (linear deflection ``deflection``): points, their
    face index (in :func:`shape_faces` order) and their (u, v) on that face."""
    BRepMesh_IncrementalMesh(shape, deflection, False, 0.35, False)
    points, owner, uv = [], [], []
    for k, face in enumerate(shape_faces(shape)):
        location = TopLoc_Location()
        tri = BRep_Tool.Triangulation_s(face, location)
        if tri is None:
            continue
        trsf = location.Transformation()
        n = tri.NbNodes()
        pts = np.array([tri.Node(i).Transformed(trsf).Coord() for i in range(1, n + 1)])
        if tri.HasUVNodes():
            params = np.array([tri.UVNode(i).Coord() for i in range(1, n + 1)])
        else:
            params = np.full((n, 2), np.nan)
        points.append(pts)
        owner.append(np.full(n, k))
        uv.append(params)
    if not points:
        return np.empty((0, 3)), np.empty(0, dtype=int), np.empty((0, 2))
    return np.concatenate(points), np.concatenate(owner), np.concatenate(uv)


class _Finder:
    """Nearest points on a shape's faces: a k-d tree over its tessellation for the start,
    then a local projection on the nearest face (a boundary point: exact extrema)."""

    def __init__(self, shape: TopoDS_Shape, deflection: float) -> None:
        self.faces: list[TopoDS_Face] = shape_faces(shape)
        nodes, self.owner, self.uv = tessellation_nodes(shape, deflection)
        if not len(nodes):
            raise ExchangeError("<shape>", "cannot tessellate the surface to measure it")
        self.tree = cKDTree(nodes)
        self.deflection = deflection
        self._analysis: dict[int, ShapeAnalysis_Surface] = {}

    def distance(self, points: np.ndarray) -> np.ndarray:
        k = min(4, len(self.owner))
        _, near = self.tree.query(points, k=k)
        near = near.reshape(len(points), k)
        out = np.empty(len(points))
        for i, p in enumerate(points):
            out[i] = self._one(p, near[i])
        return out

    def _one(self, point: np.ndarray, near: np.ndarray) -> float:
        best = np.inf
        target = gp_Pnt(*map(float, point))
        for face_index in dict.fromkeys(self.owner[near].tolist()):
            start = self.uv[near[self.owner[near] == face_index][0]]
            best = min(best, self._on_face(face_index, target, start))
        return best

    def _on_face(self, k: int, target: gp_Pnt, start: np.ndarray) -> float:
        face = self.faces[k]
        if k not in self._analysis:
            self._analysis[k] = ShapeAnalysis_Surface(BRep_Tool.Surface_s(face))
        analysis = self._analysis[k]
        if np.all(np.isfinite(start)):
            uv = analysis.NextValueOfUV(gp_Pnt2d(*map(float, start)), target, 1e-12, -1.0)
        else:
            uv = analysis.ValueOfUV(target, 1e-12)
        state = BRepClass_FaceClassifier(face, uv, 1e-9).State()
        if state in (TopAbs_IN, TopAbs_ON):
            return float(analysis.Value(uv).Distance(target))
        # the nearest point of the untrimmed surface is off the face: on its boundary
        vertex = BRepBuilderAPI_MakeVertex(target).Vertex()
        extrema = BRepExtrema_DistShapeShape(vertex, face)
        return extrema.Value() if extrema.IsDone() else np.inf
