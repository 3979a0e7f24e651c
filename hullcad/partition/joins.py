"""What merging one region into a union of regions gives, without building the merged region.

:func:`join` answers the two questions the recursive search asks of a merge: is the result one
disk (the same test as :func:`hullcad.partition.regions.merge`), and how many corners has it.
It reads only the joining region's loop and which region owns each face, so it costs
O(that loop) however large the union is; the union's loop, faces and corners are never built.

It holds for *plain* regions: the loop passes each node once and is exactly the darts between
the region's faces and the rest. Faces are plain unless they touch themselves (a spur or a
pinch); merges of plain regions are plain. Then a merge is one disk exactly when the two meet
along a single arc of removable edges and touch nowhere else, which these lookups decide.
"""

from __future__ import annotations

from collections.abc import Container, Iterable, Sequence
from dataclasses import dataclass
from functools import cached_property

from hullcad.network.faces import Faces


@dataclass(frozen=True, eq=False)
class Lookups:
    """Per dart, node and edge, the facts a join needs, as plain lists for fast indexing."""

    dart_face: list[int]
    tail: list[int]
    #: darts leaving each node
    leaving: tuple[tuple[int, ...], ...]
    #: faces around each node (not the open boundary)
    node_faces: tuple[tuple[int, ...], ...]
    removable: list[bool]
    #: per dart, the darts that continue it along its polycurve (no corner between them)
    continuing: tuple[frozenset[int], ...]


def lookups(faces: Faces) -> Lookups:
    """The lookups of a network's faces."""
    g = faces.graph
    darts = range(2 * len(g.edges))
    dart_face = [int(f) for f in faces.dart_face]
    leaving: list[list[int]] = [[] for _ in range(g.node_count)]
    for d in darts:
        leaving[g.tail(d)].append(d)
    node_faces = tuple(
        tuple(sorted({dart_face[d] for d in out if dart_face[d] >= 0})) for out in leaving
    )
    continuing = tuple(frozenset(o for o in leaving[g.head(d)] if g.continues(d, o)) for d in darts)
    return Lookups(
        dart_face=dart_face,
        tail=[g.tail(d) for d in darts],
        leaving=tuple(tuple(out) for out in leaving),
        node_faces=node_faces,
        removable=[bool(r) for r in faces.removable],
        continuing=continuing,
    )


def corner_flags(lk: Lookups, loop: Sequence[int]) -> list[bool]:
    """Per position of a plain loop, whether its dart leaves a corner (as corner_positions)."""
    return [loop[i] not in lk.continuing[loop[i - 1]] for i in range(len(loop))]


def is_plain(lk: Lookups, loop: Sequence[int]) -> bool:
    """Whether a face's loop passes each node once and never runs an edge both ways."""
    darts = set(loop)
    return len({lk.tail[d] for d in loop}) == len(loop) and not any(d ^ 1 in darts for d in loop)


@dataclass(frozen=True, eq=False)
class Loop:
    """A plain region's loop: its darts, the nodes they leave, which of those are corners,
    and where each dart and node is along it (for joins worked out from the other side)."""

    darts: list[int]
    tails: list[int]
    flags: list[bool]

    @cached_property
    def position(self) -> dict[int, int]:
        return {d: i for i, d in enumerate(self.darts)}

    @cached_property
    def node_position(self) -> dict[int, int]:
        return {n: i for i, n in enumerate(self.tails)}


def plain_loop(lk: Lookups, darts: Sequence[int]) -> Loop:
    """A loop with its lookups (the flags as :func:`corner_flags`)."""
    ints = [int(d) for d in darts]
    return Loop(ints, [lk.tail[d] for d in ints], corner_flags(lk, ints))


