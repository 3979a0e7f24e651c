"""Faces of the curve network from the rotation system at each node, not a cycle search.

At every node the edges are ordered around the node in its local tangent plane (normal:
the cyclic order of the edge directions with the largest vector area). Node normals are
oriented consistently along a maximum spanning tree of normal agreement (Hoppe et al. 1992),
outward for a hull. Each face is an orbit of ``next(d) = clockwise-next(reverse(d))`` and runs
counter-clockwise seen from outside. Orbits that turn by less than zero in total are the open
boundary, not faces. Near-linear in the number of edges; exact for faces of any size.
"""

from __future__ import annotations

import itertools
from collections import Counter
from dataclasses import dataclass
from functools import cache, cached_property

import networkx as nx
import numpy as np

from hullcad.errors import NetworkError
from hullcad.network.corners import corner_nodes
from hullcad.network.graph import CurveGraph

#: orders searched exhaustively up to this node degree; above it the normal is refined
EXHAUSTIVE_DEGREE = 6


@dataclass(frozen=True, eq=False)
class Face:
    """The smallest area bounded by curves: its darts (counter-clockwise), nodes and corners."""

    id: int
    darts: tuple[int, ...]
    nodes: tuple[int, ...]
    corners: tuple[int, ...]

    @property
    def sides(self) -> int:
        return len(self.corners)

    @property
    def edges(self) -> frozenset[int]:
        return frozenset(d >> 1 for d in self.darts)


@dataclass(frozen=True, eq=False)
class Faces:
    """All faces of a network, its open boundary loops and which edges may be removed."""

    graph: CurveGraph
    faces: tuple[Face, ...]
    boundaries: tuple[tuple[int, ...], ...]
    dart_face: np.ndarray
    rotation: tuple[tuple[int, ...], ...]
    normals: np.ndarray
    #: the next dart along the same face (or boundary) orbit
    successor: np.ndarray

    def __len__(self) -> int:
        return len(self.faces)

    @cached_property
    def removable(self) -> np.ndarray:
        """Edges with a face on both sides (two faces, not the boundary) and not on a chine."""
        left, right = self.dart_face[0::2], self.dart_face[1::2]
        chine = np.array([e.chine for e in self.graph.edges], dtype=bool)
        return (left >= 0) & (right >= 0) & (left != right) & ~chine

    def neighbours(self, edge: int) -> tuple[int, int]:
        """The faces on the left of the edge's forward and backward darts (-1: boundary)."""
        return int(self.dart_face[2 * edge]), int(self.dart_face[2 * edge + 1])

    def side_histogram(self) -> dict[int, int]:
        return dict(sorted(Counter(f.sides for f in self.faces).items()))


def find_faces(graph: CurveGraph) -> Faces:
    """The faces of ``graph``; raises :class:`NetworkError` if they cannot be laid out."""
    out_darts: list[list[int]] = [[] for _ in range(graph.node_count)]
    for e in graph.edges:
        out_darts[e.start].append(2 * e.id)
        out_darts[e.end].append(2 * e.id + 1)
    directions = _dart_directions(graph)
    normals, weights = zip(*(_node_normal(directions[d]) for d in out_darts), strict=True)
    oriented = _orient(graph, np.array(normals), np.array(weights))
    rotation, angle = _rotation(out_darts, directions, oriented)
    position = np.empty(2 * len(graph.edges), dtype=int)
    for darts in rotation:
        for i, d in enumerate(darts):
            position[d] = i
    heads = np.array([graph.head(d) for d in range(2 * len(graph.edges))])

    def follow(d: int) -> int:
        ring = rotation[heads[d]]
        return ring[(position[d ^ 1] - 1) % len(ring)]

    successor = np.array([follow(d) for d in range(2 * len(graph.edges))], dtype=int)
    seen = np.zeros(2 * len(graph.edges), dtype=bool)
    orbits: list[list[int]] = []
    for start in range(2 * len(graph.edges)):
        if seen[start]:
            continue
        orbit, d = [], start
        while not seen[d]:
            seen[d] = True
            orbit.append(d)
            d = successor[d]
        orbits.append(orbit)
    _check_planar(graph, len(orbits))
    faces: list[Face] = []
    boundaries: list[tuple[int, ...]] = []
    dart_face = np.full(2 * len(graph.edges), -1, dtype=int)
    for orbit in orbits:
        if _turning(orbit, angle) < 0:
            boundaries.append(tuple(orbit))
            continue
        fid = len(faces)
        dart_face[orbit] = fid
        faces.append(
            Face(
                id=fid,
                darts=tuple(orbit),
                nodes=tuple(graph.tail(d) for d in orbit),
                corners=corner_nodes(graph, orbit),
            )
        )
    return Faces(graph, tuple(faces), tuple(boundaries), dart_face, rotation, oriented, successor)


def _dart_directions(graph: CurveGraph) -> np.ndarray:
    """Unit direction in which each dart leaves its tail (its first segment)."""
    out = np.empty((2 * len(graph.edges), 3))
    for e in graph.edges:
        out[2 * e.id] = e.points[1] - e.points[0]
        out[2 * e.id + 1] = e.points[-2] - e.points[-1]
    return out / np.linalg.norm(out, axis=1)[:, None]


