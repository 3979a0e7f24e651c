"""How far the designer's points are from a conversion's patches: every point of every
polycurve, measured as the file check measures a file's faces
(:func:`hullcad.check.flaws.network_distances`)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from OCP.TopoDS import TopoDS_Face

from hullcad.check.flaws import network_distances as face_distances
from hullcad.check.locate import RECHECK_MM
from hullcad.network.faces import Faces
from hullcad.surface.patch import Patch


def network_points(faces: Faces) -> np.ndarray:
    """Every point of every edge of the network, once (model units)."""
    index: dict[tuple[float, float, float], int] = {}
    for e in faces.graph.edges:
        for p in e.points:
            index.setdefault((float(p[0]), float(p[1]), float(p[2])), len(index))
    return np.array(list(index), dtype=float).reshape(-1, 3)


def network_distances(
    faces: Faces, patches: list[Patch], patch_faces: Sequence[TopoDS_Face]
) -> tuple[np.ndarray, dict[str, float]]:
    """Distance of each network point to the nearest patch (its face in ``patch_faces``,
    in the patches' order), and per patch the largest distance of the points nearest to it
    (model units)."""
    tol = faces.graph.network.tolerances
    nearest = face_distances(patch_faces, network_points(faces), recheck=tol.from_mm(RECHECK_MM))
    per_patch: dict[str, float] = {p.name: 0.0 for p in patches}
    for d, k in zip(nearest.distance, nearest.face, strict=True):
        if k >= 0:
            per_patch[patches[k].name] = max(per_patch[patches[k].name], float(d))
    return nearest.distance, per_patch
