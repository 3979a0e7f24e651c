"""The design intent of a conversion: the faces it makes and where its shell is sharp.

Chines and knuckle lines come from the network, exactly: along each side two patches share,
the pieces lying on sharp network edges (:func:`~hullcad.surface.continuity.is_sharp`),
mirrored too with ``--mirror``. Where the hull meets its mirror image or a cap, and where
caps meet, the corner is designed: every such shared edge is a ``corner`` stretch.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import TYPE_CHECKING

import numpy as np
from OCP.BRepAdaptor import BRepAdaptor_Curve

from hullcad.exchange.intent import Intent, Kind, Stretch, rounded
from hullcad.exchange.topology import edge_uses
from hullcad.network import Faces
from hullcad.network.graph import snapped
from hullcad.surface.continuity import Seam, find_seams, is_sharp
from hullcad.surface.curves import SideCurves
from hullcad.surface.patch import curve_sharpness

if TYPE_CHECKING:
    from hullcad.convert import Conversion


def _runs(faces: Faces, sides: SideCurves, seam: Seam) -> Iterator[tuple[Kind, int, float, float]]:
    """The sharp pieces of a seam: kind, polycurve and curve parameter range, merged where
    sharp network edges of one kind follow each other."""
    if not (isinstance(seam.curve, tuple) and seam.curve[0] == "curve"):
        return  # a spoke of a cut region is never sharp
    c = seam.curve[1]
    graph = faces.graph
    params = sides.spline(c).params
    current: tuple[Kind, float, float] | None = None
    for e in graph.curve_edges[c]:
        edge = graph.edges[e]
        lo = max(seam.lo, float(params[edge.first]))
        hi = min(seam.hi, float(params[edge.last]))
        if hi <= lo or not is_sharp(faces, e):
            if current is not None:
                yield current[0], c, current[1], current[2]
            current = None
            continue
        kind: Kind = "chine" if edge.chine else "knuckle"
        if current is not None and current[0] == kind:
            current = (kind, current[1], hi)
        else:
            if current is not None:
                yield current[0], c, current[1], current[2]
            current = (kind, lo, hi)
    if current is not None:
        yield current[0], c, current[1], current[2]


def _network_stretches(conversion: Conversion) -> list[Stretch]:
    """The chine and knuckle pieces of every seam of the half hull, in mm."""
    graph = conversion.faces.graph
    # the curves the patches' sides were cut from (a Conversion made by hand may lack them)
    sides = conversion.sides or SideCurves(snapped(graph))
    mm = conversion.network.tolerances.mm_per_unit
    keys = [p.keys for p in conversion.patches]
    out = []
    for seam in find_seams(keys, curve_sharpness(conversion.faces, sides)):
        for kind, c, t0, t1 in _runs(conversion.faces, sides, seam):
            spline = sides.numpy_spline(c)
            points = spline(np.array([t0, 0.5 * (t0 + t1), t1])) * mm
            a, b, d = (rounded(p) for p in points)
            out.append(Stretch(kind, graph.network.polycurves[c].name, (a, b, d)))
    return out


def _corner_stretches(conversion: Conversion) -> list[Stretch]:
    """Every shared edge of the written shape between faces of different groups (half,
    its mirror image, caps) or between two caps, in mm."""
    groups = conversion.groups
    mm = conversion.network.tolerances.mm_per_unit
    out = []
    for edge, used in edge_uses(conversion.shape):
        users = sorted(set(used))
        if len(users) != 2:
            continue
        a, b = (groups[k] for k in users)
        if a == b and a != "cap":
            continue
        curve = BRepAdaptor_Curve(edge)
        t0, t1 = curve.FirstParameter(), curve.LastParameter()
        ends = [np.array(curve.Value(t).Coord()) * mm for t in (t0, 0.5 * (t0 + t1), t1)]
        p, q, r = (rounded(e) for e in ends)
        out.append(Stretch("corner", "", (p, q, r)))
    return out


def design_intent(conversion: Conversion) -> Intent:
    """What a file of ``conversion`` must say for a checker that has no network."""
    half = _network_stretches(conversion)
    mirrored = [s.mirrored() for s in half] if conversion.mirror else []
    sharp = half + mirrored + _corner_stretches(conversion)
    return Intent(tuple(conversion.names), tuple(sharp))
