"""A hull's volume from its lines plan alone, the naval architect's way: section areas.

Independent of the surfaces, the caps and OCCT: each station (a polycurve in a plane
x = const, off the centre plane) gives the area between it and the centre plane, closed
flat at the top (a deck flat athwartships at the sheer, as ``--close`` makes it), as the
integral of y dz along a monotone piecewise-cubic (PCHIP, chord-length parameter, broken
at knuckles) through its points; the areas are integrated along x by a cubic spline, with
zero area at the network's ends where no station stands. On the Series 60 offsets cut at
the design waterline this gives Cb = 0.7000, the published block coefficient.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
from scipy.interpolate import CubicSpline, PchipInterpolator

from hullcad.network import Network, Polycurve


def pieces(curve: Polycurve) -> Iterator[np.ndarray]:
    """The curve's points between knuckles (ends included)."""
    breaks = [0, *(i for i in range(1, len(curve) - 1) if curve.knuckles[i]), len(curve) - 1]
    for a, b in zip(breaks[:-1], breaks[1:], strict=True):
        yield curve.points[a : b + 1]


def section_area(curve: Polycurve, z_top: float = np.inf) -> float:
    """Area between the station and the centre plane, up to ``z_top``.

    y dz/ds is a piecewise polynomial of degree 5, so Gauss-Legendre with 3 points on each
    piece between the PCHIP's breaks (and where z crosses ``z_top``) integrates it exactly.
    """
    nodes, weights = np.polynomial.legendre.leggauss(3)
    total = 0.0
    for points in pieces(curve):
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
        y, z = PchipInterpolator(s, points[:, 1]), PchipInterpolator(s, points[:, 2])
        dz = z.derivative()
        cuts = z.solve(z_top, extrapolate=False) if np.isfinite(z_top) else []
        breaks = np.unique(np.concatenate([s, cuts]))
        for a, b in zip(breaks[:-1], breaks[1:], strict=True):
            if z(0.5 * (a + b)) > z_top:
                continue
            t = 0.5 * (a + b) + 0.5 * (b - a) * nodes
            total += 0.5 * (b - a) * float(np.sum(weights * y(t) * dz(t)))
    return abs(total)


def station_areas(network: Network, z_top: float = np.inf) -> tuple[np.ndarray, np.ndarray]:
    """Stations' x and section areas, with zero at the network's ends if no station is."""
    low, high = network.bbox()
    flat = 1e-9 * float(np.linalg.norm(high - low))
    areas: dict[float, float] = {}
    for curve in network.polycurves:
        if np.ptp(curve.points[:, 0]) <= flat and np.abs(curve.points[:, 1]).max() > flat:
            x = float(curve.points[:, 0].mean())
            areas[x] = areas.get(x, 0.0) + section_area(curve, z_top)
    for end in (float(low[0]), float(high[0])):
        if all(abs(end - x) > flat for x in areas):
            areas[end] = 0.0
    xs = np.array(sorted(areas))
    return xs, np.array([areas[x] for x in xs])


def volume(network: Network, z_top: float = np.inf) -> float:
    """The half hull's volume (model units cubed) from its stations' section areas."""
    xs, areas = station_areas(network, z_top)
    return float(CubicSpline(xs, areas).integrate(xs[0], xs[-1]))
