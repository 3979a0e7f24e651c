"""Fairness energies of a B-spline surface as quadratic forms in its poles: thin-plate and
third-order (curvature variation), scaled to the patch's side lengths."""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.polynomial.legendre import leggauss
from scipy.sparse import csr_matrix, diags, kron

from hullcad.surface.bspline import SurfaceNet, basis_ders

#: the thin-plate share of the fairness energy (by typical entries), against the bubble
BUBBLE = 1e-3
#: the share a patch is fitted with when that alone makes it meet its points: a trace that
#: keeps the energy definite (the bubble) without bending the surface from its data (the
#: full share holds Wigley's one bicubic span 0.25 mm off its analytic hull, this 0.3 um)
WEAK_BUBBLE = 1e-6


def lengths(net: SurfaceNet) -> tuple[float, float]:
    """Mean length of the patch's u and v iso-curves (model units), from its four sides."""
    s = np.linspace(0.0, 1.0, 33)
    u0, u1, v0, v1 = net.bounds
    us, vs = u0 + s * (u1 - u0), v0 + s * (v1 - v0)

    def length(u: np.ndarray, v: np.ndarray) -> float:
        return float(np.linalg.norm(np.diff(net.evaluate(u, v), axis=0), axis=1).sum())

    lu = 0.5 * (length(us, np.full_like(us, v0)) + length(us, np.full_like(us, v1)))
    lv = 0.5 * (length(np.full_like(vs, u0), vs) + length(np.full_like(vs, u1), vs))
    return max(lu, 1e-12), max(lv, 1e-12)


def gram(knots: np.ndarray, degree: int, d: int) -> csr_matrix:
    """G[i, k] = integral of N_i^(d) N_k^(d) over the domain (exact Gauss quadrature)."""
    x, w = leggauss(degree + 1)
    spans = np.unique(knots)
    a, b = spans[:-1], spans[1:]
    pts = ((a[:, None] + b[:, None]) / 2 + (b - a)[:, None] / 2 * x[None, :]).ravel()
    wts = ((b - a)[:, None] / 2 * w[None, :]).ravel()
    span, ders = basis_ders(knots, degree, pts, d)
    n = len(knots) - degree - 1
    rows = np.repeat(np.arange(len(pts)), degree + 1)
    cols = ((span - degree)[:, None] + np.arange(degree + 1)[None, :]).ravel()
    design = csr_matrix((ders[:, d, :].ravel(), (rows, cols)), shape=(len(pts), n))
    return csr_matrix(design.T @ diags(wts) @ design)


def thin_plate(net: SurfaceNet) -> csr_matrix:
    """K with poles . K poles the thin-plate energy of the surface, its parameters scaled to
    lengths along the sides (so a long, narrow patch bends as easily both ways): Kronecker
    products of the one-dimensional Gram matrices of the basis and its derivatives."""
    lu, lv = lengths(net)
    u0, u1, v0, v1 = net.bounds
    su, sv = lu / (u1 - u0), lv / (v1 - v0)
    gu = [gram(net.uknots, net.udegree, d) for d in range(3)]
    gv = [gram(net.vknots, net.vdegree, d) for d in range(3)]
    return _plate(gu, gv, su, sv)


def curvature_variation(net: SurfaceNet, bubble: float = BUBBLE) -> csr_matrix:
    """K with poles . K poles the integral of the squared third derivatives along the
    parameter lines (S_uuu and S_vvv, parameters scaled to lengths along the sides): zero on
    surfaces quadratic in each parameter, so a bulge that is the same from one section to
    the next costs nothing (the thin-plate energy flattens it between the curves: pillows)
    and Wigley's biquadratic hull is fair as it is. A little thin-plate energy (``bubble``
    of it, BUBBLE by default) is added: alone, the third-order energy does not see the
    bubble u(1-u)v(1-v), which vanishes on the sides, so a patch with nothing inside could
    fold through it. The thin-plate energy bends every curved surface from its data, so a
    patch that meets its points only with less of it takes WEAK_BUBBLE (:mod:`adapt`)."""
    lu, lv = lengths(net)
    u0, u1, v0, v1 = net.bounds
    su, sv = lu / (u1 - u0), lv / (v1 - v0)
    # the energy depends on the knots and the side lengths only, which stay the same over
    # a patch's parameter corrections (its sides never move): made once for them
    return _variation(
        net.uknots.tobytes(), net.vknots.tobytes(), net.udegree, net.vdegree, su, sv, bubble
    )


@lru_cache(maxsize=64)
def _variation(
    uknots: bytes, vknots: bytes, udegree: int, vdegree: int, su: float, sv: float, bubble: float
) -> csr_matrix:
    ku, kv = np.frombuffer(uknots), np.frombuffer(vknots)
    gu = [gram(ku, udegree, d) for d in range(4)]
    gv = [gram(kv, vdegree, d) for d in range(4)]
    energy = csr_matrix((kron(gu[3], gv[0]) / su**6 + kron(gu[0], gv[3]) / sv**6) * (su * sv))
    plate = _plate(gu, gv, su, sv)
    return csr_matrix(energy + bubble * typical(energy) / max(typical(plate), 1e-300) * plate)


def _plate(gu: list[csr_matrix], gv: list[csr_matrix], su: float, sv: float) -> csr_matrix:
    """The thin-plate energy from the Gram matrices of the basis and its derivatives."""
    energy = (
        kron(gu[2], gv[0]) / su**4
        + 2.0 * kron(gu[1], gv[1]) / (su * sv) ** 2
        + kron(gu[0], gv[2]) / sv**4
    )
    return csr_matrix(energy * (su * sv))


def typical(k: csr_matrix) -> float:
    """A matrix's typical diagonal entry (the median of the non-zero ones): the scale that
    balances fairness against the points, which the largest entries (short knot spans, an
    energy of third derivatives grows as span^-5) must not set."""
    d = np.abs(k.diagonal())
    d = d[d > 0]
    return float(np.median(d)) if len(d) else 0.0
