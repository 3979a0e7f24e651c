"""The recursive merge of the thesis, section 3.3.1: ``combine`` and recursive ``find_next``.

Faces are taken in order (shuffled by ``seed``). From each region, ``find_next`` combines it
with a neighbour, and while the result is not four-sided combines that with a further
neighbour, at most ``max_combs`` times; the first four-sided result replaces the regions it
was made of and the search starts again from it. Greedy and order-dependent, as the thesis
says (its Table 4.1: Type A 65 -> 13 faces with max_combs = 3).

Fast, with the same result: a combination in the search is only the list of regions it
joins, with its corner count and loop length, judged by :func:`hullcad.partition.joins.join`
in O(the joining region's loop); only the four-sided region found is built, merge by merge
along that list (the region the full merge built: a merged loop does not depend on where its
inputs' loops start). With plain faces a merge's outcome depends only on the faces it joins,
so the full merge's memo of merges by face set is not needed. Two neighbours' join is kept
until either changes; a region meeting the combination at one member joins it as it joins
that member; the last step looks up, per change in corners, the first neighbour making four
sides instead of trying each; regions too short to bring the corners to four are not joined.
A network with a face touching itself at a node (or a spur in a part without open boundary)
is searched by full merges with the memo, as the thesis's combine: there a merge's outcome
can depend on the order of the two regions, so the memo's first answer counts.
"""

from __future__ import annotations

import itertools
import random
import time
from typing import NamedTuple

from hullcad.network.faces import Faces
from hullcad.partition.joins import Lookups, is_plain, join, join_from_union, lookups, plain_loop
from hullcad.partition.model import Partition, Region, TriangleMode
from hullcad.partition.regions import face_region, merge


class _Union(NamedTuple):
    """A combination in the search: its corners, loop length and, in full mode, the region."""

    corners: int
    length: int
    region: Region | None = None


def _fast(faces: Faces, lk: Lookups) -> bool:
    """Whether joins decide every merge: plain faces, or spurs, whose merges are never disks.

    A face with a spur keeps both darts of the spur in any merged loop, which then passes a
    node twice, unless the merged loop is the spur alone: a whole part without open boundary.
    """
    spur = [False] * len(faces.faces)
    for f in faces.faces:
        if not is_plain(lk, f.darts):
            darts = set(f.darts)
            if not any(d ^ 1 in darts for d in f.darts):
                return False  # the face touches itself at a node
            spur[f.id] = True
    if not any(spur):
        return True
    parent = list(range(len(faces.faces)))

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    open_boundary = set()
    for d, f in enumerate(lk.dart_face):
        other = lk.dart_face[d ^ 1]
        if f >= 0 and other >= 0:
            parent[root(f)] = root(other)
        elif f >= 0:
            open_boundary.add(f)
    open_parts = {root(f) for f in open_boundary}
    return all(root(f) in open_parts for f in range(len(faces.faces)) if spur[f])


