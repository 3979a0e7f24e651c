"""Curve pieces in mm, sampled into a k-d tree: the nearest curve to a point, exactly."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from hullcad.exchange.pieces import Piece, nearest_on_piece

#: samples per curve in a :class:`CurveIndex`
CURVE_SAMPLES = 64


@dataclass(frozen=True, eq=False)
class CurveIndex:
    """Curve pieces ``(curve, first, last)`` in mm, densely sampled in a k-d tree."""

    pieces: tuple[Piece, ...]
    owner: np.ndarray
    tree: cKDTree
    spacing: np.ndarray


def curve_index(pieces: Sequence[Piece]) -> CurveIndex:
    """A nearest-curve index over ``pieces`` (at least one)."""
    samples, owner, spacing = [], [], []
    for k, (curve, a, b) in enumerate(pieces):
        pts = np.array([curve.Value(float(t)).Coord() for t in np.linspace(a, b, CURVE_SAMPLES)])
        samples.append(pts)
        owner.append(np.full(len(pts), k))
        spacing.append(float(np.linalg.norm(np.diff(pts, axis=0), axis=1).max()))
    return CurveIndex(
        tuple(pieces), np.concatenate(owner), cKDTree(np.vstack(samples)), np.array(spacing)
    )


def nearest(index: CurveIndex, point: np.ndarray, exclude: int = -1) -> tuple[float, int, float]:
    """Distance to the nearest piece (other than ``exclude``), its index and parameter there.

    Pieces are candidates when their nearest sample is within the nearest sample distance
    plus both pieces' sample spacings; each candidate is projected on exactly.
    """
    k = min(len(index.owner), 4 * CURVE_SAMPLES)
    dists, rows = index.tree.query(point, k=k)
    dists, rows = np.atleast_1d(dists), np.atleast_1d(rows)
    near: dict[int, float] = {}
    for d, row in zip(dists, rows, strict=True):
        c = int(index.owner[row])
        if c != exclude and c not in near:
            near[c] = float(d)
    if not near:
        return np.inf, -1, 0.0
    first = min(near, key=near.__getitem__)
    reach = near[first] + index.spacing[first]
    best = (np.inf, -1, 0.0)
    for c, d in near.items():
        if d <= reach + index.spacing[c]:
            dist, t = nearest_on_piece(index.pieces[c], point)
            if dist < best[0]:
                best = (dist, c, t)
    return best


def on_curves(index: CurveIndex | None, points: np.ndarray, within: float) -> np.ndarray:
    """Which points lie within ``within`` (mm) of the indexed curves."""
    on = np.zeros(len(points), bool)
    if index is None or not len(points):
        return on
    # a sample farther than the spacing plus the tolerance proves a point off the curves
    sampled = index.tree.query(points)[0]
    for i in np.flatnonzero(sampled <= index.spacing.max() + within):
        on[i] = nearest(index, points[i])[0] <= within
    return on
