"""Fit a patch's interior poles to the designer's points, its boundary poles held fixed.

Least squares on the interior poles: the points of the curves a merge removed from the
layout are matched at their parameters, and the surface's thin-plate energy keeps it fair
where there are no points. Along sides that must meet a neighbour's tangent plane, the
first row of interior poles (which alone, with the boundary, makes the derivative across
the side) is solved first: as near as it can be to a target derivative (the patch's own
first fit's), with ``n . dS/dcross = 0`` at given parameters as hard equality constraints
(a small KKT system), so the shared tangent plane holds up to rounding at every condition.
The rest of the interior is then fitted with that row held. Boundary poles never move: the
four sides stay exactly the side curves.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.linalg import LinAlgError
from scipy.linalg import cho_solve_banded, cholesky_banded
from scipy.sparse import block_diag, bmat, csr_matrix, diags, identity
from scipy.sparse.linalg import splu

from hullcad.errors import HullcadError
from hullcad.surface.bspline import SurfaceNet
from hullcad.surface.envelope import FREE, Bounds, Samples, keep_to
from hullcad.surface.fairness import BUBBLE, curvature_variation, typical
from hullcad.tolerance import PATCH_POLES, SOLVE_MB

#: weight of the fairness energy against matching the points, relative (by trace)
FAIRNESS = 0.1
#: rounds of holding poles at their bounds
BOUND_ROUNDS = 8
#: where a fit's matrix is singular, the weight (relative) holding poles where they are
RIDGE = 1e-9
#: in a tangent-distance fit, the weight of the distance along the surface against along
#: its normal (a little, so that the problem stays definite where the points are sparse)
TANGENTIAL = 1e-6
#: how strongly the rows next to conditioned sides stay where they are, against their
#: target derivatives (relative), so that rows no condition reaches stay put
RING_HOLD = 1e-6
#: the KKT system's regularisation of the constraints, relative to the energy's scale
KKT_EPS = 1e-12


class FitBudgetError(HullcadError):
    """A fit asked for more poles or solve memory than a patch's budget allows."""


def solve_mb(grid: tuple[int, int], degrees: tuple[int, int]) -> float:
    """Memory (MB) of the banded factor of a fit whose unknowns form ``grid``, coupled up to
    ``degrees`` apart each way (numbered along the shorter side first, as solved)."""
    (ni, nj), (pi, pj) = grid, degrees
    band = pj * ni + pi if ni < nj else pi * nj + pj
    return (band + 1) * ni * nj * 8 / 2**20


def within_budget(shape: tuple[int, int], degrees: tuple[int, int]) -> bool:
    """Whether a patch of ``shape`` poles may be fitted: at most PATCH_POLES poles, and its
    largest solve (every interior pole) within SOLVE_MB."""
    nu, nv = shape
    inner = (max(nu - 2, 0), max(nv - 2, 0))
    return nu * nv <= PATCH_POLES and solve_mb(inner, degrees) <= SOLVE_MB


@dataclass(frozen=True)
class Planes:
    """Conditions on the derivative across sides at (u, v) on boundary ``side`` (0: v = 0,
    1: u = 1, 2: v = 1, 3: u = 0): near ``target`` (relative to ``scale``, its typical
    length), and, where ``hard``, normal to ``normals``."""

    side: np.ndarray
    u: np.ndarray
    v: np.ndarray
    target: np.ndarray
    scale: np.ndarray
    hard: np.ndarray
    normals: np.ndarray

    def __len__(self) -> int:
        return len(self.u)


