"""The lines' envelope: the box their curves span, which a hull's patches keep to.

Below the lowest curve, beyond the largest half-breadth, across the centre plane of a half
hull: a patch that goes there is not the designer's hull. The fit keeps every interior pole
at or above the lowest curve, within the largest half-breadth and, for a half hull, off the
far side of the centre plane, so the patch (in its poles' convex hull) does too.
"""

from __future__ import annotations

from dataclasses import dataclass

from hullcad.surface.bspline import SurfaceNet
from hullcad.surface.curves import SideCurves

#: per coordinate (x, y, z), the lowest and the highest a pole may be (None: free)
Bounds = tuple[tuple[float | None, float | None], ...]
#: no bounds on any coordinate
FREE: Bounds = ((None, None), (None, None), (None, None))


@dataclass(frozen=True)
class Envelope:
    """The lines' box (model units): their lowest point, largest half-breadth, and whether
    they are a half hull (none across the centre plane), and how far a patch may leave it."""

    lowest: float
    widest: float
    half: bool
    slack: float

    @property
    def bounds(self) -> Bounds:
        """Where a pole may be: x free; y within the largest half-breadth (and at or above 0
        for a half hull); z at or above the lowest curve."""
        return ((None, None), (0.0 if self.half else None, self.widest), (self.lowest, None))

    def left_by(self, net: SurfaceNet) -> float:
        """How far a patch leaves the box (0 inside)."""
        p = net.sweep()
        out = max(self.lowest - float(p[:, 2].min()), float(p[:, 1].max()) - self.widest, 0.0)
        if self.half:
            out = max(out, -float(p[:, 1].min()))
        return out


def envelope(sides: SideCurves, slack: float) -> Envelope:
    """The box of the network's curves (their designer's splines, sampled densely)."""
    p = sides.designed_samples()
    half = bool(p[:, 1].min() >= -slack)
    return Envelope(float(p[:, 2].min()), float(p[:, 1].max()), half, slack)
