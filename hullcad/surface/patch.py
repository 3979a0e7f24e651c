"""One untrimmed B-spline surface per four-sided region, its sides the designer's curves.

A patch starts as the Coons patch of its four side curves (:mod:`coons`), whose boundary
iso-curves are exactly those curves. Its interior poles are fitted to the curves inside the
region (:mod:`fit`), knots added where a point is missed, boundary poles held. Then, along
every smooth side two patches share, one normal field is set from both first fits
(:mod:`continuity`) and both are refitted with it as hard tangent-plane conditions, knots
added along the side where a patch still turns away from the field: the shell is G1 there.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from dataclasses import dataclass, replace

import numpy as np
from OCP.Geom import Geom_BSplineSurface

from hullcad.network.faces import Faces
from hullcad.network.graph import CurveGraph
from hullcad.network.model import Network
from hullcad.partition.model import Partition, Region, TriangleMode
from hullcad.surface.bspline import SurfaceNet, from_net, greville
from hullcad.surface.continuity import (
    ACROSS,
    MIN_SINE,
    Field,
    Seam,
    SideKey,
    Singular,
    boundary_uv,
    find_seams,
    is_sharp,
    key_range,
    normal_field,
    singular_ends,
)
from hullcad.surface.coons import coons
from hullcad.surface.curves import SideCurves
from hullcad.surface.fit import Planes, fit_interior
from hullcad.surface.project import project
from hullcad.surface.split import Quad, make_four, split_around_point

SideRef = tuple[int, int, int]  # polycurve, first point, last point
#: knot spans a patch gets at least in each direction
MIN_SPANS = 4
#: fit rounds: refit, reproject, add knots where points (or the field) are missed
ROUNDS = 14
#: a patch may turn its normal this far (degrees) from a seam's field: two patches, twice
FIELD_DEG = 0.2
#: samples of an interior curve's spline between two of its points, fitted like points
CURVE_SAMPLES = 3
#: the G1 angle the shell must keep across smooth seams (degrees)
G1_DEG = 0.5
#: near a node where the network has no tangent plane, the part of the adjacent edge
#: (this fraction of it) within which the two patches turn to each other
SINGULAR_REACH = 0.02
#: knot spans shorter than this (of the domain) are not split again
MIN_SPAN = 1e-4
#: how far along a side (of its length) a degenerate corner keeps it from following a field
DEGENERATE_ZONE = 0.1
#: samples per knot span measuring how a patch follows a seam's field
FIELD_SAMPLES = 6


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
            spline, params = sides.numpy_spline(e.curve), sides.spline(e.curve).params
            t = params[e.first : e.last + 1]
            f = np.arange(1, CURVE_SAMPLES + 1) / (CURVE_SAMPLES + 1)
            out.append(spline((t[:-1, None] + f[None, :] * np.diff(t)[:, None]).ravel()))
    return np.concatenate(out) if out else np.zeros((0, 3))


def snapped(graph: CurveGraph) -> Network:
    """The network with every node point moved onto its node, so that side curves meeting at
    a corner meet exactly (points tagged within TOLERANCE are otherwise only that close)."""
    curves = []
    for ci, curve in enumerate(graph.network.polycurves):
        points = np.array(curve.points)
        for e in graph.curve_edges[ci]:
            edge = graph.edges[e]
            points[edge.first] = graph.nodes[edge.start]
            points[edge.last] = graph.nodes[edge.end]
        curves.append(replace(curve, points=points))
    return replace(graph.network, polycurves=tuple(curves))


def side_key(sides: SideCurves, ref: SideRef) -> SideKey:
    """The key of a network side: its polycurve and the parameters of its end points."""
    params = sides.spline(ref[0]).params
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
        return refs, [Quad(tuple(curves), tuple(keys), inner, between)]
    if n < 3 or (n == 3 and triangles == "degenerate"):
        four, four_keys = make_four(curves, keys)
        return refs, [Quad(tuple(four), tuple(four_keys), inner, between)]
    return refs, split_around_point(curves, keys, inner, between, name)


@dataclass(frozen=True, eq=False)
class Fitted:
    """A patch's surface, the parameters of its interior points and their distances."""

    net: SurfaceNet
    u: np.ndarray
    v: np.ndarray
    distance: np.ndarray

    def deviation_of(self, count: int) -> float:
        """The largest distance of the first ``count`` points (the network's own)."""
        return float(self.distance[:count].max()) if count else 0.0


