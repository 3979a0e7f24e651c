"""Along every side two patches share: the gap between their surfaces and the angle between
their normals, sampled on the shared curve; chines and knuckle lines reported apart.

Every patch's normal points outward (its sides run counter-clockwise seen from outside), so
the angle is measured between the two outward normals: a fold, where one patch turns back
over the other, reads as up to 180 degrees, not as a small angle.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hullcad.network.faces import Faces
from hullcad.surface.continuity import Seam, boundary_uv, find_seams
from hullcad.surface.curves import SideCurves
from hullcad.surface.patch import Patch, curve_sharpness, seam_nodes
from hullcad.surface.project import project

#: samples along a seam: this many, plus this many per network node inside it
SAMPLES_PER_SEAM = 8
SAMPLES_PER_NODE = 4


@dataclass(frozen=True)
class SeamReport:
    """Largest gap (model units) and normal angles (degrees) over all shared sides."""

    max_gap: float
    smooth_angles: np.ndarray
    sharp_angles: np.ndarray
    samples: int

    @property
    def g1_smooth_max(self) -> float:
        return float(self.smooth_angles.max()) if len(self.smooth_angles) else 0.0

    @property
    def g1_smooth_p95(self) -> float:
        return float(np.percentile(self.smooth_angles, 95)) if len(self.smooth_angles) else 0.0

    @property
    def g1_sharp_min(self) -> float | None:
        return float(self.sharp_angles.min()) if len(self.sharp_angles) else None


def _samples(seam: Seam, nodes: int) -> np.ndarray:
    """Curve parameters strictly inside the seam, at even steps."""
    n = SAMPLES_PER_SEAM + SAMPLES_PER_NODE * nodes
    return seam.lo + (np.arange(n) + 0.5) / n * (seam.hi - seam.lo)


def seams(faces: Faces, patches: list[Patch], sides: SideCurves) -> SeamReport:
    """Gap and outward-normal angle at samples along every seam. Points are taken on the
    shared curve (the network's spline, or a spoke as the first patch holds it) and
    projected onto both patches, starting from where they should be."""
    keys = [p.keys for p in patches]
    gaps, smooth, sharp_angles = [0.0], [], []
    count = 0
    for seam in find_seams(keys, curve_sharpness(faces, sides)):
        t = _samples(seam, len(seam_nodes(seam, faces, sides)) - 2)
        feet = {}
        for patch, side in ((seam.a, seam.a_side), (seam.b, seam.b_side)):
            feet[patch] = boundary_uv(side, seam.params(patch, keys, t))
        if isinstance(seam.curve, tuple) and seam.curve[0] == "curve":
            points = sides.numpy_spline(seam.curve[1])(t)
        else:
            points = patches[seam.a].net.evaluate(*feet[seam.a])
        normals = []
        worst = np.zeros(len(t))
        for patch in (seam.a, seam.b):
            net = patches[patch].net
            proj = project(net, points, start=feet[patch])
            worst = np.maximum(worst, proj.distance)
            normals.append(net.normals(proj.u, proj.v))
        cos = np.clip(np.einsum("ij,ij->i", normals[0], normals[1]), -1.0, 1.0)
        angles = np.degrees(np.arccos(cos))
        on_sharp = seam.sharp(t)
        gaps.append(float(worst.max()))
        smooth.extend(angles[~on_sharp].tolist())
        sharp_angles.extend(angles[on_sharp].tolist())
        count += len(t)
    return SeamReport(float(max(gaps)), np.array(smooth), np.array(sharp_angles), count)
