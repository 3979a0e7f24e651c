"""A network's curves in mm for the check: its edges, open boundary and points,
with their mirror image for a file holding both halves."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from OCP.Bnd import Bnd_Box
from OCP.BRepBndLib import BRepBndLib
from OCP.Geom import Geom_Curve
from OCP.gp import gp_Ax2, gp_Dir, gp_Pnt
from OCP.TopoDS import TopoDS_Shape

from hullcad.check.curve_index import CurveIndex, curve_index, on_curves
from hullcad.network import Faces, Network
from hullcad.network import faces_of as network_faces
from hullcad.network.graph import snapped
from hullcad.surface.continuity import is_sharp
from hullcad.surface.curves import SideCurves
from hullcad.tolerance import BOUNDARY_MM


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
    #: the designer's curves of the snapped network (model units), made once per check
    sides: SideCurves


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
    return NetworkCurves(
        found, index, sharp, boundary, points, inner, half, boundary, near_mm, sides
    )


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
        net.sides,
    )


def holds_both_halves(shape: TopoDS_Shape, net: NetworkCurves) -> bool:
    """Whether the shell reaches across the centre plane as far as the half network spans
    it: a file with the mirror image too (``--mirror``)."""
    box = Bnd_Box()
    BRepBndLib.Add_s(shape, box)
    half_breadth = float(net.points[:, 1].max())
    return net.points[:, 1].min() >= -net.near_mm and -box.CornerMin().Y() > 0.5 * half_breadth
