"""The layout that respects the fit: the fewest patches each of which is faithful and lean.

A region whose patch cannot meet the fit tolerance within the pole budget, or folds, is not
one patch (how far it leaves the lines' envelope is reported; the fit keeps its poles above
the lowest curve and off the far side of the centre plane, :mod:`envelope`). The exact
partitioner's layout is fitted region by region; the face sets that fail are forbidden (no
candidate may hold all of them: more faces around a region that cannot be fitted do not
make it easier) and the layout solved again, until every region fits or no region is left
to forbid (a single face, or a method without candidates). Where forbidding alone does not
settle it (a real hull's large regions fold one after another), regions are also held to
half the faces of the largest that failed, so that the layouts come down to regions one
patch can fit.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from hullcad.errors import ConversionError
from hullcad.network.faces import Faces
from hullcad.network.graph import snapped
from hullcad.partition import Method, Partition, TriangleMode, partition
from hullcad.surface.adapt import FOLD_DEG, fold_deg
from hullcad.surface.curves import SideCurves
from hullcad.surface.envelope import Envelope, envelope, far_out
from hullcad.surface.first_fit import FirstFit, FitCache, first_fits, layout_sides
from hullcad.tolerance import ENVELOPE_MM, MAX_PATCHES, TIME_LIMIT_S

#: layouts tried at most before the last one is kept with its failures reported
ROUNDS = 24
#: layouts that fail before the regions' size is capped too (halved at each failure)
CAP_AFTER = 10
#: the share of the pole budget a region's first fit may take: its seams' refit adds knots
#: along its smooth sides (to meet the neighbours' tangent planes) within the rest
FIRST_SHARE = 0.75


@dataclass(frozen=True)
class Verdict:
    """Whether a region's quads fit: their worst distance to the points (model units),
    poles, and largest fold (degrees)."""

    region: frozenset[int]
    ok: bool
    worst: float
    poles: int
    fold: float
    #: how far (model units) a quad leaves the lines' envelope
    outside: float = 0.0


@dataclass(frozen=True, eq=False)
class FittedLayout:
    """A layout, its side curves and first fits, and each region's verdict."""

    partition: Partition
    sides: SideCurves
    fits: list[FirstFit]
    verdicts: list[Verdict]
    rounds: int
    forbidden: int
    #: seconds solving layouts, and fitting their regions
    partition_seconds: float = 0.0
    fit_seconds: float = 0.0
    #: the most faces a region was let hold in the last layout (None: no cap)
    max_faces: int | None = None

    @property
    def failed(self) -> list[Verdict]:
        return [v for v in self.verdicts if not v.ok]


def verdicts(
    fits: list[FirstFit], tolerance: float, budget: int, box: Envelope | None = None
) -> list[Verdict]:
    """Per region (in order of first appearance), whether all its quads fit: within the
    tolerance, the budget, unfolded, and not far out of the lines' ``box``."""
    out: dict[frozenset[int], list[FirstFit]] = {}
    for f in fits:
        out.setdefault(f.region.faces, []).append(f)
    result = []
    for faces, group in out.items():
        worst = max(float(f.fitted.distance[: f.quad.checked].max(initial=0.0)) for f in group)
        poles = sum(f.fitted.net.poles.shape[0] * f.fitted.net.poles.shape[1] for f in group)
        fold = max(fold_deg(f.fitted.net) for f in group)
        outside = max((box.left_by(f.fitted.net) for f in group), default=0.0) if box else 0.0
        ok = (
            worst <= tolerance
            and fold <= FOLD_DEG
            and not (box is not None and any(far_out(box, f.fitted.net) for f in group))
            and all(
                f.fitted.net.poles.shape[0] * f.fitted.net.poles.shape[1] <= budget for f in group
            )
        )
        result.append(Verdict(faces, ok, worst, poles, fold, outside))
    return result


def fitted_layout(
    faces: Faces,
    method: Method,
    tolerance: float,
    budget: int,
    *,
    time_limit: float = TIME_LIMIT_S,
    triangles: TriangleMode = "split",
    seed: int | None = None,
    limits: bool = True,
) -> FittedLayout:
    """The method's layout; with ``limits`` (exact only), solved again without the regions
    whose patches do not fit ``tolerance`` within ``budget`` poles, until all fit."""
    forbid: list[frozenset[int]] = []
    cap: int | None = None
    base = SideCurves(snapped(faces.graph))  # the designer's curves, shared by every layout
    cache: FitCache = {}
    rounds = 0
    solving = fitting = 0.0
    while True:
        rounds += 1
        t0 = time.perf_counter()
        layout = partition(
            faces,
            method,
            time_limit=time_limit,
            triangles=triangles,
            seed=seed,
            forbid=forbid,
            max_faces=cap,
        )
        t1 = time.perf_counter()
        if layout.patches > MAX_PATCHES:
            raise ConversionError(
                f"{faces.graph.network.source}: the layout needs {layout.patches} patches, "
                f"more than the {MAX_PATCHES} a conversion makes"
            )
        sides = layout_sides(layout, faces, base)
        box = envelope(sides, faces.graph.network.tolerances.from_mm(ENVELOPE_MM))
        first = int(FIRST_SHARE * budget)
        fits = first_fits(layout, faces, tolerance, sides, first, box.bounds, cache)
        found = verdicts(fits, tolerance, first, box)
        solving, fitting = solving + t1 - t0, fitting + time.perf_counter() - t1
        bad = [v.region for v in found if not v.ok and len(v.region) > 1]
        if not (limits and method == "exact" and bad) or rounds >= ROUNDS:
            return FittedLayout(
                layout, sides, fits, found, rounds, len(forbid), solving, fitting, cap
            )
        forbid += bad
        if rounds >= CAP_AFTER:
            half = max(len(r) for r in bad) // 2
            cap = half if cap is None else min(cap, half)