@dataclass(frozen=True)
class Condition:
    """Part [lo, hi] of boundary ``side`` of a patch that must follow ``normal(s)``."""

    side: int
    lo: float
    hi: float
    normal: Callable[[np.ndarray], np.ndarray]
    #: where the seam is a chine or knuckle line: no field there
    sharp: Callable[[np.ndarray], np.ndarray]
    #: where it is followed only as nearly as the patch can, not exactly: near a node where
    #: the network has no tangent plane
    loose: Callable[[np.ndarray], np.ndarray]


def _insert(fitted: Fitted, direction: str, values: np.ndarray) -> Fitted:
    """Knots at ``values`` added to the surface (which keeps its shape)."""
    net = fitted.net
    for t in np.unique(values):
        net = net.insert(direction, float(t))
    return replace(fitted, net=net)


def _mid_spans(knots: np.ndarray, params: np.ndarray) -> np.ndarray:
    """The middle of every knot span holding one of ``params``, unless the span is already
    shorter than MIN_SPAN of the domain (refining further would not help)."""
    values = np.unique(knots)
    spans = np.unique(
        np.clip(np.searchsorted(values, params, side="right") - 1, 0, len(values) - 2)
    )
    wide = values[spans + 1] - values[spans] > MIN_SPAN * (values[-1] - values[0])
    spans = spans[wide]
    return 0.5 * (values[spans] + values[spans + 1])


def _at_least(fitted: Fitted, spans: int) -> Fitted:
    """Split the longest knot spans until each direction has ``spans``."""
    for direction in ("u", "v"):
        while True:
            knots = np.unique(fitted.net.uknots if direction == "u" else fitted.net.vknots)
            if len(knots) - 1 >= spans:
                break
            k = int(np.argmax(np.diff(knots)))
            fitted = _insert(fitted, direction, np.array([0.5 * (knots[k] + knots[k + 1])]))
    return fitted


def start_fit(curves: tuple, interior: np.ndarray) -> Fitted:
    """The Coons patch of the four sides, with the interior points projected on it."""
    net = coons(curves)
    fitted = _at_least(Fitted(net, np.zeros(0), np.zeros(0), np.zeros(0)), MIN_SPANS)
    proj = project(fitted.net, interior)
    return replace(fitted, u=proj.u, v=proj.v, distance=proj.distance)


def plane_conditions(
    net: SurfaceNet, first: SurfaceNet, conditions: list[Condition]
) -> Planes | None:
    """Conditions along every side that has a seam to follow: at the Greville abscissae
    and halfway between them, the derivative across the side near the first fit's; at the
    Greville abscissae inside a seam (not where it is sharp, near a singular node or where
    the patch's normal is ill defined), that derivative in the field's tangent plane."""
    by_side: dict[int, list[Condition]] = {}
    for c in conditions:
        by_side.setdefault(c.side, []).append(c)
    parts = []
    for side, conds in sorted(by_side.items()):
        along_u = ACROSS[side] == "v"
        knots, degree = (net.uknots, net.udegree) if along_u else (net.vknots, net.vdegree)
        g = greville(knots, degree)[1:-1]
        s = np.concatenate([g, 0.5 * (g[1:] + g[:-1])])
        hard = np.concatenate([np.ones(len(g), dtype=bool), np.zeros(len(g) - 1, dtype=bool)])
        u, v = boundary_uv(side, s)
        d = first.derivatives(u, v, 1)
        target = d[0, 1] if along_u else d[1, 0]
        normals = np.zeros((len(s), 3))
        follow = np.zeros(len(s), dtype=bool)
        exact = np.zeros(len(s), dtype=bool)
        for c in conds:
            on = (s > c.lo + 1e-9) & (s < c.hi - 1e-9)
            on[on] = ~c.sharp(s[on])
            normals[on] = c.normal(s[on])
            follow |= on
            exact[on] |= ~c.loose(s[on])
        hard &= exact & ~_near_degenerate_corner(net, side, s)
        along = d[1, 0] if along_u else d[0, 1]
        target[follow] = _turned(target[follow], along[follow], normals[follow])
        scale = np.linalg.norm(d[0, 1] if along_u else d[1, 0], axis=1)
        parts.append((np.full(len(s), side), u, v, target, scale, hard, normals))
    if not parts:
        return None
    return Planes(*(np.concatenate(arrays) for arrays in zip(*parts, strict=True)))


