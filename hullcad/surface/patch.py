"""One untrimmed B-spline surface per four-sided region, its sides the designer's curves.

A patch starts as the Coons patch of its four side curves (:mod:`coons`), whose boundary
iso-curves are exactly those curves. Its interior poles are fitted to the curves inside the
region (:mod:`fit`, in rounds: :mod:`rounds`), knots added where a point is missed,
boundary poles held. Then, along every smooth side two patches share, one normal field is
set from both first fits (:mod:`continuity`) and both are refitted with it as tangent-plane
conditions (:mod:`conditions`), knots added along the side where a patch still turns away
from the field: the shell is G1 there.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from dataclasses import dataclass, replace

import numpy as np
from OCP.Geom import Geom_BSplineSurface

from hullcad.network.faces import Faces
from hullcad.partition.model import Partition, Region
from hullcad.surface.adapt import adapt
from hullcad.surface.bspline import SurfaceNet, from_net
from hullcad.surface.conditions import Condition, as_condition, field_angles
from hullcad.surface.continuity import (
    Seam,
    SideKey,
    Singular,
    find_seams,
    is_sharp,
    normal_field,
    singular_ends,
)
from hullcad.surface.curves import SideCurves
from hullcad.surface.envelope import Envelope, envelope, far_out
from hullcad.surface.first_fit import (
    FirstFit,
    dense_samples,
    first_fits,
    held_between,
    layout_sides,
)
from hullcad.surface.quads import SideRef
from hullcad.surface.rounds import Fitted
from hullcad.tolerance import ENVELOPE_MM, G1_DEG, REGION_POLES, SINGULAR_REACH


@dataclass(frozen=True, eq=False)
class Patch:
    """A region's surface, its sides and how closely it meets the curves inside it."""

    name: str
    region: Region
    surface: Geom_BSplineSurface
    sides: tuple[SideRef, ...]
    interior: np.ndarray
    deviation: float
    net: SurfaceNet
    keys: tuple[SideKey, ...]
    #: largest angle (degrees) between the patch's normal and its seams' fields
    field_deg: float = 0.0
    #: ends of its smooth seams where the network has no tangent plane (G1 is impossible)
    singular: tuple[Singular, ...] = ()
    #: why its fit stopped short of what it wanted (:attr:`rounds.Fitted.stopped`)
    stopped: str = ""


def curve_sharpness(faces: Faces, sides: SideCurves) -> Callable[[Hashable], Callable]:
    """For a curve key, where along it the surface is sharp (a chine or knuckle line)."""
    g = faces.graph

    def of(curve: Hashable) -> Callable[[np.ndarray], np.ndarray]:
        if not (isinstance(curve, tuple) and curve[0] == "curve"):
            return lambda t: np.zeros(np.shape(t), dtype=bool)
        c = curve[1]
        params = sides.designed(c).params
        edges = g.curve_edges[c]
        lo = np.array([params[g.edges[e].first] for e in edges])
        hi = np.array([params[g.edges[e].last] for e in edges])
        sharp = np.array([is_sharp(faces, e) for e in edges])

        def at(t: np.ndarray) -> np.ndarray:
            t = np.asarray(t, float)
            k = np.clip(np.searchsorted(hi, t, side="left"), 0, len(hi) - 1)
            return sharp[k] & (t >= lo[k] - 1e-12)

        return at

    return of