def fit_interior(
    net: SurfaceNet,
    points: np.ndarray,
    u: np.ndarray,
    v: np.ndarray,
    planes: Planes | None = None,
    fairness: float = FAIRNESS,
    normals: np.ndarray | None = None,
    weights: np.ndarray | None = None,
    bounds: Bounds = FREE,
    bubble: float = BUBBLE,
) -> SurfaceNet:
    """Interior poles near ``points`` at (u, v), fair (the third-order energy with
    ``bubble`` of thin-plate energy, :func:`fairness.curvature_variation`), and meeting
    ``planes`` exactly. With ``normals`` (the surface's at each point's foot) the distance
    is measured mostly along them (tangent distance: a point may slide along the surface,
    which the next projection will find), so the fit does not hold on to poor parameters.
    The surface
    keeps to ``bounds`` (per coordinate, low and high; None: free): where it would leave
    them, the interior poles of the spans it leaves by that are held inside, so those spans
    are (they lie in their poles' convex hull): a flat of bottom does not ring below the
    base line, a half hull does not cross its centre plane nor bulge beyond its beam. Poles
    beyond a bound where the surface is not (the poles of a curved hull stand off it: a
    section's bulge at the beam has its poles beyond B/2) stay free, so a patch is not
    refined only for its poles to come close to it (:func:`_bounded`)."""
    nu, nv, _ = net.poles.shape
    if nu < 3 or nv < 3:
        return net
    if not within_budget((nu, nv), (net.udegree, net.vdegree)):
        need = solve_mb((nu - 2, nv - 2), (net.udegree, net.vdegree))
        raise FitBudgetError(
            f"a patch of {nu} x {nv} poles (its solve {need:.0f} MB) is beyond the budget of "
            f"{PATCH_POLES} poles and {SOLVE_MB} MB"
        )
    sides = set() if planes is None or not len(planes) else {int(b) for b in planes.side}
    if sides:
        ring = _ring(nu, nv, sides)
        rows = _fit_rows(net, planes, ring)
        # the rows the tangent planes set keep to the bounds too, where the surface (with
        # the rest of the interior as it was) would leave them
        flat_rows = rows.reshape(-1, 3)
        keep_rows = keep_to(net, ring, flat_rows[~ring], bounds)
        index = np.flatnonzero(ring)
        for c, (low, high) in enumerate(bounds):
            values = flat_rows[ring, c]
            out = (low is not None and (values < low).any()) or (
                high is not None and (values > high).any()
            )
            if keep_rows is not None and out:
                near = index[keep_rows.near(flat_rows[ring], c, low, high)]
                flat_rows[near, c] = np.clip(flat_rows[near, c], low, high)
        net = net.with_poles(flat_rows.reshape(nu, nv, 3))
    # the interior poles not held by the rows next to conditioned sides: a rectangle
    i0, i1 = (2 if 3 in sides else 1), (nu - 2 if 1 in sides else nu - 1)
    j0, j1 = (2 if 0 in sides else 1), (nv - 2 if 2 in sides else nv - 1)
    if i1 <= i0 or j1 <= j0:
        return net
    inner = np.zeros((nu, nv), dtype=bool)
    inner[i0:i1, j0:j1] = True
    inner = inner.ravel()
    flat = net.poles.reshape(-1, 3)
    fixed = flat[~inner]
    keep = keep_to(net, inner, fixed, bounds)
    energy = curvature_variation(net, bubble)
    k = csr_matrix(energy[inner][:, inner])
    rhs = -(energy[inner][:, ~inner] @ fixed)
    if len(points):
        b = net.basis(u, v)
        if weights is not None:
            b = csr_matrix(diags(np.sqrt(weights)) @ b)
            points = points * np.sqrt(weights)[:, None]
        bi, bf = b[:, inner], b[:, ~inner]
        kb = csr_matrix(bi.T @ bi)
        weight = fairness * typical(kb) / max(typical(k), 1e-300)
        if normals is not None:
            try:
                solved = _tangent_solve(
                    bi, points - bf @ fixed, normals, weight * k, weight * rhs, (i1 - i0, j1 - j0)
                )
            except LinAlgError:
                solved = None  # too few points to hold the poles along the surface
            if solved is not None:
                k, rhs = kb + weight * k, bi.T @ (points - bf @ fixed) + weight * rhs
                solved = _bounded(solved, k, np.asarray(rhs), (i1 - i0, j1 - j0), bounds, keep)
                out = flat.copy()
                out[inner] = solved
                return net.with_poles(out.reshape(nu, nv, 3))
        k = kb + weight * k
        rhs = bi.T @ (points - bf @ fixed) + weight * rhs
    try:
        solved = BandedCholesky(csr_matrix(k), (i1 - i0, j1 - j0)).solve(np.asarray(rhs))
    except LinAlgError:  # poles nothing holds (no points near, fairness blind to them): stay
        ridge = RIDGE * float(np.abs(k.diagonal()).mean())
        current = flat[inner]
        held = csr_matrix(k + ridge * identity(k.shape[0]))
        solved = BandedCholesky(held, (i1 - i0, j1 - j0)).solve(np.asarray(rhs) + ridge * current)
    solved = _bounded(solved, csr_matrix(k), np.asarray(rhs), (i1 - i0, j1 - j0), bounds, keep)
    out = flat.copy()
    out[inner] = solved
    return net.with_poles(out.reshape(nu, nv, 3))


