"""Exact B-spline side curves from the network's polycurves.

Each polycurve becomes one interpolating B-spline with chord-length parameters (so its
parameter is arc-length-like, in model units), C2 between knuckles and a C0 knot of full
multiplicity at each knuckle. A patch side is the exact piece of that spline between two of
the polycurve's points; neighbouring patches share one cached piece (or its exact reverse).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from OCP.collections import Array1_double, Array1_gp_Pnt, Array1_int
from OCP.Geom import Geom_BSplineCurve
from OCP.gp import gp_Pnt
from scipy.interpolate import BSpline, make_interp_spline

from hullcad.network.model import Network
from hullcad.surface.interp import interpolate_run
from hullcad.surface.lean import lean_curve
from hullcad.tolerance import ENVELOPE_MM, LEAN_MM

#: knots of different curves closer than this (on [0, 1]) are one knot in make_compatible
KNOT_MERGE = 1e-10
#: a run is a graph over an axis when every chord is within acos(GRAPH_COS) of it
GRAPH_COS = 0.7
#: samples of a designer's spline between two of its points (its shape, its envelope)
CURVE_SAMPLES = 8


@dataclass(frozen=True, eq=False)
class CurveSpline:
    """A polycurve's spline and the parameter of each of its points."""

    spline: Geom_BSplineCurve
    params: np.ndarray


def to_numpy(spline: Geom_BSplineCurve) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Poles (n, 3), distinct knots, multiplicities and degree of a non-rational B-spline."""
    if spline.IsRational():
        raise ValueError("rational B-splines are not supported")
    poles = np.array([(p.X(), p.Y(), p.Z()) for p in spline.Poles()], dtype=float)
    knots = np.array(list(spline.Knots()), dtype=float)
    mults = np.array(list(spline.Multiplicities()), dtype=int)
    return poles.reshape(-1, 3), knots, mults, spline.Degree()


def from_numpy(
    poles: np.ndarray, knots: np.ndarray, mults: np.ndarray, degree: int
) -> Geom_BSplineCurve:
    """A non-periodic, non-rational B-spline from poles (n, 3), distinct knots and mults."""
    poles = np.asarray(poles, dtype=float).reshape(-1, 3)
    return Geom_BSplineCurve(
        _pnt_array(poles), _double_array(knots), _int_array(mults), int(degree)
    )


def chord_params(points: np.ndarray) -> np.ndarray:
    """Cumulative chord length at each point, starting at 0."""
    chords = np.linalg.norm(np.diff(points, axis=0), axis=1)
    if np.any(chords <= 0.0):
        raise ValueError("polycurve has coincident consecutive points")
    return np.concatenate([[0.0], np.cumsum(chords)])


def run_steps(points: np.ndarray) -> np.ndarray:
    """Parameter steps between a run's consecutive points: along the axis the run spans most
    where it is a graph over that axis (every chord advances along it, at most
    acos(GRAPH_COS) from it), so polynomial graphs (a waterline y(x), a station y(z)) are
    reproduced exactly; else the chord lengths."""
    d = np.diff(points, axis=0)
    chords = np.linalg.norm(d, axis=1)
    along = d[:, int(np.argmax(np.ptp(points, axis=0)))]
    if np.all(along * along[0] > 0) and np.all(np.abs(along) >= GRAPH_COS * chords):
        return np.abs(along)
    return chords


def curve_params(points: np.ndarray, cuts: Sequence[int]) -> np.ndarray:
    """Each point's parameter: the cumulative :func:`run_steps` of the runs between
    consecutive ``cuts`` (point indices: the ends and the knuckles)."""
    chord_params(points)  # refuses coincident consecutive points
    steps = [run_steps(points[a : b + 1]) for a, b in zip(cuts[:-1], cuts[1:], strict=True)]
    return np.concatenate([[0.0], np.cumsum(np.concatenate(steps))])


def polycurve_spline(points: np.ndarray, knuckles: Sequence[bool], degree: int = 3) -> CurveSpline:
    """The spline through every point: C2 between knuckles, a tangent break at each knuckle."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    n = len(points)
    if n < 2 or len(knuckles) != n:
        raise ValueError("need at least 2 points and one knuckle flag per point")
    if not 1 <= degree <= Geom_BSplineCurve.MaxDegree_s():
        raise ValueError(f"degree {degree} out of range")
    cuts = [0] + [i for i in range(1, n - 1) if knuckles[i]] + [n - 1]
    params = curve_params(points, cuts)
    runs = [
        _run_spline(points[a : b + 1], params[a : b + 1], degree)
        for a, b in zip(cuts[:-1], cuts[1:], strict=True)
    ]
    spline = from_numpy(*_join(runs, degree), degree)
    return CurveSpline(spline=spline, params=params)


