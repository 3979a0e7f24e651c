"""Where polycurves touch: segment pairs within a tolerance, found through a k-d tree in chunks,
their closest points, and the contacts grouped into crossings."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from hullcad.network.model import Polycurve

#: A piece may have about this many neighbours in the tree before ``h`` is shrunk.
_NEIGHBOURS = 24
#: Never cut the segments into more pieces than this.
_MAX_PIECES = 4_000_000
#: Segment pairs whose closest points are computed at once.
_CHUNK = 500_000


@dataclass(frozen=True)
class Segments:
    """All segments of a network, numbered globally, curve by curve."""

    start: np.ndarray  # (n, 3) first point
    end: np.ndarray  # (n, 3) last point
    delta: np.ndarray  # (n, 3) last point minus first
    curve: np.ndarray  # (n,) index of the polycurve
    local: np.ndarray  # (n,) index of the segment in its polycurve
    offset: np.ndarray  # (curves,) global number of each polycurve's first segment

    @classmethod
    def of(cls, curves: tuple[Polycurve, ...]) -> Segments:
        counts = np.array([len(c) - 1 for c in curves], dtype=np.int64)
        curve = np.repeat(np.arange(len(curves), dtype=np.int64), counts)
        local = np.arange(len(curve), dtype=np.int64) - np.repeat(
            np.cumsum(counts) - counts, counts
        )
        start = np.concatenate([c.points[:-1] for c in curves])
        end = np.concatenate([c.points[1:] for c in curves])
        return cls(start, end, end - start, curve, local, np.cumsum(counts) - counts)

    def __len__(self) -> int:
        return len(self.curve)


@dataclass(frozen=True)
class Contacts:
    """One row per contact between two curves: its closest pair of segments and points."""

    seg_i: np.ndarray  # global segment on the lower-numbered curve
    seg_j: np.ndarray  # global segment on the other curve
    point_i: np.ndarray  # (m, 3) closest point on seg_i
    point_j: np.ndarray  # (m, 3) closest point on seg_j
    span_i: np.ndarray  # (m, 2) first and last local segment of the contact on curve i
    span_j: np.ndarray  # (m, 2) the same on curve j


def candidate_pairs(segments: Segments, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Pairs of segments of different curves that may come within ``tol``, lower curve first."""
    length = np.linalg.norm(segments.delta, axis=1)
    total = float(length.sum())
    h = max(float(np.median(length)), tol, total / _MAX_PIECES)
    while True:
        count = np.maximum(1, np.ceil(length / h)).astype(np.int64)
        owner = np.repeat(np.arange(len(segments), dtype=np.int64), count)
        k = np.arange(len(owner), dtype=np.int64) - np.repeat(np.cumsum(count) - count, count)
        fraction = (k + 0.5) / count[owner]
        centres = segments.start[owner] + fraction[:, None] * segments.delta[owner]
        radius = (h + tol) * (1 + 1e-9)
        tree = cKDTree(centres)
        sample = centres[:: max(1, len(centres) // 1000)]
        mean = float(np.mean(tree.query_ball_point(sample, radius, return_length=True)))
        shorter = max(h * (_NEIGHBOURS / 2) / mean, tol, total / _MAX_PIECES)
        if mean <= _NEIGHBOURS or shorter > 0.8 * h:
            break
        h = shorter
    pairs = tree.query_pairs(radius, output_type="ndarray")
    a, b = owner[pairs[:, 0]], owner[pairs[:, 1]]
    ca, cb = segments.curve[a], segments.curve[b]
    keep = ca != cb
    a, b, swap = a[keep], b[keep], (ca > cb)[keep]
    lo, hi = np.where(swap, b, a), np.where(swap, a, b)
    n = len(segments)
    key = np.unique(lo * n + hi)
    return key // n, key % n


def closest_points(
    p1: np.ndarray, d1: np.ndarray, p2: np.ndarray, d2: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Closest points of segments ``p1 + s d1`` and ``p2 + t d2`` (row by row) and their gap."""
    r = p1 - p2
    a = np.maximum(np.einsum("ij,ij->i", d1, d1), np.finfo(float).tiny)
    e = np.maximum(np.einsum("ij,ij->i", d2, d2), np.finfo(float).tiny)
    b = np.einsum("ij,ij->i", d1, d2)
    c = np.einsum("ij,ij->i", d1, r)
    f = np.einsum("ij,ij->i", d2, r)
    denom = a * e - b * b
    skew = denom > 1e-12 * a * e  # parallel segments: start from s = 0
    s = np.where(skew, np.clip((b * f - c * e) / np.where(skew, denom, 1.0), 0.0, 1.0), 0.0)
    t = (b * s + f) / e
    s = np.where(t < 0, np.clip(-c / a, 0, 1), np.where(t > 1, np.clip((b - c) / a, 0, 1), s))
    t = np.clip(t, 0.0, 1.0)
    x1 = p1 + s[:, None] * d1
    x2 = p2 + t[:, None] * d2
    return x1, x2, np.linalg.norm(x1 - x2, axis=1)


def find_contacts(
    segments: Segments, seg_i: np.ndarray, seg_j: np.ndarray, tol: float
) -> Contacts | None:
    """The near pairs of segments, grouped into contacts, each with its closest pair."""
    near_i, near_j, pts_i, pts_j, gaps = [], [], [], [], []
    for lo in range(0, len(seg_i), _CHUNK):
        i, j = seg_i[lo : lo + _CHUNK], seg_j[lo : lo + _CHUNK]
        x1, x2, gap = closest_points(
            segments.start[i], segments.delta[i], segments.start[j], segments.delta[j]
        )
        near = gap <= tol
        near_i.append(i[near])
        near_j.append(j[near])
        pts_i.append(x1[near])
        pts_j.append(x2[near])
        gaps.append(gap[near])
    if not sum(len(g) for g in gaps):
        return None
    i, j = np.concatenate(near_i), np.concatenate(near_j)
    gap = np.concatenate(gaps)
    labels, count = _group(segments, i, j, tol)
    # the closest pair of each contact; ties go to the lowest segments
    n = len(segments)
    order = np.lexsort((i * n + j, gap, labels))
    first = order[np.r_[True, labels[order][1:] != labels[order][:-1]]]
    span_i = _span(segments.local[i], labels, count)
    span_j = _span(segments.local[j], labels, count)
    return Contacts(
        i[first],
        j[first],
        np.concatenate(pts_i)[first],
        np.concatenate(pts_j)[first],
        span_i,
        span_j,
    )


def _group(segments: Segments, i: np.ndarray, j: np.ndarray, tol: float) -> tuple[np.ndarray, int]:
    """Label near pairs of segments by contact: the connected parts of the near set.

    In the (s, t) parameter square of two segments the distance is convex, so the near set of
    each pair is convex, and the near sets of two neighbouring pairs (neighbours on both
    curves, corners included) are connected exactly when the edge or corner they share comes
    within ``tol``. Two crossings on neighbouring segments (a curve folding back) stay apart.
    """
    n, m = len(segments), len(i)
    key = i * n + j  # sorted: the pairs come from np.unique
    rows, cols = [], []
    for di, dj in ((0, 1), (1, 0), (1, 1), (1, -1)):
        ni, nj = i + di, j + dj
        ok = (ni < n) & (nj >= 0) & (nj < n)
        ok[ok] &= (segments.curve[ni[ok]] == segments.curve[i[ok]]) & (
            segments.curve[nj[ok]] == segments.curve[j[ok]]
        )
        wanted = ni * n + nj
        pos = np.minimum(np.searchsorted(key, wanted), m - 1)
        hit = np.flatnonzero(ok & (key[pos] == wanted))
        a, b = i[hit], j[hit]
        if (di, dj) == (0, 1):  # the shared edge: segment a against the end of segment b
            gap = _point_to_segment(segments.end[b], segments.start[a], segments.delta[a])
        elif (di, dj) == (1, 0):
            gap = _point_to_segment(segments.end[a], segments.start[b], segments.delta[b])
        elif (di, dj) == (1, 1):  # the shared corner: two vertices
            gap = np.linalg.norm(segments.end[a] - segments.end[b], axis=1)
        else:
            gap = np.linalg.norm(segments.end[a] - segments.start[b], axis=1)
        linked = gap <= tol
        rows.append(hit[linked])
        cols.append(pos[hit[linked]])
    r, c = np.concatenate(rows), np.concatenate(cols)
    graph = coo_matrix((np.ones(len(r), dtype=np.int8), (r, c)), shape=(m, m))
    count, labels = connected_components(graph, directed=False)
    return labels, int(count)


def _point_to_segment(point: np.ndarray, start: np.ndarray, delta: np.ndarray) -> np.ndarray:
    dd = np.maximum(np.einsum("ij,ij->i", delta, delta), np.finfo(float).tiny)
    t = np.clip(np.einsum("ij,ij->i", point - start, delta) / dd, 0.0, 1.0)
    return np.linalg.norm(start + t[:, None] * delta - point, axis=1)


def _span(local: np.ndarray, labels: np.ndarray, count: int) -> np.ndarray:
    lo = np.full(count, np.iinfo(np.int64).max, dtype=np.int64)
    hi = np.full(count, -1, dtype=np.int64)
    np.minimum.at(lo, labels, local)
    np.maximum.at(hi, labels, local)
    return np.stack([lo, hi], axis=1)
