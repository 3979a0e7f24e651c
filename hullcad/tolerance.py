"""Units and tolerances in one place, passed along the pipeline, never module globals."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

Unit = Literal["M", "MM"]

MM_PER_UNIT: dict[str, float] = {"M": 1000.0, "MM": 1.0}

#: Default point-matching distance, as a fraction of the bounding-box diagonal.
DEFAULT_RELATIVE_TOLERANCE = 1e-6
#: patches must meet every network point this closely (mm)
FIT_MM = 0.5
#: the G1 angle allowed across smooth shared sides (degrees)
G1_DEG = 0.5
#: a shell may leave the lines' envelope (below their lowest point, beyond their largest
#: half-breadth, across the centre plane) by this much at most (mm)
ENVELOPE_MM = 0.01
#: patch sides keep within this of the designer's interpolating splines (mm): knots the
#: interpolant has at every point are removed while it holds (the sides' poles are rows of
#: both patches they bound)
LEAN_MM = 0.05


@dataclass(frozen=True)
class Tolerances:
    """The distances every stage compares against, in model units unless named ``_mm``."""

    units: Unit = "M"
    point: float = 1e-6
    #: shared sides must coincide within this (strict gate of the checker)
    gap_mm: float = 1e-4
    #: tangent-plane angle allowed across smooth shared sides
    g1_deg: float = G1_DEG

    @property
    def mm_per_unit(self) -> float:
        return MM_PER_UNIT[self.units]

    def to_mm(self, value: float) -> float:
        """A length in model units, in millimetres."""
        return value * self.mm_per_unit

    def from_mm(self, value_mm: float) -> float:
        """A length in millimetres, in model units."""
        return value_mm / self.mm_per_unit
