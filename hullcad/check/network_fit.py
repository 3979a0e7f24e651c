"""How far the designer's points are from the surfaces: every point of every polycurve."""

from __future__ import annotations

from collections import defaultdict

import numpy as np

from hullcad.check.locate import locate
from hullcad.network.faces import Faces
from hullcad.surface.patch import Patch


def network_distances(faces: Faces, patches: list[Patch]) -> tuple[np.ndarray, dict[str, float]]:
    """Distance of each network point to the nearest patch of the regions it borders, and
    per patch the largest distance of the points nearest to it (model units)."""
    region_patches: dict[int, list[int]] = defaultdict(list)
    for k, patch in enumerate(patches):
        for f in patch.region.faces:
            region_patches[f].append(k)
    df = faces.dart_face
    best: dict[tuple[float, float, float], tuple[float, int]] = {}
    for e in faces.graph.edges:
        near = {
            k
            for f in (int(df[2 * e.id]), int(df[2 * e.id + 1]))
            if f >= 0
            for k in region_patches[f]
        }
        for p in e.points:
            key = (float(p[0]), float(p[1]), float(p[2]))
            for k in near:
                d = locate(patches[k].surface, p)[0]
                if key not in best or d < best[key][0]:
                    best[key] = (d, k)
    per_patch: dict[str, float] = {p.name: 0.0 for p in patches}
    for d, k in best.values():
        per_patch[patches[k].name] = max(per_patch[patches[k].name], d)
    return np.array([d for d, _ in best.values()]), per_patch