def _bounded(
    solved: np.ndarray,
    k: csr_matrix,
    rhs: np.ndarray,
    grid: tuple[int, int],
    bounds: Bounds,
    surface: Samples | None = None,
) -> np.ndarray:
    """The poles with the surface kept within its bounds: the poles outside a bound, of the
    spans where the ``surface`` leaves it (all of them without a surface), held at the bound
    they passed and the rest of that coordinate solved again (point distance), until the
    surface keeps to the bound or every pole of the spans that left it does (an active set
    that only grows)."""
    out = solved.copy()
    for c, (low, high) in enumerate(bounds):
        if low is None and high is None:
            continue
        held = np.zeros(len(out), dtype=bool)
        at = np.zeros(len(out))
        for _ in range(BOUND_ROUNDS):
            below = out[:, c] < low if low is not None else np.zeros(len(out), bool)
            above = out[:, c] > high if high is not None else np.zeros(len(out), bool)
            if surface is not None and (below.any() or above.any()):
                near = surface.near(out, c, low, high)
                below, above = below & near, above & near
            if not (below.any() or above.any()):
                break
            at[below], at[above] = low, high
            held |= below | above
            out[held, c] = at[held]
            free = ~held
            if not free.any():
                break
            sub = csr_matrix(k[free][:, free])
            b = rhs[free, c] - k[free][:, held] @ out[held, c]
            try:
                out[free, c] = BandedCholesky(sub, grid, keep=free).solve(b)
            except LinAlgError:
                break
    return out


def _tangent_solve(
    b: csr_matrix,
    target: np.ndarray,
    normals: np.ndarray,
    fair: csr_matrix,
    fair_rhs: np.ndarray,
    grid: tuple[int, int],
) -> np.ndarray:
    """Poles (n, 3) minimising sum |M_k^(1/2) (B_k P - target_k)|^2 + P' fair P - 2 P' fair_rhs
    with M_k = n n' + TANGENTIAL (I - n n'): mostly the distance along each normal. The
    3n unknowns are interleaved (a pole's x, y, z together) so the system keeps the band of
    the grid of poles (banded Cholesky)."""
    n = b.shape[1]
    m = (1.0 - TANGENTIAL) * normals[:, :, None] * normals[:, None, :]
    m += TANGENTIAL * np.eye(3)[None, :, :]
    blocks = [[csr_matrix(b.T @ diags(m[:, a, c]) @ b) for c in range(3)] for a in range(3)]
    for a in range(3):
        blocks[a][a] = blocks[a][a] + fair
    rhs = np.stack(
        [
            b.T @ np.einsum("kc,kc->k", m[:, a, :], target) + np.asarray(fair_rhs)[:, a]
            for a in range(3)
        ],
        axis=1,
    )
    big = bmat(blocks).tocsr()
    # unknown (coordinate a, pole i) sits at 3 * i + a
    perm = np.arange(3 * n).reshape(3, n).T.ravel()
    inter = csr_matrix(big[perm][:, perm])
    ni, nj = grid
    solved = BandedCholesky(inter, (ni, nj), block=3).solve(rhs.ravel())
    return solved.reshape(n, 3)


def _ring(nu: int, nv: int, sides: set[int]) -> np.ndarray:
    """The interior poles next to the given sides (flat mask)."""
    ring = np.zeros((nu, nv), dtype=bool)
    if 0 in sides:
        ring[1:-1, 1] = True
    if 2 in sides:
        ring[1:-1, nv - 2] = True
    if 3 in sides:
        ring[1, 1:-1] = True
    if 1 in sides:
        ring[nu - 2, 1:-1] = True
    return ring.ravel()


