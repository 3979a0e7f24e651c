"""Generate the hull curve network fixtures: lines plans of parametric hull forms as ``.hcn``.

Each hull is a surface P(u, s) on the unit square: u runs aft to forward, s is the girth
parameter of the sections from keel (s = 0) to sheer (s = 1). The sections are strakes between
vertex lines (keel, chines, knuckle lines, sheer) at fixed s, so the surface breaks only there.
Every curve of the lines plan is a level set on the square and a graph over u (waterlines
z = c, buttocks y = c, chines s = c, keel, sheer) or over s (stations x = c, the aft and forward
edges). Curves are traced on a grid and solved to the last bit by bisection; each crossing is
solved once and written identically on both curves; 2 to 4 points go between crossings.

Parts: hull-form helpers (:func:`strake`, :func:`sectioned`), curves (:class:`Curve`,
:func:`station`, :func:`waterline`, :func:`buttock`, :func:`girth_line`), tracing and crossings
(:func:`trace`, :func:`pair_crossings`), the plan (:func:`build`, :func:`spread`,
:func:`network`), the hulls (``type_a``, ``type_a_plus``, ``type_b``, ``type_c``, ``wigley``)
and the tiny hand-made networks.

Usage: ``python scripts/make_fixtures.py [--out DIR]``. With the default ``fixtures/`` it also
copies ``type_a.hcn`` to ``hullcad/data/``. The output is deterministic.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import textwrap
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from functools import cache
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from hullcad.network.io import read_network, write_network  # noqa: E402
from hullcad.network.model import Network, Polycurve  # noqa: E402

TOLERANCE = 0.0005
GRID = np.linspace(0.0, 1.0, 801)
SCRIPT = "scripts/make_fixtures.py"

Array = np.ndarray
Surface = Callable[[Array, Array], Array]
Field = Callable[[Array, Array, Array], Array]
LineFn = Callable[[Array], Array]
Panel = Callable[[Array, Array], Array]
Crossing = tuple[str, str, float, float]


# ---------------------------------------------------------------------------------------------
# Hull forms: strakes between vertex lines


def vertex_line(x: Callable, y: Callable, z: Callable) -> LineFn:
    """A longitudinal line of the sections (keel, chine, knuckle, sheer) as a function of u."""
    return lambda u: np.stack([x(u) + 0.0 * u, y(u) + 0.0 * u, z(u) + 0.0 * u], axis=-1)


def strake(lower: LineFn, upper: LineFn, bulge: Callable[[Array], Array]) -> Panel:
    """The strake between two vertex lines: their chord plus an outward bulge in the section."""

    def panel(u: Array, t: Array) -> Array:
        a, b = lower(u), upper(u)
        d = b - a
        yz = np.hypot(d[..., 1], d[..., 2])
        normal = np.stack([0.0 * t, d[..., 2] / yz, -d[..., 1] / yz], axis=-1)
        return a + t[..., None] * d + (4.0 * bulge(u) * t * (1.0 - t))[..., None] * normal

    return panel


def sectioned(panels: Sequence[Panel], breaks: Sequence[float]) -> Surface:
    """The surface whose sections are ``panels`` laid end to end at the girth ``breaks``."""
    br = np.asarray(breaks, dtype=float)

    def surface(u: Array, s: Array) -> Array:
        u, s = np.broadcast_arrays(np.asarray(u, dtype=float), np.asarray(s, dtype=float))
        k = np.clip(np.searchsorted(br, s, side="right") - 1, 0, len(panels) - 1)
        out = np.empty(u.shape + (3,))
        for i, panel in enumerate(panels):
            m = k == i
            if m.any():
                out[m] = panel(u[m], (s[m] - br[i]) / (br[i + 1] - br[i]))
        return out

    return surface


def ramp(r: Array) -> Array:
    """A C2 step from 0 at r <= 0 to 1 at r >= 1."""
    r = np.clip(r, 0.0, 1.0)
    return r**3 * (10.0 - 15.0 * r + 6.0 * r**2)


def plan_form(u: Array, fullness: float) -> Array:
    """A plan-form shape, 0 at both ends and 1 amidships, fuller for larger ``fullness``."""
    w = 4.0 * u * (1.0 - u)
    return w * (1.0 + fullness - fullness * w)


def rise(u: Array, length: float) -> Array:
    """A C2 rise towards u = 0 over ``length``: (1 - u/length)^3, zero beyond."""
    return np.clip(1.0 - u / length, 0.0, None) ** 3


# ---------------------------------------------------------------------------------------------
# Curves of the lines plan: level sets on the parameter square


@dataclass(frozen=True)
class Curve:
    """A lines-plan curve: the level set ``field(u, s, P) == level``.

    ``along`` is the parameter the curve is a graph over ("u": longitudinal, "s": transverse);
    ``field`` increases with the other one. ``fixed`` curves are parameter lines (other ==
    level). Points crossing a ``knuckle`` line are knuckles; ``movable`` levels may be nudged.
    """

    name: str
    along: str
    field: Field
    level: float
    chine: bool = False
    knuckle: bool = False
    fixed: bool = False
    movable: bool = False


def _x(u: Array, s: Array, p: Array) -> Array:
    return p[..., 0]


def _y(u: Array, s: Array, p: Array) -> Array:
    return p[..., 1]


def _z(u: Array, s: Array, p: Array) -> Array:
    return p[..., 2]


def _s(u: Array, s: Array, p: Array) -> Array:
    return s


def _u(u: Array, s: Array, p: Array) -> Array:
    return u


def station(name: str, x: float, movable: bool = False) -> Curve:
    """The station x = ``x``."""
    return Curve(name, "s", _x, x, movable=movable)


def waterline(name: str, z: float) -> Curve:
    """The waterline z = ``z``."""
    return Curve(name, "u", _z, z, movable=True)


def buttock(name: str, y: float) -> Curve:
    """The buttock y = ``y``."""
    return Curve(name, "u", _y, y, movable=True)


def girth_line(name: str, s: float) -> Curve:
    """A chine or knuckle line at girth ``s``: the sections break there (flagged CHINE)."""
    return Curve(name, "u", _s, s, chine=True, knuckle=True, fixed=True)


@dataclass(frozen=True, eq=False)
class Hull:
    """A hull form: its surface, the names of the edges of its square and its point spacing.

    ``edges`` names the aft (u0), forward (u1), keel (s0) and sheer (s1) edges; the edges in
    ``knuckle_edges`` (a transom) are knuckle lines. ``min_gap`` keeps crossings apart.
    """

    name: str
    surface: Surface
    edges: dict[str, str]
    spacing: float
    min_gap: float
    knuckle_edges: tuple[str, ...] = ()

    @property
    def edge_curves(self) -> tuple[Curve, ...]:
        """The open boundary of the half hull: keel, sheer, aft and forward edges."""
        kn, e = self.knuckle_edges, self.edges
        return (
            Curve(e["s0"], "u", _s, 0.0, knuckle="s0" in kn, fixed=True),
            Curve(e["s1"], "u", _s, 1.0, knuckle="s1" in kn, fixed=True),
            Curve(e["u0"], "s", _u, 0.0, knuckle="u0" in kn, fixed=True),
            Curve(e["u1"], "s", _u, 1.0, knuckle="u1" in kn, fixed=True),
        )


# ---------------------------------------------------------------------------------------------
# Solving level sets and their crossings


def uv(curve: Curve, p: Array, q: Array) -> tuple[Array, Array]:
    """(u, s) of the points at along-parameter ``p`` and other parameter ``q`` of ``curve``."""
    return (p, q) if curve.along == "u" else (q, p)


def level_gap(hull: Hull, curve: Curve, u: Array, s: Array) -> Array:
    """``field - level`` of ``curve`` at the points (u, s) of the square."""
    u, s = np.broadcast_arrays(np.asarray(u, dtype=float), np.asarray(s, dtype=float))
    return curve.field(u, s, hull.surface(u, s)) - curve.level


def _secant(f: Callable[[float], float], a: float, b: float) -> float:
    """A root of ``f`` bracketed by [a, b]: secant steps kept inside the bracket, then brentq."""
    fa, fb = f(a), f(b)
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    x0, f0, x1, f1 = a, fa, b, fb
    for _ in range(12):
        if f1 == f0:
            break
        x = x1 - f1 * (x1 - x0) / (f1 - f0)
        if not a < x < b:
            break
        fx = f(x)
        if fx == 0.0 or abs(x - x1) < 1e-15:
            return x
        if (fx > 0) == (fb > 0):
            b, fb = x, fx
        else:
            a, fa = x, fx
        x0, f0, x1, f1 = x1, f1, x, fx
    return brentq(f, a, b, xtol=1e-15, rtol=1e-15)


def solve_other(hull: Hull, curve: Curve, p: Array) -> Array:
    """The other parameter of ``curve`` at along-parameters ``p``, by bisection to the last bit
    (or bracketed secant steps for a single point)."""
    p = np.asarray(p, dtype=float)
    if curve.fixed:
        return np.full(p.shape, curve.level)
    if p.size == 1:

        def gap(q: float) -> float:
            return float(level_gap(hull, curve, *uv(curve, p.reshape(1), np.array([q])))[0])

        return np.full(p.shape, _secant(gap, 0.0, 1.0))
    lo, hi = np.zeros(p.shape), np.ones(p.shape)
    for _ in range(64):
        mid = 0.5 * (lo + hi)
        below = level_gap(hull, curve, *uv(curve, p, mid)) < 0.0
        lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
    return 0.5 * (lo + hi)


@cache
def check_grid(hull: Hull, n: int = 601) -> tuple[Array, Array, Array]:
    """An n x n grid of the square, (u, s, P) with P the hull's points there."""
    g = np.linspace(0.0, 1.0, n)
    u, s = np.meshgrid(g, g, indexing="ij")
    return u, s, hull.surface(u, s)


