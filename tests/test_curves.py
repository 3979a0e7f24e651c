"""Side curves: interpolating polycurve splines, exact segments, shared sides, compatibility."""

from __future__ import annotations

import numpy as np
import pytest
from OCP.gp import gp_Pnt, gp_Vec

from hullcad.network.model import Network, Polycurve
from hullcad.surface.curves import (
    CurveSpline,
    SideCurves,
    from_numpy,
    make_compatible,
    polycurve_spline,
    sample,
    segment,
    to_numpy,
)

N = 40
KNUCKLE = 20


def helix_points() -> np.ndarray:
    """A helix that climbs to point KNUCKLE and then descends: a sharp corner there."""
    t = np.linspace(0.0, 1.5 * np.pi, N)
    z = 0.3 * np.where(t <= t[KNUCKLE], t, 2 * t[KNUCKLE] - t)
    return np.c_[2.0 * np.cos(t), 2.0 * np.sin(t), z]


def knuckle_flags(n: int, *at: int) -> tuple[bool, ...]:
    return tuple(i in at for i in range(n))


@pytest.fixture(scope="module")
def helix() -> CurveSpline:
    return polycurve_spline(helix_points(), knuckle_flags(N, KNUCKLE))


def xyz(p: gp_Pnt) -> np.ndarray:
    return np.array(p.Coord())


def length(cs: CurveSpline) -> float:
    return float(cs.params[-1])


def derivs(curve, u: float) -> tuple[np.ndarray, np.ndarray]:
    p, d1, d2 = gp_Pnt(), gp_Vec(), gp_Vec()
    curve.D2(u, p, d1, d2)
    return np.array(d1.Coord()), np.array(d2.Coord())


def angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    c = np.dot(a, b) / (np.linalg.norm(a) * np.linalg.norm(b))
    return float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))


def test_interpolates_with_chord_length_params(helix: CurveSpline) -> None:
    pts = helix_points()
    chords = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    np.testing.assert_allclose(helix.params, np.r_[0.0, np.cumsum(chords)], rtol=0, atol=1e-12)
    s = helix.spline
    assert s.Degree() == 3
    assert s.FirstParameter() == 0.0 and s.LastParameter() == helix.params[-1]
    err = max(
        np.linalg.norm(xyz(s.Value(float(u))) - p) for u, p in zip(helix.params, pts, strict=True)
    )
    assert err < 1e-9 * length(helix)
    assert np.array_equal(xyz(s.Value(float(helix.params[KNUCKLE]))), pts[KNUCKLE])


def test_c2_away_from_knuckles(helix: CurveSpline) -> None:
    _, knots, mults, _ = to_numpy(helix.spline)
    h = 1e-6 * length(helix)
    inner = [k for k, m in zip(knots[1:-1], mults[1:-1], strict=True) if m == 1]
    assert len(inner) > 20
    for u in inner:
        d1a, d2a = derivs(helix.spline, u - h)
        d1b, d2b = derivs(helix.spline, u + h)
        assert np.linalg.norm(d1a - d1b) < 1e-4 * np.linalg.norm(d1a)
        assert np.linalg.norm(d2a - d2b) < 1e-3 * max(np.linalg.norm(d2a), 1.0)


def test_tangent_break_at_knuckle(helix: CurveSpline) -> None:
    pts = helix_points()
    _, knots, mults, _ = to_numpy(helix.spline)
    assert mults[list(knots).index(helix.params[KNUCKLE])] == 3
    u, h = float(helix.params[KNUCKLE]), 1e-9 * length(helix)
    left, _ = derivs(helix.spline, u - h)
    right, _ = derivs(helix.spline, u + h)
    corner = angle_deg(pts[KNUCKLE] - pts[KNUCKLE - 1], pts[KNUCKLE + 1] - pts[KNUCKLE])
    assert corner > 10.0
    assert angle_deg(left, right) == pytest.approx(corner, abs=5.0)


def test_straight_and_short_runs() -> None:
    line = polycurve_spline(np.array([[0.0, 0, 0], [3.0, 4.0, 0]]), (False, False))
    poles, _, _, degree = to_numpy(line.spline)
    assert degree == 3 and len(poles) == 4
    assert np.allclose(np.cross(poles - poles[0], [3.0, 4.0, 0.0]), 0.0, atol=1e-14)
    # a graph over y, the axis it spans most: parameter = y
    assert line.params[-1] == 4.0
    assert np.allclose(xyz(line.spline.Value(2.0)), [1.5, 2.0, 0.0], atol=1e-14)
    # runs of 2 and 3 points on either side of a knuckle
    pts = np.array([[0.0, 0, 0], [1.0, 0, 0], [2.0, 1.0, 0], [3.0, 1.5, 0.5]])
    cs = polycurve_spline(pts, knuckle_flags(4, 1))
    err = max(
        np.linalg.norm(xyz(cs.spline.Value(float(u))) - p)
        for u, p in zip(cs.params, pts, strict=True)
    )
    assert err < 1e-12 and cs.spline.Degree() == 3


