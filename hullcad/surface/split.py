"""Regions that are not four-sided, made into four-sided pieces for surfacing.

An n-sided region (n = 3 or n >= 5) is cut into n quads around an inner point, the
exporters' way (thesis Fig. 2.4): a spoke runs from the inner point to the middle of each
side. A triangle may instead become one degenerate quad (its longest side cut in two, a
straight corner there), and a region with fewer than three corners takes corners on its
longest sides. Spokes follow a smooth fit of the region's own points, so they lie on the hull,
and pass through the designer's curves where they cross them: the quads meet along a spoke,
so a curve the spoke missed there could not be met by either.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from matplotlib.path import Path
from OCP.Geom import Geom_BSplineCurve
from OCP.gp import gp_Pnt
from scipy.interpolate import RBFInterpolator

from hullcad.surface.continuity import SideKey
from hullcad.surface.curves import polycurve_spline, sample

SPOKE_POINTS = 9
#: a side is halved at a knot of its own within this share of its parameter range from the
#: middle, if it has one: cut beside a knot, a half would start with a sliver of a knot span
#: (1e-7 of it on type_c's GA layout), whose energy swamps the fit's fairness term
HALF_SNAP = 0.05
#: points each value of the height field is interpolated from (a global thin-plate fit
#: is cubic in the number of points)
HEIGHT_NEIGHBOURS = 64
#: a spoke's own points nearer than this share of its length to a crossing give way to it
#: (and crossings this near the spoke's ends are left to the ends)
CROSSING_GAP = 0.25 / (SPOKE_POINTS - 1)


@dataclass(frozen=True, eq=False)
class Quad:
    """Four curves meeting end to end, the curve each lies on, and the interior points the
    quad should meet."""

    curves: tuple[Geom_BSplineCurve, ...]
    keys: tuple[SideKey, ...]
    interior: np.ndarray
    #: points of the interior curves between the network's points
    between: np.ndarray
    #: the (u, v) to start the fit from, one per point of :attr:`data`; None: projections
    #: onto the Coons patch
    params: tuple[np.ndarray, np.ndarray] | None = None
    #: points inside the network's faces (estimates between the curves, fitted lightly)
    filler: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))

    @property
    def checked(self) -> int:
        """How many of :attr:`data` must meet the tolerance (the points and curve samples)."""
        return len(self.interior) + len(self.between)

    @property
    def data(self) -> np.ndarray:
        """Everything the surface is fitted to: the network's points first."""
        return np.concatenate([self.interior, self.between, self.filler])


def half_cut(curve: Geom_BSplineCurve) -> float:
    """The parameter where :func:`halves` cuts: the middle, or the inner knot nearest to it
    within HALF_SNAP of the range (the same point on the curve and on its reverse)."""
    u0, u1 = curve.FirstParameter(), curve.LastParameter()
    knots = np.array(list(curve.Knots()))[1:-1]
    gaps = np.abs((knots - u0) / (u1 - u0) - 0.5)
    best = knots[(gaps <= HALF_SNAP) & (gaps == gaps.min(initial=np.inf))]
    return float(best[0]) if len(best) == 1 else 0.5 * (u0 + u1)  # none, or a tie


def half_share(curve: Geom_BSplineCurve) -> float:
    """Where :func:`halves` cuts, as a share of the curve's parameter range."""
    u0, u1 = curve.FirstParameter(), curve.LastParameter()
    return (half_cut(curve) - u0) / (u1 - u0)


def halves(curve: Geom_BSplineCurve) -> tuple[Geom_BSplineCurve, Geom_BSplineCurve]:
    """The two halves of a curve at :func:`half_cut`, exactly."""
    u0, u1 = curve.FirstParameter(), curve.LastParameter()
    mid = half_cut(curve)
    a, b = curve.Copy(), curve.Copy()
    a.Segment(u0, mid)
    b.Segment(mid, u1)
    middle = curve.Value(mid)
    a.SetPole(a.NbPoles(), middle)
    b.SetPole(1, middle)
    return a, b


def _length(curve: Geom_BSplineCurve) -> float:
    pts = sample(curve, 24)
    return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())


def key_halves(key: SideKey, curve: Geom_BSplineCurve) -> tuple[SideKey, SideKey]:
    """The keys of the two :func:`halves` of ``curve``, the side of ``key`` (its parameter
    is linear in the curve's)."""
    mid = key.start + half_share(curve) * (key.end - key.start)
    return SideKey(key.curve, key.start, mid), SideKey(key.curve, mid, key.end)


def make_four(
    curves: list[Geom_BSplineCurve], keys: list[SideKey]
) -> tuple[list[Geom_BSplineCurve], list[SideKey]]:
    """Fewer than four sides: cut the longest side in two until there are four."""
    curves, keys = list(curves), list(keys)
    while len(curves) < 4:
        k = int(np.argmax([_length(c) for c in curves]))
        keys[k : k + 1] = key_halves(keys[k], curves[k])
        curves[k : k + 1] = halves(curves[k])
    return curves, keys


