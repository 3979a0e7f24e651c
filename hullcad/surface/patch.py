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
from hullcad.network.graph import CurveGraph, snapped
from hullcad.partition.model import Partition, Region, TriangleMode
from hullcad.partition.names import numbered, region_names
from hullcad.surface.adapt import MAX_POLES, adapt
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
from hullcad.surface.coons import coons
from hullcad.surface.curves import SideCurves, to_numpy
from hullcad.surface.envelope import FREE, Bounds, envelope
from hullcad.surface.param import CURVE_SAMPLES, region_data
from hullcad.surface.rounds import Fitted, start_fit
from hullcad.surface.split import Quad, make_four, split_around_point
from hullcad.tolerance import ENVELOPE_MM, G1_DEG

SideRef = tuple[int, int, int]  # polycurve, first point, last point
#: near a node where the network has no tangent plane, the part of the adjacent edge
#: (this fraction of it) within which the two patches turn to each other
SINGULAR_REACH = 0.02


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


def side_ref(graph: CurveGraph, chain: tuple[int, ...]) -> SideRef:
    """A side as (polycurve, first point, last point) from its chain of darts."""
    a, b = graph.edges[chain[0] >> 1], graph.edges[chain[-1] >> 1]
    first = a.last if chain[0] & 1 else a.first
    last = b.first if chain[-1] & 1 else b.last
    return a.curve, first, last


def interior_points(faces: Faces, region: Region) -> np.ndarray:
    """Points of the network edges inside the region (the ones the merge removed)."""
    df = faces.dart_face
    inside = region.faces
    boundary_nodes = {faces.graph.tail(d) for d in region.loop}
    pts: list[np.ndarray] = []
    for e in faces.graph.edges:
        a, b = int(df[2 * e.id]), int(df[2 * e.id + 1])
        if a in inside and b in inside:
            keep = np.ones(len(e.points), dtype=bool)
            keep[0] = e.start not in boundary_nodes
            keep[-1] = e.end not in boundary_nodes
            pts.append(e.points[keep])
    if not pts:
        return np.zeros((0, 3))
    return np.unique(np.concatenate(pts), axis=0)


def curve_samples(faces: Faces, sides: SideCurves, region: Region) -> np.ndarray:
    """Points of the interior curves' splines between their points (CURVE_SAMPLES between
    each two): the designer's curves inside the region, not only their points."""
    df = faces.dart_face
    inside = region.faces
    out = []
    for e in faces.graph.edges:
        if int(df[2 * e.id]) in inside and int(df[2 * e.id + 1]) in inside:
            spline = sides.numpy_spline(e.curve, designed=True)
            params = sides.designed(e.curve).params
            t = params[e.first : e.last + 1]
            f = np.arange(1, CURVE_SAMPLES + 1) / (CURVE_SAMPLES + 1)
            out.append(spline((t[:-1, None] + f[None, :] * np.diff(t)[:, None]).ravel()))
    return np.concatenate(out) if out else np.zeros((0, 3))


def side_key(sides: SideCurves, ref: SideRef) -> SideKey:
    """The key of a network side: its polycurve and the parameters of its end points."""
    params = sides.designed(ref[0]).params
    return SideKey(("curve", ref[0]), float(params[ref[1]]), float(params[ref[2]]))


def region_quads(
    sides: SideCurves, faces: Faces, region: Region, triangles: TriangleMode, name: str
) -> tuple[tuple[SideRef, ...], list[Quad]]:
    """A region's sides, and the quads its surface is made of: itself when four-sided."""
    refs = tuple(side_ref(faces.graph, chain) for chain in region.sides)
    curves = [sides.side(*ref) for ref in refs]
    keys = [side_key(sides, ref) for ref in refs]
    inner = interior_points(faces, region)
    between = curve_samples(faces, sides, region)
    n = len(curves)
    if n == 4:
        data = region_data(faces, sides, region)
        c, h = data.count, data.checked
        return refs, [
            Quad(
                tuple(curves),
                tuple(keys),
                data.points[:c],
                data.points[c:h],
                (data.u, data.v),
                data.points[h:],
            )
        ]
    if n < 3 or (n == 3 and triangles == "degenerate"):
        four, four_keys = make_four(curves, keys)
        return refs, [Quad(tuple(four), tuple(four_keys), inner, between)]
    return refs, split_around_point(curves, keys, inner, between, name)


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
    budget: int = MAX_POLES,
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
            cache[key] = (refs, quads, fits)
        _, quads, fits = cache[key]
        for j, (quad, fitted) in enumerate(zip(quads, fits, strict=True)):
            name = names[k] if len(quads) == 1 else numbered(names[k], j + 1)
            out.append(FirstFit(name, region, refs, quad, fitted))
    return out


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
    bounds = envelope(sides, slack).bounds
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
        ends = singular_ends(seam, nets, keys, G1_DEG, _singular_reach(nodes))
        field = normal_field(seam, nets, keys, _reach(nodes), ends)
        for patch, side in pair:
            conditions[patch].append(as_condition(field, patch, side, keys))
            odd[patch].extend(ends)
    out = []
    for k, ((name, region, refs, quad), fitted) in enumerate(zip(made, first, strict=True)):
        worst = 0.0
        if conditions[k]:
            fitted = adapt(
                fitted,
                quad.data,
                tolerance,
                conditions[k],
                count=len(quad.interior),
                budget=MAX_POLES,
                checked=quad.checked,
                bounds=bounds,
            )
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


def singular_nodes(patches: list[Patch], mm_per_unit: float = 1.0) -> list[dict[str, object]]:
    """The nodes where smooth seams meet and the network has no tangent plane (so no G1
    there), once each: where (mm), the angle between the patches' corners, and how far
    (mm, along the seam) the patches turn to each other."""
    found: dict[tuple[float, ...], dict[str, object]] = {}
    for patch in patches:
        for s in patch.singular:
            key = tuple(round(c * mm_per_unit, 3) for c in s.point)
            best = found.get(key)
            if best is None or float(best["angle_deg"]) < s.angle:  # type: ignore[arg-type]
                found[key] = {
                    "point_mm": list(key),
                    "angle_deg": round(s.angle, 3),
                    "reach_mm": round(s.reach * mm_per_unit, 3),
                }
    return [found[k] for k in sorted(found)]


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


def _singular_reach(nodes: np.ndarray) -> Callable[[float], float]:
    """How far from a singular end the seam is let go: SINGULAR_REACH of its first edge."""

    def reach(t: float) -> float:
        gaps = np.abs(nodes - t)
        return SINGULAR_REACH * float(gaps[gaps > 0].min(initial=nodes[-1] - nodes[0]))

    return reach