def check_graph(hull: Hull, curve: Curve) -> None:
    """Raise unless ``curve`` crosses each line of a grid across it at most once."""
    u, s, pts = check_grid(hull)
    axis = 1 if curve.along == "u" else 0
    flips = np.diff(curve.field(u, s, pts) - curve.level >= 0.0, axis=axis).sum(axis=axis)
    if flips.max() > 1:
        where = u[:, 0][int(np.argmax(flips))]
        raise ValueError(f"{hull.name} {curve.name}: not a graph over {curve.along} at {where:.3f}")


@dataclass(frozen=True, eq=False)
class Trace:
    """One connected piece of a curve: dense samples (p, q) with exact ends on the edges."""

    name: str
    p: Array
    q: Array
    ends: tuple[str, str]


def _edge_root(hull: Hull, curve: Curve, a: float, b: float, q: float) -> float:
    """The along-parameter in [a, b] where ``curve`` leaves the square across other == q."""

    def gap(p: float) -> float:
        return float(level_gap(hull, curve, *uv(curve, np.array(p), np.array(q))))

    return _secant(gap, a, b)


def _runs(ok: Array) -> list[tuple[int, int]]:
    """The (first, last) indices of the runs of True in ``ok``."""
    edges = np.flatnonzero(np.diff(np.r_[0, ok.astype(int), 0]))
    return [(int(a), int(b) - 1) for a, b in zip(edges[0::2], edges[1::2], strict=True)]


