"""Edge flips toward a regular lattice's valences: six for a point inside a face, four for one
on an edge.

The honeycomb cell around a point has as many sides as the point has neighbours, so every
inner point of valence six is a hexagon. Where the rows built from two sides of a narrow
face meet, or a front meets the lattice, the Delaunay triangulation of the chart picks
diagonals that leave points of valence five and seven side by side; flipping such an edge
(inside one face, the quad around it convex in the face's parameters) is the classic
valence-driven clean-up: each flip is taken when it brings the four points' valences
nearer their targets, until none does.
"""

from __future__ import annotations

import numpy as np

from hullcad.mesh.model import INNER, ON_EDGE, Triangulation

#: passes over the edges at most
PASSES = 8


def _targets(tri: Triangulation) -> tuple[np.ndarray, np.ndarray]:
    """Target valence and weight of every point (vertices of the shell have none)."""
    target = np.where(tri.kind == INNER, 6, 4)
    weight = np.where(tri.kind == INNER, 1.0, np.where(tri.kind == ON_EDGE, 1.0, 0.0))
    return target, weight


def _area(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> float:
    return float((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))


def flip_to_valence(tri: Triangulation) -> Triangulation:
    """``tri`` with edges flipped (face by face) while a flip brings the valences of its
    four points nearer the targets; geometry is left as it is."""
    target, weight = _targets(tri)
    triangles = tri.triangles.copy()
    corner_use = tri.corner_use.copy()
    corner_uv = tri.corner_uv()
    for f in np.unique(tri.tri_face):
        rows = np.flatnonzero(tri.tri_face == f)
        _flip_face(triangles, corner_use, corner_uv, rows, target, weight)
    return tri.moved(triangles=triangles, corner_use=corner_use)


def _flip_face(
    triangles: np.ndarray,
    corner_use: np.ndarray,
    corner_uv: np.ndarray,
    rows: np.ndarray,
    target: np.ndarray,
    weight: np.ndarray,
) -> None:
    """Flip edges of one face's triangles (``rows`` of the arrays, changed in place)."""
    # each point's occurrence and parameters on this face (the same at all its corners)
    use: dict[int, int] = {}
    uv: dict[int, np.ndarray] = {}
    for r in rows.tolist():
        for k in range(3):
            p = int(triangles[r, k])
            use[p] = int(corner_use[r, k])
            uv[p] = corner_uv[r, k]
    directed: dict[tuple[int, int], int] = {}
    neighbours: dict[int, set[int]] = {}
    for r in rows.tolist():
        a, b, c = (int(x) for x in triangles[r])
        for x, y in ((a, b), (b, c), (c, a)):
            directed[(x, y)] = r
            neighbours.setdefault(x, set()).add(y)
            neighbours.setdefault(y, set()).add(x)

    def cost(p: int, change: int) -> float:
        return weight[p] * ((len(neighbours[p]) + change - target[p]) ** 2)

    def opposite(r: int, x: int, y: int) -> int:
        return next(int(z) for z in triangles[r] if z != x and z != y)

    def put(r: int, a: int, b: int, c: int) -> None:
        triangles[r] = (a, b, c)
        corner_use[r] = (use[a], use[b], use[c])
        for x, y in ((a, b), (b, c), (c, a)):
            directed[(x, y)] = r

    for _ in range(PASSES):
        flipped = 0
        irregular = [p for p in neighbours if weight[p] and len(neighbours[p]) != target[p]]
        for a in irregular:
            for b in list(neighbours[a]):
                if (a, b) not in directed or (b, a) not in directed:
                    continue
                r1, r2 = directed[(a, b)], directed[(b, a)]
                c, d = opposite(r1, a, b), opposite(r2, a, b)
                if c == d or d in neighbours[c]:
                    continue
                gain = (
                    cost(a, 0)
                    + cost(b, 0)
                    + cost(c, 0)
                    + cost(d, 0)
                    - cost(a, -1)
                    - cost(b, -1)
                    - cost(c, 1)
                    - cost(d, 1)
                )
                if gain <= 0:
                    continue
                if _area(uv[a], uv[d], uv[c]) <= 0 or _area(uv[d], uv[b], uv[c]) <= 0:
                    continue
                del directed[(a, b)], directed[(b, a)]
                put(r1, a, d, c)
                put(r2, d, b, c)
                neighbours[a].discard(b)
                neighbours[b].discard(a)
                neighbours[c].add(d)
                neighbours[d].add(c)
                flipped += 1
        if not flipped:
            break