def build_patches(
    partition: Partition,
    faces: Faces,
    tolerance: float,
    sides: SideCurves | None = None,
    fits: list[FirstFit] | None = None,
) -> list[Patch]:
    """The patches of a layout, every side built once and shared by its neighbours (from
    ``sides``, :func:`layout_sides` by default), from their first fits (``fits``, made
    here by default) refitted along their smooth seams."""
    sides = layout_sides(partition, faces) if sides is None else sides
    slack = faces.graph.network.tolerances.from_mm(ENVELOPE_MM)
    box = envelope(sides, slack)
    bounds = box.bounds
    fits = first_fits(partition, faces, tolerance, sides, bounds=bounds) if fits is None else fits
    made = [(f.name, f.region, f.refs, f.quad) for f in fits]
    first = [f.fitted for f in fits]
    keys = [quad.keys for _, _, _, quad in made]
    sharp = curve_sharpness(faces, sides)
    conditions: list[list[Condition]] = [[] for _ in made]
    nets = [f.net for f in first]
    odd: list[list[Singular]] = [[] for _ in made]
    for seam in find_seams(keys, sharp):
        if seam.sharp(_inside(seam)).all():
            continue
        pair = ((seam.a, seam.a_side), (seam.b, seam.b_side))
        nodes = seam_nodes(seam, faces, sides)
        ends = singular_ends(seam, nets, keys, G1_DEG, singular_reach(nodes))
        field = normal_field(seam, nets, keys, _reach(nodes), ends)
        for patch, side in pair:
            conditions[patch].append(as_condition(field, patch, side, keys))
            odd[patch].extend(ends)
    refit = list(first)
    for k, (_, _, _, quad) in enumerate(made):
        if conditions[k]:
            refit[k] = adapt(
                first[k],
                quad.data,
                tolerance,
                conditions[k],
                count=len(quad.interior),
                budget=REGION_POLES,
                checked=quad.checked,
                bounds=bounds,
            )
    quads = [quad for _, _, _, quad in made]
    by_region: dict[frozenset[int], list[int]] = {}
    for k, (_, region, _, _) in enumerate(made):
        by_region.setdefault(region.faces, []).append(k)
    for ks in by_region.values():
        if not any(conditions[k] for k in ks):
            continue  # the first fits stand, checked already
        # the seams' refit moves the surface between its data: checked again as the first
        # fits were, at the shape check's samples of the curves inside the region
        dense = dense_samples(faces, sides, made[ks[0]][1])
        held = held_between(
            [quads[k] for k in ks],
            [refit[k] for k in ks],
            dense,
            tolerance,
            REGION_POLES,
            bounds,
            [conditions[k] for k in ks],
        )
        for k, quad, fitted in zip(ks, *held, strict=True):
            quads[k], refit[k] = quad, fitted
    for k, fitted in enumerate(refit):
        if fitted is not first[k] and _spoilt(fitted, first[k], box):
            # the seams' conditions took the patch out of the lines' box (a real hull's
            # skewed quad, metres out): its first fit stands, its seams not G1
            refit[k], conditions[k] = first[k], []
    out = []
    for k, ((name, region, refs, _), fitted) in enumerate(zip(made, refit, strict=True)):
        quad = quads[k]
        worst = max(
            (
                float(field_angles(fitted.net, first[k].net, c)[1].max(initial=0.0))
                for c in conditions[k]
            ),
            default=0.0,
        )
        surface = from_net(fitted.net)
        deviation = fitted.deviation_of(len(quad.interior))
        patch = Patch(name, region, surface, refs, quad.interior, deviation, fitted.net, quad.keys)
        out.append(replace(patch, field_deg=worst, singular=tuple(odd[k]), stopped=fitted.stopped))
    return out


def _spoilt(fitted: Fitted, first: Fitted, box: Envelope) -> bool:
    """Whether the seams' refit takes a patch far out of the lines' box where its first
    fit was not."""
    return far_out(box, fitted.net) and not far_out(box, first.net)


def _inside(seam: Seam, samples: int = 17) -> np.ndarray:
    """Curve parameters at even steps strictly inside a seam."""
    return seam.lo + (np.arange(samples) + 0.5) / samples * (seam.hi - seam.lo)


def seam_nodes(seam: Seam, faces: Faces, sides: SideCurves) -> np.ndarray:
    """Curve parameters of the seam's ends and of the network nodes between them."""
    inside: list[float] = []
    if isinstance(seam.curve, tuple) and seam.curve[0] == "curve":
        g = faces.graph
        params = sides.designed(seam.curve[1]).params
        ends = {float(params[g.edges[e].first]) for e in g.curve_edges[seam.curve[1]]}
        inside = [t for t in ends if seam.lo < t < seam.hi]
    return np.array(sorted([seam.lo, seam.hi, *inside]))


def _reach(nodes: np.ndarray) -> float:
    """How far from a corner the field turns to that corner's normal: the mean spacing of
    the nodes along the seam."""
    return float(nodes[-1] - nodes[0]) / (len(nodes) - 1)


def singular_reach(nodes: np.ndarray) -> Callable[[float], float]:
    """How far from a singular end the seam is let go: SINGULAR_REACH of its first edge."""

    def reach(t: float) -> float:
        gaps = np.abs(nodes - t)
        return SINGULAR_REACH * float(gaps[gaps > 0].min(initial=nodes[-1] - nodes[0]))

    return reach
