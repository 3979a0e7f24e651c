"""What OCCT shapes hold, in one place: faces and edges in exploration order, the faces using
each edge, the one shell inside a compound, the bounding box's diagonal and a face's area.

Every package that walks a shape (exchange, check, mesh, convert) asks here, so that one
face order, one edge-to-face map and one box serve them all.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from OCP.Bnd import Bnd_Box
from OCP.BRep import BRep_Tool
from OCP.BRepBndLib import BRepBndLib
from OCP.BRepGProp import BRepGProp
from OCP.collections import (
    IndexedDataMap_TopoDS_Shape_List_TopoDS_Shape_TopTools_ShapeMapHasher as EdgeFaceMap,
)
from OCP.collections import IndexedMap_TopoDS_Shape_TopTools_ShapeMapHasher as ShapeMap
from OCP.GProp import GProp_GProps
from OCP.TopAbs import TopAbs_COMPOUND, TopAbs_EDGE, TopAbs_FACE, TopAbs_SHELL
from OCP.TopExp import TopExp
from OCP.TopoDS import TopoDS, TopoDS_Edge, TopoDS_Face, TopoDS_Iterator, TopoDS_Shape


def as_topods(shape: Any) -> TopoDS_Shape:
    """The OCCT shape of ``shape`` (a ``TopoDS_Shape`` or a build123d object)."""
    return getattr(shape, "wrapped", shape)


def shape_faces(shape: TopoDS_Shape) -> list[TopoDS_Face]:
    """The distinct faces of ``shape``, in exploration order (the order names refer to)."""
    faces = ShapeMap()
    TopExp.MapShapes_s(as_topods(shape), TopAbs_FACE, faces)
    return [TopoDS.Face(faces.FindKey(i)) for i in range(1, faces.Extent() + 1)]


def edges_of(shape: TopoDS_Shape) -> list[TopoDS_Edge]:
    """The distinct edges of ``shape``, in exploration order."""
    edges = ShapeMap()
    TopExp.MapShapes_s(as_topods(shape), TopAbs_EDGE, edges)
    return [TopoDS.Edge(edges.FindKey(i)) for i in range(1, edges.Extent() + 1)]


def edge_face_map(shape: TopoDS_Shape) -> EdgeFaceMap:
    """OCCT's map of each edge of ``shape`` to the faces using it (a seam's face twice)."""
    ancestors = EdgeFaceMap()
    TopExp.MapShapesAndAncestors_s(as_topods(shape), TopAbs_EDGE, TopAbs_FACE, ancestors)
    return ancestors


def edge_faces(shape: TopoDS_Shape) -> list[tuple[TopoDS_Edge, list[TopoDS_Face]]]:
    """Each non-degenerate edge of ``shape`` with the faces using it."""
    ancestors = edge_face_map(shape)
    out = []
    for i in range(1, ancestors.Extent() + 1):
        edge = TopoDS.Edge(ancestors.FindKey(i))
        if not BRep_Tool.Degenerated_s(edge):
            out.append((edge, [TopoDS.Face(f) for f in ancestors.FindFromIndex(i)]))
    return out


def face_index(faces: Sequence[TopoDS_Face]) -> ShapeMap:
    """An index of ``faces``: ``FindIndex(face) - 1`` is its position."""
    index = ShapeMap()
    for face in faces:
        index.Add(face)
    return index


def edge_uses(
    shape: TopoDS_Shape, faces: Sequence[TopoDS_Face] | None = None
) -> list[tuple[TopoDS_Edge, list[int]]]:
    """Each non-degenerate edge of ``shape`` with the faces using it, as indices into
    ``faces`` (:func:`shape_faces` by default); a seam lists its face twice."""
    index = face_index(shape_faces(shape) if faces is None else faces)
    return [(edge, [index.FindIndex(f) - 1 for f in users]) for edge, users in edge_faces(shape)]


def free_edges(shape: TopoDS_Shape) -> list[TopoDS_Edge]:
    """Edges of ``shape`` used by one face only (degenerate edges aside)."""
    return [edge for edge, users in edge_faces(shape) if len(users) == 1]


def children(shape: TopoDS_Shape) -> list[TopoDS_Shape]:
    """The shapes directly inside ``shape`` (a compound's members, a shell's faces)."""
    out = []
    it = TopoDS_Iterator(shape)
    while it.More():
        out.append(it.Value())
        it.Next()
    return out


def unwrapped(shape: TopoDS_Shape) -> TopoDS_Shape:
    """The shape inside compounds of one member (``shape`` itself when it is none)."""
    while shape.ShapeType() == TopAbs_COMPOUND:
        inside = children(shape)
        if len(inside) != 1:
            return shape
        shape = inside[0]
    return shape


def one_shell(shape: TopoDS_Shape) -> TopoDS_Shape | None:
    """The shell ``shape`` is, or the one shell that compounds of one member hold; None
    for anything else."""
    inner = unwrapped(as_topods(shape))
    return TopoDS.Shell(inner) if inner.ShapeType() == TopAbs_SHELL else None


def diagonal(shape: TopoDS_Shape) -> float:
    """The diagonal of the shape's bounding box."""
    box = Bnd_Box()
    BRepBndLib.Add_s(as_topods(shape), box)
    return float(box.CornerMin().Distance(box.CornerMax()))


def area_and_centre(shape: TopoDS_Shape) -> tuple[float, tuple[float, float, float]]:
    """The area of the faces of ``shape`` and their centre of area."""
    props = GProp_GProps()
    BRepGProp.SurfaceProperties_s(as_topods(shape), props)
    return abs(props.Mass()), props.CentreOfMass().Coord()


def face_area(shape: TopoDS_Shape) -> float:
    """The area of the faces of ``shape`` (a face, a shell)."""
    return area_and_centre(shape)[0]