def test_bad_input() -> None:
    with pytest.raises(ValueError):
        polycurve_spline(np.array([[0.0, 0, 0], [0.0, 0, 0], [1.0, 0, 0]]), (False,) * 3)
    with pytest.raises(ValueError):
        polycurve_spline(np.zeros((1, 3)), (False,))


@pytest.mark.parametrize(("first", "last"), [(0, N - 1), (5, 30), (3, 12), (30, 5), (KNUCKLE, 0)])
def test_segment_is_exact(helix: CurveSpline, first: int, last: int) -> None:
    s = helix.spline
    piece = segment(helix, first, last)
    u1, u2 = float(helix.params[first]), float(helix.params[last])
    assert np.array_equal(xyz(piece.StartPoint()), xyz(s.Value(u1)))
    assert np.array_equal(xyz(piece.EndPoint()), xyz(s.Value(u2)))
    lo, hi = sorted((u1, u2))
    assert (piece.FirstParameter(), piece.LastParameter()) == (lo, hi)
    for u in np.linspace(lo, hi, 57):
        v = u if first < last else lo + hi - u  # a reversed piece runs the other way
        assert np.linalg.norm(xyz(piece.Value(float(v))) - xyz(s.Value(float(u)))) < 1e-12


def network() -> Network:
    pts = helix_points()
    helix = Polycurve("helix", pts, knuckle_flags(N, KNUCKLE), ((),) * N)
    line = Polycurve("line", [[0.0, 0, 0], [0.0, 0, 5.0]], (False, False), ((),) * 2)
    return Network(polycurves=(helix, line))


def test_side_curves_cache_and_reverse() -> None:
    sides = SideCurves(network())
    fwd = sides.side(0, 5, 30)
    assert sides.side(0, 5, 30) is fwd
    rev = sides.side(0, 30, 5)
    assert sides.side(0, 30, 5) is rev and rev is not fwd
    assert np.array_equal(to_numpy(rev)[0], to_numpy(fwd)[0][::-1])
    assert sides.spline(0) is sides.spline(0)
    # reversing first still shares the forward piece's poles
    rev2 = sides.side(1, 1, 0)
    assert np.array_equal(to_numpy(rev2)[0], to_numpy(sides.side(1, 0, 1))[0][::-1])


def test_side_points() -> None:
    sides = SideCurves(network(), lean=0.0)
    pts = sides.side_points(0, 30, 5, 11)
    assert pts.shape == (11, 3)
    assert np.linalg.norm(pts[0] - helix_points()[30]) < 1e-9
    assert np.linalg.norm(pts[-1] - helix_points()[5]) < 1e-9
    line = sides.side_points(1, 0, 1, 5)
    np.testing.assert_allclose(line[:, 2], np.linspace(0.0, 5.0, 5), atol=1e-12)


def test_numpy_round_trip(helix: CurveSpline) -> None:
    poles, knots, mults, degree = to_numpy(helix.spline)
    again = to_numpy(from_numpy(poles, knots, mults, degree))
    assert all(np.array_equal(a, b) for a, b in zip(again[:3], (poles, knots, mults), strict=True))
    assert again[3] == degree


def test_make_compatible(helix: CurveSpline) -> None:
    sides = SideCurves(network())
    polyline = from_numpy(np.array([[0.0, 0, 0], [1, 1, 0], [2, 0, 1]]), [0, 0.3, 1], [2, 1, 2], 1)
    curves = [sides.side(0, 5, 30), sides.side(0, 12, 3), sides.side(1, 0, 1), polyline]
    out = make_compatible(curves)
    ref = to_numpy(out[0])
    for orig, new in zip(curves, out, strict=True):
        _, knots, mults, degree = to_numpy(new)
        assert degree == ref[3] == 3
        assert np.array_equal(knots, ref[1]) and np.array_equal(mults, ref[2])
        assert new.NbPoles() == out[0].NbPoles()
        assert (new.FirstParameter(), new.LastParameter()) == (0.0, 1.0)
        a, b = orig.FirstParameter(), orig.LastParameter()
        us = np.linspace(0.0, 1.0, 200)
        old = np.array([xyz(orig.Value(float(a + u * (b - a)))) for u in us])
        size = np.linalg.norm(np.diff(old, axis=0), axis=1).sum()
        assert np.abs(sample(new, 200) - old).max() < 1e-9 * size
    assert curves[0].Degree() == 3 and polyline.Degree() == 1  # the inputs are untouched