class _Height:
    """The region as a height field over its best-fit plane: thin-plate interpolation of
    the nearest HEIGHT_NEIGHBOURS points (local, so only piecewise smooth where the
    neighbours change)."""

    def __init__(self, points: np.ndarray) -> None:
        self.origin = points.mean(axis=0)
        _, _, vt = np.linalg.svd(points - self.origin)
        self.frame = vt  # rows: two in-plane axes, then the normal
        local = (points - self.origin) @ vt.T
        self.fit = RBFInterpolator(
            local[:, :2],
            local[:, 2],
            neighbors=min(HEIGHT_NEIGHBOURS, len(local)),
            kernel="thin_plate_spline",
            smoothing=0.0,
            degree=1,
        )

    def flat(self, points: np.ndarray) -> np.ndarray:
        return ((points - self.origin) @ self.frame.T)[:, :2]

    def lift(self, st: np.ndarray) -> np.ndarray:
        h = self.fit(st)
        return self.origin + st @ self.frame[:2] + h[:, None] * self.frame[2]


def split_around_point(
    curves: list[Geom_BSplineCurve],
    keys: list[SideKey],
    interior: np.ndarray,
    between: np.ndarray,
    name: str,
    lines: Sequence[np.ndarray] = (),
) -> list[Quad]:
    """n quads around an inner point: corner k, half of side k, spoke k, spoke k - 1, and the
    second half of side k - 1; spoke k lies on the curve ``(name, k)`` and passes through
    the region's curves (``lines``, polylines of their splines) where it crosses them."""
    n = len(curves)
    boundary = np.concatenate([sample(c, 12)[:-1] for c in curves])
    height = _Height(np.concatenate([boundary, interior]) if len(interior) else boundary)
    firsts, seconds = zip(*(halves(c) for c in curves), strict=True)
    mids = np.array([_xyz(c.EndPoint()) for c in firsts])
    st_mid = height.flat(mids)
    st_centre = height.flat(boundary).mean(axis=0)
    spokes = []
    for k in range(n):
        t = np.linspace(0.0, 1.0, SPOKE_POINTS)
        pts = height.lift(st_centre + t[:, None] * (st_mid[k] - st_centre))
        pts[-1] = mids[k]
        if k:
            pts[0] = _xyz(spokes[0].StartPoint())
        pts = _through_crossings(t, pts, _crossings(height, st_centre, st_mid[k], lines))
        spokes.append(polycurve_spline(pts, [False] * len(pts)).spline)
    half_keys = [key_halves(key, c) for key, c in zip(keys, curves, strict=True)]
    spoke_keys = [
        SideKey((name, k), s.FirstParameter(), s.LastParameter()) for k, s in enumerate(spokes)
    ]
    quads = []
    for k in range(n):
        back = spokes[k].Copy()
        back.Reverse()
        loop = [seconds[k - 1], firsts[k], back, spokes[k - 1]]
        out = spoke_keys[k]
        loop_keys = (
            half_keys[k - 1][1],
            half_keys[k][0],
            SideKey(out.curve, out.end, out.start),
            spoke_keys[k - 1],
        )
        outline = Path(height.flat(np.concatenate([sample(c, 8)[:-1] for c in loop])))

        def inside(pts: np.ndarray, outline: Path = outline) -> np.ndarray:
            return pts[outline.contains_points(height.flat(pts))] if len(pts) else pts

        quads.append(Quad(tuple(loop), loop_keys, inside(interior), inside(between)))
    return quads


def _crossings(
    height: _Height, start: np.ndarray, end: np.ndarray, lines: Sequence[np.ndarray]
) -> tuple[np.ndarray, np.ndarray]:
    """Where the spoke from ``start`` to ``end`` (in the height field's plane) crosses the
    polylines ``lines``: its parameters (0 to 1) and the points on the lines there."""
    d = end - start
    ts, points = [], []
    for line in lines:
        st = height.flat(line)
        p, r = st[:-1], np.diff(st, axis=0)
        denom = d[0] * r[:, 1] - d[1] * r[:, 0]
        ok = np.abs(denom) > 1e-12 * np.linalg.norm(d) * np.linalg.norm(r, axis=1)
        w = np.where(ok, denom, 1.0)
        q = p - start
        t = (q[:, 0] * r[:, 1] - q[:, 1] * r[:, 0]) / w
        s = (q[:, 0] * d[1] - q[:, 1] * d[0]) / w
        hit = ok & (t > CROSSING_GAP) & (t < 1.0 - CROSSING_GAP) & (s >= 0.0) & (s < 1.0)
        ts.append(t[hit])
        points.append(line[:-1][hit] + s[hit, None] * np.diff(line, axis=0)[hit])
    if not ts:
        return np.zeros(0), np.zeros((0, 3))
    t, pts = np.concatenate(ts), np.concatenate(points)
    order = np.argsort(t, kind="stable")
    # two curves crossing each other on the spoke: one point there
    keep = np.diff(t[order], prepend=-1.0) > CROSSING_GAP / 2
    return t[order][keep], pts[order][keep]


def _through_crossings(
    t: np.ndarray, pts: np.ndarray, crossings: tuple[np.ndarray, np.ndarray]
) -> np.ndarray:
    """A spoke's points (at parameters ``t``) with its crossings put in, in order; its own
    points too near a crossing dropped (its ends kept)."""
    ct, cp = crossings
    if not len(ct):
        return pts
    near = np.abs(t[:, None] - ct[None, :]).min(axis=1) < CROSSING_GAP
    near[[0, -1]] = False
    order = np.argsort(np.concatenate([t[~near], ct]), kind="stable")
    return np.concatenate([pts[~near], cp])[order]


def _xyz(p: gp_Pnt) -> np.ndarray:
    return np.array([p.X(), p.Y(), p.Z()])
