"""Shape-preserving C2 cubic interpolation of one knuckle-free run of a polycurve's points.

The first choice is the chord-length cubic interpolant with not-a-knot ends: fourth-order
accurate on smooth data (Floater 2006; centripetal and uniform parameters are only
second-order accurate on uneven spacing), so it is kept wherever it keeps the data's shape.
Where it does not (a flat of bottom given by two offsets at z = 0 followed by a tight bilge
makes it bulge 0.64 m out of the flat), the curve is refined (a knot midway between each two
points) and solved as a convex QP per coordinate: as near as possible to that interpolant
(the energy of the difference's second derivative) while interpolating every point,
constant on a coordinate's flats (two consecutive points with equal values, a plateau or a
maximum given twice: all its poles there equal) and monotone where the data is monotone on
the interval and both its neighbours (its poles there monotone, which makes the curve so).
Intervals next to an extremum of the data between two points are free, so a smooth maximum
there is not cut off. HiGHS solves the QP and finds which constraints bind; the
equality-constrained problem on those is then solved exactly, so points and flats hold to
rounding.
"""

from __future__ import annotations

import highspy
import numpy as np
from scipy.interpolate import make_interp_spline
from scipy.sparse import bmat, csc_matrix, csr_matrix, diags, tril
from scipy.sparse.linalg import splu

from hullcad.highs import quiet_highs
from hullcad.surface.bspline import basis_ders, insert_knot
from hullcad.surface.fairness import gram

#: samples per interval checking whether the first interpolant keeps the data's shape
CHECK_SAMPLES = 16
#: a coordinate's monotonicity or flatness counts as broken beyond this share of the run's
#: size (rounding is not a shape change)
SHAPE_SLACK = 1e-9
#: regularisation of the exact step's constraint block, relative to the energy's diagonal
KKT_EPS = 1e-13
#: steps of iterative refinement of the exact step on the unregularised system
REFINE = 2
#: a constraint counts as binding in HiGHS's solution when this close (of the run's size:
#: the QP is solved in those units, so that HiGHS's absolute tolerances, 1e-7, are the same
#: whatever the model's units; a row that close to binding is held exactly)
ACTIVE = 1e-6


def interval_signs(values: np.ndarray) -> np.ndarray:
    """Per interval between consecutive points: +1 or -1 where the coordinate is monotone
    there and on its neighbours (no strict sign change among the three), 0 on a flat (two
    equal values: a plateau, or a maximum the designer gave twice, as a waterline's B/2 at
    two stations; the curve goes no further than the data there), and 2 where the interval
    is left free (next to an extremum of the data between two points)."""
    delta = np.sign(np.diff(values))
    n = len(delta)
    out = np.full(n, 2)
    for i in range(n):
        left = delta[i - 1] if i > 0 else 0.0
        right = delta[i + 1] if i < n - 1 else 0.0
        if delta[i] == 0:
            out[i] = 0
        elif left * delta[i] >= 0 and right * delta[i] >= 0:
            out[i] = int(delta[i])
    return out


def _refined(params: np.ndarray) -> np.ndarray:
    """Clamped cubic knots: every parameter and the midpoint of every interval."""
    mids = 0.5 * (params[:-1] + params[1:])
    inner = np.sort(np.concatenate([params[1:-1], mids]))
    return np.concatenate([[params[0]] * 4, inner, [params[-1]] * 4])


