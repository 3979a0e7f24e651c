"""Gate figures that see the hull's shape, not only its points (with the network).

``curve_max_mm``: how far the shell strays from the network's curves between their points:
the designer's splines sampled densely (between every two points, not only at them) and
each sample's distance to the shell. ``envelope_mm``: how far the shell leaves the lines'
envelope, the box the curves span: below the lowest of them, beyond the largest
half-breadth, across the centre plane (a half hull's), each in mm, and above the highest,
aft or forward of their ends by more than ENVELOPE_ENDS_SHARE of the box, the largest
reported.
The curves' own splines may pass a little beyond their points (a waterline's beam between
two stations), so the envelope is theirs, sampled as densely.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from OCP.BRep import BRep_Tool
from OCP.Geom import Geom_BSplineSurface
from OCP.TopoDS import TopoDS_Face

from hullcad.check.truth import NetsSurface
from hullcad.network import Network
from hullcad.surface.bspline import SurfaceNet, to_net
from hullcad.surface.curves import CURVE_SAMPLES, SideCurves
from hullcad.surface.envelope import ends_margin
from hullcad.tolerance import FIT_AIM, FIT_MM

#: curve samples farther than this (mm, what a fit aims at) are looked for again globally
CURVE_RECHECK_MM = FIT_AIM * FIT_MM
#: surface samples per knot span (each way) when the shell is swept for its envelope
ENVELOPE_SAMPLES = 6


@dataclass(frozen=True)
class ShapeFigures:
    """Curve and envelope figures (mm) and where the worst curve sample is."""

    curve_max_mm: float
    curve_rms_mm: float
    curve_worst_at_mm: tuple[float, float, float]
    envelope_mm: float
    below_mm: float
    beyond_mm: float
    across_mm: float
    #: above the highest curve, aft of the aftmost, forward of the foremost
    above_mm: float = 0.0
    aft_mm: float = 0.0
    fore_mm: float = 0.0

    def measures(self) -> dict[str, float]:
        """The figures a check report carries."""
        return {"curve_max_mm": self.curve_max_mm, "envelope_mm": self.envelope_mm}


def curve_samples(network: Network, sides: SideCurves | None = None) -> np.ndarray:
    """Points (model units) of every polycurve's designer's spline, CURVE_SAMPLES between
    each two of its points and the points themselves (from the network's ``sides`` when
    given: a conversion's, whose designer's curves are made already)."""
    sides = SideCurves(network, lean=0.0) if sides is None else sides
    return sides.designed_samples(CURVE_SAMPLES)


def bspline_nets(faces: Sequence[TopoDS_Face]) -> list[SurfaceNet]:
    """The B-spline surfaces among the faces, rational ones too (a hull's patches; caps,
    planes, are not)."""
    surfaces = (BRep_Tool.Surface_s(face) for face in faces)
    return [to_net(s) for s in surfaces if isinstance(s, Geom_BSplineSurface)]


def shape_figures(
    faces: Sequence[TopoDS_Face],
    network: Network,
    both_halves: bool = False,
    sides: SideCurves | None = None,
) -> ShapeFigures:
    """The curve and envelope figures of a shell (in mm, as the checker reads files) against
    its network (model units, its designer's curves ``sides`` when made already);
    ``both_halves`` for a file holding the mirror image too (no centre plane to cross: the
    half-breadth is measured as |y|)."""
    return net_figures(bspline_nets(faces), network, both_halves, sides)


def net_figures(
    nets: Sequence[SurfaceNet],
    network: Network,
    both_halves: bool = False,
    sides: SideCurves | None = None,
) -> ShapeFigures:
    """:func:`shape_figures` of the patches' nets (in mm): what ``convert`` grades its own
    result by, before any file is written (on its ``sides``)."""
    mm = network.tolerances.mm_per_unit
    samples = curve_samples(network, sides) * mm
    if not nets:
        return ShapeFigures(
            np.inf, np.inf, (0.0, 0.0, 0.0), np.inf, np.inf, np.inf, np.inf, np.inf, np.inf, np.inf
        )
    shell_surface = NetsSurface(nets)
    d = shell_surface.distance(samples, recheck=CURVE_RECHECK_MM)
    if both_halves:
        image = samples * np.array([1.0, -1.0, 1.0])
        d = np.minimum(d, shell_surface.distance(image, recheck=CURVE_RECHECK_MM))
    k = int(np.argmax(d))
    shell = np.concatenate([net.sweep(ENVELOPE_SAMPLES) for net in nets])
    lowest, widest = float(samples[:, 2].min()), float(samples[:, 1].max())
    y = np.abs(shell[:, 1]) if both_halves else shell[:, 1]
    below = max(lowest - float(shell[:, 2].min(initial=lowest)), 0.0)
    beyond = max(float(y.max(initial=widest)) - widest, 0.0)
    across = 0.0 if both_halves else max(-float(shell[:, 1].min(initial=0.0)), 0.0)
    highest = float(samples[:, 2].max())
    above = max(float(shell[:, 2].max(initial=highest)) - highest, 0.0)
    aft = max(float(samples[:, 0].min()) - float(shell[:, 0].min(initial=np.inf)), 0.0)
    fore = max(float(shell[:, 0].max(initial=-np.inf)) - float(samples[:, 0].max()), 0.0)
    return ShapeFigures(
        float(d[k]),
        float(np.sqrt(np.mean(d**2))),
        tuple(float(c) for c in samples[k]),  # type: ignore[arg-type]
        max(below, beyond, across, max(above, aft, fore) - ends_margin(samples)),
        below,
        beyond,
        across,
        above,
        aft,
        fore,
    )