def _fit_rows(net: SurfaceNet, planes: Planes, ring: np.ndarray) -> np.ndarray:
    """Poles with the rows next to the conditioned sides solved: least squares towards the
    target derivatives (a little towards their present place, where nothing else holds
    them), the plane conditions exact (KKT, its constraint block regularised a little so
    that redundant conditions at a corner do not make it singular)."""
    nu, nv, _ = net.poles.shape
    flat = net.poles.reshape(-1, 3)
    across_u = (planes.side == 1) | (planes.side == 3)
    du = net.basis(planes.u, planes.v, 1, 0)
    dv = net.basis(planes.u, planes.v, 0, 1)
    d = csr_matrix(diags(across_u.astype(float)) @ du + diags((~across_u).astype(float)) @ dv)
    w = 1.0 / np.maximum(planes.scale, 1e-300)
    a, known = csr_matrix(diags(w) @ d[:, ring]), d[:, ~ring] @ flat[~ring]
    h = csr_matrix(a.T @ a)
    hold = RING_HOLD * float(h.diagonal().mean())
    h = h + hold * identity(h.shape[0])
    start = flat[ring]
    rhs = a.T @ (w[:, None] * (planes.target - known)) + hold * start
    hard = np.flatnonzero(planes.hard)
    n = planes.normals[hard] * w[hard, None]
    rows = d[hard][:, ring]
    c = csr_matrix(bmat([[diags(n[:, k]) @ rows for k in range(3)]]))
    goal = -np.einsum("ij,ij->i", known[hard], n)
    m = h.shape[0]
    eps = KKT_EPS * float(h.diagonal().mean())
    kkt = bmat(
        [
            [block_diag([h, h, h]), c.T],
            [c, -eps * identity(len(hard))],
        ]
    ).tocsc()
    try:
        lu = splu(kkt)
    except RuntimeError as exc:  # "Factor is exactly singular"
        raise np.linalg.LinAlgError(str(exc)) from None
    solved = lu.solve(np.concatenate([np.asarray(rhs).T.ravel(), goal]))
    out = flat.copy()
    out[ring] = solved[: 3 * m].reshape(3, m).T
    return out.reshape(nu, nv, 3)


class BandedCholesky:
    """Cholesky factor of a symmetric positive definite matrix on a grid of unknowns (``block``
    of them per grid point, together), in band form, the grid numbered along its shorter
    side first (the narrowest band): for these tensor-product systems far faster than a
    general sparse LU."""

    def __init__(
        self,
        k: csr_matrix,
        grid: tuple[int, int],
        block: int = 1,
        keep: np.ndarray | None = None,
    ) -> None:
        ni, nj = grid
        natural = np.arange(ni * nj)
        transposed = natural.reshape(ni, nj).T.ravel()  # position -> grid point
        points = transposed if ni < nj else natural
        order = (points[:, None] * block + np.arange(block)[None, :]).ravel()
        if keep is not None:  # ``k`` is the submatrix of the unknowns kept, in their order
            index = np.cumsum(keep) - 1
            order = index[order[keep[order]]]
        self.order = order
        where = np.empty_like(order)
        where[order] = np.arange(len(order))
        coo = k.tocoo()
        r, c = where[coo.row], where[coo.col]
        upper = r <= c
        band = int((c - r)[upper].max(initial=0))
        need = (band + 1) * k.shape[0] * 8 / 2**20
        if need > SOLVE_MB:
            raise FitBudgetError(
                f"a fit's banded solve needs {need:.0f} MB, more than the {SOLVE_MB} MB allowed"
            )
        ab = np.zeros((band + 1, k.shape[0]))
        np.add.at(ab, (band + r[upper] - c[upper], c[upper]), coo.data[upper])
        self.factor = cholesky_banded(ab, overwrite_ab=True)

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        out = np.empty_like(rhs, dtype=float)
        out[self.order] = cho_solve_banded((self.factor, False), rhs[self.order])
        return out
