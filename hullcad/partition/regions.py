"""Regions as unions of faces: their boundary loop, whether they are disks, their corners.

Also the domains: the independent parts of the network fenced by chines and the open
boundary, inside which every region must lie.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from hullcad.network.corners import corner_nodes, sides
from hullcad.network.faces import Faces
from hullcad.partition.model import Region


def boundary_loops(faces: Faces, members: frozenset[int]) -> list[list[int]]:
    """The boundary of a set of faces as closed dart loops with the set on their left."""
    inside = np.zeros(len(faces.faces) + 1, dtype=bool)  # index -1: the open boundary
    inside[list(members)] = True
    df = faces.dart_face
    darts = {d for f in members for d in faces.faces[f].darts if not inside[df[d ^ 1]]}
    loops = []
    while darts:
        start = min(darts)
        loop, d = [], start
        while True:
            loop.append(d)
            darts.discard(d)
            c = int(faces.successor[d])
            while inside[df[c ^ 1]]:  # an inner edge: cross to the face beyond it
                c = int(faces.successor[c ^ 1])
            d = c
            if d == start:
                break
        loops.append(loop)
    return loops


def is_connected(faces: Faces, members: frozenset[int]) -> bool:
    """Whether the faces are joined through shared edges."""
    if not members:
        return False
    seen, stack = set(), [next(iter(members))]
    df = faces.dart_face
    while stack:
        f = stack.pop()
        if f in seen:
            continue
        seen.add(f)
        stack.extend(int(df[d ^ 1]) for d in faces.faces[f].darts if df[d ^ 1] in members)
    return len(seen) == len(members)


def region_of(faces: Faces, members: Iterable[int]) -> Region | None:
    """The region made of these faces, or None when they do not form a topological disk or
    when a chine runs between two of them."""
    members = frozenset(members)
    if not is_connected(faces, members):
        return None
    loops = boundary_loops(faces, members)
    if len(loops) != 1:
        return None
    g = faces.graph
    loop = loops[0]
    if len({g.tail(d) for d in loop}) != len(loop):
        return None  # the boundary touches itself: pinched, not a disk
    edges = {d >> 1 for f in members for d in faces.faces[f].darts}
    nodes = {n for f in members for n in faces.faces[f].nodes}
    if len(nodes) - len(edges) + len(members) != 1 or crosses_fence(faces, members):
        return None
    return Region(
        faces=members,
        loop=tuple(loop),
        corners=corner_nodes(g, loop),
        sides=tuple(tuple(s) for s in sides(g, loop)),
    )


def merge(faces: Faces, a: Region, b: Region) -> Region | None:
    """Two disjoint disk regions as one, or None unless they meet along one arc of
    removable edges (a chine or the open boundary is never inside a region).

    Two disks with disjoint interiors make a disk exactly when they meet along a single
    arc; the merged loop is each loop with that arc cut out, joined. O(boundary length).
    """
    in_b = {d ^ 1 for d in b.loop}
    shared = [d in in_b for d in a.loop]
    n = len(a.loop)
    if not any(shared) or all(shared):
        return None
    # rotate a's loop so that the shared arc is at its end, and check it is one run
    first = next(i for i in range(n) if shared[i] and not shared[i - 1])
    rolled = a.loop[first:] + a.loop[:first]
    run = sum(shared)
    if not all(d in in_b for d in rolled[:run]):
        return None
    arc, a_rest = rolled[:run], rolled[run:]
    if not all(faces.removable[d >> 1] for d in arc):
        return None
    arc_back = {d ^ 1 for d in arc}
    at = b.loop.index(arc[-1] ^ 1)  # b runs the arc backwards: it starts at arc's end
    b_rolled = b.loop[at:] + b.loop[:at]
    b_rest = b_rolled[run:]
    if any(d in arc_back for d in b_rest):
        return None
    loop = list(a_rest) + list(b_rest)
    g = faces.graph
    if len({g.tail(d) for d in loop}) != len(loop):
        return None  # the two also touch elsewhere: the union is pinched or has a hole
    return Region(
        faces=a.faces | b.faces,
        loop=tuple(loop),
        corners=corner_nodes(g, loop),
        sides=tuple(tuple(s) for s in sides(g, loop)),
    )


def crosses_fence(faces: Faces, members: frozenset[int]) -> bool:
    """Whether an edge that may not be removed (a chine) lies between two of the faces."""
    df = faces.dart_face
    return any(
        df[d ^ 1] in members and df[d ^ 1] != f and not faces.removable[d >> 1]
        for f in members
        for d in faces.faces[f].darts
    )


def face_region(faces: Faces, face: int) -> Region:
    """A single face as a region (a face is always a disk)."""
    f = faces.faces[face]
    g = faces.graph
    return Region(
        faces=frozenset([face]),
        loop=f.darts,
        corners=f.corners,
        sides=tuple(tuple(s) for s in sides(g, f.darts)),
    )


def domains(faces: Faces) -> list[frozenset[int]]:
    """Faces grouped into the parts that removable edges join (fenced by chines, boundary)."""
    n = len(faces.faces)
    edges = np.flatnonzero(faces.removable)
    left, right = faces.dart_face[2 * edges], faces.dart_face[2 * edges + 1]
    adjacency = coo_matrix((np.ones(len(edges)), (left, right)), shape=(n, n))
    count, labels = connected_components(adjacency, directed=False)
    groups: list[list[int]] = [[] for _ in range(count)]
    for f, label in enumerate(labels):
        groups[label].append(f)
    return [frozenset(g) for g in groups]


def shared_edges(faces: Faces, a: frozenset[int], b: frozenset[int]) -> list[int]:
    """Edges with a face of ``a`` on one side and a face of ``b`` on the other."""
    df = faces.dart_face
    return sorted({d >> 1 for f in a for d in faces.faces[f].darts if df[d ^ 1] in b})
