"""OCC's plain loft through a lines plan's stations: the baseline a conversion must beat.

``BRepOffsetAPI_ThruSections`` (smooth, not ruled) through the stations alone, waterlines
and buttocks ignored, each station the designer's spline through its points: what an
exporter that skins sections gives, measured side by side with the conversion over the
span the stations cover.
"""

from __future__ import annotations

import numpy as np
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge, BRepBuilderAPI_MakeWire
from OCP.BRepOffsetAPI import BRepOffsetAPI_ThruSections
from OCP.TopoDS import TopoDS_Shape

from hullcad.exchange.read import ExchangeError
from hullcad.network.model import Network
from hullcad.surface.curves import SideCurves


def stations(network: Network, prefix: str = "ST") -> list[int]:
    """The network's stations (polycurves named ``prefix`` + number, x constant), aft to
    forward."""
    found = []
    for k, c in enumerate(network.polycurves):
        numbered = c.name[len(prefix) :].replace(".", "", 1).isdigit()
        flat = np.ptp(c.points[:, 0]) <= network.tolerance
        if c.name.startswith(prefix) and numbered and flat:
            found.append(k)
    return sorted(found, key=lambda k: float(network.polycurves[k].points[0, 0]))


def loft_stations(network: Network) -> TopoDS_Shape:
    """The smooth loft through the stations' splines (model units)."""
    sides = SideCurves(network, lean=0.0)
    maker = BRepOffsetAPI_ThruSections(False, False, 1e-6)
    picked = stations(network)
    if len(picked) < 2:
        raise ExchangeError(network.source, "fewer than two stations to loft through")
    for k in picked:
        edge = BRepBuilderAPI_MakeEdge(sides.designed(k).spline).Edge()
        maker.AddWire(BRepBuilderAPI_MakeWire(edge).Wire())
    maker.Build()
    if not maker.IsDone():
        raise ExchangeError(network.source, "the loft through the stations failed")
    return maker.Shape()


def station_span(network: Network) -> tuple[float, float]:
    """The x range (model units) the stations cover."""
    xs = [float(network.polycurves[k].points[0, 0]) for k in stations(network)]
    return min(xs), max(xs)