def _first(points: np.ndarray, params: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The not-a-knot (or lower degree, raised to cubic) interpolant's flat knots and poles."""
    k = min(3, len(points) - 1)
    bs = make_interp_spline(params, points, k=k)
    knots, poles = np.asarray(bs.t, float), np.asarray(bs.c, float)
    while k < 3:
        knots, poles = _raise(knots, poles, k)
        k += 1
    return knots, poles


def _raise(knots: np.ndarray, poles: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """A single-span Bezier of degree k (k < 3, no inner knots) raised by one degree."""
    n = len(poles)
    out = np.empty((n + 1, poles.shape[1]))
    out[0], out[-1] = poles[0], poles[-1]
    for i in range(1, n):
        a = i / (k + 1)
        out[i] = a * poles[i - 1] + (1 - a) * poles[i]
    return np.concatenate([[knots[0]] * (k + 2), [knots[-1]] * (k + 2)]), out


def _kept(
    knots: np.ndarray, poles: np.ndarray, params: np.ndarray, signs: np.ndarray, size: float
) -> bool:
    """Whether the spline keeps every constrained interval's sign (sampled), within
    SHAPE_SLACK of the run's ``size``."""
    f = (np.arange(CHECK_SAMPLES + 1) / CHECK_SAMPLES)[None, :]
    t = params[:-1, None] + f * np.diff(params)[:, None]
    span, ders = basis_ders(knots, 3, t.ravel(), 0)
    idx = (span - 3)[:, None] + np.arange(4)[None, :]
    values = np.einsum("mk,mk->m", ders[:, 0, :], poles[idx]).reshape(t.shape)
    steps = np.diff(values, axis=1)
    slack = SHAPE_SLACK * size
    for i, s in enumerate(signs):
        if s == 2:
            continue
        if s == 0 and np.abs(values[i] - values[i, 0]).max() > slack:
            return False
        if s != 0 and (s * steps[i]).min() < -slack:
            return False
    return True


def interpolate_run(points: np.ndarray, params: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Flat knots and poles (m, 3) of the cubic through ``points`` at ``params``, C2,
    keeping each coordinate's flats and monotone stretches (see the module's docstring)."""
    points = np.asarray(points, float).reshape(-1, 3)
    knots, poles = _first(points, params)
    signs = [interval_signs(points[:, c]) for c in range(3)]
    size = max(float(np.ptp(points, axis=0).max()), 1e-300)
    if len(points) < 3 or all(
        _kept(knots, poles[:, c], params, signs[c], size) for c in range(3) if (signs[c] != 2).any()
    ):
        poles = poles.copy()
        poles[0], poles[-1] = points[0], points[-1]  # exact ends (equal to rounding anyway)
        return knots, poles
    fine = _refined(params)
    start = poles
    for t in fine[4:-4]:
        if not np.any(knots == t):
            knots, start = insert_knot(knots, 3, start, float(t))
    if len(knots) != len(fine):
        # a knot of the first interpolant that the refined vector lacks cannot happen: the
        # refined vector holds every parameter, and the first one's knots are parameters
        raise ValueError("refined knots do not contain the interpolant's")
    span, ders = basis_ders(fine, 3, params, 0)
    m = len(start)
    a = np.zeros((len(params), m))
    for r in range(4):
        a[np.arange(len(params)), span - 3 + r] = ders[:, 0, r]
    energy = gram(fine, 3, 2).toarray()
    out = start.copy()
    for c in range(3):
        if (signs[c] == 2).all() or _kept(fine, start[:, c], params, signs[c], size):
            continue
        out[:, c] = _solve(energy, a, start[:, c], signs[c], points[:, c], size)
    out[0], out[-1] = points[0], points[-1]
    return fine, out


def _rows(signs: np.ndarray, m: int) -> tuple[np.ndarray, np.ndarray]:
    """Difference rows D (P_{j+1} - P_j) over each constrained interval's poles and their
    signs (0: equal, +-1: that way)."""
    rows: dict[int, int] = {}
    for i, s in enumerate(signs):
        if s == 2:
            continue
        for j in range(2 * i, min(2 * i + 4, m - 1)):
            rows[j] = 0 if (s == 0 or rows.get(j) == 0) else int(s)
    idx = np.array(sorted(rows), dtype=int)
    d = np.zeros((len(idx), m))
    d[np.arange(len(idx)), idx] = -1.0
    d[np.arange(len(idx)), idx + 1] = 1.0
    return d, np.array([rows[j] for j in idx], dtype=int)


def _solve(
    energy: np.ndarray,
    a: np.ndarray,
    start: np.ndarray,
    signs: np.ndarray,
    values: np.ndarray,
    scale: float,
) -> np.ndarray:
    """One coordinate's poles: nearest ``start`` in ``energy`` through ``values`` (rows
    ``a``), keeping the sign of each constrained interval; fewer constraints if infeasible."""
    m = len(start)
    d, sign = _rows(signs, m)
    for keep in (np.ones(len(sign), bool), sign == 0):
        solved = _qp(energy, a, values, d[keep], sign[keep], start, scale)
        if solved is not None:
            return solved
    return start


def _qp(
    energy: np.ndarray,
    a: np.ndarray,
    values: np.ndarray,
    d: np.ndarray,
    sign: np.ndarray,
    start: np.ndarray,
    scale: float,
) -> np.ndarray | None:
    """Minimise (x - start)' E (x - start) subject to a x = values and sign * d x >= 0 (= 0
    where sign is 0); HiGHS finds the binding rows (on the problem in units of ``scale``),
    numpy solves on them exactly."""
    m = len(start)
    h = quiet_highs()
    inf = highspy.kHighsInf
    h.addVars(m, np.full(m, -inf), np.full(m, inf))
    given, start, values = values, start / scale, values / scale
    # the energy of second derivatives in a parameter that runs over the run's size: the
    # same numbers in any units (the parameter is chord length, in model units)
    unit = scale**3
    hess = csc_matrix(tril(csc_matrix(energy * unit)))
    h.passHessian(
        m,
        hess.nnz,
        highspy.HessianFormat.kTriangular,
        hess.indptr.astype(np.int32),
        hess.indices.astype(np.int32),
        hess.data,
    )
    h.changeColsCost(m, np.arange(m, dtype=np.int32), -(energy @ start) * unit)
    rows = np.vstack([a, d]) if len(d) else a
    lower = np.concatenate([values, np.where(sign >= 0, 0.0, -inf)])
    upper = np.concatenate([values, np.where(sign <= 0, 0.0, inf)])
    sparse = csc_matrix(rows).tocsr()
    h.addRows(
        len(lower),
        lower,
        upper,
        sparse.nnz,
        sparse.indptr[:-1].astype(np.int32),
        sparse.indices.astype(np.int32),
        sparse.data,
    )
    h.run()
    if h.getModelStatus() != highspy.HighsModelStatus.kOptimal:
        return None
    x = np.asarray(h.getSolution().col_value, float)
    bind = np.abs(d @ x) <= ACTIVE if len(d) else np.zeros(0, bool)
    bind |= sign == 0
    equal = [tuple(np.flatnonzero(row)) for row in d[bind]]
    return _exact(energy, a, given, start * scale, equal)


def _exact(
    energy: np.ndarray,
    a: np.ndarray,
    values: np.ndarray,
    start: np.ndarray,
    equal: list[tuple[int, ...]],
) -> np.ndarray:
    """Nearest ``start`` in ``energy`` through ``a x = values``, the pole pairs in ``equal``
    (the binding constraints: flats, monotone limits) equal exactly: equal poles merged
    into one unknown, repeated point rows dropped, then the KKT system solved sparse."""
    m = len(start)
    group = np.arange(m)

    def root(j: int) -> int:
        while group[j] != j:
            group[j] = group[group[j]]
            j = int(group[j])
        return j

    for i, j in equal:
        group[root(i)] = root(j)
    roots = np.array([root(j) for j in range(m)])
    _, column = np.unique(roots, return_inverse=True)
    merge = csr_matrix((np.ones(m), (np.arange(m), column)), shape=(m, column.max() + 1))
    rows = np.asarray(csr_matrix(a) @ merge.toarray())
    key = np.round(np.column_stack([rows, values]) / max(float(np.abs(values).max()), 1e-300), 12)
    _, keep = np.unique(key, axis=0, return_index=True)
    c, goal = rows[np.sort(keep)], values[np.sort(keep)]
    reduced = merge.T @ csr_matrix(energy) @ merge
    eps = KKT_EPS * float(np.abs(reduced.diagonal()).mean())
    exact = bmat([[reduced, csr_matrix(c).T], [csr_matrix(c), None]]).tocsc()
    n = merge.shape[1]
    shift = diags(np.concatenate([np.zeros(n), np.full(len(c), eps)]))
    lu = splu((exact - shift).tocsc())
    rhs = np.concatenate([merge.T @ (energy @ start), goal])
    solved = lu.solve(rhs)
    for _ in range(REFINE):  # the regularisation's error, refined away on the exact system
        solved = solved + lu.solve(rhs - exact @ solved)
    return merge @ solved[:n]
