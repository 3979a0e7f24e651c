"""Points inside the network's faces: each four-sided face's own Coons patch of its curves.

Curves hold a surface only along themselves; between them a fit is free, and a fairness
energy alone lets it sag between stations (Series 60's flat of bottom, 81 mm between two
stations 10 m apart) or flatten a bulge into pillows. Each face of the network is a small
four-sided bay of curves; the bilinearly blended Coons patch of its four sides (the
designer's splines) is what the lines say the hull does there: flat where the four curves
lie in a plane, the section's bulge carried from one station to the next. A few of its
points, weighted lightly, tell the fit so; the curves themselves still decide.
"""

from __future__ import annotations

import numpy as np

from hullcad.network.corners import sides as loop_sides
from hullcad.network.faces import Faces
from hullcad.partition.model import Region
from hullcad.surface.curves import SideCurves

#: samples per edge describing a face's side
EDGE_SAMPLES = 12
#: where in each face (both Coons parameters) its points are taken
AT = (1.0 / 3.0, 2.0 / 3.0)


def _side(
    faces: Faces, sides: SideCurves, chain: list[int], uv: dict[int, np.ndarray]
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A face's side as a polyline: points (designer's splines), their (u, v), and the
    chord-length parameter on [0, 1]."""
    g = faces.graph
    f = np.linspace(0.0, 1.0, EDGE_SAMPLES)
    pts, params = [], []
    for k, dart in enumerate(chain):
        e = g.edges[dart >> 1]
        t = sides.designed(e.curve).params
        a, b = (e.last, e.first) if dart & 1 else (e.first, e.last)
        na, nb = (e.end, e.start) if dart & 1 else (e.start, e.end)
        steps = f if k == 0 else f[1:]
        pts.append(sides.numpy_spline(e.curve, designed=True)(t[a] + steps * (t[b] - t[a])))
        params.append((1 - steps)[:, None] * uv[na][None, :] + steps[:, None] * uv[nb][None, :])
    xyz, p = np.concatenate(pts), np.concatenate(params)
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xyz, axis=0), axis=1))])
    return xyz, p, arc / max(arc[-1], 1e-300)


def _at(side: tuple[np.ndarray, np.ndarray, np.ndarray], s: float) -> np.ndarray:
    """The side's point and (u, v) at chord parameter ``s`` (5 values)."""
    xyz, p, arc = side
    both = np.hstack([xyz, p])
    return np.array([np.interp(s, arc, both[:, c]) for c in range(both.shape[1])])


def face_points(
    faces: Faces, sides: SideCurves, region: Region, uv: dict[int, np.ndarray]
) -> tuple[np.ndarray, np.ndarray]:
    """Points (n, 3) inside the region's four-sided faces, on each face's Coons patch of
    its sides, and their (u, v) (n, 2) by the same blend of the sides' parameters."""
    out = []
    for f in sorted(region.faces):
        face = faces.faces[f]
        chains = loop_sides(faces.graph, list(face.darts))
        if len(chains) != 4 or any(not chain for chain in chains):
            continue
        c = [_side(faces, sides, chain, uv) for chain in chains]
        corners = [_at(c[0], 0.0), _at(c[1], 0.0), _at(c[2], 0.0), _at(c[3], 0.0)]
        p00, p10, p11, p01 = corners
        for s in AT:
            for t in AT:
                out.append(
                    (1 - t) * _at(c[0], s)
                    + t * _at(c[2], 1 - s)
                    + (1 - s) * _at(c[3], 1 - t)
                    + s * _at(c[1], t)
                    - (1 - s) * (1 - t) * p00
                    - s * (1 - t) * p10
                    - s * t * p11
                    - (1 - s) * t * p01
                )
    if not out:
        return np.zeros((0, 3)), np.zeros((0, 2))
    values = np.array(out)
    return values[:, :3], np.clip(values[:, 3:], 0.0, 1.0)