class _Layout:
    """The current regions in list order, who owns each face, and who borders whom."""

    def __init__(self, faces: Faces, order: list[int]) -> None:
        self.faces = faces
        self.lk = lk = lookups(faces)
        self.fast = _fast(faces, lk)
        self.regions: list[Region | None] = [face_region(faces, f) for f in order]
        self.owner = [0] * (len(order) + 1)  # owner[-1]: the open boundary
        self.owner[-1] = -1
        for i, f in enumerate(order):
            self.owner[f] = i
        self.version = [0] * len(order)
        self.loops = [plain_loop(lk, faces.faces[f].darts) for f in order]
        self.corners = [len(faces.faces[f].corners) for f in order]
        #: fast mode: the faces that are not plain have spurs and never join (see _fast)
        self.plain = [is_plain(lk, loop.darts) for loop in self.loops]
        #: regions across an edge of each region's loop (itself across a spur)
        self.nb = [self._across(loop.darts) for loop in self.loops]
        #: regions with a face at a node of each region's loop (itself included)
        self.touch = [self._at_nodes(loop.darts) for loop in self.loops]
        #: per region, its joins with neighbours: (shared darts, corners of the union) or None
        self.pairs: list[dict[int, tuple[int, int] | None]] = [{} for _ in order]
        #: per region, the neighbours a join with which changes its corners by each amount
        self.makers: list[dict[int, list[int]] | None] = [None] * len(order)
        #: full mode: merges already worked out, as the thesis's combine
        self.merged: dict[frozenset[int], Region | None] = {}

    def _across(self, loop: list[int]) -> set[int]:
        df = self.lk.dart_face
        return {self.owner[df[d ^ 1]] for d in loop if df[d ^ 1] >= 0}

    def _at_nodes(self, loop: list[int]) -> set[int]:
        lk = self.lk
        return {self.owner[f] for d in loop for f in lk.node_faces[lk.tail[d]]}

    def neighbours(self, members: set[int]) -> list[int]:
        """Regions across the boundary of the union of ``members``, in list order."""
        return sorted(set().union(*(self.nb[u] for u in members)) - members)

    def around(self, slot: int) -> tuple[tuple[int, int], ...]:
        """The versions of a region and its neighbours: unchanged means same search result."""
        near = sorted(self.nb[slot])
        return tuple((j, self.version[j]) for j in near) + ((slot, self.version[slot]),)

    def pair(self, u: int, j: int) -> tuple[int, int] | None:
        """The join of two neighbouring regions, worked out from the shorter loop."""
        if j not in self.pairs[u]:
            got = None
            if self.plain[u] and self.plain[j]:
                small, big = sorted((u, j), key=lambda r: len(self.loops[r].darts))
                length = len(self.loops[big].darts)
                joined = join(self.lk, self.owner, {big}, length, self.loops[small])
                if joined is not None:
                    got = (joined[0], self.corners[big] + joined[1])
            self.pairs[u][j] = self.pairs[j][u] = got
        return self.pairs[u][j]

    def makers_of(self, u: int) -> dict[int, list[int]]:
        """Neighbours of ``u`` by the change in corners joining them to ``u`` brings."""
        makers = self.makers[u]
        if makers is None:
            makers = {}
            for j in sorted(self.nb[u] - {u}):
                got = self.pair(u, j)
                if got is not None:
                    makers.setdefault(got[1] - self.corners[u], []).append(j)
            self.makers[u] = makers
        return makers

    def only_touch(self, j: int, path: tuple[int, ...]) -> int | None:
        """The one member of ``path`` region ``j`` touches, or None if it touches several."""
        touching = [u for u in path if u in self.touch[j]]
        return touching[0] if len(touching) == 1 else None

    def child(self, path: tuple[int, ...], union: _Union, j: int) -> _Union | None:
        """The union of the regions of ``path`` with region ``j``, or None if not a disk."""
        if not self.fast:
            assert union.region is not None
            other = self.regions[j]
            assert other is not None
            key = union.region.faces | other.faces
            if key not in self.merged:
                # the thesis's ``combine``: corners follow from the merged boundary
                self.merged[key] = merge(self.faces, union.region, other)
            got = self.merged[key]
            return None if got is None else _Union(len(got.corners), len(got.loop), got)
        if not self.plain[j]:
            return None
        u = self.only_touch(j, path)
        if u is not None:
            # j meets the union only at u: their join is the union's (it cannot share the
            # union's whole loop, which has nodes of the other members)
            pair = self.pair(u, j)
            if pair is None:
                return None
            shared, change = pair[0], pair[1] - self.corners[u]
        else:
            members = set(path)
            loops = [self.loops[u].darts for u in path]
            if sum(map(len, loops)) < len(self.loops[j].darts):
                joined = join_from_union(
                    self.lk, self.owner, members, loops, union.length, j, self.loops[j]
                )
            else:
                joined = join(self.lk, self.owner, members, union.length, self.loops[j])
            if joined is None:
                return None
            shared, change = joined
        length = union.length + len(self.loops[j].darts) - 2 * shared
        return _Union(union.corners + change, length, None)

    def last_step(self, path: tuple[int, ...], union: _Union) -> int | None:
        """The first neighbour (list order) joining which makes the union four-sided."""
        members = set(path)
        best: int | None = None
        for u in path:
            for j in self.makers_of(u).get(4 - union.corners, ()):
                if best is not None and j >= best:
                    break
                if j not in members and self.only_touch(j, path) == u:
                    best = j
                    break
        # regions touching two or more members: joined in full unless they cannot make four
        several = set().union(
            *(self.touch[a] & self.touch[b] for a, b in itertools.combinations(path, 2))
        )
        for j in sorted(several - members):
            if best is not None and j >= best:
                break
            if self.may_make_four(members, union, j):
                got = self.child(path, union, j)
                if got is not None and got.corners == 4:
                    best = j
        return best

    def may_make_four(self, members: set[int], union: _Union, j: int) -> bool:
        """False when joining region ``j`` cannot leave the union four-sided.

        Along an arc of k shared darts the union loses at most its k + 1 corners there, and
        ``j`` keeps all its corners but those k + 1; the two ends may turn into corners.
        """
        darts = self.loops[j].darts
        if union.corners - len(darts) > 4:
            return False
        df = self.lk.dart_face
        k = sum(self.owner[df[d ^ 1]] in members for d in darts)
        return k > 0 and union.corners - (k + 1) + max(0, self.corners[j] - (k + 1)) <= 4

    def find_next(
        self, path: tuple[int, ...], union: _Union, max_combs: int, tried: set
    ) -> tuple[tuple[int, ...], Region | None] | None:
        """Depth-limited search for a four-sided region grown from the union of ``path``.

        ``tried`` holds the combinations already searched from at this depth or deeper, so a
        combination reached in another order is not searched again (same result). Gives
        the regions taken and, in full mode, the four-sided region they make.
        """
        if max_combs <= 1 and self.fast:
            j = self.last_step(path, union)
            return None if j is None else ((*path, j), None)
        for j in self.neighbours(set(path)):
            got = self.child(path, union, j)
            if got is None:
                continue
            grown = (*path, j)
            if got.corners == 4:
                return grown, got.region
            if max_combs > 1 and (frozenset(grown), max_combs) not in tried:
                tried.add((frozenset(grown), max_combs))
                found = self.find_next(grown, got, max_combs - 1, tried)
                if found is not None:
                    return found
        return None

    def search(self, slot: int, max_combs: int) -> tuple[Region, tuple[int, ...]] | None:
        """The four-sided region ``find_next`` grows from ``slot`` and the regions it takes."""
        region = self.regions[slot]
        assert region is not None
        start = _Union(self.corners[slot], len(self.loops[slot].darts), region)
        found = self.find_next((slot,), start, max_combs, set())
        if found is None:
            return None
        path, merged = found
        if merged is None:  # fast mode: build the one region found, merge by merge
            merged = region
            for j in path[1:]:
                other = self.regions[j]
                assert merged is not None and other is not None
                merged = merge(self.faces, merged, other)
        assert merged is not None and merged.four_sided
        return merged, path[1:]

    def replace(self, slot: int, merged: Region, used: tuple[int, ...]) -> None:
        parts = {slot, *used}
        for j in used:
            self.regions[j] = None
        self.regions[slot] = merged
        self.version[slot] += 1
        for f in merged.faces:
            self.owner[f] = slot
        self.loops[slot] = plain_loop(self.lk, merged.loop)
        self.corners[slot] = len(merged.corners)
        self.plain[slot] = True
        self.nb[slot] = self._across(self.loops[slot].darts)
        self.touch[slot] = self._at_nodes(self.loops[slot].darts)
        for w in self.nb[slot]:
            self.nb[w].difference_update(parts)
            self.nb[w].add(slot)
            for u in parts:
                self.pairs[w].pop(u, None)
            self.makers[w] = None
        for w in self.touch[slot] - {slot}:
            self.touch[w].difference_update(parts)
            self.touch[w].add(slot)
        self.pairs[slot] = {}
        self.makers[slot] = None


def recursive(
    faces: Faces,
    max_combs: int = 3,
    seed: int | None = None,
    triangles: TriangleMode = "split",
) -> Partition:
    """Merge faces greedily into four-sided regions (thesis section 3.3.1)."""
    start = time.perf_counter()
    order = list(range(len(faces.faces)))
    if seed is not None:
        random.Random(seed).shuffle(order)
    layout = _Layout(faces, order)
    failed: dict[int, tuple[tuple[int, int], ...]] = {}
    changed = True
    while changed:
        changed = False
        for slot in range(len(layout.regions)):
            while layout.regions[slot] is not None:
                if failed.get(slot) == layout.around(slot):
                    break
                found = layout.search(slot, max_combs)
                if found is None:
                    failed[slot] = layout.around(slot)
                    break
                layout.replace(slot, *found)
                changed = True
    regions = tuple(r for r in layout.regions if r is not None)
    return Partition(
        regions=regions,
        method="recursive",
        faces=len(faces.faces),
        seconds=time.perf_counter() - start,
        triangles=triangles,
        parameters={"max_combs": max_combs, "seed": seed},
    )