@cache
def trace(hull: Hull, curve: Curve) -> tuple[Trace, ...]:
    """The pieces of ``curve`` in order of p, named with a suffix a, b, ... if several."""
    check_graph(hull, curve)
    lo = level_gap(hull, curve, *uv(curve, GRID, np.zeros_like(GRID)))
    hi = level_gap(hull, curve, *uv(curve, GRID, np.ones_like(GRID)))
    runs = _runs((lo <= 0.0) & (hi >= 0.0))
    cross, own = (
        (("u0", "u1"), ("s0", "s1")) if curve.along == "s" else (("s0", "s1"), ("u0", "u1"))
    )
    out = []
    for k, (i, j) in enumerate(runs):
        p, q = list(GRID[i : j + 1]), list(solve_other(hull, curve, GRID[i : j + 1]))
        start, end = own
        if i > 0:
            qe = 0.0 if lo[i - 1] > 0.0 else 1.0
            p.insert(0, _edge_root(hull, curve, GRID[i - 1], GRID[i], qe))
            q.insert(0, qe)
            start = cross[int(qe)]
        if j < len(GRID) - 1:
            qe = 0.0 if lo[j + 1] > 0.0 else 1.0
            p.append(_edge_root(hull, curve, GRID[j], GRID[j + 1], qe))
            q.append(qe)
            end = cross[int(qe)]
        keep = np.r_[True, np.diff(p) > 1e-12]
        name = curve.name if len(runs) == 1 else curve.name + "abcdefgh"[k]
        piece = Trace(name, np.array(p)[keep], np.array(q)[keep], (start, end))
        xyz = hull.surface(*uv(curve, piece.p, piece.q))
        if len(piece.p) < 3 or np.linalg.norm(np.diff(xyz, axis=0), axis=1).sum() < hull.min_gap:
            raise ValueError(f"{hull.name} {name}: a piece of no length (through a corner?)")
        out.append(piece)
    return tuple(out)


def _nested_root(hull: Hull, a: Curve, b: Curve, u0: float, u1: float) -> tuple[float, float]:
    """The crossing of longitudinal ``a`` with ``b`` for u in [u0, u1], by brentq along a."""

    def gap(u: float) -> float:
        s = solve_other(hull, a, np.array([u]))
        if b.along == "u":
            return float(s[0] - solve_other(hull, b, np.array([u]))[0])
        return float(level_gap(hull, b, u, s[0]))

    u = _secant(gap, u0, u1)
    return float(u), float(solve_other(hull, a, np.array([u]))[0])


def newton(
    hull: Hull, a: Curve, field_b: Field, levels: Array, u: Array | float, s: Array | float
) -> tuple[Array, Array, Array]:
    """Newton on crossings of ``a`` with the level sets ``field_b == levels[i]`` at once, from
    (u[i], s[i]); the solved u, s and which settled nearby."""
    h = 1e-7
    u, s = np.atleast_1d(np.asarray(u, dtype=float)), np.atleast_1d(np.asarray(s, dtype=float))
    u0, s0 = u.copy(), s.copy()
    settled = np.zeros(len(u), dtype=bool)
    for _ in range(30):
        uu = np.stack([u, u + h, u], axis=-1)
        ss = np.stack([s, s, s + h], axis=-1)
        pts = hull.surface(uu, ss)
        fa = a.field(uu, ss, pts) - a.level
        fb = field_b(uu, ss, pts) - levels[:, None]
        j = np.stack([fa[:, 1:] - fa[:, :1], fb[:, 1:] - fb[:, :1]], axis=1) / h
        det = j[:, 0, 0] * j[:, 1, 1] - j[:, 0, 1] * j[:, 1, 0]
        du = (-fa[:, 0] * j[:, 1, 1] + fb[:, 0] * j[:, 0, 1]) / det
        ds = (-fb[:, 0] * j[:, 0, 0] + fa[:, 0] * j[:, 1, 0]) / det
        u, s = u + du, s + ds
        settled = np.maximum(np.abs(du), np.abs(ds)) < 1e-13
        if (np.maximum(np.abs(du), np.abs(ds)) < 1e-16).all():
            break
    near = np.maximum(np.abs(u - u0), np.abs(s - s0)) < 0.01
    return u, s, settled & near & np.isfinite(u) & np.isfinite(s)


def solve_crossing(
    hull: Hull, a: Curve, b: Curve, lo: tuple[float, float, float], hi: tuple[float, float, float]
) -> tuple[float, float]:
    """The crossing of longitudinal ``a`` with ``b`` between samples lo and hi (u, s, gap) of a."""
    (u0, s0, g0), (u1, s1, g1) = lo, hi
    if a.fixed or b.fixed:
        fixed, other = (a, b) if a.fixed else (b, a)
        s = fixed.level
        u = _secant(lambda t: float(level_gap(hull, other, t, s)), u0, u1)
        return float(u), s
    t = g0 / (g0 - g1)
    u, s, ok = newton(hull, a, b.field, np.array([b.level]), u0 + t * (u1 - u0), s0 + t * (s1 - s0))
    if ok[0] and u0 - 1e-9 <= u[0] <= u1 + 1e-9:
        return float(u[0]), float(s[0])
    return _nested_root(hull, a, b, u0, u1)


def _other_at(hull: Hull, curve: Curve, piece: Trace, p: Array) -> Array:
    """The other parameter of ``piece`` at along-parameters ``p`` (stored samples reused)."""
    k = np.clip(np.searchsorted(piece.p, p), 0, len(piece.p) - 1)
    hit = piece.p[k] == p
    out = np.empty(len(p))
    out[hit] = piece.q[k[hit]]
    if (~hit).any():
        out[~hit] = solve_other(hull, curve, p[~hit])
    return out


def _flips(g: Array) -> Array:
    """Indices i where the gap changes sign between samples i and i + 1 (zero counts as +)."""
    up = g >= 0.0
    return np.flatnonzero(up[:-1] != up[1:])


@cache
def pair_crossings(hull: Hull, a: Curve, b: Curve) -> tuple[Crossing, ...]:
    """Where the pieces of longitudinal ``a`` and ``b`` cross: (piece, piece, u, s)."""
    if a.fixed and b.fixed:
        return ()
    found = []
    for pa in trace(hull, a):
        for pb in trace(hull, b):
            lo, hi = max(pa.p[0], pb.p[0]), min(pa.p[-1], pb.p[-1])
            if lo >= hi:
                continue
            u = np.union1d(pa.p[(pa.p >= lo) & (pa.p <= hi)], pb.p[(pb.p >= lo) & (pb.p <= hi)])
            s = _other_at(hull, a, pa, u)
            g = s - _other_at(hull, b, pb, u)
            for k in _flips(g):
                cu, cs = solve_crossing(
                    hull, a, b, (u[k], s[k], g[k]), (u[k + 1], s[k + 1], g[k + 1])
                )
                found.append((pa.name, pb.name, cu, cs))
    return tuple(found)


