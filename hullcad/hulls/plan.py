"""The lines plan of a hull: traced pieces, their nodes, sampled and written as polycurves."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np
from OCP.Geom import Geom_BSplineCurve
from OCP.GeomAPI import GeomAPI_ProjectPointOnCurve
from OCP.gp import gp_Pnt

from hullcad.hulls.curves import Curve, Hull
from hullcad.hulls.forms import Array, Crossing
from hullcad.hulls.trace import (
    Trace,
    level_gap,
    pair_crossings,
    solve_other,
    station_crossings,
    trace,
    uv,
)
from hullcad.network.model import Network, Polycurve
from hullcad.surface.curves import polycurve_spline

#: the point-matching tolerance written into the fixtures (m)
TOLERANCE = 0.0005
#: a hull sampled to a fit (``Hull.sample_fit``, m) has points added between two nodes
#: (doubling, up to MAX_BETWEEN, in SAMPLE_ROUNDS) where a curve's spline through them
#: strays further from the true curve, as at a forefoot's tight turn; this fit by default
SAMPLE_FIT = 5e-5
MAX_BETWEEN = 31
SAMPLE_ROUNDS = 4


@dataclass
class Piece:
    """A traced piece of a curve and the nodes on it, in order along it."""

    curve: Curve
    trace: Trace
    nodes: list[int] = field(default_factory=list)

    def along(self, node: Node) -> tuple[float, float]:
        """(along, other) parameters of a node on this piece."""
        return (node.u, node.s) if self.curve.along == "u" else (node.s, node.u)


@dataclass
class Node:
    """A crossing, T-junction or corner: where it is and which pieces pass through it."""

    u: float
    s: float
    xyz: Array
    pieces: list[str]


@dataclass
class LinesPlan:
    """A traced lines plan: its curves, pieces by name, nodes and sampled point parameters."""

    hull: Hull
    curves: tuple[Curve, ...]
    pieces: dict[str, Piece]
    nodes: list[Node]
    samples: dict[str, Array] = field(default_factory=dict)

    @property
    def edge_count(self) -> int:
        return sum(len(p.nodes) - 1 for p in self.pieces.values())

    @property
    def face_count(self) -> int:
        """Faces of the network on its disk: E - V + 1."""
        return self.edge_count - len(self.nodes) + 1

    def close_pairs(self, gap: float) -> list[tuple[float, str, set[str]]]:
        """Consecutive nodes on a piece closer than ``gap``: distance, piece, curves at both."""
        out = []
        for name, piece in self.pieces.items():
            ends = np.array([self.nodes[k].xyz for k in piece.nodes])
            dist = np.linalg.norm(np.diff(ends, axis=0), axis=1)
            for i in np.flatnonzero(dist < gap):
                at = (*self.nodes[piece.nodes[i]].pieces, *self.nodes[piece.nodes[i + 1]].pieces)
                out.append((float(dist[i]), name, {self.pieces[n].curve.name for n in at}))
        return sorted(out, key=lambda c: (c[0], c[1], sorted(c[2])))


def locate(hull: Hull, curves: Sequence[Curve]) -> LinesPlan:
    """Trace ``curves`` and the edges, and merge their crossings and ends into nodes."""
    edge_names = set(hull.edges.values())
    all_curves = (*hull.edge_curves, *curves)
    pieces = {t.name: Piece(c, t) for c in all_curves for t in trace(hull, c)}
    found: list[Crossing] = []
    for piece in pieces.values():
        for end, i in zip(piece.trace.ends, (0, -1), strict=True):
            u, s = uv(piece.curve, piece.trace.p[i], piece.trace.q[i])
            found.append((piece.trace.name, hull.edges[end], float(u), float(s)))
    longs = [c for c in curves if c.along == "u" and c.name not in edge_names]
    trans = [c for c in curves if c.along == "s" and c.name not in edge_names]
    families = {c.field: tuple(d for d in trans if d.field is c.field) for c in trans}
    for i, a in enumerate(longs):
        for b in longs[i + 1 :]:
            found += pair_crossings(hull, a, b)
        for family in families.values():
            found += station_crossings(hull, a, family)
    nodes: list[Node] = []
    where: dict[tuple[int, int], int] = {}
    for a, b, u, s in sorted(found, key=lambda f: (f[2], f[3], f[0], f[1])):
        key = (round(u * 1e8), round(s * 1e8))
        k = where.get(key)
        if k is None:
            k = len(nodes)
            nodes.append(Node(u, s, np.zeros(3), []))
            for du in (-1, 0, 1):
                for ds in (-1, 0, 1):
                    where.setdefault((key[0] + du, key[1] + ds), k)
        for name in (a, b):
            if name not in nodes[k].pieces:
                nodes[k].pieces.append(name)
                pieces[name].nodes.append(k)
    xyz = hull.surface(np.array([n.u for n in nodes]), np.array([n.s for n in nodes]))
    for node, p in zip(nodes, xyz, strict=True):
        node.xyz = p
    for piece in pieces.values():
        order = np.argsort([piece.along(nodes[k])[0] for k in piece.nodes], kind="stable")
        piece.nodes = [piece.nodes[k] for k in order]
    return LinesPlan(hull, tuple(curves), pieces, nodes)


NUDGES = (1, -1, 2, -2, 3, -3, 4, -4, 0.5, -0.5, 1.5, -1.5, 2.5, -2.5)


def leximin(plan: LinesPlan, gap: float) -> tuple[float, ...]:
    """The close distances of ``plan``, smallest first: a plan is better if this is larger."""
    return tuple(d for d, _, _ in plan.close_pairs(gap))


def _better(trial: tuple[float, ...], now: tuple[float, ...], gap: float) -> bool:
    """Whether ``trial`` beats ``now`` in leximin order (a missing pair counts as ``gap``)."""
    n = max(len(trial), len(now))
    return (*trial, *[gap] * (n - len(trial))) > (*now, *[gap] * (n - len(now)))


def _trials(curves: list[Curve], i: int, nominal: float, gap: float) -> list[Curve]:
    """Curve ``i`` at each nudge from ``nominal`` that keeps clear of the rest of its family."""
    family = [c.level for j, c in enumerate(curves) if j != i and c.field is curves[i].field]
    levels = [nominal + k * gap for k in NUDGES]
    return [
        replace(curves[i], level=v)
        for v in levels
        if v != curves[i].level and all(abs(v - other) > 2 * gap for other in family)
    ]


def spread(hull: Hull, curves: Sequence[Curve], rounds: int = 200) -> list[Curve]:
    """Nudge movable levels until no two nodes on a piece are closer than ``hull.min_gap``.

    Greedy and deterministic: for the closest pair, its movable curves try their nudges
    (up to 4 times ``min_gap`` from the nominal level) and the first trial that improves the
    plan in :func:`leximin` order is kept; if none does, the next closest pair is tried.
    """
    curves = list(curves)
    index = {c.name: i for i, c in enumerate(curves)}
    nominal = {c.name: c.level for c in curves}
    gap = hull.min_gap
    plan = locate(hull, curves)
    for _ in range(rounds):
        close = plan.close_pairs(gap)
        if not close:
            return curves
        now = tuple(d for d, _, _ in close)
        for _, _, names in close:
            found = None
            for name in sorted(n for n in names if n in index and curves[index[n]].movable):
                for trial in _trials(curves, index[name], nominal[name], gap):
                    tried = [trial if c.name == name else c for c in curves]
                    p = locate(hull, tried)
                    if _better(leximin(p, gap), now, gap):
                        found = (tried, p)
                        break
                if found:
                    break
            if found:
                curves, plan = found
                break
        else:
            raise ValueError(
                f"{hull.name}: cannot spread nodes {close[0][0]:.4f} apart: {close[0][2]}"
            )
    raise ValueError(f"{hull.name}: could not spread the crossings in {rounds} rounds")


def gap_count(length: float, spacing: float) -> int:
    """How many points go between two nodes ``length`` apart at first: 2 to 4."""
    return int(np.clip(np.ceil(length / spacing), 2, 4))


def sample(plan: LinesPlan, piece: Piece) -> Array:
    """Along-parameters of all points of ``piece``: its nodes and, between each two, 2 to 4
    points evenly by arc length, more where the spline through them (the network's own
    interpolant) strays from the true curve by more than the hull's ``sample_fit``."""
    ends = [piece.along(plan.nodes[k]) for k in piece.nodes]
    gaps = list(zip(ends[:-1], ends[1:], strict=True))
    arcs = [_arc(plan, piece, a, b) for a, b in gaps]
    counts = np.array([gap_count(arc[1][-1], plan.hull.spacing) for arc in arcs])
    fit = plan.hull.sample_fit
    for _ in range(SAMPLE_ROUNDS if fit is not None else 0):
        params = _params(ends, arcs, counts)
        strays = _strays(plan, piece, params, counts, fit)  # type: ignore[arg-type]
        grow = strays & (counts < MAX_BETWEEN)
        if not grow.any():
            break
        counts = np.where(grow, np.minimum(2 * counts + 1, MAX_BETWEEN), counts)
    return _params(ends, arcs, counts)


