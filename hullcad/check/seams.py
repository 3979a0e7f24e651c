"""Along every side two regions share: the gap between their surfaces and the angle between
their normals, sampled on the designer's curve; chines and knuckle lines reported apart.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass

import numpy as np

from hullcad.check.locate import locate, normal
from hullcad.network.faces import Faces
from hullcad.surface.curves import SideCurves, sample
from hullcad.surface.patch import Patch

SAMPLES_PER_EDGE = 5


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


def is_sharp(faces: Faces, edge: int) -> bool:
    """A chine, or a piece of a knuckle line: the curves crossing it break at both its ends."""
    g = faces.graph
    e = g.edges[edge]
    if e.chine:
        return True
    return all(any(c != e.curve for c in g.knuckles[n]) for n in (e.start, e.end))


def _nearest(patches: list[Patch], point: np.ndarray) -> tuple[float, np.ndarray]:
    """Distance to the nearest of the patches and its unit normal there."""
    best = (np.inf, np.zeros(3))
    for patch in patches:
        dist, u, v = locate(patch.surface, point)
        if dist < best[0]:
            best = (dist, normal(patch.surface, u, v))
    return best


def seams(faces: Faces, patches: list[Patch], sides: SideCurves) -> SeamReport:
    """Gap and normal angle at samples along every edge between two different regions,
    sampled on the edge's side curve (which both neighbours hold exactly)."""
    region_of_face: dict[int, int] = {}
    by_region: dict[int, list[Patch]] = defaultdict(list)
    ids = {id(p.region): k for k, p in enumerate(patches)}
    for patch in patches:
        key = ids[id(patch.region)]
        by_region[key].append(patch)
        for f in patch.region.faces:
            region_of_face[f] = key
    gaps, smooth, sharp = [0.0], [], []
    df = faces.dart_face
    for e in faces.graph.edges:
        a, b = int(df[2 * e.id]), int(df[2 * e.id + 1])
        if a < 0 or b < 0 or region_of_face[a] == region_of_face[b]:
            continue
        left, right = by_region[region_of_face[a]], by_region[region_of_face[b]]
        pts = sample(sides.side(e.curve, e.first, e.last), SAMPLES_PER_EDGE + 2)[1:-1]
        for p in pts:
            da, na = _nearest(left, p)
            db, nb = _nearest(right, p)
            gaps.append(max(da, db))
            angle = float(np.degrees(np.arccos(np.clip(abs(na @ nb), -1.0, 1.0))))
            (sharp if is_sharp(faces, e.id) else smooth).append(angle)
    return SeamReport(float(max(gaps)), np.array(smooth), np.array(sharp), len(gaps) - 1)
