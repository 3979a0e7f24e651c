"""The curve graph: nodes at curve ends, crossings and knuckles; edges are curve pieces.

Nodes closer than the network's TOLERANCE are merged. Each edge is the piece of one
polycurve between consecutive nodes and keeps its points. A *dart* is an edge with a
direction: dart ``2*e`` runs along the polycurve (start to end), ``2*e + 1`` against it.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property

import networkx as nx
import numpy as np
from scipy.spatial import cKDTree

from hullcad.errors import NetworkError
from hullcad.network.model import Network


@dataclass(frozen=True, eq=False)
class Edge:
    """The piece of polycurve ``curve`` between points ``first`` and ``last`` (inclusive)."""

    id: int
    curve: int
    order: int
    start: int
    end: int
    first: int
    last: int
    points: np.ndarray
    chine: bool

    @property
    def length(self) -> float:
        return float(np.linalg.norm(np.diff(self.points, axis=0), axis=1).sum())


def tail(dart: int, edges: tuple[Edge, ...]) -> int:
    """The node a dart leaves."""
    e = edges[dart >> 1]
    return e.end if dart & 1 else e.start


def head(dart: int, edges: tuple[Edge, ...]) -> int:
    """The node a dart arrives at."""
    e = edges[dart >> 1]
    return e.start if dart & 1 else e.end


def reverse(dart: int) -> int:
    """The same edge, the other way."""
    return dart ^ 1


@dataclass(frozen=True, eq=False)
class CurveGraph:
    """Nodes, edges and, per polycurve, its edges in order along it."""

    network: Network
    nodes: np.ndarray
    knuckles: tuple[frozenset[int], ...]
    edges: tuple[Edge, ...]
    curve_edges: tuple[tuple[int, ...], ...]

    @property
    def node_count(self) -> int:
        return len(self.nodes)

    def tail(self, dart: int) -> int:
        return tail(dart, self.edges)

    def head(self, dart: int) -> int:
        return head(dart, self.edges)

    def dart_points(self, dart: int) -> np.ndarray:
        """The edge's points in the dart's direction."""
        pts = self.edges[dart >> 1].points
        return pts[::-1] if dart & 1 else pts

    def curve_name(self, edge: int) -> str:
        return self.network.polycurves[self.edges[edge].curve].name

    def is_closed(self, curve: int) -> bool:
        ids = self.curve_edges[curve]
        return self.edges[ids[0]].start == self.edges[ids[-1]].end

    def continues(self, d_in: int, d_out: int) -> bool:
        """Whether ``d_out`` follows ``d_in`` along one polycurve, through no knuckle of it.

        This is the negation of the corner rule: a node of a boundary is a corner unless the
        boundary stays on the same polycurve there and the polycurve has no knuckle there.
        """
        a, b = self.edges[d_in >> 1], self.edges[d_out >> 1]
        if a.curve != b.curve or a.curve in self.knuckles[self.head(d_in)]:
            return False
        if a.id == b.id:  # only a closed polycurve of one piece runs on into itself
            return d_in == d_out and self.is_closed(a.curve)
        count = len(self.curve_edges[a.curve])
        step = b.order - a.order
        forward = (d_in & 1) == 0
        if (d_in & 1) != (d_out & 1):
            return False
        if step == (1 if forward else -1):
            return True
        # a closed polycurve continues through its seam
        return self.is_closed(a.curve) and step == (-(count - 1) if forward else count - 1)

    @cached_property
    def nx_graph(self) -> nx.MultiGraph:
        """The graph for networkx algorithms: key = edge id, attributes curve and chine."""
        g = nx.MultiGraph()
        for i, p in enumerate(self.nodes):
            g.add_node(i, pos=tuple(p))
        for e in self.edges:
            g.add_edge(e.start, e.end, key=e.id, curve=self.curve_name(e.id), chine=e.chine)
        return g


def build_graph(network: Network) -> CurveGraph:
    """Split every polycurve at its ends, crossings and knuckles; merge nodes within tolerance."""
    marks: list[tuple[int, int]] = []  # (curve, point index) of every node point
    at_curve: list[list[int]] = []  # per polycurve, its node points' indices in order
    for ci, curve in enumerate(network.polycurves):
        last = len(curve) - 1
        at = [
            i
            for i in range(len(curve))
            if i in (0, last) or curve.knuckles[i] or curve.crossings[i]
        ]
        marks.extend((ci, i) for i in at)
        at_curve.append(at)
    coords = np.array([network.polycurves[c].points[i] for c, i in marks])
    labels = _cluster(coords, network.tolerance)
    count = int(labels.max()) + 1
    sums = np.zeros((count, 3))
    np.add.at(sums, labels, coords)
    nodes = sums / np.bincount(labels, minlength=count)[:, None]
    knuckles: list[set[int]] = [set() for _ in range(count)]
    node_of: dict[tuple[int, int], int] = {}
    for (c, i), label in zip(marks, labels, strict=True):
        node_of[(c, i)] = int(label)
        if network.polycurves[c].knuckles[i]:
            knuckles[label].add(c)
    edges: list[Edge] = []
    curve_edges: list[tuple[int, ...]] = []
    for ci, (curve, at) in enumerate(zip(network.polycurves, at_curve, strict=True)):
        ids = []
        for order, (i, j) in enumerate(zip(at[:-1], at[1:], strict=True)):
            start, end = node_of[(ci, i)], node_of[(ci, j)]
            if start == end and j == i + 1:
                raise NetworkError(
                    f"points {i + 1} and {j + 1} fall into one node (closer than TOLERANCE)",
                    source=network.source,
                    line=curve.point_lines[j],
                    curve=curve.name,
                )
            edge = Edge(
                len(edges), ci, order, start, end, i, j, curve.points[i : j + 1], curve.chine
            )
            ids.append(edge.id)
            edges.append(edge)
        curve_edges.append(tuple(ids))
    return CurveGraph(
        network=network,
        nodes=nodes,
        knuckles=tuple(frozenset(k) for k in knuckles),
        edges=tuple(edges),
        curve_edges=tuple(curve_edges),
    )


def _cluster(points: np.ndarray, tolerance: float) -> np.ndarray:
    """Labels 0..k-1 grouping points closer than ``tolerance``, in order of first appearance."""
    parent = np.arange(len(points))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i, j in sorted(cKDTree(points).query_pairs(tolerance)):
        ri, rj = find(i), find(j)
        if ri != rj:
            parent[max(ri, rj)] = min(ri, rj)
    roots = np.array([find(i) for i in range(len(points))])
    _, first, labels = np.unique(roots, return_index=True, return_inverse=True)
    # relabel by first appearance so node numbering follows the file
    rank = np.argsort(np.argsort(first))
    return rank[labels]


def snapped(graph: CurveGraph) -> Network:
    """The network with every node point moved onto its node, so that side curves meeting at
    a corner meet exactly (points tagged within TOLERANCE are otherwise only that close)."""
    curves = []
    for ci, curve in enumerate(graph.network.polycurves):
        points = np.array(curve.points)
        for e in graph.curve_edges[ci]:
            edge = graph.edges[e]
            points[edge.first] = graph.nodes[edge.start]
            points[edge.last] = graph.nodes[edge.end]
        curves.append(replace(curve, points=points))
    return replace(graph.network, polycurves=tuple(curves))