def _arc(
    plan: LinesPlan, piece: Piece, a: tuple[float, float], b: tuple[float, float]
) -> tuple[Array, Array]:
    """Along-parameters of the piece's trace from node ``a`` to node ``b``, and the arc
    length at each."""
    tr = piece.trace
    inside = (tr.p > a[0]) & (tr.p < b[0])
    p, q = np.r_[a[0], tr.p[inside], b[0]], np.r_[a[1], tr.q[inside], b[1]]
    xyz = plan.hull.surface(*uv(piece.curve, p, q))
    return p, np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(xyz, axis=0), axis=1))]


def _params(
    ends: list[tuple[float, float]], arcs: list[tuple[Array, Array]], counts: Array
) -> Array:
    """The nodes' along-parameters and ``counts[i]`` points evenly by arc length in gap i."""
    out = [ends[0][0]]
    for (p, arc), n, (pb, _) in zip(arcs, counts, ends[1:], strict=True):
        out += [*np.interp(np.arange(1, n + 1) / (n + 1), arc / arc[-1], p), pb]
    return np.array(out, dtype=float)


def _strays(plan: LinesPlan, piece: Piece, params: Array, counts: Array, fit: float) -> Array:
    """Per gap between nodes: whether the spline through the points at ``params`` strays
    from the true curve by more than ``fit``, at the midpoints between the points."""
    points, knuckles = _points(plan, piece, params)
    mids = 0.5 * (params[:-1] + params[1:])
    true = plan.hull.surface(*uv(piece.curve, mids, solve_other(plan.hull, piece.curve, mids)))
    off = spline_strays(points, knuckles, [m[None] for m in true], fit)
    gap = np.repeat(np.arange(len(counts)), counts + 1)  # the gap of each point interval
    return np.bincount(gap, weights=off, minlength=len(counts)) > 0