@cache
def station_crossings(hull: Hull, a: Curve, bs: tuple[Curve, ...]) -> tuple[Crossing, ...]:
    """Where longitudinal ``a`` crosses the transverse curves ``bs`` (of one field), batched."""
    found = []
    for pa in trace(hull, a):
        pts = hull.surface(pa.p, pa.q)
        brackets = []
        for b in bs:
            g = b.field(pa.p, pa.q, pts) - b.level
            brackets += [(b, k, g[k], g[k + 1]) for k in _flips(g)]
        if not brackets:
            continue
        k = np.array([br[1] for br in brackets])
        t = np.array([br[2] / (br[2] - br[3]) for br in brackets])
        u = pa.p[k] + t * (pa.p[k + 1] - pa.p[k])
        s = pa.q[k] + t * (pa.q[k + 1] - pa.q[k])
        if a.fixed:
            settled = np.zeros(len(u), dtype=bool)
        else:
            levels = np.array([br[0].level for br in brackets])
            u, s, settled = newton(hull, a, bs[0].field, levels, u, s)
            settled &= (u >= pa.p[k] - 1e-9) & (u <= pa.p[k + 1] + 1e-9)
        for i, (b, kk, g0, g1) in enumerate(brackets):
            cu, cs = float(u[i]), float(s[i])
            if not settled[i]:
                lo, hi = (pa.p[kk], pa.q[kk], g0), (pa.p[kk + 1], pa.q[kk + 1], g1)
                cu, cs = solve_crossing(hull, a, b, lo, hi)
            for pb in trace(hull, b):
                if pb.p[0] - 1e-12 <= cs <= pb.p[-1] + 1e-12:
                    found.append((pa.name, pb.name, cu, cs))
    return tuple(found)


# ---------------------------------------------------------------------------------------------
# The lines plan: pieces, nodes, sampled polycurves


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
    """How many points go between two nodes ``length`` apart: 2 to 4."""
    return int(np.clip(np.ceil(length / spacing), 2, 4))


def sample(plan: LinesPlan, piece: Piece) -> Array:
    """Along-parameters of all points of ``piece``: its nodes and 2 to 4 points between each,
    evenly by arc length."""
    ends = [piece.along(plan.nodes[k]) for k in piece.nodes]
    tr = piece.trace
    out = [ends[0][0]]
    for (pa, qa), (pb, qb) in zip(ends[:-1], ends[1:], strict=True):
        inside = (tr.p > pa) & (tr.p < pb)
        p, q = np.r_[pa, tr.p[inside], pb], np.r_[qa, tr.q[inside], qb]
        xyz = plan.hull.surface(*uv(piece.curve, p, q))
        arc = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(xyz, axis=0), axis=1))]
        n = gap_count(arc[-1], plan.hull.spacing)
        out += [*np.interp(np.arange(1, n + 1) / (n + 1), arc / arc[-1], p), pb]
    return np.array(out, dtype=float)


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


