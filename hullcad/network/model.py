"""The hull curve network as read: polycurves of points with knuckle and crossing flags.

A :class:`Network` is what a ``.hcn`` (or JSON) file says, with every crossing tagged on both
polycurves (the reader inserts the partner point where a crossing was tagged on one side only).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from hullcad.tolerance import Tolerances, Unit


@dataclass(frozen=True, eq=False)
class Polycurve:
    """One designer's curve: ordered points, which are knuckles, which cross which curves.

    ``crossings[i]`` names the polycurves that point ``i`` crosses, meets or ends on.
    ``line`` and ``point_lines`` locate the curve in its source file (0 where unknown).
    """

    name: str
    points: np.ndarray
    knuckles: tuple[bool, ...]
    crossings: tuple[tuple[str, ...], ...]
    chine: bool = False
    line: int = 0
    point_lines: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        pts = np.array(self.points, dtype=float).reshape(-1, 3)
        pts.flags.writeable = False
        object.__setattr__(self, "points", pts)
        if not self.point_lines:
            object.__setattr__(self, "point_lines", (0,) * len(pts))

    def __len__(self) -> int:
        return len(self.points)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Polycurve):
            return NotImplemented
        return (
            self.name == other.name
            and self.chine == other.chine
            and self.knuckles == other.knuckles
            and self.crossings == other.crossings
            and np.array_equal(self.points, other.points)
        )

    __hash__ = None  # type: ignore[assignment]

    @property
    def length(self) -> float:
        return float(np.linalg.norm(np.diff(self.points, axis=0), axis=1).sum())

    def with_points(
        self,
        points: np.ndarray,
        knuckles: tuple[bool, ...],
        crossings: tuple[tuple[str, ...], ...],
        point_lines: tuple[int, ...],
    ) -> Polycurve:
        return replace(
            self, points=points, knuckles=knuckles, crossings=crossings, point_lines=point_lines
        )


@dataclass(frozen=True, eq=False)
class Network:
    """A hull curve network: its polycurves, units and point-matching tolerance."""

    polycurves: tuple[Polycurve, ...]
    units: Unit = "M"
    tolerance: float = 1e-6
    source: str = "<network>"
    _index: dict[str, int] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_index", {c.name: i for i, c in enumerate(self.polycurves)})

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Network):
            return NotImplemented
        return (
            self.units == other.units
            and self.tolerance == other.tolerance
            and self.polycurves == other.polycurves
        )

    __hash__ = None  # type: ignore[assignment]

    def __getitem__(self, name: str) -> Polycurve:
        return self.polycurves[self._index[name]]

    def __contains__(self, name: object) -> bool:
        return name in self._index

    def index(self, name: str) -> int:
        return self._index[name]

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.polycurves)

    @property
    def tolerances(self) -> Tolerances:
        return Tolerances(units=self.units, point=self.tolerance)

    def bbox(self) -> tuple[np.ndarray, np.ndarray]:
        pts = np.concatenate([c.points for c in self.polycurves])
        return pts.min(axis=0), pts.max(axis=0)

    @property
    def point_count(self) -> int:
        return sum(len(c) for c in self.polycurves)
