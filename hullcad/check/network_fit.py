"""How far the designer's points are from the surfaces: every point of every polycurve."""

from __future__ import annotations

from collections import defaultdict

import numpy as np

from hullcad.check.locate import RECHECK_MM, Locator
from hullcad.network.faces import Faces
from hullcad.surface.patch import Patch
from hullcad.surface.project import project


def network_distances(faces: Faces, patches: list[Patch]) -> tuple[np.ndarray, dict[str, float]]:
    """Distance of each network point to the nearest patch of the regions it borders, and
    per patch the largest distance of the points nearest to it (model units)."""
    recheck = faces.graph.network.tolerances.from_mm(RECHECK_MM)
    region_patches: dict[int, list[int]] = defaultdict(list)
    for k, patch in enumerate(patches):
        for f in patch.region.faces:
            region_patches[f].append(k)
    df = faces.dart_face
    index: dict[tuple[float, float, float], int] = {}
    per_patch_points: dict[int, list[int]] = defaultdict(list)
    for e in faces.graph.edges:
        near = {
            k
            for f in (int(df[2 * e.id]), int(df[2 * e.id + 1]))
            if f >= 0
            for k in region_patches[f]
        }
        for p in e.points:
            key = (float(p[0]), float(p[1]), float(p[2]))
            i = index.setdefault(key, len(index))
            for k in near:
                per_patch_points[k].append(i)
    points = np.array(list(index), dtype=float).reshape(-1, 3)
    best = np.full(len(points), np.inf)
    owner = np.full(len(points), -1)
    candidates: dict[int, list[int]] = defaultdict(list)
    for k, ids in per_patch_points.items():
        ids_arr = np.unique(ids)
        dist = project(patches[k].net, points[ids_arr]).distance
        better = dist < best[ids_arr]
        best[ids_arr[better]] = dist[better]
        owner[ids_arr[better]] = k
        for i in ids_arr:
            candidates[int(i)].append(k)
    locators: dict[int, Locator] = {}
    for i in np.flatnonzero(best > recheck):  # a poor local start, perhaps: look globally
        for k in candidates[int(i)]:
            dist = locators.setdefault(k, Locator(patches[k].surface)).distance(points[i])
            if dist < best[i]:
                best[i], owner[i] = dist, k
    per_patch: dict[str, float] = {p.name: 0.0 for p in patches}
    for d, k in zip(best, owner, strict=True):
        if k >= 0:
            per_patch[patches[k].name] = max(per_patch[patches[k].name], float(d))
    return best, per_patch