def polycurve(plan: LinesPlan, piece: Piece) -> Polycurve:
    """The polycurve of ``piece``: node points exactly as solved, tagged, knuckles flagged."""
    at = {piece.along(plan.nodes[k])[0]: plan.nodes[k] for k in piece.nodes}
    params = plan.samples[piece.trace.name]
    inner = np.array([p for p in params if p not in at])
    q = solve_other(plan.hull, piece.curve, inner)
    inner_xyz = iter(plan.hull.surface(*uv(piece.curve, inner, q)))
    pts, knuckles, tags = [], [], []
    for p in params:
        node = at.get(p)
        others = sorted(n for n in node.pieces if n != piece.trace.name) if node else []
        pts.append(node.xyz if node else next(inner_xyz))
        knuckles.append(any(plan.pieces[n].curve.knuckle for n in others))
        tags.append(tuple(others))
    return Polycurve(
        name=piece.trace.name,
        points=np.array(pts),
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


# ---------------------------------------------------------------------------------------------
# Type A: a 24 m hard-chine workboat with one chine and one knuckle line


def type_a_hull() -> Hull:
    """A 24 m hard-chine half hull: keel, chine, knuckle, sheer; vertical transom, raked stem."""
    keel = vertex_line(lambda u: 20.7 * u, lambda u: 0.0, lambda u: 1.3 * u**5)
    chine = vertex_line(
        lambda u: 22.4 * u, lambda u: 2.9 * (1 - u**2.4), lambda u: 0.75 + 1.4 * u**3
    )
    knuckle = vertex_line(
        lambda u: 23.3 * u, lambda u: 3.3 * (1 - u**2.2), lambda u: 2.1 + 0.6 * u**2
    )
    sheer = vertex_line(
        lambda u: 24.0 * u, lambda u: 3.6 * (1 - u**2.3), lambda u: 3.2 + 0.8 * u**2
    )
    panels = [
        strake(keel, chine, lambda u: 0.05 * (1 - u)),
        strake(chine, knuckle, lambda u: 0.04 * (1 - u)),
        strake(knuckle, sheer, lambda u: 0.03 * (1 - u)),
    ]
    edges = {"u0": "TRANSOM", "u1": "STEM", "s0": "KEEL", "s1": "SHEER"}
    surface = sectioned(panels, [0.0, 0.5, 0.75, 1.0])
    return Hull("type_a", surface, edges, spacing=1.0, min_gap=0.1, knuckle_edges=("u0",))


def type_a_curves() -> list[Curve]:
    """CH1, KN1; stations ST1-ST7 every 3 m; waterlines WL1, WL3 (z = 0.6 k); BT1, BT2 (0.8 k)."""
    curves = [girth_line("CH1", 0.5), girth_line("KN1", 0.75)]
    curves += [station(numbered("ST", k), 3.0 * k) for k in range(1, 8)]
    curves += [waterline(numbered("WL", k), 0.6 * k) for k in (1, 3)]
    curves += [buttock(numbered("BT", k), 0.8 * k) for k in (1, 2)]
    return [replace(c, movable=False) for c in curves]


def type_a_plus_curves() -> list[Curve]:
    """Type A's curves unchanged, and between them half stations (quarter stations at the
    ends), waterlines WL0.5-WL3 and buttocks BT0.5-BT4 on the same scales."""
    stations = sorted({0.25, *np.arange(1, 16) / 2, 6.25, 7.25, 7.75})
    new = [station(numbered("ST", k), 3.0 * k, movable=True) for k in map(float, stations)]
    new += [waterline(numbered("WL", k / 2), 0.3 * k) for k in range(1, 7)]
    new += [buttock(numbered("BT", k / 2), 0.4 * k) for k in range(1, 9)]
    coarse = type_a_curves()
    names = {c.name for c in coarse}
    return coarse + [c for c in new if c.name not in names]


# ---------------------------------------------------------------------------------------------
# The Wigley hull: y = B/2 (1 - (2x/L)^2) (1 - (z/T)^2), smooth, no chines

WIGLEY_L, WIGLEY_B, WIGLEY_T = 100.0, 10.0, 6.25


def wigley_surface(u: Array, s: Array) -> Array:
    """The analytic Wigley hull below its design waterline z = 0, amidships at x = 0."""
    x = WIGLEY_L * (np.asarray(u, dtype=float) - 0.5)
    z = WIGLEY_T * (np.asarray(s, dtype=float) - 1.0)
    y = 0.5 * WIGLEY_B * (1.0 - (2.0 * x / WIGLEY_L) ** 2) * (1.0 - (z / WIGLEY_T) ** 2)
    return np.stack(np.broadcast_arrays(x, y, z), axis=-1)


def wigley_hull() -> Hull:
    """The Wigley hull, L = 100 m, B = 10 m, T = 6.25 m; its sheer is the waterline z = 0."""
    edges = {"u0": "STERN", "u1": "STEM", "s0": "KEEL", "s1": "SHEER"}
    return Hull("wigley", wigley_surface, edges, spacing=2.0, min_gap=0.08)


def wigley_curves() -> list[Curve]:
    """Stations 1-19 every 5 m, waterlines 1-9 every T/10 up from the keel, buttocks 1-4 m."""
    curves = [station(numbered("ST", k), 5.0 * k - 50.0) for k in range(1, 20)]
    curves += [waterline(numbered("WL", k), WIGLEY_T * (k / 10 - 1)) for k in range(1, 10)]
    curves += [buttock(numbered("BT", k), float(k)) for k in range(1, 5)]
    return curves


# ---------------------------------------------------------------------------------------------
# Type B: a 100 m multi-chine ship, bow to stern, with a bulbous bow and a cruiser stern


def type_b_lines() -> list[LineFn]:
    """Keel, two bilge chines, a knuckle line and the sheer, from stern profile to stem."""

    def ends(u: Array, aft: float, fwd: float, length: float) -> Array:
        return aft * rise(u, length) + fwd * rise(1.0 - u, length)

    return [
        vertex_line(lambda u: 4.0 + 93.3 * u, lambda u: 0.0, lambda u: ends(u, 3.0, 0.0, 0.18)),
        vertex_line(
            lambda u: 2.6 + 92.9 * u,
            lambda u: 7.0 * plan_form(u, 0.3),
            lambda u: 1.25 + ends(u, 2.75, 2.35, 0.3),
        ),
        vertex_line(
            lambda u: 1.4 + 95.4 * u,
            lambda u: 7.8 * plan_form(u, 0.4),
            lambda u: 3.25 + ends(u, 2.75, 2.25, 0.3),
        ),
        vertex_line(
            lambda u: 0.5 + 97.5 * u,
            lambda u: 8.1 * plan_form(u, 0.45),
            lambda u: 7.25 + ends(u, 0.95, 1.15, 0.3),
        ),
        vertex_line(
            lambda u: 100.0 * u,
            lambda u: 8.4 * plan_form(u, 0.5),
            lambda u: 10.25 + ends(u, 0.6, 2.0, 0.4),
        ),
    ]


def bulb_strake(
    lower: LineFn, upper: LineFn, bulge: Callable, length: float, width: float
) -> Panel:
    """The bottom strake with a bulb: pushed forward and widened below the neck at the stem."""
    base = strake(lower, upper, bulge)

    def panel(u: Array, t: Array) -> Array:
        lobe = np.sin(np.pi * t) ** 2
        reach = ramp((u - 0.86) / 0.14)
        swell = np.sqrt(np.clip(1.0 - u, 0.0, None) / 0.04) * np.exp(-(((1.0 - u) / 0.05) ** 2))
        bulb = np.stack([length * reach * lobe, width * swell * lobe, 0.0 * u], axis=-1)
        return base(u, t) + bulb

    return panel


def type_b_hull() -> Hull:
    """Type B: keel, CH1, CH2, KN1, sheer; a bulb on the bottom strake; a cruiser stern."""
    keel, ch1, ch2, kn1, sheer = type_b_lines()
    panels = [
        bulb_strake(keel, ch1, lambda u: 0.25 * plan_form(u, 0.0), 2.2, 1.6),
        strake(ch1, ch2, lambda u: 0.15 * plan_form(u, 0.0)),
        strake(ch2, kn1, lambda u: 0.10 * plan_form(u, 0.0)),
        strake(kn1, sheer, lambda u: 0.05 * plan_form(u, 0.0)),
    ]
    edges = {"u0": "STERN", "u1": "STEM", "s0": "KEEL", "s1": "SHEER"}
    surface = sectioned(panels, [0.0, 0.35, 0.55, 0.8, 1.0])
    return Hull("type_b", surface, edges, spacing=2.0, min_gap=0.02)


def type_b_curves() -> list[Curve]:
    """Chines CH1, CH2, knuckle KN1; stations every 2.5 m, waterlines 0.5 m, buttocks 1 m."""
    curves = [girth_line("CH1", 0.35), girth_line("CH2", 0.55), girth_line("KN1", 0.8)]
    ends = [k / 2 for k in (*range(1, 8, 2), *range(73, 80, 2))]
    curves += [station(numbered("ST", k), 2.5 * k) for k in sorted([*range(1, 40), *ends])]
    curves += [waterline(numbered("WL", k), 0.5 * k) for k in range(1, 21)]
    curves += [buttock(numbered("BT", k), float(k)) for k in range(2, 7)]
    return curves


# ---------------------------------------------------------------------------------------------
# Type C: the aft body of an 80 m vessel: raked transom, skeg, chine and knuckle lines

C_MID, C_TIP = 36.0, 0.591


def c_transom_x(z: Array) -> Array:
    """x of the raked transom plane at height z (top aft)."""
    return 1.2 - 0.16 * z


def c_canoe_lines() -> list[LineFn]:
    """The canoe body without its skeg: centreline, CH1, KN1, KN2, sheer (x set later)."""
    return [
        vertex_line(
            lambda u: 0.0, lambda u: 0.0, lambda u: 2.4 * np.clip(1 - u / 0.85, 0, None) ** 2.5
        ),
        vertex_line(
            lambda u: 0.0, lambda u: 6.6 - 1.4 * (1 - u) ** 2, lambda u: 0.6 + 2.2 * (1 - u) ** 2.2
        ),
        vertex_line(
            lambda u: 0.0, lambda u: 7.1 - 0.9 * (1 - u) ** 2, lambda u: 3.65 + 0.2 * (1 - u)
        ),
        vertex_line(
            lambda u: 0.0, lambda u: 7.3 - 0.6 * (1 - u) ** 2, lambda u: 5.7 + 0.1 * (1 - u)
        ),
        vertex_line(
            lambda u: 0.0, lambda u: 7.4 - 0.5 * (1 - u) ** 2, lambda u: 7.25 + 0.25 * (1 - u) ** 2
        ),
    ]


def c_skeg_share(u: Array) -> Array:
    """The share of the bottom strake's girth taken by the skeg side (< 0 forward of it)."""
    return 0.3 * (1.0 - np.exp((u - C_TIP) / 0.05))


def skeg_strake(canoe: Panel, keel_z: Callable[[Array], Array]) -> Panel:
    """The bottom strake with a skeg: skeg side from its keel up to the root on the canoe."""

    def panel(u: Array, t: Array) -> Array:
        share = np.clip(c_skeg_share(u), 0.0, None)
        root_t = np.clip(0.08 * (1.0 - np.exp((u - C_TIP) / 0.06)), 0.0, None)
        root = canoe(u, root_t)
        on_skeg = t < share
        tau = np.where(on_skeg, t / np.where(share > 0, share, 1.0), 0.0)
        keel = np.stack([0.0 * u, 0.0 * u, keel_z(u)], axis=-1)
        side = keel + tau[..., None] * (root - keel)
        side[..., 1] += 0.03 * np.sin(np.pi * tau) * share / 0.3
        body = canoe(u, root_t + (t - share) / (1.0 - share) * (1.0 - root_t))
        return np.where(on_skeg[..., None], side, body)

    return panel


def type_c_hull() -> Hull:
    """Type C: aft body from a raked transom to midships, with a skeg, CH1, KN1 and KN2."""
    cl, ch1, kn1, kn2, sheer = c_canoe_lines()
    bottom = strake(cl, ch1, lambda u: 0.12 + 0.0 * u)
    tip_z = float(cl(np.array(C_TIP))[2])

    def keel_z(u: Array) -> Array:
        return tip_z * np.exp((u - C_TIP) / 0.02)

    panels = [
        skeg_strake(bottom, keel_z),
        strake(ch1, kn1, lambda u: 0.08 + 0.0 * u),
        strake(kn1, kn2, lambda u: 0.04 + 0.0 * u),
        strake(kn2, sheer, lambda u: 0.03 + 0.0 * u),
    ]
    body = sectioned(panels, [0.0, 0.4, 0.6, 0.8, 1.0])

    def surface(u: Array, s: Array) -> Array:
        p = body(u, s)
        xt = c_transom_x(p[..., 2])
        p[..., 0] = xt + np.asarray(u) * (C_MID - xt)
        return p

    edges = {"u0": "TRANSOM", "u1": "MIDSHIP", "s0": "KEEL", "s1": "SHEER"}
    return Hull("type_c", surface, edges, spacing=0.5, min_gap=0.02, knuckle_edges=("u0",))


def type_c_curves() -> list[Curve]:
    """Skeg root, CH1, KN1, KN2; stations every metre (half stations aft); waterlines and
    buttocks every 0.25 m, clear of the heights where the chine and knuckles run level."""

    def skeg_root(u: Array, s: Array, p: Array) -> Array:
        return s - 0.4 * c_skeg_share(u)

    curves = [Curve("SKEG", "u", skeg_root, 0.0, chine=True, knuckle=True)]
    curves += [girth_line("CH1", 0.4), girth_line("KN1", 0.6), girth_line("KN2", 0.8)]
    aft = [0.5, 1.5, 2.5, 3.5, 4.5]
    curves += [station(numbered("ST", k), float(k)) for k in sorted([*range(1, 36), *aft])]
    level_bands = {1, 3, 14, 15, 16, 22, 23, 24}  # skeg tip, CH1 amidships, KN1, KN2
    curves += [waterline(numbered("WL", k), 0.25 * k) for k in range(1, 29) if k not in level_bands]
    curves += [buttock(numbered("BT", k), 0.25 * k) for k in range(3, 21)]
    return curves


# ---------------------------------------------------------------------------------------------
# Tiny hand-made networks for unit tests: patches of a hull side, 10 m by 4 m


def side(x: float, z: float, fold: bool = False) -> tuple[float, float, float]:
    """A point of a gently curved hull side at (x, z); with ``fold`` it breaks along z = 2."""
    if fold:
        y = 1.0 + 0.6 * z if z <= 2.0 else 2.2 + 0.15 * (z - 2.0)
    else:
        y = 1.0 + 0.5 * z - 0.04 * z * z
    return (x, round(y - 0.01 * (x - 5.0) ** 2, 6), z)


def edge(
    name: str,
    corners: Sequence[tuple[float, float]],
    tags: Sequence[tuple[str, ...]],
    knuckles: Sequence[bool] = (),
    chine: bool = False,
    fold: bool = False,
) -> Polycurve:
    """A polycurve through (x, z) corners on the side, two points between each, corners tagged."""
    pts, knk, crs = [], [], []
    for i, (a, b) in enumerate(zip(corners[:-1], corners[1:], strict=True)):
        for t in (0.0, 1 / 3, 2 / 3):
            pts.append(side(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), fold))
            knk.append(bool(knuckles[i]) if t == 0.0 and knuckles else False)
            crs.append(tags[i] if t == 0.0 else ())
    pts.append(side(*corners[-1], fold))
    knk.append(bool(knuckles[-1]) if knuckles else False)
    crs.append(tags[-1])
    return Polycurve(name, np.array(pts), tuple(knk), tuple(crs), chine=chine)


