"""Rhino ``.3dm`` models through rhino3dm (OpenNURBS), exact as OCCT B-splines: the curve
objects for ``import`` (:func:`read_3dm_curves`) and the surfaces for ``slice``
(:func:`read_3dm`).

Curves: every curve object becomes one :class:`~hullcad.exchange.wireframe.WireCurve` named by
the object's name, on its layer's full path. A polycurve's segments are its pieces (joints may
be knuckles), a polyline is a polyline, any other curve (NURBS, arc, line) its NURBS form.
Objects that are not curves (surfaces, breps, meshes) are counted and left out.

Surfaces: each Brep face becomes its NURBS surface bounded by the face's loops (the Brep's 3D
edge curves, made into wires; OCCT adds the curves on the surface); an untrimmed face, or a
bare NURBS surface, keeps its natural bounds.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
from OCP.BRep import BRep_Builder
from OCP.BRepBuilderAPI import (
    BRepBuilderAPI_MakeEdge,
    BRepBuilderAPI_MakeFace,
    BRepBuilderAPI_MakeWire,
)
from OCP.collections import Array2_double, Array2_gp_Pnt
from OCP.Geom import Geom_BSplineCurve, Geom_BSplineSurface
from OCP.gp import gp_Pnt
from OCP.ShapeFix import ShapeFix_Face
from OCP.TopoDS import TopoDS_Compound, TopoDS_Face, TopoDS_Shape

from hullcad.exchange.read import ExchangeError, checked_path
from hullcad.exchange.wireframe import (
    Piece,
    WireCurve,
    Wireframe,
    bspline,
    flat_knots,
    no_curves,
    polyline,
)
from hullcad.surface.curves import _double_array, _int_array
from hullcad.tolerance import Unit, mm_per_unit

#: rhino3dm unit systems, in millimetres
RHINO_UNIT_MM: dict[str, float] = {
    "Millimeters": 1.0,
    "Centimeters": 10.0,
    "Decimeters": 100.0,
    "Meters": 1000.0,
    "Kilometers": 1.0e6,
    "Microns": 1.0e-3,
    "Inches": 25.4,
    "Feet": 304.8,
    "Yards": 914.4,
    "Miles": 1609344.0,
    "Mils": 0.0254,
    "NauticalMiles": 1852000.0,
}
#: the model units a surface is sliced in when the 3DM model's own unit is one of these
_OWN_UNITS: dict[str, Unit] = {"Millimeters": "MM", "Meters": "M", "Feet": "FT", "Inches": "IN"}


def _open(path: str | os.PathLike[str]) -> tuple[Any, Path, str]:
    """The rhino3dm model of a 3DM file, the file's path and the model's unit name."""
    import rhino3dm

    p = checked_path(path)
    model = rhino3dm.File3dm.Read(str(p))
    if model is None:
        raise ExchangeError(p, "not a readable Rhino 3DM file")
    return model, p, str(model.Settings.ModelUnitSystem).rsplit(".", 1)[-1]


def _knots(rhino: Any, degree: int) -> tuple[np.ndarray, np.ndarray]:
    """OpenNURBS knots (the textbook vector less its two end knots) as distinct knots and
    multiplicities (at most ``degree + 1``)."""
    values = np.array([rhino[i] for i in range(len(rhino))], dtype=float)
    knots, mults = flat_knots(np.r_[values[0], values, values[-1]])
    return knots, np.minimum(mults, degree + 1)


def _homogeneous(point: Any, rational: bool, scale: float) -> tuple[np.ndarray, float]:
    """A control point (homogeneous when rational) as a scaled pole and its weight."""
    w = float(point.W) if rational else 1.0
    return np.array([point.X, point.Y, point.Z]) / w * scale, w


def nurbs_curve(nurbs: Any, scale: float = 1.0) -> Geom_BSplineCurve:
    """An OCCT B-spline from a rhino3dm NurbsCurve, its coordinates times ``scale``."""
    rational = bool(nurbs.IsRational)
    rows = [_homogeneous(nurbs.Points[i], rational, scale) for i in range(len(nurbs.Points))]
    poles = np.array([p for p, _ in rows])
    weights = np.array([w for _, w in rows])
    knots, mults = _knots(nurbs.Knots, int(nurbs.Degree))
    exact = rational and not np.allclose(weights, weights[0])
    return bspline(poles, weights if exact else None, knots, mults, int(nurbs.Degree))


# -- curves (import) ---------------------------------------------------------------------------


def _nurbs_piece(nurbs: Any) -> Piece:
    domain = nurbs.Domain
    return Piece(nurbs_curve(nurbs), float(domain.T0), float(domain.T1))


def _pieces(curve: Any) -> tuple[Piece, ...]:
    import rhino3dm

    if isinstance(curve, rhino3dm.PolyCurve):
        out: list[Piece] = []
        for i in range(curve.SegmentCount):
            out += _pieces(curve.SegmentCurve(i))
        return tuple(out)
    if isinstance(curve, rhino3dm.PolylineCurve):
        pts = [curve.Point(i) for i in range(curve.PointCount)]
        return (polyline(np.array([[p.X, p.Y, p.Z] for p in pts])),)
    return (_nurbs_piece(curve.ToNurbsCurve()),)


def read_3dm_curves(path: str | os.PathLike[str]) -> Wireframe:
    """The curve objects of a ``.3dm`` file (in its unit), named, on their layers."""
    import rhino3dm

    model, p, unit = _open(path)
    layers = {i: layer.FullPath or layer.Name for i, layer in enumerate(model.Layers)}
    curves: list[WireCurve] = []
    skipped: dict[str, int] = {}
    for k, item in enumerate(model.Objects):
        geometry = item.Geometry
        if not isinstance(geometry, rhino3dm.Curve):
            kind = type(geometry).__name__
            skipped[kind] = skipped.get(kind, 0) + 1
            continue
        attributes = item.Attributes
        layer = layers.get(attributes.LayerIndex, "")
        curves.append(WireCurve(attributes.Name or "", layer, _pieces(geometry), f"object {k + 1}"))
    if not curves:
        raise ExchangeError(p, no_curves("3DM", skipped))
    return Wireframe(str(p), tuple(curves), RHINO_UNIT_MM.get(unit), skipped)


# -- surfaces (slice) --------------------------------------------------------------------------


def read_3dm(path: str | os.PathLike[str], units: Unit | None = None) -> tuple[TopoDS_Shape, Unit]:
    """The surfaces of a 3DM file as a compound of faces, in ``units`` (default: the model's
    own if metres, millimetres, feet or inches, else metres), and those units."""
    model, p, unit = _open(path)
    if unit not in RHINO_UNIT_MM:
        raise ExchangeError(p, f"3DM model units {unit} are not a length hullcad reads")
    model_units: Unit = units or _OWN_UNITS.get(unit, "M")
    scale = RHINO_UNIT_MM[unit] / mm_per_unit(model_units)
    compound = TopoDS_Compound()
    builder = BRep_Builder()
    builder.MakeCompound(compound)
    count = 0
    for obj in model.Objects:
        for face in _faces(obj.Geometry, scale, p):
            builder.Add(compound, face)
            count += 1
    if count == 0:
        raise ExchangeError(p, "no surfaces in file")
    return compound, model_units


def _faces(geometry: Any, scale: float, path: Path) -> list[TopoDS_Face]:
    import rhino3dm

    if isinstance(geometry, rhino3dm.Extrusion):
        geometry = geometry.ToBrep(True)
    if isinstance(geometry, rhino3dm.Surface):
        surface = _surface(geometry.ToNurbsSurface(), scale)
        return [BRepBuilderAPI_MakeFace(surface, 1e-9).Face()]
    if not isinstance(geometry, rhino3dm.Brep):
        return []
    faces = []
    for face in geometry.Faces:
        surface = _surface(face.UnderlyingSurface().ToNurbsSurface(), scale)
        if geometry.IsSurface:
            faces.append(BRepBuilderAPI_MakeFace(surface, 1e-9).Face())
            continue
        faces.append(_trimmed(geometry, face, surface, scale, path))
    return faces


def _trimmed(
    brep: Any, face: Any, surface: Geom_BSplineSurface, scale: float, path: Path
) -> TopoDS_Face:
    """The face bounded by its loops' 3D edges (outer loop first)."""
    wires = []
    for loop in face.Loops:
        wire = BRepBuilderAPI_MakeWire()
        for trim in loop.Trims:
            if trim.EdgeIndex < 0:
                continue  # a singular trim has no edge
            curve = nurbs_curve(brep.Edges[trim.EdgeIndex].ToNurbsCurve(), scale)
            edge = BRepBuilderAPI_MakeEdge(curve).Edge()
            wire.Add(edge.Reversed() if trim.IsReversed else edge)
        if not wire.IsDone():
            raise ExchangeError(path, "a trimmed 3DM face whose loop is not closed")
        wires.append((loop.LoopType.name == "Outer", wire.Wire()))
    wires.sort(key=lambda w: not w[0])
    maker = BRepBuilderAPI_MakeFace(surface, wires[0][1], True)
    for _, wire in wires[1:]:
        maker.Add(wire)
    if not maker.IsDone():
        raise ExchangeError(path, "a trimmed 3DM face cannot be built")
    fix = ShapeFix_Face(maker.Face())
    fix.Perform()
    return fix.Face()


def _surface(nurbs: Any, scale: float) -> Geom_BSplineSurface:
    """An OCCT B-spline surface from a rhino3dm NurbsSurface, coordinates times ``scale``."""
    nu, nv = nurbs.Points.CountU, nurbs.Points.CountV
    rational = bool(nurbs.IsRational)
    poles = Array2_gp_Pnt(1, nu, 1, nv)
    weights = Array2_double(1, nu, 1, nv)
    for i in range(nu):
        for j in range(nv):
            xyz, w = _homogeneous(nurbs.Points[i, j], rational, scale)
            poles.SetValue(i + 1, j + 1, gp_Pnt(*map(float, xyz)))
            weights.SetValue(i + 1, j + 1, w)
    du, dv = nurbs.Degree(0), nurbs.Degree(1)
    knots_u, mults_u = _knots(nurbs.KnotsU, du)
    knots_v, mults_v = _knots(nurbs.KnotsV, dv)
    uk, um = _double_array(knots_u), _int_array(mults_u)
    vk, vm = _double_array(knots_v), _int_array(mults_v)
    if rational:
        return Geom_BSplineSurface(poles, weights, uk, vk, um, vm, du, dv)
    return Geom_BSplineSurface(poles, uk, vk, um, vm, du, dv)
