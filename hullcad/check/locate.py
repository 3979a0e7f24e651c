"""The nearest point of a patch to a point: on its surface or on one of its four sides.

Surface projection alone can miss a point that lies exactly on a side of a strongly shaped
patch (it starts from a coarse grid), so the four boundary iso-curves are searched too.
"""

from __future__ import annotations

from functools import cache

import numpy as np
from OCP.Geom import Geom_BSplineSurface, Geom_Curve
from OCP.GeomAPI import GeomAPI_ProjectPointOnCurve, GeomAPI_ProjectPointOnSurf
from OCP.GeomLProp import GeomLProp_SLProps
from OCP.gp import gp_Pnt


@cache
def _sides(surface: Geom_BSplineSurface) -> tuple[tuple[Geom_Curve, str, float], ...]:
    u0, u1, v0, v1 = surface.Bounds()
    return (
        (surface.UIso(u0), "u", u0),
        (surface.UIso(u1), "u", u1),
        (surface.VIso(v0), "v", v0),
        (surface.VIso(v1), "v", v1),
    )


def locate(surface: Geom_BSplineSurface, point: np.ndarray) -> tuple[float, float, float]:
    """Distance from ``point`` to the patch and the parameters (u, v) of the nearest point."""
    p = gp_Pnt(*map(float, point))
    best = (np.inf, 0.0, 0.0)
    proj = GeomAPI_ProjectPointOnSurf(p, surface)
    if proj.NbPoints():
        u, v = proj.LowerDistanceParameters()
        best = (proj.LowerDistance(), u, v)
    for iso, fixed, value in _sides(surface):
        on = GeomAPI_ProjectPointOnCurve(p, iso)
        if on.NbPoints() and on.LowerDistance() < best[0]:
            t, d = on.LowerDistanceParameter(), on.LowerDistance()
            best = (d, value, t) if fixed == "u" else (d, t, value)
    return best


def normal(surface: Geom_BSplineSurface, u: float, v: float) -> np.ndarray:
    """The unit normal at (u, v), or zeros where it is not defined."""
    props = GeomLProp_SLProps(surface, u, v, 1, 1e-9)
    if not props.IsNormalDefined():
        return np.zeros(3)
    n = props.Normal()
    return np.array([n.X(), n.Y(), n.Z()])