def tiny_networks() -> dict[str, tuple[Network, str, int]]:
    """The tiny fixtures: (network, description, faces) by name."""
    a, b, c, d = (0.0, 0.0), (10.0, 0.0), (10.0, 4.0), (0.0, 4.0)
    quad = (
        edge("KEEL", [a, b], [("TRANSOM",), ("STEM",)]),
        edge("STEM", [b, c], [("KEEL",), ("SHEER",)]),
        edge("SHEER", [d, c], [("TRANSOM",), ("STEM",)]),
        edge("TRANSOM", [a, d], [("KEEL",), ("SHEER",)]),
    )
    triangle = (
        edge("KEEL", [a, b], [("SHEER",), ("STEM",)]),
        edge("STEM", [b, c], [("KEEL",), ("SHEER",)]),
        edge("SHEER", [a, c], [("KEEL",), ("STEM",)]),
    )
    p1, p2 = (0.0, 1.5), (3.0, 0.0)
    pentagon = (
        edge("SKEG", [p1, p2], [("TRANSOM",), ("KEEL",)]),
        edge("KEEL", [p2, b], [("SKEG",), ("STEM",)]),
        edge("STEM", [b, c], [("KEEL",), ("SHEER",)]),
        edge("SHEER", [d, c], [("TRANSOM",), ("STEM",)]),
        edge("TRANSOM", [p1, d], [("SKEG",), ("SHEER",)]),
    )

    def stacked(middle: str, chine: bool) -> tuple[Polycurve, ...]:
        m0, m1 = (0.0, 2.0), (10.0, 2.0)
        k = (False, chine, False)
        return (
            edge("KEEL", [a, b], [("TRANSOM",), ("STEM",)], fold=chine),
            edge("STEM", [b, m1, c], [("KEEL",), (middle,), ("SHEER",)], k, fold=chine),
            edge(middle, [m0, m1], [("TRANSOM",), ("STEM",)], chine=chine, fold=chine),
            edge("SHEER", [d, c], [("TRANSOM",), ("STEM",)], fold=chine),
            edge("TRANSOM", [a, m0, d], [("KEEL",), (middle,), ("SHEER",)], k, fold=chine),
        )

    def net(curves: tuple[Polycurve, ...]) -> Network:
        return Network(polycurves=curves, units="M", tolerance=TOLERANCE)

    return {
        "tiny_quad": (net(quad), "one four-sided face: keel, stem, sheer, transom", 1),
        "tiny_triangle": (net(triangle), "one three-sided face: keel, stem, sheer", 1),
        "tiny_pentagon": (
            net(pentagon),
            "one five-sided face: skeg, keel, stem, sheer, transom",
            1,
        ),
        "tiny_merge": (
            net(stacked("WL1", False)),
            "two four-sided faces split by waterline WL1, which is removable: they merge into one",
            2,
        ),
        "tiny_chine": (
            net(stacked("CH1", True)),
            "the same two faces split by chine CH1 (the side folds there): they cannot merge",
            2,
        ),
    }


