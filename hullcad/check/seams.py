"""Along every side two patches share: the gap between their surfaces and the angle between
their normals, sampled on the shared curve; chines and knuckle lines reported apart.

Every patch's normal points outward (its sides run counter-clockwise seen from outside), so
the angle is measured between the two outward normals: a fold, where one patch turns back
over the other, reads as up to 180 degrees, not as a small angle.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hullcad.check.figures import SingularNode, singular_nodes
from hullcad.network.faces import Faces
from hullcad.surface.continuity import Seam, Singular, boundary_uv, find_seams, singular_ends
from hullcad.surface.curves import SideCurves
from hullcad.surface.patch import Patch, curve_sharpness, seam_nodes, singular_reach
from hullcad.surface.project import project
from hullcad.tolerance import G1_DEG

#: samples along a seam: this many, plus this many per network node inside it
SAMPLES_PER_SEAM = 8
SAMPLES_PER_NODE = 4


@dataclass(frozen=True)
class SeamReport:
    """Largest gap (model units) and normal angles (degrees) over all shared sides, and
    the singular nodes (their reach left out of the smooth angles)."""

    max_gap: float
    smooth_angles: np.ndarray
    sharp_angles: np.ndarray
    samples: int
    singular: tuple[Singular, ...] = ()

    def singular_nodes(self, mm_per_unit: float = 1.0) -> tuple[SingularNode, ...]:
        """The singular nodes in mm, each once."""
        return singular_nodes(
            SingularNode.at(np.multiply(s.point, mm_per_unit), s.angle, s.reach * mm_per_unit)
            for s in self.singular
        )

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
    projected onto both patches, starting from where they should be. Within a singular
    end's reach (the one the patches turn to each other in) the angles are left out."""
    keys = [p.keys for p in patches]
    nets = [p.net for p in patches]
    gaps, smooth, sharp_angles = [0.0], [], []
    singular: list[Singular] = []
    count = 0
    for seam in find_seams(keys, curve_sharpness(faces, sides)):
        nodes = seam_nodes(seam, faces, sides)
        t = _samples(seam, len(nodes) - 2)
        points = _seam_points(seam, patches, sides, t)
        odd = singular_ends(seam, nets, keys, G1_DEG, singular_reach(nodes))
        singular.extend(odd)
        loose = np.zeros(len(t), dtype=bool)
        for s in odd:
            loose |= np.linalg.norm(points - np.array(s.point), axis=1) < s.reach
        normals = []
        worst = np.zeros(len(t))
        for patch, side in ((seam.a, seam.a_side), (seam.b, seam.b_side)):
            net = nets[patch]
            proj = project(net, points, start=boundary_uv(side, seam.params(patch, keys, t)))
            worst = np.maximum(worst, proj.distance)
            normals.append(net.normals(proj.u, proj.v))
        cos = np.clip(np.einsum("ij,ij->i", normals[0], normals[1]), -1.0, 1.0)
        angles = np.degrees(np.arccos(cos))
        on_sharp = seam.sharp(t)
        gaps.append(float(worst.max()))
        smooth.extend(angles[~on_sharp & ~loose].tolist())
        sharp_angles.extend(angles[on_sharp].tolist())
        count += len(t)
    return SeamReport(
        float(max(gaps)), np.array(smooth), np.array(sharp_angles), count, tuple(singular)
    )


def _seam_points(seam: Seam, patches: list[Patch], sides: SideCurves, t: np.ndarray) -> np.ndarray:
    """Points of the shared curve at parameters ``t``: the network's spline, or a spoke as
    the first patch holds it."""
    if isinstance(seam.curve, tuple) and seam.curve[0] == "curve":
        return sides.numpy_spline(seam.curve[1])(t)
    keys = [p.keys for p in patches]
    return patches[seam.a].net.evaluate(*boundary_uv(seam.a_side, seam.params(seam.a, keys, t)))
