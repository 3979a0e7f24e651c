"""The lines' envelope: the box their curves span, which a hull's patches keep to.

Below the lowest curve, beyond the largest half-breadth, across the centre plane of a half
hull, above the highest curve, aft or forward of the curves' ends: a patch that goes there
is not the designer's hull. The fit keeps every interior pole at or above the lowest curve,
within the largest half-breadth and, for a half hull, off the far side of the centre plane,
so the patch (in its poles' convex hull) does too; and below the highest curve and within
the curves' ends, each but for a margin (ENVELOPE_ENDS_SHARE of the box: a patch may round a
stem a little). A patch past that margin is not one region's patch (:mod:`feasible`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hullcad.surface.bspline import SurfaceNet
from hullcad.surface.curves import SideCurves
from hullcad.tolerance import ENVELOPE_ENDS_SHARE

#: per coordinate (x, y, z), the lowest and the highest a pole may be (None: free)
Bounds = tuple[tuple[float | None, float | None], ...]
#: no bounds on any coordinate
FREE: Bounds = ((None, None), (None, None), (None, None))


@dataclass(frozen=True)
class Envelope:
    """The lines' box (model units): their lowest point, largest half-breadth, and whether
    they are a half hull (none across the centre plane), and how far a patch may leave it;
    their highest point and their extent along the hull."""

    lowest: float
    widest: float
    half: bool
    slack: float
    highest: float = float("inf")
    aft: float = -float("inf")
    fore: float = float("inf")
    #: how far beyond the top and the ends a patch may go (ENVELOPE_ENDS_SHARE of the box)
    ends_margin: float = 0.0

    @property
    def bounds(self) -> Bounds:
        """Where a pole may be: x within the curves' ends and z at most the highest curve,
        each with the ends' margin; y within the largest half-breadth (and at or above 0
        for a half hull); z at or above the lowest curve."""
        m = self.ends_margin
        return (
            (self.aft - m, self.fore + m),
            (0.0 if self.half else None, self.widest),
            (self.lowest, self.highest + m),
        )

    def left_by(self, net: SurfaceNet) -> float:
        """How far a patch leaves the box (0 inside; beyond the top and the ends, past their
        margin)."""
        p = net.sweep()
        out = max(
            self.lowest - float(p[:, 2].min()),
            float(p[:, 1].max()) - self.widest,
            self._past_ends(p),
            0.0,
        )
        if self.half:
            out = max(out, -float(p[:, 1].min()))
        return out

    def _past_ends(self, p: np.ndarray) -> float:
        """How far points go above the highest curve or beyond the curves' ends, past the
        margin (may be negative)."""
        ends = max(
            float(p[:, 2].max()) - self.highest,
            self.aft - float(p[:, 0].min()),
            float(p[:, 0].max()) - self.fore,
        )
        return ends - self.ends_margin


def far_out(box: Envelope, net: SurfaceNet) -> bool:
    """Whether a patch goes above the highest curve or beyond the curves' ends by more than
    the margin (and the slack): not a patch of the hull (a folded fit metres out, a bulge
    over the deck), whatever its distances to the curves. (Below, beyond and across, the
    fit's pole bounds keep it in.)"""
    return box._past_ends(net.sweep()) > box.slack


def envelope(sides: SideCurves, slack: float) -> Envelope:
    """The box of the network's curves (their designer's splines, sampled densely)."""
    p = sides.designed_samples()
    half = bool(p[:, 1].min() >= -slack)
    return Envelope(
        float(p[:, 2].min()),
        float(p[:, 1].max()),
        half,
        slack,
        float(p[:, 2].max()),
        float(p[:, 0].min()),
        float(p[:, 0].max()),
        ends_margin(p),
    )


def ends_margin(points: np.ndarray) -> float:
    """How far beyond the top and the ends of the curves' ``points`` a shell may go."""
    return ENVELOPE_ENDS_SHARE * float(np.linalg.norm(np.ptp(points, axis=0)))
