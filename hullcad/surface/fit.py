"""Fit a patch's interior poles to the designer's points, its boundary poles held fixed.

Least squares on the interior poles: the points of the curves a merge removed from the
layout are matched at their parameters, and the surface's thin-plate energy keeps it fair
where there are no points. Tangent-plane
conditions along the sides (``n . dS/dcross = 0`` at given parameters, linear in the poles)
are hard equality constraints, solved with the KKT system: the shared tangent plane along a
smooth side holds up to rounding at every condition, whatever the points want. Boundary poles
never move: the four sides stay exactly the side curves.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.polynomial.legendre import leggauss
from scipy.linalg import cho_factor, cho_solve, cho_solve_banded, cholesky_banded
from scipy.sparse import csr_matrix, diags, kron

from hullcad.surface.bspline import SurfaceNet, basis_ders

#: weight of the fairness energy against matching the points, relative (by trace)
FAIRNESS = 1e-4
#: the KKT system's regularisation of the constraints, relative to the energy's scale
KKT_EPS = 1e-12


@dataclass(frozen=True)
class Planes:
    """Tangent-plane conditions: at (u, v) on a side, the derivative across it ("u" or "v")
    must be normal to ``normals``; ``scale`` is that derivative's typical length."""

    u: np.ndarray
    v: np.ndarray
    across: np.ndarray
    normals: np.ndarray
    scale: np.ndarray

    def __len__(self) -> int:
        return len(self.u)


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
    energy = (
        kron(gu[2], gv[0]) / su**4
        + 2.0 * kron(gu[1], gv[1]) / (su * sv) ** 2
        + kron(gu[0], gv[2]) / sv**4
    )
    return csr_matrix(energy * (su * sv))


def fit_interior(
    net: SurfaceNet,
    points: np.ndarray,
    u: np.ndarray,
    v: np.ndarray,
    planes: Planes | None = None,
    fairness: float = FAIRNESS,
) -> SurfaceNet:
    """Interior poles near ``points`` at (u, v), fair, and meeting ``planes`` exactly."""
    nu, nv, _ = net.poles.shape
    if nu < 3 or nv < 3:
        return net
    inner = np.zeros((nu, nv), dtype=bool)
    inner[1:-1, 1:-1] = True
    inner = inner.ravel()
    flat = net.poles.reshape(-1, 3)
    fixed = flat[~inner]
    energy = thin_plate(net)
    k = csr_matrix(energy[inner][:, inner])
    rhs = -(energy[inner][:, ~inner] @ fixed)
    if len(points):
        b = net.basis(u, v)
        bi, bf = b[:, inner], b[:, ~inner]
        kb = csr_matrix(bi.T @ bi)
        weight = fairness * kb.diagonal().sum() / max(k.diagonal().sum(), 1e-300)
        k = kb + weight * k
        rhs = bi.T @ (points - bf @ fixed) + weight * rhs
    solver = BandedCholesky(csr_matrix(k), (nu - 2, nv - 2))
    if planes is None or not len(planes):
        solved = solver.solve(np.asarray(rhs))
    else:
        solved = _constrained(net, solver, np.asarray(rhs), planes, inner, fixed)
    out = flat.copy()
    out[inner] = solved
    return net.with_poles(out.reshape(nu, nv, 3))


class BandedCholesky:
    """Cholesky factor of a symmetric positive definite matrix on a grid of unknowns, in
    band form, the grid numbered along its shorter side first (the narrowest band): for
    these tensor-product systems far faster than a general sparse LU."""

    def __init__(self, k: csr_matrix, grid: tuple[int, int]) -> None:
        ni, nj = grid
        natural = np.arange(ni * nj)
        transposed = natural.reshape(ni, nj).T.ravel()  # position -> unknown
        order = transposed if ni < nj else natural
        self.order = order
        where = np.empty_like(order)
        where[order] = np.arange(len(order))
        coo = k.tocoo()
        r, c = where[coo.row], where[coo.col]
        upper = r <= c
        band = int((c - r)[upper].max(initial=0))
        ab = np.zeros((band + 1, k.shape[0]))
        np.add.at(ab, (band + r[upper] - c[upper], c[upper]), coo.data[upper])
        self.factor = cholesky_banded(ab)

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        out = np.empty_like(rhs, dtype=float)
        out[self.order] = cho_solve_banded((self.factor, False), rhs[self.order])
        return out


def _constrained(
    net: SurfaceNet,
    solver: BandedCholesky,
    rhs: np.ndarray,
    planes: Planes,
    inner: np.ndarray,
    fixed: np.ndarray,
) -> np.ndarray:
    """The three coordinates' poles with the tangent-plane equalities, by the Schur
    complement of the KKT system: one factorisation of the normal matrix serves all three
    coordinates and every condition (the complement is regularised a little, so that
    redundant conditions at a corner do not make it singular)."""
    cross_u = planes.across == "u"
    du = net.basis(planes.u, planes.v, 1, 0)
    dv = net.basis(planes.u, planes.v, 0, 1)
    d = csr_matrix(diags(cross_u.astype(float)) @ du + diags((~cross_u).astype(float)) @ dv)
    w = 1.0 / np.maximum(planes.scale, 1e-300)
    n = planes.normals * w[:, None]
    di, df = d[:, inner], d[:, ~inner]
    target = -np.einsum("ij,ij->i", df @ fixed, n)
    blocks = [csr_matrix(diags(n[:, a]) @ di) for a in range(3)]  # c x m each
    # only the poles the conditions touch matter for the complement
    touched = np.unique(np.concatenate([b.indices for b in blocks]))
    free = solver.solve(np.asarray(rhs))  # (m, 3): the fit without conditions
    ys = [solver.solve(np.asarray(b.T.toarray())) for b in blocks]  # m x c each
    schur = sum(b[:, touched] @ y[touched] for b, y in zip(blocks, ys, strict=True))
    residual = sum(b @ free[:, a] for a, b in enumerate(blocks)) - target
    schur = 0.5 * (schur + schur.T)
    schur[np.diag_indices_from(schur)] += KKT_EPS * float(np.abs(np.diag(schur)).max(initial=1.0))
    lam = cho_solve(cho_factor(schur), residual)
    return free - np.column_stack([y @ lam for y in ys])