def field_angles(net: SurfaceNet, c: Condition) -> tuple[np.ndarray, np.ndarray]:
    """Boundary parameters along a condition's part and the angle (degrees) between the
    patch's outward normal and the field there (a fold reads as up to 180)."""
    knots = net.uknots if ACROSS[c.side] == "v" else net.vknots
    values = np.unique(knots)
    s = np.concatenate(
        [
            np.linspace(a, b, FIELD_SAMPLES, endpoint=False)[1:]
            for a, b in zip(values[:-1], values[1:], strict=True)
        ]
    )
    s = s[(s > c.lo) & (s < c.hi)]
    s = s[~(c.sharp(s) | c.loose(s))]
    if not len(s):
        return s, s
    s = s[~_near_degenerate_corner(net, c.side, s)]
    u, v = boundary_uv(c.side, s)
    cos = np.einsum("ij,ij->i", net.normals(u, v), c.normal(s))
    return s, np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def _turned(cross: np.ndarray, along: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """Derivatives across a side turned about the side's tangent into the planes normal to
    ``normals``: the same length and the same part along the side, still pointing into
    the patch (a projection could point it out of it, folding the patch)."""
    t = along / np.maximum(np.linalg.norm(along, axis=1, keepdims=True), 1e-300)
    a = np.einsum("ij,ij->i", cross, t)
    perp = cross - a[:, None] * t
    w = np.cross(normals, t)
    w /= np.maximum(np.linalg.norm(w, axis=1, keepdims=True), 1e-300)
    w *= np.where(np.einsum("ij,ij->i", w, perp) < 0, -1.0, 1.0)[:, None]
    return a[:, None] * t + np.linalg.norm(perp, axis=1)[:, None] * w


def _near_degenerate_corner(net: SurfaceNet, side: int, s: np.ndarray) -> np.ndarray:
    """Where along a side the patch is within DEGENERATE_ZONE of a corner whose two sides
    meet at a sine below MIN_SINE (a triangle's straight corner, a cusp): its normal is
    not defined well enough there to be asked to follow a field."""
    out = np.zeros(len(s), dtype=bool)
    for end in (0.0, 1.0):
        u, v = boundary_uv(side, np.array([end]))
        if _sine(net.derivatives(u, v, 1))[0] < MIN_SINE:
            out |= np.abs(s - end) < DEGENERATE_ZONE
    return out


def _sine(d: np.ndarray) -> np.ndarray:
    """Sine of the angle between the parameter lines, from first derivatives ``d``."""
    size = np.linalg.norm(d[1, 0], axis=1) * np.linalg.norm(d[0, 1], axis=1)
    return np.linalg.norm(np.cross(d[1, 0], d[0, 1]), axis=1) / np.maximum(size, 1e-300)


def refit(
    fitted: Fitted,
    points: np.ndarray,
    tolerance: float,
    conditions: list[Condition],
    rounds: int = ROUNDS,
) -> tuple[Fitted, float]:
    """Fit, reproject, and add knots where a point or the field is missed, for ``rounds``;
    the worst angle to the field at the end."""
    worst = 0.0
    first = fitted.net
    for _ in range(rounds):
        planes = plane_conditions(fitted.net, first, conditions) if conditions else None
        net = fit_interior(fitted.net, points, fitted.u, fitted.v, planes)
        proj = project(net, points, start=(fitted.u, fitted.v)) if len(points) else None
        fitted = replace(fitted, net=net)
        if proj is not None:
            fitted = replace(fitted, u=proj.u, v=proj.v, distance=proj.distance)
        bad = fitted.distance > tolerance
        add_u = [_mid_spans(net.uknots, fitted.u[bad])] if bad.any() else []
        add_v = [_mid_spans(net.vknots, fitted.v[bad])] if bad.any() else []
        worst = 0.0
        for c in conditions:
            s, angle = field_angles(net, c)
            off = angle > FIELD_DEG
            worst = max(worst, float(angle.max(initial=0.0)))
            if off.any():
                along = ACROSS[c.side] == "v"
                (add_u if along else add_v).append(
                    _mid_spans(net.uknots if along else net.vknots, s[off])
                )
        if not add_u and not add_v:
            break
        if add_u:
            fitted = _insert(fitted, "u", np.concatenate(add_u))
        if add_v:
            fitted = _insert(fitted, "v", np.concatenate(add_v))
    return fitted, worst


def curve_sharpness(faces: Faces, sides: SideCurves) -> Callable[[Hashable], Callable]:
    """For a curve key, where along it the surface is sharp (a chine or knuckle line)."""
    g = faces.graph

    def of(curve: Hashable) -> Callable[[np.ndarray], np.ndarray]:
        if not (isinstance(curve, tuple) and curve[0] == "curve"):
            return lambda t: np.zeros(np.shape(t), dtype=bool)
        c = curve[1]
        params = sides.spline(c).params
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


def build_patches(partition: Partition, faces: Faces, tolerance: float) -> list[Patch]:
    """The patches of a layout, every side built once and shared by its neighbours."""
    sides = SideCurves(snapped(faces.graph))
    made: list[tuple[str, Region, tuple[SideRef, ...], Quad]] = []
    for k, region in enumerate(partition.regions):
        refs, quads = region_quads(sides, faces, region, partition.triangles, f"spoke_{k}")
        for j, quad in enumerate(quads):
            name = f"region_{k}" if len(quads) == 1 else f"region_{k}_{j}"
            made.append((name, region, refs, quad))
    first = []
    for _, _, _, quad in made:
        fitted = start_fit(quad.curves, quad.data)
        first.append(refit(fitted, quad.data, tolerance, [])[0])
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
            conditions[patch].append(_condition(field, patch, side, keys))
            odd[patch].extend(ends)
    out = []
    for k, ((name, region, refs, quad), fitted) in enumerate(zip(made, first, strict=True)):
        worst = 0.0
        if conditions[k]:
            fitted, worst = refit(fitted, quad.data, tolerance, conditions[k])
        surface = from_net(fitted.net)
        deviation = fitted.deviation_of(len(quad.interior))
        patch = Patch(name, region, surface, refs, quad.interior, deviation, fitted.net, quad.keys)
        out.append(replace(patch, field_deg=worst, singular=tuple(odd[k])))
    return out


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
        params = sides.spline(seam.curve[1]).params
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


def _condition(field: Field, patch: int, side: int, keys: list[tuple[SideKey, ...]]) -> Condition:
    """The field as a condition on one patch's side, in that side's own parameter."""
    seam = field.seam
    t0, t1 = key_range(keys[patch][side], side)
    s_lo, s_hi = sorted(((seam.lo - t0) / (t1 - t0), (seam.hi - t0) / (t1 - t0)))

    def at(s: np.ndarray) -> np.ndarray:
        return t0 + np.asarray(s, float) * (t1 - t0)

    return Condition(
        side,
        s_lo,
        s_hi,
        lambda s: field.normal(at(s)),
        lambda s: seam.sharp(at(s)),
        lambda s: field.loose(at(s)),
    )