# ---------------------------------------------------------------------------------------------
# Writing and checking the fixtures

TITLES = {
    "type_a": "Type A: a 24 m hard-chine workboat half hull with one chine (CH1) and one knuckle "
    "line (KN1), vertical transom, raked stem.",
    "type_a_plus": "Type A+: the Type A hull and all its curves (same names, same points) with "
    "half and quarter stations, waterlines and buttocks between them.",
    "wigley": "Wigley hull: y = B/2 (1 - (2x/L)^2) (1 - (z/T)^2), L = 100 m, B = 10 m, "
    "T = 6.25 m, below the waterline z = 0 (the sheer); smooth, no chines.",
    "type_b": "Type B: a 100 m multi-chine ship, bow to stern: bilge chines CH1, CH2, knuckle "
    "line KN1, a bulbous bow (stations through it split in pieces a, b) and a cruiser stern.",
    "type_c": "Type C: the aft body of an 80 m vessel, transom to midships (x = 36 m): raked "
    "transom, a skeg (root SKEG fairs into the keel at x = 21.8 m), bilge chine CH1, "
    "knuckle lines KN1, KN2.",
}


def node_stats(net: Network) -> tuple[int, int, int, float]:
    """Faces (E - V + 1 on a disk), edges, nodes and the shortest edge chord of a network.

    Nodes are curve ends, tagged crossings and knuckles, matched by their exact coordinates.
    """
    nodes: set[tuple[float, ...]] = set()
    edges, closest = 0, np.inf
    for c in net.polycurves:
        at = [i for i in range(len(c)) if c.crossings[i] or c.knuckles[i] or i in (0, len(c) - 1)]
        nodes.update(tuple(c.points[i]) for i in at)
        edges += len(at) - 1
        closest = min(closest, float(np.linalg.norm(np.diff(c.points[at], axis=0), axis=1).min()))
    return edges - len(nodes) + 1, edges, len(nodes), closest


