"""The numpy B-spline machinery against OCC: evaluation and derivatives, knot insertion,
projection of points, the banded solver and the thin-plate energy."""

from __future__ import annotations

import numpy as np
import pytest
from OCP.GeomAPI import GeomAPI_ProjectPointOnSurf
from OCP.gp import gp_Pnt, gp_Vec
from scipy.sparse import csr_matrix
from scipy.sparse import random as sparse_random

from hullcad.surface.bspline import SurfaceNet, from_net, greville, to_net
from hullcad.surface.fairness import thin_plate
from hullcad.surface.fit import BandedCholesky
from hullcad.surface.project import project


@pytest.fixture(scope="module", params=["polynomial", "rational"])
def net(request: pytest.FixtureRequest) -> SurfaceNet:
    """A wavy bicubic-by-quadratic surface on uneven knots, one of them double; polynomial,
    or rational with uneven weights (a NURBS surface of another tool)."""
    rng = np.random.default_rng(3)
    uk = np.array([0, 0, 0, 0, 0.15, 0.2, 0.5, 0.5, 0.8, 1, 1, 1, 1.0])
    vk = np.array([0, 0, 0, 0.3, 0.35, 0.7, 1, 1, 1.0])
    nu, nv = len(uk) - 4, len(vk) - 3
    gu, gv = np.meshgrid(np.linspace(0, 10, nu), np.linspace(0, 6, nv), indexing="ij")
    poles = np.stack([gu, gv, np.sin(gu / 3) + 0.2 * rng.normal(size=gu.shape)], axis=-1)
    weights = rng.uniform(0.4, 2.5, gu.shape) if request.param == "rational" else None
    return SurfaceNet(poles, uk, vk, 3, 2, weights)


def test_derivatives_match_occ(net: SurfaceNet) -> None:
    rng = np.random.default_rng(0)
    u, v = rng.uniform(0, 1, 60), rng.uniform(0, 1, 60)
    u[:4], v[:4] = [0, 1, 0.5, 0.2], [0, 1, 1, 0.35]  # ends and knots
    d = net.derivatives(u, v, 2)
    surface = from_net(net)
    for k in range(len(u)):
        p, du, dv, duu, dvv, duv = gp_Pnt(), gp_Vec(), gp_Vec(), gp_Vec(), gp_Vec(), gp_Vec()
        surface.D2(float(u[k]), float(v[k]), p, du, dv, duu, dvv, duv)
        occ = [p.Coord(), du.Coord(), dv.Coord(), duu.Coord(), dvv.Coord(), duv.Coord()]
        mine = [d[0, 0, k], d[1, 0, k], d[0, 1, k], d[2, 0, k], d[0, 2, k], d[1, 1, k]]
        for a, b in zip(occ, mine, strict=True):
            np.testing.assert_allclose(b, a, atol=1e-9)
    back = to_net(surface)
    np.testing.assert_array_equal(back.poles, net.poles)
    assert back.rational == net.rational
    if net.weights is None:
        np.testing.assert_allclose(
            net.basis(u, v, 1, 0) @ net.poles.reshape(-1, 3), d[1, 0], atol=1e-12
        )
    else:
        np.testing.assert_array_equal(back.weights, net.weights)
        with pytest.raises(ValueError, match="rational"):
            net.basis(u, v)


def test_knot_insertion_keeps_the_surface(net: SurfaceNet) -> None:
    finer = net.insert("u", 0.37).insert("v", 0.5).insert("u", 0.5)
    assert finer.poles.shape[:2] == (net.poles.shape[0] + 2, net.poles.shape[1] + 1)
    g = np.linspace(0, 1, 23)
    u, v = (a.ravel() for a in np.meshgrid(g, g))
    np.testing.assert_allclose(finer.evaluate(u, v), net.evaluate(u, v), atol=1e-12)


def test_projection_finds_the_nearest_point(net: SurfaceNet) -> None:
    """Points near the surface, some beyond its sides: the same distance as OCC's global
    projection (or, beyond a side, the distance to that side, which OCC also finds)."""
    rng = np.random.default_rng(1)
    u, v = rng.uniform(-0.05, 1.05, 200), rng.uniform(-0.05, 1.05, 200)
    base = net.evaluate(np.clip(u, 0, 1), np.clip(v, 0, 1))
    points = base + rng.normal(scale=0.05, size=base.shape)
    found = project(net, points)
    np.testing.assert_allclose(
        np.linalg.norm(net.evaluate(found.u, found.v) - points, axis=1), found.distance
    )
    surface = from_net(net)
    for k in range(len(points)):
        occ = GeomAPI_ProjectPointOnSurf(gp_Pnt(*points[k]), surface)
        if occ.NbPoints():  # a foot inside: ours is as near (never farther)
            assert found.distance[k] <= occ.LowerDistance() + 1e-9
        assert found.distance[k] <= np.linalg.norm(points[k] - base[k]) + 1e-9


def test_banded_cholesky_solves() -> None:
    rng = np.random.default_rng(2)
    a = sparse_random(60, 60, density=0.05, random_state=rng)
    k = csr_matrix(a @ a.T + 60 * np.eye(60))  # symmetric positive definite
    rhs = rng.normal(size=(60, 3))
    for grid in ((6, 10), (10, 6)):
        np.testing.assert_allclose(
            BandedCholesky(k, grid).solve(rhs), np.linalg.solve(k.toarray(), rhs)
        )


def test_thin_plate_is_zero_for_a_plane_and_positive_for_a_bump(net: SurfaceNet) -> None:
    """The energy of a flat net with evenly spread poles is zero; bending it costs."""
    nu, nv, _ = net.poles.shape
    flat = np.zeros_like(net.poles)  # poles linear in the Greville abscissae: a plane
    gu, gv = greville(net.uknots, 3), greville(net.vknots, 2)
    flat[..., 0], flat[..., 1] = 10 * gu[:, None], 6 * gv[None, :]
    plane = net.with_poles(flat)
    energy = thin_plate(plane)
    p = flat.reshape(-1, 3)
    assert np.einsum("ia,ij,ja->", p, energy.toarray(), p) == pytest.approx(0.0, abs=1e-9)
    bumped = flat.copy()
    bumped[nu // 2, nv // 2, 2] = 1.0
    q = bumped.reshape(-1, 3)
    assert np.einsum("ia,ij,ja->", q, thin_plate(plane.with_poles(bumped)).toarray(), q) > 1e-3