def _run_spline(
    points: np.ndarray, params: np.ndarray, degree: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Poles, knots, mults of the interpolant of one knuckle-free run, at ``degree``: the
    shape-preserving cubic (:mod:`hullcad.surface.interp`) for degree 3."""
    if degree == 3 and len(points) > 2:
        flat, poles = interpolate_run(points, params)
        knots, mults = np.unique(flat, return_counts=True)
        return poles, knots, mults
    k = min(degree, len(points) - 1)
    bs = make_interp_spline(params, points, k=k)
    knots, mults = np.unique(bs.t, return_counts=True)
    poles = np.array(bs.c, dtype=float)
    poles[0], poles[-1] = points[0], points[-1]  # exact ends (equal to rounding anyway)
    if k < degree:
        curve = from_numpy(poles, knots, mults, k)
        curve.IncreaseDegree(degree)
        poles, knots, mults, _ = to_numpy(curve)
        poles[0], poles[-1] = points[0], points[-1]
    return poles, knots, mults


def _join(
    runs: list[tuple[np.ndarray, np.ndarray, np.ndarray]], degree: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Concatenate clamped runs sharing end points into one spline with C0 knots between."""
    poles, knots, mults = runs[0]
    for p, k, m in runs[1:]:
        poles = np.concatenate([poles, p[1:]])
        knots = np.concatenate([knots, k[1:]])
        mults = np.concatenate([mults[:-1], [degree], m[1:]])
    return poles, knots, mults


def segment(cs: CurveSpline, first: int, last: int) -> Geom_BSplineCurve:
    """The exact piece between points ``first`` and ``last`` (reversed if ``first > last``)."""
    if first == last:
        raise ValueError("a segment needs two different points")
    lo, hi = sorted((first, last))
    u1, u2 = float(cs.params[lo]), float(cs.params[hi])
    piece = cs.spline.Copy()
    piece.Segment(u1, u2)
    piece.SetPole(1, cs.spline.Value(u1))
    piece.SetPole(piece.NbPoles(), cs.spline.Value(u2))
    if first > last:
        piece.Reverse()
    return piece


class SideCurves:
    """Per-polycurve splines and cached, shared side pieces of a network.

    Two splines per polycurve: the designer's curve (the interpolant through every point,
    :meth:`designed`) and the lean one sides are cut from (:meth:`spline`: approximated
    with fewer knots within ``lean`` model units of the designer's, LEAN_MM by default;
    ``lean=0`` keeps the interpolant). The lean one passes exactly through the points named
    in ``held`` (per polycurve, point indices: the corners of the patches it bounds, so
    that the curves meeting there still meet exactly), through every node of the curve
    when ``held`` is None, and always through its ends and knuckles."""

    def __init__(
        self,
        network: Network,
        degree: int = 3,
        lean: float | None = None,
        held: dict[int, set[int]] | None = None,
    ) -> None:
        self.network = network
        self.degree = degree
        self.lean = network.tolerances.from_mm(LEAN_MM) if lean is None else lean
        self.held = held
        self._designed: dict[int, CurveSpline] = {}
        self._splines: dict[int, CurveSpline] = {}
        self._sides: dict[tuple[int, int, int], Geom_BSplineCurve] = {}
        self._numpy: dict[tuple[int, bool], BSpline] = {}
        self._box: tuple[np.ndarray, np.ndarray] | None = None

    def relaid(self, held: dict[int, set[int]]) -> SideCurves:
        """The same network's side curves held at other points (another layout's corners),
        sharing this one's designer's curves (the interpolants do not depend on them)."""
        out = SideCurves(self.network, self.degree, self.lean, held)
        out._designed = self._designed
        out._numpy = {k: bs for k, bs in self._numpy.items() if k[1]}
        out._box = self._box
        return out

    def designed(self, curve: int) -> CurveSpline:
        """The (cached) interpolant of polycurve ``curve``: the designer's curve."""
        cs = self._designed.get(curve)
        if cs is None:
            pc = self.network.polycurves[curve]
            cs = polycurve_spline(pc.points, pc.knuckles, self.degree)
            self._designed[curve] = cs
        return cs

    def spline(self, curve: int) -> CurveSpline:
        """The (cached) lean spline of polycurve ``curve``, same parameters as designed."""
        cs = self._splines.get(curve)
        if cs is None:
            cs = self.designed(curve)
            if self.lean > 0:
                pc = self.network.polycurves[curve]
                nodes = sorted(
                    {0, len(pc) - 1}
                    | {i for i in range(len(pc)) if pc.knuckles[i]}
                    | (
                        {i for i in range(len(pc)) if pc.crossings[i]}
                        if self.held is None
                        else self.held.get(curve, set())
                    )
                )
                poles, knots, mults, degree = to_numpy(cs.spline)
                flat, lean = lean_curve(
                    np.repeat(knots, mults),
                    poles,
                    cs.params[nodes],
                    pc.points[nodes],
                    self.lean,
                    self.lines_box(),
                )
                distinct, counts = np.unique(flat, return_counts=True)
                cs = CurveSpline(from_numpy(lean, distinct, counts, degree), cs.params)
            self._splines[curve] = cs
        return cs

    def designed_samples(self, between: int = CURVE_SAMPLES) -> np.ndarray:
        """Points (model units) of every designer's spline: its points and ``between`` - 1
        samples between each two."""
        f = np.arange(between) / between
        out = []
        for k, _ in enumerate(self.network.polycurves):
            t = self.designed(k).params
            fine = np.append((t[:-1, None] + f[None, :] * np.diff(t)[:, None]).ravel(), t[-1])
            out.append(self.numpy_spline(k, designed=True)(fine))
        return np.concatenate(out)

    def lines_box(self) -> tuple[np.ndarray, np.ndarray]:
        """Where a lean curve may go (model units, per coordinate low and high): not below
        the lowest designer's curve, beyond the largest half-breadth or (a half hull's)
        across the centre plane by more than half ENVELOPE_MM, so that a lean keel does not
        dip below the base line its designer's curve lies on."""
        if self._box is None:
            p = self.designed_samples()
            slack = 0.5 * self.network.tolerances.from_mm(ENVELOPE_MM)
            half = float(p[:, 1].min()) >= -slack
            low = np.array([-np.inf, -slack if half else -np.inf, p[:, 2].min() - slack])
            high = np.array([np.inf, p[:, 1].max() + slack, np.inf])
            self._box = (low, high)
        return self._box

    def numpy_spline(self, curve: int, designed: bool = False) -> BSpline:
        """The (cached) lean spline of polycurve ``curve`` (or the designer's) for
        vectorised evaluation."""
        bs = self._numpy.get((curve, designed))
        if bs is None:
            cs = self.designed(curve) if designed else self.spline(curve)
            poles, knots, mults, degree = to_numpy(cs.spline)
            bs = BSpline(np.repeat(knots, mults), poles, degree, extrapolate=False)
            self._numpy[(curve, designed)] = bs
        return bs

    def side(self, curve: int, first: int, last: int) -> Geom_BSplineCurve:
        """The (cached) piece of ``curve`` from point ``first`` to ``last``; do not modify it."""
        key = (curve, first, last)
        piece = self._sides.get(key)
        if piece is None:
            if first < last:
                piece = segment(self.spline(curve), first, last)
            else:
                piece = self.side(curve, last, first).Copy()
                piece.Reverse()  # poles exactly the forward poles, in reverse order
            self._sides[key] = piece
        return piece

    def side_points(self, curve: int, first: int, last: int, n: int) -> np.ndarray:
        """``n`` points (n, 3) at even parameter steps along a side, from ``first`` to ``last``."""
        return sample(self.side(curve, first, last), n)


def sample(spline: Geom_BSplineCurve, n: int) -> np.ndarray:
    """``n`` points (n, 3) at even parameter steps over the whole curve."""
    us = np.linspace(spline.FirstParameter(), spline.LastParameter(), n)
    return np.array([_xyz(spline.Value(float(u))) for u in us]).reshape(-1, 3)


def make_compatible(curves: list[Geom_BSplineCurve]) -> list[Geom_BSplineCurve]:
    """Copies on [0, 1] with one degree and one knot vector (so one pole count); same geometry."""
    degree = max(c.Degree() for c in curves)
    out = []
    for c in curves:
        copy = c.Copy()
        knots = np.array(list(copy.Knots()))
        copy.SetKnots(_double_array(_unit_map(knots)))
        copy.IncreaseDegree(degree)
        out.append(copy)
    knots, mults = _knot_union([(np.array(list(c.Knots())), list(c.Multiplicities())) for c in out])
    for c in out:
        c.InsertKnots(_double_array(knots), _int_array(mults), KNOT_MERGE, False)
        if c.NbKnots() != len(knots):
            raise ValueError("curves have knots closer than KNOT_MERGE that cannot be merged")
        c.SetKnots(_double_array(knots))  # snap knots merged within tolerance to one value
    return out


def _unit_map(knots: np.ndarray) -> np.ndarray:
    """Knots mapped linearly onto [0, 1], ends exact."""
    mapped = (knots - knots[0]) / (knots[-1] - knots[0])
    mapped[0], mapped[-1] = 0.0, 1.0
    return mapped


def _knot_union(knot_sets: list[tuple[np.ndarray, list[int]]]) -> tuple[np.ndarray, np.ndarray]:
    """Distinct knots (merged within KNOT_MERGE) and the largest multiplicity of each."""
    pairs = sorted((float(k), int(m)) for ks, ms in knot_sets for k, m in zip(ks, ms, strict=True))
    knots: list[float] = []
    mults: list[int] = []
    for k, m in pairs:
        if knots and k - knots[-1] <= KNOT_MERGE:
            mults[-1] = max(mults[-1], m)
        else:
            knots.append(k)
            mults.append(m)
    knots[0], knots[-1] = 0.0, 1.0
    return np.array(knots), np.array(mults)


def _xyz(p: gp_Pnt) -> tuple[float, float, float]:
    return p.X(), p.Y(), p.Z()


def _pnt_array(points: np.ndarray) -> Array1_gp_Pnt:
    arr = Array1_gp_Pnt(1, len(points))
    for i, (x, y, z) in enumerate(points, start=1):
        arr.SetValue(i, gp_Pnt(float(x), float(y), float(z)))
    return arr


def _double_array(values: np.ndarray | Sequence[float]) -> Array1_double:
    arr = Array1_double(1, len(values))
    for i, v in enumerate(values, start=1):
        arr.SetValue(i, float(v))
    return arr


def _int_array(values: np.ndarray | Sequence[int]) -> Array1_int:
    arr = Array1_int(1, len(values))
    for i, v in enumerate(values, start=1):
        arr.SetValue(i, int(v))
    return arr
