"""Plane cuts of B-spline surfaces: stations, waterlines and buttocks of a shell, exactly.

A cut x = c (or y, z) of a patch is found as contours of that coordinate on a dense grid of
its parameters (contourpy), then each point is moved onto the exact level set by Newton
steps along the coordinate's gradient in (u, v). Along the cut the surface's derivatives
give the section's signed curvature in the cutting plane (no differences of sampled
points): what a fairing designer reads from a curvature comb.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import contourpy
import numpy as np

from hullcad.surface.bspline import SurfaceNet

#: parameter grid per patch (each way) the contours are traced on, at least
CUT_GRID = 121
#: grid points per knot span, each way
GRID_PER_SPAN = 6
#: Newton steps moving a contour point onto the exact plane
NEWTON = 6
#: the planes' axes: station (x), buttock (y), waterline (z)
AXES = {"station": 0, "buttock": 1, "waterline": 2}
#: the in-plane axes each plane's curvature is signed with (right-handed with the normal)
PLANE_AXES = {0: (1, 2), 1: (2, 0), 2: (0, 1)}

Evaluator = Callable[[np.ndarray, np.ndarray, int], np.ndarray]


@dataclass(frozen=True)
class Cut:
    """One connected piece of a plane cut on one surface: points (n, 3), the signed
    curvature of the section at each (1 / model unit), and the surface it lies on."""

    axis: int
    level: float
    points: np.ndarray
    curvature: np.ndarray
    surface: int


def _grid(knots: np.ndarray, degree: int, lo: float, hi: float) -> np.ndarray:
    spans = len(np.unique(knots)) - 1
    return np.linspace(lo, hi, max(CUT_GRID, spans * GRID_PER_SPAN + 1))


def net_evaluator(net: SurfaceNet) -> Evaluator:
    """Derivatives d[k, l] (m, 3) of a pole net, k + l <= nder."""
    return lambda u, v, nder: net.derivatives(u, v, nder)


def _curvature(d: np.ndarray, axis: int) -> np.ndarray:
    """Signed curvature of the section x_axis = const at each point from the surface's
    derivatives up to second order (the level set's tangent and its second derivative)."""
    a = axis
    su, sv = d[1, 0], d[0, 1]
    suu, suv, svv = d[2, 0], d[1, 1], d[0, 2]
    xu, xv = su[:, a], sv[:, a]
    du, dv = -xv, xu
    c1 = su * du[:, None] + sv * dv[:, None]
    second = suu * (du**2)[:, None] + 2 * suv * (du * dv)[:, None] + svv * (dv**2)[:, None]
    g2 = np.maximum(xu**2 + xv**2, 1e-300)
    lam = second[:, a] / g2
    c2 = second - lam[:, None] * (su * xu[:, None] + sv * xv[:, None])
    i, j = PLANE_AXES[a]
    cross = c1[:, i] * c2[:, j] - c1[:, j] * c2[:, i]
    speed = np.hypot(c1[:, i], c1[:, j])
    return cross / np.maximum(speed**3, 1e-300)


def cut(
    evaluate: Evaluator,
    bounds: tuple[float, float, float, float],
    grids: tuple[np.ndarray, np.ndarray],
    axis: int,
    level: float,
    surface: int = 0,
) -> list[Cut]:
    """The pieces of the plane x_axis = level through one surface."""
    gu, gv = grids
    uu, vv = np.meshgrid(gu, gv, indexing="ij")
    values = evaluate(uu.ravel(), vv.ravel(), 0)[0, 0][:, axis].reshape(uu.shape)
    if not values.min() <= level <= values.max():
        return []
    gen = contourpy.contour_generator(x=vv, y=uu, z=values, line_type="Separate")
    out = []
    u0, u1, v0, v1 = bounds
    for line in gen.lines(level):
        if len(line) < 3:
            continue
        v, u = line[:, 0].copy(), line[:, 1].copy()
        for _ in range(NEWTON):
            d = evaluate(u, v, 1)
            f = d[0, 0][:, axis] - level
            xu, xv = d[1, 0][:, axis], d[0, 1][:, axis]
            g2 = np.maximum(xu**2 + xv**2, 1e-300)
            u = np.clip(u - f * xu / g2, u0, u1)
            v = np.clip(v - f * xv / g2, v0, v1)
        d = evaluate(u, v, 2)
        out.append(Cut(axis, level, d[0, 0], _curvature(d, axis), surface))
    return out


def net_cuts(nets: Sequence[SurfaceNet], axis: int, levels: Sequence[float]) -> list[Cut]:
    """Every piece of every plane x_axis = level through the pole nets."""
    out = []
    for k, net in enumerate(nets):
        u0, u1, v0, v1 = net.bounds
        grids = (_grid(net.uknots, net.udegree, u0, u1), _grid(net.vknots, net.vdegree, v0, v1))
        for level in levels:
            out += cut(net_evaluator(net), net.bounds, grids, axis, float(level), k)
    return out


def sign_changes(curvature: np.ndarray, flat: float) -> int:
    """Sign changes of a curvature along a cut, with hysteresis: from above ``flat`` to
    below ``-flat`` or back (curvature within +-flat is straight, and counts for neither)."""
    state = 0
    changes = 0
    for k in curvature:
        s = 1 if k > flat else (-1 if k < -flat else 0)
        if s and state and s != state:
            changes += 1
        if s:
            state = s
    return changes


def parametric_evaluator(fn: Callable[[np.ndarray, np.ndarray], np.ndarray]) -> Evaluator:
    """Derivatives of a vectorised P(u, s) on the unit square by central differences
    (one-sided at the square's edges), up to second order."""
    h = 1e-4

    def evaluate(u: np.ndarray, v: np.ndarray, nder: int) -> np.ndarray:
        u = np.clip(np.asarray(u, float), 0.0, 1.0)
        v = np.clip(np.asarray(v, float), 0.0, 1.0)
        out = np.zeros((nder + 1, nder + 1, len(u), 3))
        out[0, 0] = fn(u, v)
        if nder == 0:
            return out
        cu = np.clip(u, h, 1 - h)
        cv = np.clip(v, h, 1 - h)

        def p(du: float, dv: float) -> np.ndarray:
            return np.asarray(fn(cu + du, cv + dv))

        mid = p(0, 0)
        out[1, 0] = (p(h, 0) - p(-h, 0)) / (2 * h)
        out[0, 1] = (p(0, h) - p(0, -h)) / (2 * h)
        if nder >= 2:
            out[2, 0] = (p(h, 0) - 2 * mid + p(-h, 0)) / h**2
            out[0, 2] = (p(0, h) - 2 * mid + p(0, -h)) / h**2
            out[1, 1] = (p(h, h) - p(h, -h) - p(-h, h) + p(-h, -h)) / (4 * h * h)
        return out

    return evaluate


def parametric_cuts(
    fn: Callable[[np.ndarray, np.ndarray], np.ndarray],
    axis: int,
    levels: Sequence[float],
    grid: int = 401,
) -> list[Cut]:
    """Every piece of every plane x_axis = level through P(u, s) on the unit square."""
    g = np.linspace(0.0, 1.0, grid)
    out = []
    for level in levels:
        out += cut(parametric_evaluator(fn), (0.0, 1.0, 0.0, 1.0), (g, g), axis, float(level))
    return out