def _pick(arc: Array, n: int) -> list[int]:
    """Indices into the inner points of a gap (arc lengths ``arc``, ends included): n of them,
    each the nearest free one to its share of the arc length."""
    inner = list(range(1, len(arc) - 1))
    chosen: list[int] = []
    for j in range(1, n + 1):
        room = inner[len(chosen) :] if not chosen else [i for i in inner if i > chosen[-1]]
        room = room[: len(room) - (n - j)]
        target = arc[-1] * j / (n + 1)
        chosen.append(min(room, key=lambda i: (abs(arc[i] - target), i)))
    return chosen


def coarsen(fine: Network, names: set[str], knuckles: set[str], spacing: float) -> Network:
    """The network of the polycurves ``names`` alone, its points a subset of ``fine``'s: the
    crossings among them and 2 to 4 of the fine points between each two."""
    out = []
    for c in fine.polycurves:
        if c.name not in names:
            continue
        tags = [tuple(n for n in x if n in names) for x in c.crossings]
        at = [i for i, t in enumerate(tags) if t or i in (0, len(c) - 1)]
        keep = [at[0]]
        for i0, i1 in zip(at[:-1], at[1:], strict=True):
            seg = c.points[i0 : i1 + 1]
            arc = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(seg, axis=0), axis=1))]
            n = min(gap_count(arc[-1], spacing), i1 - i0 - 1)
            keep += [i0 + k for k in _pick(arc, n)] + [i1]
        out.append(
            Polycurve(
                name=c.name,
                points=c.points[keep],
                knuckles=tuple(any(n in knuckles for n in tags[i]) for i in keep),
                crossings=tuple(tags[i] for i in keep),
                chine=c.chine,
            )
        )
    return Network(polycurves=tuple(out), units="M", tolerance=TOLERANCE)


def hull_fixtures() -> dict[str, tuple[Network, list[str]]]:
    """The parametric hulls' networks and header lines; type_a is taken from type_a_plus."""
    plus = build(replace(type_a_hull(), name="type_a_plus", min_gap=0.03), type_a_plus_curves())
    coarse = type_a_curves()
    names = {t.name for c in (*type_a_hull().edge_curves, *coarse) for t in trace(plus.hull, c)}
    knuckles = {n for n in names if plus.pieces[n].curve.knuckle}
    type_a = coarsen(network(plus), names, knuckles, type_a_hull().spacing)
    out = {
        "type_a": (_same_faces(type_a, locate(type_a_hull(), coarse)), legend(coarse)),
        "type_a_plus": (_same_faces(network(plus), plus), legend(plus.curves)),
    }
    for name, hull, curves in (
        ("wigley", wigley_hull(), wigley_curves()),
        ("type_b", type_b_hull(), type_b_curves()),
        ("type_c", type_c_hull(), type_c_curves()),
    ):
        plan = build(hull, curves)
        out[name] = (_same_faces(network(plan), plan), legend(plan.curves))
    return out


def _same_faces(net: Network, plan: LinesPlan) -> Network:
    """``net``, checked to have the faces of the plan it was traced from."""
    if node_stats(net)[0] != plan.face_count:
        raise ValueError(f"{plan.hull.name}: {node_stats(net)[0]} faces, {plan.face_count} traced")
    return net


def legend(curves: Sequence[Curve]) -> list[str]:
    """Header lines: the level of every curve, family by family."""
    fields = ((_x, "stations, x"), (_z, "waterlines, z"), (_y, "buttocks, y"), (_s, "girth, s"))
    out = []
    for f, what in fields:
        family = [c for c in curves if c.field is f]
        if family:
            text = ", ".join(f"{c.name} {c.level:.6g}" for c in family)
            out += textwrap.wrap(f"{what}: {text}", 96, subsequent_indent="  ")
    return out


def count_faces(path: Path) -> int | None:
    """Faces found by hullcad's face finder, or None where it is not available."""
    try:
        from hullcad.network.faces import find_faces
        from hullcad.network.graph import build_graph
    except ImportError:
        return None
    return len(find_faces(build_graph(read_network(path))).faces)


def write_fixture(path: Path, net: Network, lines: list[str]) -> int:
    """Write ``net`` with a header, read it back (validating) and check its faces; their count."""
    faces, edges, nodes, closest = node_stats(net)
    count = f"E - V + 1 = {edges} - {nodes} + 1; nodes at least {closest:.3f} m apart"
    header = "\n".join([*lines, f"faces: {faces} ({count})", f"(generated by {SCRIPT})"])
    write_network(net, path, header=header)
    found = count_faces(path)
    if found is not None and found != faces:
        raise ValueError(f"{path.name}: {found} faces found, {faces} expected")
    return faces


def main(argv: Sequence[str] | None = None) -> int:
    """Write every fixture to ``--out`` (default fixtures/; there type_a also goes to data/)."""
    default = ROOT / "fixtures"
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=default, help="output directory")
    out = parser.parse_args(argv).out
    out.mkdir(parents=True, exist_ok=True)
    for name, (net, lines) in hull_fixtures().items():
        faces = write_fixture(out / f"{name}.hcn", net, [*textwrap.wrap(TITLES[name], 96), *lines])
        print(f"{name}: {faces} faces, {len(net.polycurves)} polycurves")
    for name, (net, text, expected) in tiny_networks().items():
        faces = write_fixture(out / f"{name}.hcn", net, [f"{name}: {text}."])
        if faces != expected:
            raise ValueError(f"{name}: {faces} faces, {expected} meant")
        print(f"{name}: {faces} faces")
    if out.resolve() == default.resolve():
        shutil.copyfile(out / "type_a.hcn", ROOT / "hullcad" / "data" / "type_a.hcn")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