def join(
    lk: Lookups, owner: Sequence[int], union: Container[int], union_length: int, loop: Loop
) -> tuple[int, int] | None:
    """Merge the plain region with ``loop`` into the union of the plain regions ``union``
    (owner ids; ``owner[face]``, ``owner[-1]`` the open boundary, never in ``union``) whose
    loop has ``union_length`` darts: (shared darts, change in corner count), or None when
    :func:`hullcad.partition.regions.merge` would give None. O(``loop``)."""
    df, darts = lk.dart_face, loop.darts
    n = len(darts)
    shared = [owner[df[d ^ 1]] in union for d in darts]
    k = shared.count(True)
    if k == 0 or k >= n or k >= union_length:
        return None
    starts = [i for i in range(n) if shared[i] and not shared[i - 1]]
    if len(starts) != 1:
        return None  # they meet along more than one arc
    i0 = starts[0]
    inside = [(i0 + t) % n for t in range(k + 1, n)]  # the rest of the loop but its first
    tails = loop.tails
    for i in inside:  # the rest's inner nodes may not touch the union anywhere
        if any(owner[f] in union for f in lk.node_faces[tails[i]]):
            return None
    return _join_at(lk, owner, union, loop, i0, k, sum(loop.flags[i] for i in inside))


def join_from_union(
    lk: Lookups,
    owner: Sequence[int],
    union: Container[int],
    union_loops: Iterable[Sequence[int]],
    union_length: int,
    region: int,
    loop: Loop,
) -> tuple[int, int] | None:
    """The same as :func:`join` for the region of owner id ``region``, read from the loops of
    the regions in the union instead: O(their length + the shared arc)."""
    df, n = lk.dart_face, len(loop.darts)
    at = loop.position
    ours = [x for u in union_loops for x in u]
    positions = {at[x ^ 1] for x in ours if owner[df[x ^ 1]] == region}
    k = len(positions)
    if k == 0 or k >= n or k >= union_length:
        return None
    starts = [i for i in positions if (i - 1) % n not in positions]
    if len(starts) != 1:
        return None  # they meet along more than one arc
    i0 = starts[0]
    nodes = loop.node_position
    tail = lk.tail
    for x in ours:  # union nodes on this loop: only along the arc and at its ends
        i = nodes.get(tail[x])
        if i is not None and (i - i0) % n > k:
            return None
    flags = loop.flags
    gained = sum(flags) - sum(flags[(i0 + t) % n] for t in range(k + 1))
    return _join_at(lk, owner, union, loop, i0, k, gained)


def _join_at(
    lk: Lookups,
    owner: Sequence[int],
    union: Container[int],
    loop: Loop,
    i0: int,
    k: int,
    gained: int,
) -> tuple[int, int] | None:
    """A join along the arc of ``k`` darts from position ``i0`` of ``loop``, with ``gained``
    corners inside the rest of the loop: the arc must be removable; then the corner count."""
    df, darts, n = lk.dart_face, loop.darts, len(loop.darts)
    arc = [darts[(i0 + t) % n] for t in range(k)]  # from q to p; the rest runs p back to q
    if not all(lk.removable[d >> 1] for d in arc):
        return None
    first, last = darts[(i0 + k) % n], darts[i0 - 1]
    p, q = lk.tail[first], lk.tail[arc[0]]
    into_p = next(
        o ^ 1 for o in lk.leaving[p] if owner[df[o ^ 1]] in union and owner[df[o]] not in union
    )
    from_q = next(
        o for o in lk.leaving[q] if owner[df[o]] in union and owner[df[o ^ 1]] not in union
    )
    cont = lk.continuing
    # the union's loop runs the arc backwards (p to q); its corners at p, inside and at q go
    lost = (
        (arc[-1] ^ 1 not in cont[into_p])
        + (from_q not in cont[arc[0] ^ 1])
        + sum(arc[t] ^ 1 not in cont[arc[t + 1] ^ 1] for t in range(k - 1))
    )
    # p and q are corners of the joined loop or not anew
    return k, gained + (first not in cont[into_p]) + (from_q not in cont[last]) - lost