@cache
def _cyclic_orders(k: int) -> np.ndarray:
    """Every cyclic order of ``k`` items, the first item fixed, as rows of indices."""
    return np.array([(0, *p) for p in itertools.permutations(range(1, k))], dtype=int)


def _node_normal(dirs: np.ndarray) -> tuple[np.ndarray, float]:
    """A unit normal of the node's tangent plane (unoriented) and how much to trust it."""
    k = len(dirs)
    if k < 2:
        return np.zeros(3), 0.0
    if k == 2:
        c = np.cross(dirs[0], dirs[1])
        size = float(np.linalg.norm(c))
        return (c / size if size > 1e-9 else np.zeros(3)), size
    if k <= EXHAUSTIVE_DEGREE:
        ring = dirs[_cyclic_orders(k)]
        area = np.cross(ring, np.roll(ring, -1, axis=1)).sum(axis=1)
        best = area[np.argmax(np.einsum("ij,ij->i", area, area))]
    else:
        best = np.linalg.svd(dirs - 0.0)[2][-1]
        for _ in range(3):
            ring = dirs[np.argsort(_angles(dirs, best))]
            best = np.cross(ring, np.roll(ring, -1, axis=0)).sum(axis=0)
    size = float(np.linalg.norm(best))
    return (best / size if size > 1e-12 else np.zeros(3)), min(1.0, size / 2.0)


def _orient(graph: CurveGraph, normals: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Flip normals to agree along a maximum spanning tree; nodes without one inherit."""
    g = nx.Graph()
    g.add_nodes_from(range(graph.node_count))
    for e in graph.edges:
        u, v = e.start, e.end
        w = abs(float(normals[u] @ normals[v])) * min(weights[u], weights[v]) + 1e-6
        if not g.has_edge(u, v) or g[u][v]["weight"] < w:
            g.add_edge(u, v, weight=w)
    tree = nx.maximum_spanning_tree(g)
    out = normals.copy()
    for component in nx.connected_components(tree):
        root = max(sorted(component), key=lambda n: weights[n])
        if weights[root] == 0:
            out[list(component)] = [0.0, 0.0, 1.0]
        for parent, child in nx.bfs_edges(tree, root):
            if weights[child] == 0 or not out[child].any():
                out[child] = out[parent]
            elif out[child] @ out[parent] < 0:
                out[child] = -out[child]
        _outward(graph, out, sorted(component))
    return out


def _outward(graph: CurveGraph, normals: np.ndarray, component: list[int]) -> None:
    """Turn a component's normals to point away from the hull's axis (y = 0 for a half hull)."""
    pts = graph.nodes[component]
    low, high = pts.min(axis=0), pts.max(axis=0)
    centre = (low + high) / 2
    if low[1] >= -graph.network.tolerance:
        centre[1] = 0.0
    if np.einsum("ij,ij->", normals[component], pts - centre) < 0:
        normals[component] = -normals[component]


def _angles(dirs: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """Angles of directions around ``normal`` in its plane, counter-clockwise."""
    n = normal / (np.linalg.norm(normal) or 1.0)
    flat = dirs - np.outer(dirs @ n, n)
    lengths = np.linalg.norm(flat, axis=1)
    e1 = flat[int(np.argmax(lengths))] / (lengths.max() or 1.0)
    e2 = np.cross(n, e1)
    return np.arctan2(flat @ e2, flat @ e1)


def _rotation(
    out_darts: list[list[int]], directions: np.ndarray, normals: np.ndarray
) -> tuple[tuple[tuple[int, ...], ...], np.ndarray]:
    """Darts around each node counter-clockwise, and each dart's angle at its tail."""
    angle = np.zeros(len(directions))
    rings = []
    for node, darts in enumerate(out_darts):
        if not darts:
            rings.append(())
            continue
        a = _angles(directions[darts], normals[node])
        angle[darts] = a
        rings.append(tuple(darts[i] for i in np.argsort(a, kind="stable")))
    return tuple(rings), angle


def _turning(orbit: list[int], angle: np.ndarray) -> float:
    """Total turning walking the orbit (about +2 pi for a face, negative for the outside)."""
    total = 0.0
    for d_in, d_out in zip(orbit[-1:] + orbit[:-1], orbit, strict=True):
        interior = (angle[d_in ^ 1] - angle[d_out]) % (2 * np.pi)
        if d_out == d_in ^ 1:
            interior = 2 * np.pi
        total += np.pi - interior
    return total


def _check_planar(graph: CurveGraph, orbits: int) -> None:
    """Every component must lay out like a sphere with holes: V - E + orbits = 2."""
    g = graph.nx_graph
    components = nx.number_connected_components(g)
    chi = graph.node_count - len(graph.edges) + orbits
    if chi != 2 * components:
        raise NetworkError(
            f"the curves do not form a surface: V - E + F = {chi}, expected "
            f"{2 * components}; a crossing may be untagged (try --find-intersections)",
            source=graph.network.source,
        )
