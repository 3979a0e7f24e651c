"""Corners and sides of a boundary loop: the definition every partitioner uses.

Walking around a face or region, a node is a corner if the boundary passes there from one
polycurve to another, or if it is a knuckle of the polycurve it stays on. Sides = corners;
four-sided means four corners. Spurs (a dangling curve walked out and back) are not boundary.
"""

from __future__ import annotations

from collections.abc import Sequence

from hullcad.network.graph import CurveGraph


def without_spurs(darts: Sequence[int]) -> list[int]:
    """The loop with every out-and-back excursion (``d`` then ``reverse(d)``) cut out."""
    out: list[int] = []
    for d in darts:
        if out and out[-1] == d ^ 1:
            out.pop()
        else:
            out.append(d)
    while len(out) >= 2 and out[0] == out[-1] ^ 1:
        out = out[1:-1]
    return out


def corner_positions(graph: CurveGraph, darts: Sequence[int]) -> list[int]:
    """Positions ``i`` in the spur-free loop whose dart ``i`` leaves a corner."""
    loop = without_spurs(darts)
    return [i for i in range(len(loop)) if not graph.continues(loop[i - 1], loop[i])]


def corner_nodes(graph: CurveGraph, darts: Sequence[int]) -> tuple[int, ...]:
    """The corner nodes of a closed loop of darts, in walking order."""
    loop = without_spurs(darts)
    return tuple(graph.tail(loop[i]) for i in corner_positions(graph, loop))


def sides(graph: CurveGraph, darts: Sequence[int]) -> list[list[int]]:
    """The loop cut at its corners: each side a chain of darts along one polycurve."""
    loop = without_spurs(darts)
    cuts = corner_positions(graph, loop)
    if not cuts:
        return [loop] if loop else []
    start = cuts[0]
    rolled = loop[start:] + loop[:start]
    marks = [c - start if c >= start else c - start + len(loop) for c in cuts] + [len(loop)]
    return [rolled[a:b] for a, b in zip(marks[:-1], marks[1:], strict=True)]
