"""The nearest point of a patch to a point: on its surface or on one of its four sides.

Surface projection alone can miss a point that lies exactly on a side of a strongly shaped
patch (it starts from a coarse grid), so the four boundary iso-curves are searched too.
"""

from __future__ import annotations

import numpy as np
from OCP.Geom import Geom_BSplineSurface, Geom_Surface
from OCP.GeomAPI import GeomAPI_ProjectPointOnCurve, GeomAPI_ProjectPointOnSurf
from OCP.gp import gp_Pnt

#: points a local projection leaves farther than this (mm) are looked for again, globally:
#: a local projection finds a point of the surface, so its distance is never too small,
#: but from a poor start it may not find the nearest
RECHECK_MM = 0.02


class Locator:
    """Global projection onto one surface and its four sides, the projectors built once
    for all the points looked for on it."""

    def __init__(self, surface: Geom_Surface) -> None:
        u0, u1, v0, v1 = surface.Bounds()
        self._surface = GeomAPI_ProjectPointOnSurf()
        self._surface.Init(surface, u0, u1, v0, v1)
        self._sides = []
        for iso, fixed, value in (
            (surface.UIso(u0), "u", u0),
            (surface.UIso(u1), "u", u1),
            (surface.VIso(v0), "v", v0),
            (surface.VIso(v1), "v", v1),
        ):
            proj = GeomAPI_ProjectPointOnCurve()
            proj.Init(iso, iso.FirstParameter(), iso.LastParameter())
            self._sides.append((proj, fixed, value))

    def locate(self, point: np.ndarray) -> tuple[float, float, float]:
        """Distance from ``point`` to the patch and the parameters (u, v) of the nearest
        point."""
        p = gp_Pnt(*map(float, point))
        best = (np.inf, 0.0, 0.0)
        self._surface.Perform(p)
        if self._surface.NbPoints():
            u, v = self._surface.LowerDistanceParameters()
            best = (self._surface.LowerDistance(), u, v)
        for proj, fixed, value in self._sides:
            proj.Perform(p)
            if proj.NbPoints() and proj.LowerDistance() < best[0]:
                t, d = proj.LowerDistanceParameter(), proj.LowerDistance()
                best = (d, value, t) if fixed == "u" else (d, t, value)
        return best

    def distance(self, point: np.ndarray) -> float:
        """Distance from ``point`` to the patch."""
        return self.locate(point)[0]


def locate(surface: Geom_BSplineSurface, point: np.ndarray) -> tuple[float, float, float]:
    """Distance from ``point`` to the patch and the parameters (u, v) of the nearest point."""
    return Locator(surface).locate(point)
