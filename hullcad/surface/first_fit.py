"""First fits: every quad of a layout fitted on its own, before its seams' tangent planes.

The side curves of a layout are lean, held at the layout's corners (:func:`layout_sides`).
A region's fit is kept across layouts while its faces and side pieces stay the same
(:data:`FitCache`), and is checked at the samples the shape check takes: what the check
would find missed is fitted again (:func:`held_between`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from hullcad.network.faces import Faces
from hullcad.network.graph import snapped
from hullcad.partition.model import Partition, Region
from hullcad.partition.names import numbered, region_names
from hullcad.surface.adapt import adapt
from hullcad.surface.conditions import Condition
from hullcad.surface.coons import coons
from hullcad.surface.curves import CURVE_SAMPLES as CHECKED_SAMPLES
from hullcad.surface.curves import SideCurves, to_numpy
from hullcad.surface.envelope import FREE, Bounds
from hullcad.surface.project import project
from hullcad.surface.quads import SideRef, curve_samples, region_quads, side_ref
from hullcad.surface.rounds import Fitted, start_fit
from hullcad.surface.split import Quad
from hullcad.tolerance import REGION_POLES

#: rounds of adding the designer's curve samples a first fit misses, at the check's density
DENSE_ROUNDS = 3


def layout_sides(partition: Partition, faces: Faces, base: SideCurves | None = None) -> SideCurves:
    """The network's side curves for a layout: lean, each through the corners of the
    regions it bounds exactly (where other side curves meet it); the designer's curves
    shared with ``base`` (the same network's) when given."""
    held: dict[int, set[int]] = {}
    for region in partition.regions:
        for chain in region.sides:
            curve, first, last = side_ref(faces.graph, chain)
            held.setdefault(curve, set()).update((first, last))
    if base is not None:
        return base.relaid(held)
    return SideCurves(snapped(faces.graph), held=held)


#: first fits of regions met before: a region whose faces and side pieces are the same
#: fits the same (keyed by :func:`_fit_key`)
FitCache = dict[tuple, tuple[tuple[SideRef, ...], list[Quad], list[Fitted]]]


def _fit_key(
    sides: SideCurves, faces: Faces, region: Region, triangles: str
) -> tuple[tuple[SideRef, ...], tuple]:
    """A region's side refs, and a key of everything its first fits depend on: its faces,
    the triangle mode, and its side pieces' exact poles and knots."""
    refs = tuple(side_ref(faces.graph, chain) for chain in region.sides)
    pieces = []
    for ref in refs:
        poles, knots, mults, _ = to_numpy(sides.side(*ref))
        pieces.append((ref, poles.tobytes(), knots.tobytes(), mults.tobytes()))
    return refs, (region.faces, triangles, tuple(pieces))


@dataclass(frozen=True, eq=False)
class FirstFit:
    """One quad of a region, fitted on its own (before its seams' tangent planes)."""

    name: str
    region: Region
    refs: tuple[SideRef, ...]
    quad: Quad
    fitted: Fitted


def first_fits(
    partition: Partition,
    faces: Faces,
    tolerance: float,
    sides: SideCurves,
    budget: int = REGION_POLES,
    bounds: Bounds = FREE,
    cache: FitCache | None = None,
) -> list[FirstFit]:
    """Every quad of every region fitted on its own, within ``budget`` poles each, no pole
    outside ``bounds`` (:mod:`hullcad.surface.envelope`); regions found in ``cache`` (of
    the same tolerance, budget and bounds) are not fitted again, new ones are added."""
    out = []
    names = region_names(faces, partition.regions)
    cache = {} if cache is None else cache
    for k, region in enumerate(partition.regions):
        refs, key = _fit_key(sides, faces, region, partition.triangles)
        if key not in cache:
            _, quads = region_quads(sides, faces, region, partition.triangles, f"spoke_{k}")
            fits = [
                adapt(
                    start_at(quad.curves, quad.data, quad.params),
                    quad.data,
                    tolerance,
                    count=len(quad.interior),
                    budget=budget,
                    checked=quad.checked,
                    bounds=bounds,
                )
                for quad in quads
            ]
            dense = dense_samples(faces, sides, region)
            quads, fits = held_between(quads, fits, dense, tolerance, budget, bounds)
            cache[key] = (refs, quads, fits)
        _, quads, fits = cache[key]
        for j, (quad, fitted) in enumerate(zip(quads, fits, strict=True)):
            name = names[k] if len(quads) == 1 else numbered(names[k], j + 1)
            out.append(FirstFit(name, region, refs, quad, fitted))
    return out


def dense_samples(faces: Faces, sides: SideCurves, region: Region) -> np.ndarray:
    """The samples the shape check takes of the designer's curves inside ``region``:
    CHECKED_SAMPLES to an interval between two points."""
    return curve_samples(faces, sides, region, CHECKED_SAMPLES - 1)


def held_between(
    quads: list[Quad],
    fits: list[Fitted],
    dense: np.ndarray,
    tolerance: float,
    budget: int,
    bounds: Bounds,
    conditions: list[list[Condition]] | None = None,
) -> tuple[list[Quad], list[Fitted]]:
    """The fits checked at the samples the shape check takes (``dense``,
    :func:`dense_samples`): samples a quad misses by more than ``tolerance`` join its curve
    samples, and it is fitted again from where it was (along its seams' ``conditions``,
    per quad, when given), until none is missed (or DENSE_ROUNDS). Each sample goes to the
    nearest quad."""
    if not len(dense):
        return quads, fits
    quads, fits = list(quads), list(fits)
    conditions = conditions or [[] for _ in quads]
    for _ in range(DENSE_ROUNDS):
        found = [project(f.net, dense) for f in fits]
        nearest = np.argmin(np.stack([p.distance for p in found]), axis=0)
        again = False
        for j, (quad, fitted) in enumerate(zip(quads, fits, strict=True)):
            proj = found[j]
            miss = (nearest == j) & (proj.distance > tolerance)
            if not miss.any():
                continue
            again = True
            c, h = len(quad.interior), quad.checked
            quad = replace(quad, between=np.concatenate([quad.between, dense[miss]]))
            start = replace(
                fitted,
                u=np.concatenate([fitted.u[:h], proj.u[miss], fitted.u[h:]]),
                v=np.concatenate([fitted.v[:h], proj.v[miss], fitted.v[h:]]),
                distance=np.concatenate(
                    [fitted.distance[:h], proj.distance[miss], fitted.distance[h:]]
                ),
            )
            quads[j] = quad
            fits[j] = adapt(
                start,
                quad.data,
                tolerance,
                conditions[j],
                count=c,
                budget=budget,
                checked=quad.checked,
                bounds=bounds,
            )
        if not again:
            break
    return quads, fits


def start_at(
    curves: tuple, data: np.ndarray, params: tuple[np.ndarray, np.ndarray] | None
) -> Fitted:
    """The Coons patch of the four sides and the points' parameters on it: ``params`` (the
    curves' own, :mod:`hullcad.surface.param`) or, without them, their projections."""
    if params is None:
        return start_fit(curves, data)
    net = coons(curves)
    u, v = params
    distance = np.linalg.norm(net.evaluate(u, v) - data, axis=1) if len(data) else np.zeros(0)
    return Fitted(net, np.array(u, float), np.array(v, float), distance)
