"""The recursive merge as it was before it was made fast: the reference its results are
checked against (tests/test_recursive.py and tests/make_recursive_expected.py).

A frozen copy of hullcad/partition/recursive.py at commit ec92486: every combination is merged
in full and remembered by its face set. Do not optimise it.
"""

from __future__ import annotations

import random
import time

from hullcad.network.corners import corner_nodes, sides
from hullcad.network.faces import Faces
from hullcad.partition.model import Partition, Region, TriangleMode
from hullcad.partition.regions import face_region


def merge(faces: Faces, a: Region, b: Region) -> Region | None:
    """Frozen copy of hullcad.partition.regions.merge at commit ec92486."""
    in_b = {d ^ 1 for d in b.loop}
    shared = [d in in_b for d in a.loop]
    n = len(a.loop)
    if not any(shared) or all(shared):
        return None
    first = next(i for i in range(n) if shared[i] and not shared[i - 1])
    rolled = a.loop[first:] + a.loop[:first]
    run = sum(shared)
    if not all(d in in_b for d in rolled[:run]):
        return None
    arc, a_rest = rolled[:run], rolled[run:]
    if not all(faces.removable[d >> 1] for d in arc):
        return None
    arc_back = {d ^ 1 for d in arc}
    at = b.loop.index(arc[-1] ^ 1)
    b_rolled = b.loop[at:] + b.loop[:at]
    b_rest = b_rolled[run:]
    if any(d in arc_back for d in b_rest):
        return None
    loop = list(a_rest) + list(b_rest)
    g = faces.graph
    if len({g.tail(d) for d in loop}) != len(loop):
        return None
    return Region(
        faces=a.faces | b.faces,
        loop=tuple(loop),
        corners=corner_nodes(g, loop),
        sides=tuple(tuple(s) for s in sides(g, loop)),
    )


class _Layout:
    """The current regions in list order, and which region owns each face."""

    def __init__(self, faces: Faces, order: list[int]) -> None:
        self.faces = faces
        self.regions: list[Region | None] = [face_region(faces, f) for f in order]
        self.owner = {f: i for i, f in enumerate(order)}
        self.version = [0] * len(order)
        # merges already worked out: the same faces are reached in many orders
        self.merged: dict[frozenset[int], Region | None] = {}

    def combine(self, a: Region, b: Region) -> Region | None:
        key = a.faces | b.faces
        if key not in self.merged:
            # the thesis's ``combine``: corners follow from the merged boundary
            self.merged[key] = merge(self.faces, a, b)
        return self.merged[key]

    def neighbours(self, region: Region, exclude: set[int]) -> list[int]:
        """Regions across the boundary of ``region``, in list order."""
        df = self.faces.dart_face
        found = {self.owner[int(df[d ^ 1])] for d in region.loop if df[d ^ 1] >= 0}
        return sorted(found - exclude)

    def find_next(
        self, start: Region, used: list[int], max_combs: int, tried: set[frozenset[int]]
    ) -> tuple[Region, list[int]] | None:
        """Depth-limited search for a four-sided region grown from ``start``.

        ``tried`` holds the face sets already searched from at this depth or deeper, so a
        combination reached in another order is not searched again (same result).
        """
        for j in self.neighbours(start, set(used)):
            other = self.regions[j]
            assert other is not None
            merged = self.combine(start, other)
            if merged is None:
                continue
            if merged.four_sided:
                return merged, [*used, j]
            if max_combs > 1 and (merged.faces, max_combs) not in tried:
                tried.add((merged.faces, max_combs))  # type: ignore[arg-type]
                found = self.find_next(merged, [*used, j], max_combs - 1, tried)
                if found is not None:
                    return found
        return None

    def around(self, slot: int) -> tuple[int, ...]:
        """The versions of a region and its neighbours: unchanged means same search result."""
        region = self.regions[slot]
        assert region is not None
        near = self.neighbours(region, set())
        return tuple((j, self.version[j]) for j in near) + ((slot, self.version[slot]),)

    def replace(self, slot: int, merged: Region, used: list[int]) -> None:
        for j in used:
            self.regions[j] = None
        self.regions[slot] = merged
        self.version[slot] += 1
        for f in merged.faces:
            self.owner[f] = slot


def reference_recursive(
    faces: Faces,
    max_combs: int = 3,
    seed: int | None = None,
    triangles: TriangleMode = "split",
) -> Partition:
    """The recursive merge exactly as before (thesis section 3.3.1)."""
    start = time.perf_counter()
    order = list(range(len(faces.faces)))
    if seed is not None:
        random.Random(seed).shuffle(order)
    layout = _Layout(faces, order)
    failed: dict[int, tuple[int, ...]] = {}
    changed = True
    while changed:
        changed = False
        for slot in range(len(layout.regions)):
            while (region := layout.regions[slot]) is not None:
                if failed.get(slot) == layout.around(slot):
                    break
                found = layout.find_next(region, [slot], max_combs, set())
                if found is None:
                    failed[slot] = layout.around(slot)
                    break
                merged, used = found
                layout.replace(slot, merged, used[1:])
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


def regions_json(result: Partition) -> list[dict[str, list[int]]]:
    """What results are compared on: the regions in order, their sorted faces, loop, corners."""
    return [
        {
            "faces": sorted(map(int, r.faces)),
            "loop": list(map(int, r.loop)),
            "corners": list(map(int, r.corners)),
        }
        for r in result.regions
    ]