def spline_strays(
    points: Array, knuckles: Sequence[bool], probes: Sequence[Array], fit: float = SAMPLE_FIT
) -> Array:
    """Per interval between consecutive ``points``: whether the network's spline through them
    (:func:`~hullcad.surface.curves.polycurve_spline`) passes further than ``fit`` from
    any of the true points ``probes[i]`` lying between point i and i + 1."""
    cs = polycurve_spline(points, knuckles)
    out = np.zeros(len(points) - 1, dtype=bool)
    for i, between in enumerate(probes):
        lo, hi = float(cs.params[i]), float(cs.params[i + 1])
        out[i] = any(_distance(cs.spline, xyz, lo, hi) > fit for xyz in between)
    return out


def _distance(spline: Geom_BSplineCurve, xyz: Array, lo: float, hi: float) -> float:
    """The distance from ``xyz`` to the spline between parameters ``lo`` and ``hi``."""
    point = gp_Pnt(*map(float, xyz))
    found = GeomAPI_ProjectPointOnCurve(point, spline, lo, hi)
    ends = [spline.Value(t).Distance(point) for t in (lo, hi)]
    return min([found.LowerDistance()] if found.NbPoints() else [], default=min(ends))


def check_nodes(plan: LinesPlan) -> None:
    """Raise unless every node lies on the level set of every piece through it."""
    for name, piece in plan.pieces.items():
        u = np.array([plan.nodes[k].u for k in piece.nodes])
        s = np.array([plan.nodes[k].s for k in piece.nodes])
        worst = float(np.abs(level_gap(plan.hull, piece.curve, u, s)).max())
        if worst > 1e-9:
            raise ValueError(f"{plan.hull.name} {name}: a node {worst:.2g} off the curve")


def build(hull: Hull, curves: Sequence[Curve]) -> LinesPlan:
    """The lines plan of ``hull`` with ``curves``, spread, checked and sampled."""
    plan = locate(hull, spread(hull, curves))
    check_nodes(plan)
    for name, piece in plan.pieces.items():
        plan.samples[name] = sample(plan, piece)
    return plan


def _points(plan: LinesPlan, piece: Piece, params: Array) -> tuple[Array, list[bool]]:
    """The piece's points at along-parameters ``params`` (node points exactly as solved) and
    which are knuckles (where a knuckle line crosses)."""
    at = {piece.along(plan.nodes[k])[0]: plan.nodes[k] for k in piece.nodes}
    inner = np.array([p for p in params if p not in at])
    q = solve_other(plan.hull, piece.curve, inner)
    inner_xyz = iter(plan.hull.surface(*uv(piece.curve, inner, q)))
    pts, knuckles = [], []
    for p in params:
        node = at.get(p)
        others = [n for n in node.pieces if n != piece.trace.name] if node else []
        pts.append(node.xyz if node else next(inner_xyz))
        knuckles.append(any(plan.pieces[n].curve.knuckle for n in others))
    return np.array(pts), knuckles


def polycurve(plan: LinesPlan, piece: Piece) -> Polycurve:
    """The polycurve of ``piece``: node points exactly as solved, tagged, knuckles flagged."""
    at = {piece.along(plan.nodes[k])[0]: plan.nodes[k] for k in piece.nodes}
    params = plan.samples[piece.trace.name]
    points, knuckles = _points(plan, piece, params)
    tags = []
    for p in params:
        node = at.get(p)
        tags.append(tuple(sorted(n for n in node.pieces if n != piece.trace.name) if node else ()))
    return Polycurve(
        name=piece.trace.name,
        points=points,
        knuckles=tuple(knuckles),
        crossings=tuple(tags),
        chine=piece.curve.chine,
    )


def network(plan: LinesPlan) -> Network:
    """The :class:`Network` of a sampled lines plan."""
    curves = tuple(polycurve(plan, piece) for piece in plan.pieces.values())
    return Network(polycurves=curves, units="M", tolerance=TOLERANCE)


def numbered(prefix: str, index: float) -> str:
    """A lines-plan name: ST3 for station 3, ST3.5 for the half station after it."""
    return f"{prefix}{index:g}"
