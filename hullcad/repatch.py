"""``hullcad repatch``: a many-patch hull surface as the fewest clean four-sided patches.

The surface is sliced into a lines plan (:mod:`hullcad.slicing`), converted
(:func:`hullcad.convert.convert`), and the result measured against the surface it came from,
both ways: points of the output (a fine tessellation's nodes) to the input surface, and points
of the input to the output; max and RMS in millimetres.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from hullcad.convert import Conversion, convert
from hullcad.exchange.hull import HullSurface, hull_of, poles_of
from hullcad.exchange.topology import shape_faces
from hullcad.slicing import Planes, slice_hull
from hullcad.tolerance import MM_PER_UNIT, SLICE_KNUCKLE_DEG

#: points measured per direction are about this far apart, as a fraction of the length
SAMPLE_RELATIVE = 4e-3


@dataclass(frozen=True, eq=False)
class Repatched:
    """The conversion of a sliced hull and how far it lies from the hull."""

    hull: HullSurface
    conversion: Conversion
    report: dict[str, Any]


def distances(a: HullSurface, b: HullSurface, spacing: float) -> np.ndarray:
    """Distances from points of ``a`` (about ``spacing`` apart) to ``b``."""
    return b.distance(a.sample(spacing))


def repatch(
    hull: HullSurface, planes: Planes, knuckle_deg: float = SLICE_KNUCKLE_DEG, **options: Any
) -> Repatched:
    """Slice ``hull`` at ``planes``, convert the lines plan, measure the result against it."""
    network = slice_hull(hull, planes, knuckle_deg)
    conversion = convert(network, **options)
    out = hull_of(conversion.sewn.shape, hull.units, "<repatched>")
    spacing = SAMPLE_RELATIVE * hull.length
    mm = MM_PER_UNIT[hull.units]
    to_in = distances(out, hull, spacing) * mm
    to_out = distances(hull, out, spacing) * mm
    faces_out = len(shape_faces(conversion.sewn.shape))
    report = {
        "faces_in": hull.faces_in,
        "poles_in": hull.poles_in,
        "faces_out": faces_out,
        "poles_out": poles_of(conversion.sewn.shape),
        "curves": len(network.polycurves),
        "length": round(hull.length, 6),
        "units": hull.units,
        "out_to_in_max_mm": float(to_in.max()),
        "out_to_in_rms_mm": float(np.sqrt(np.mean(to_in**2))),
        "in_to_out_max_mm": float(to_out.max()),
        "in_to_out_rms_mm": float(np.sqrt(np.mean(to_out**2))),
    }
    worst = max(report["out_to_in_max_mm"], report["in_to_out_max_mm"])
    report["max_over_length"] = worst / (hull.length * mm)
    return Repatched(hull, conversion, report)
