"""Curve pieces ``(curve, first, last)``: a Geom curve between two parameters, and the
nearest point of one to a point (the check's curve index and the design intent's sharp
stretches both measure so)."""

from __future__ import annotations

from collections.abc import Sequence

from OCP.Geom import Geom_Curve
from OCP.GeomAPI import GeomAPI_ProjectPointOnCurve
from OCP.gp import gp_Pnt

Piece = tuple[Geom_Curve, float, float]


def nearest_on_piece(piece: Piece, point: Sequence[float]) -> tuple[float, float]:
    """Distance from ``point`` to the curve piece and the parameter of the nearest point
    (an end, unless OCCT's projection finds a nearer one between them)."""
    curve, a, b = piece
    p = gp_Pnt(*map(float, point))
    best = min((p.Distance(curve.Value(t)), t) for t in (a, b))
    proj = GeomAPI_ProjectPointOnCurve(p, curve, a, b)
    if proj.NbPoints() and proj.LowerDistance() < best[0]:
        best = (proj.LowerDistance(), proj.LowerDistanceParameter())
    return best
