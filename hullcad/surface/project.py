"""The nearest point of a B-spline surface to many points at once, in numpy.

Each point starts from the nearest of a grid of surface samples (or from parameters the
caller knows, such as those of the last fit) and is refined by Gauss-Newton steps on all
points together, kept inside the parameter domain: a point whose nearest point lies on a side
slides along that side. One OCC projection per point is far slower on surfaces with many
poles.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from hullcad.surface.bspline import SurfaceNet

#: grid samples per knot span (each way) seeding a projection, and the least per direction
SAMPLES_PER_SPAN = 3
MIN_GRID = 24
#: and the most per direction (a side of a dense polycurve has as many spans as points)
MAX_GRID = 4096
#: Gauss-Newton rounds; they stop early once every step is below STEP_STOP of the domain
ROUNDS = 30
STEP_STOP = 1e-10
#: times a step is halved at most when it does not bring the point closer
HALVINGS = 6


@dataclass(frozen=True)
class Projection:
    """Parameters of each point's nearest surface point, and its distance."""

    u: np.ndarray
    v: np.ndarray
    distance: np.ndarray


def grid_params(net: SurfaceNet) -> tuple[np.ndarray, np.ndarray]:
    """Parameters (flattened) of a grid fine enough to seed a projection on ``net``."""
    u0, u1, v0, v1 = net.bounds

    def axis(knots: np.ndarray, a: float, b: float) -> np.ndarray:
        spans = np.unique(knots[(knots >= a) & (knots <= b)])
        fine = np.concatenate(
            [
                np.linspace(s, e, SAMPLES_PER_SPAN, endpoint=False)
                for s, e in zip(spans[:-1], spans[1:], strict=True)
            ]
            + [[b]]
        )
        if len(fine) < MIN_GRID:
            fine = np.unique(np.concatenate([fine, np.linspace(a, b, MIN_GRID)]))
        if len(fine) > MAX_GRID:
            fine = fine[np.linspace(0, len(fine) - 1, MAX_GRID).round().astype(int)]
        return fine

    gu, gv = np.meshgrid(axis(net.uknots, u0, u1), axis(net.vknots, v0, v1), indexing="ij")
    return gu.ravel(), gv.ravel()


def seed(net: SurfaceNet, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For each point, the parameters of the nearest grid sample."""
    gu, gv = grid_params(net)
    _, nearest = cKDTree(net.evaluate(gu, gv)).query(points)
    return gu[nearest], gv[nearest]


def project(
    net: SurfaceNet,
    points: np.ndarray,
    start: tuple[np.ndarray, np.ndarray] | None = None,
) -> Projection:
    """Nearest points of ``net`` to ``points`` (m, 3), from the grid or from ``start``."""
    points = np.asarray(points, float).reshape(-1, 3)
    if not len(points):
        return Projection(np.zeros(0), np.zeros(0), np.zeros(0))
    u, v = (
        seed(net, points)
        if start is None
        else (np.array(start[0], float), np.array(start[1], float))
    )
    u, v = refine(net, points, u, v)
    dist = np.linalg.norm(net.evaluate(u, v) - points, axis=1)
    # a foot on the boundary may be a local minimum there, the nearest point inside: look
    # again from the nearest inner grid sample, and keep the nearer
    u0, u1, v0, v1 = net.bounds
    edge = (np.isin(u, (u0, u1)) | np.isin(v, (v0, v1))) & (dist > 0.0)
    if edge.any():
        gu, gv = grid_params(net)
        inner = ~(np.isin(gu, (u0, u1)) | np.isin(gv, (v0, v1)))
        if inner.any():
            gu, gv = gu[inner], gv[inner]
            _, nearest = cKDTree(net.evaluate(gu, gv)).query(points[edge])
            au, av = refine(net, points[edge], gu[nearest], gv[nearest])
            again = np.linalg.norm(net.evaluate(au, av) - points[edge], axis=1)
            better = again < dist[edge]
            idx = np.flatnonzero(edge)[better]
            u[idx], v[idx], dist[idx] = au[better], av[better], again[better]
    return Projection(u, v, dist)


def refine(
    net: SurfaceNet,
    points: np.ndarray,
    u: np.ndarray,
    v: np.ndarray,
    rounds: int = ROUNDS,
    bounds: tuple[float, float, float, float] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Newton steps towards each point's foot, clamped to the domain (or to a face's
    ``bounds`` within it), halved while they do not bring the point closer; at most
    ``rounds`` of them (a mesher's few, from points already near their feet)."""
    u0, u1, v0, v1 = net.bounds if bounds is None else bounds
    u, v = np.clip(u, u0, u1), np.clip(v, v0, v1)
    span = max(u1 - u0, v1 - v0)
    active = np.ones(len(points), dtype=bool)
    for _ in range(rounds):
        idx = np.flatnonzero(active)
        if not len(idx):
            break
        pts = points[idx]
        d = net.derivatives(u[idx], v[idx], 1)
        r = d[0, 0] - pts
        before = (r * r).sum(1)
        nu, nv = _step(d[1, 0], d[0, 1], r, u[idx], v[idx], (u0, u1, v0, v1))
        du, dv = nu - u[idx], nv - v[idx]
        # halve the steps that do not bring their point closer, re-evaluating only those
        trying = np.arange(len(idx))
        for _ in range(HALVINGS + 1):
            at = (u[idx[trying]] + du[trying], v[idx[trying]] + dv[trying])
            after = ((net.evaluate(*at) - pts[trying]) ** 2).sum(1)
            trying = trying[after > before[trying]]
            if not len(trying):
                break
            du[trying] /= 2
            dv[trying] /= 2
        du[trying], dv[trying] = 0.0, 0.0  # no step found that helps: stay
        u[idx], v[idx] = u[idx] + du, v[idx] + dv
        active[idx] = np.maximum(np.abs(du), np.abs(dv)) > STEP_STOP * span
    return u, v


def _step(
    su: np.ndarray,
    sv: np.ndarray,
    r: np.ndarray,
    u: np.ndarray,
    v: np.ndarray,
    bounds: tuple[float, float, float, float],
) -> tuple[np.ndarray, np.ndarray]:
    """One Gauss-Newton step, clamped; on a side, the step along that side alone."""
    u0, u1, v0, v1 = bounds
    a, b, c = (su * su).sum(1), (su * sv).sum(1), (sv * sv).sum(1)
    gu, gv = (su * r).sum(1), (sv * r).sum(1)
    det = a * c - b * b
    ok = det > 1e-12 * np.maximum(a * c, 1e-300)
    safe = np.where(ok, det, 1.0)
    nu = u + np.where(ok, -(c * gu - b * gv) / safe, -gu / np.maximum(a, 1e-300))
    nv = v + np.where(ok, -(a * gv - b * gu) / safe, -gv / np.maximum(c, 1e-300))
    out_u = (nu < u0) | (nu > u1)
    out_v = (nv < v0) | (nv > v1)
    only_u, only_v = out_u & ~out_v, out_v & ~out_u
    nu, nv = np.clip(nu, u0, u1), np.clip(nv, v0, v1)
    nv = np.where(only_u, np.clip(v - gv / np.maximum(c, 1e-300), v0, v1), nv)
    nu = np.where(only_v, np.clip(u - gu / np.maximum(a, 1e-300), u0, u1), nu)
    return nu, nv
