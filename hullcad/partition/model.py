"""What a partitioner returns: regions (unions of faces) and the four-sided patches they make.

A :class:`Region` is a topological disk of faces with its boundary loop, corners and sides
(each side a chain of darts along one polycurve). A :class:`Partition` holds the regions, the
method and its parameters, and for the exact method the lower bound it proved.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import Any

from hullcad.options import TriangleMode


def patch_cost(sides: int, triangles: TriangleMode = "split") -> int:
    """Four-sided patches a region of ``sides`` corners becomes.

    Four-sided: itself. Otherwise it is cut into ``sides`` quads around an inner point (the
    exporters' way, thesis Fig. 2.4), or a triangle becomes one degenerate quad when asked.
    A loop with fewer than two corners takes corners on its sides to become one quad.
    """
    if sides == 4 or (sides == 3 and triangles == "degenerate") or sides < 2:
        return 1
    return sides


@dataclass(frozen=True, eq=False)
class Region:
    """A disk of faces: its boundary loop (counter-clockwise darts), corner nodes and sides."""

    faces: frozenset[int]
    loop: tuple[int, ...]
    corners: tuple[int, ...]
    sides: tuple[tuple[int, ...], ...]

    @property
    def side_count(self) -> int:
        return len(self.corners)

    @property
    def four_sided(self) -> bool:
        return len(self.corners) == 4

    def cost(self, triangles: TriangleMode = "split") -> int:
        return patch_cost(len(self.corners), triangles)


@dataclass(frozen=True, eq=False)
class Partition:
    """Regions covering every face once, how they were found, and what they cost."""

    regions: tuple[Region, ...]
    method: str
    faces: int
    seconds: float
    triangles: TriangleMode = "split"
    parameters: dict[str, Any] = field(default_factory=dict)
    lower_bound: int | None = None
    optimal: bool = False

    @property
    def patches(self) -> int:
        """Four-sided patches handed on once regions that are not four-sided are split."""
        return sum(r.cost(self.triangles) for r in self.regions)

    def region_sides(self) -> dict[int, int]:
        """How many regions have each number of sides, before splitting."""
        return dict(sorted(Counter(r.side_count for r in self.regions).items()))

    def summary(self) -> dict[str, Any]:
        """The JSON report of ``hullcad partition``."""
        return {
            "method": self.method,
            "faces": self.faces,
            "regions": len(self.regions),
            "region_sides": {str(k): v for k, v in self.region_sides().items()},
            "patches": self.patches,
            "seconds": round(self.seconds, 4),
            "lower_bound": self.lower_bound,
            "optimal": self.optimal,
        }
