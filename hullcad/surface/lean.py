"""Lean side curves: the fewest knots within a tolerance, every node held exactly.

An interpolant has a knot at every point of its polycurve; most are not needed to hold its
shape within a few hundredths of a millimetre, and every knot a side keeps is a row of poles
in both patches it bounds. Each knuckle-free run is approximated anew: least squares to
dense samples of the interpolant with the run's nodes (crossings, ends) as exact
constraints, so curves crossing at a node still meet there exactly; starting from as few
knots as the constraints allow, the spans still farther than the tolerance are split (at
the interpolant's knot nearest their middle) until every span is within it. A run that
needs all its knots keeps the interpolant itself. A lean run also stays inside a box (the
lines' envelope): a span whose samples leave it is split as one beyond the tolerance is.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.interpolate import BSpline
from scipy.sparse import csc_matrix, csr_matrix
from scipy.sparse.linalg import splu, spsolve

#: samples per knot span of the interpolant the approximation is fitted to and checked at
SPAN_SAMPLES = 8
#: refinement rounds at most (each splits every span still off)
ROUNDS = 40
#: weight of the points held against the samples (relative, by trace), before the exact step
HOLD = 1e4
#: a held point counts as held within this share of the run's size (rounding)
EXACT = 1e-12

#: per coordinate, the lowest and highest a lean curve's samples may be
Box = tuple[np.ndarray, np.ndarray]
#: no bounds
OPEN: Box = (np.full(3, -np.inf), np.full(3, np.inf))


def _design(knots: np.ndarray, t: np.ndarray) -> csr_matrix:
    return csr_matrix(BSpline.design_matrix(t, knots, 3, extrapolate=False))


def _clamped(lo: float, hi: float, inner: np.ndarray) -> np.ndarray:
    return np.concatenate([[lo] * 4, np.sort(inner), [hi] * 4])


def _fit(
    knots: np.ndarray, ts: np.ndarray, ps: np.ndarray, tf: np.ndarray, pf: np.ndarray
) -> np.ndarray | None:
    """Poles of the least-squares fit to (ts, ps) through (tf, pf) exactly, or None where
    the knots cannot hold those points: a heavily weighted fit, then the least change of
    poles that makes it exact (or, with more points to hold than poles, a check that the
    fit holds them already)."""
    a, c = _design(knots, ts), _design(knots, tf)
    h_data, h_fixed = csr_matrix(a.T @ a), csr_matrix(c.T @ c)
    w = HOLD * h_data.diagonal().sum() / max(h_fixed.diagonal().sum(), 1e-300)
    poles = spsolve(csc_matrix(h_data + w * h_fixed), a.T @ ps + w * (c.T @ pf))
    poles = np.asarray(poles).reshape(-1, 3)
    size = max(float(np.ptp(ps, axis=0).max()), 1e-300)
    off = c @ poles - pf
    if np.abs(off).max() > EXACT * size and c.shape[0] <= c.shape[1]:
        try:
            step = splu(csc_matrix(c @ c.T)).solve(off)
        except RuntimeError:  # the knots cannot hold these points (Schoenberg-Whitney)
            return None
        poles = poles - c.T @ step
        off = c @ poles - pf
    if not np.all(np.isfinite(poles)) or np.abs(off).max() > EXACT * size:
        return None
    return poles


def lean_run(
    knots: np.ndarray,
    poles: np.ndarray,
    fixed: np.ndarray,
    at: np.ndarray,
    tolerance: float,
    box: Box = OPEN,
) -> tuple[np.ndarray, np.ndarray]:
    """Flat knots and poles of a cubic run within ``tolerance`` of the one given (flat
    knots, poles), through the points ``at`` exactly at the parameters ``fixed`` (its ends
    and nodes: the curve passes through them, to rounding), its samples inside ``box``."""
    original = BSpline(knots, poles, 3)
    distinct = np.unique(knots)
    lo, hi = distinct[0], distinct[-1]
    f = np.arange(SPAN_SAMPLES) / SPAN_SAMPLES
    ts = np.append((distinct[:-1, None] + f[None, :] * np.diff(distinct)[:, None]).ravel(), hi)
    ps = original(ts)
    tf, first = np.unique(np.concatenate([[lo, hi], fixed]), return_index=True)
    pf = np.vstack([original([lo, hi]), at])[first]
    candidates = distinct[1:-1]
    inner = np.zeros(0)  # one span first: an exact cubic needs no more
    for _ in range(ROUNDS):
        trial = _clamped(lo, hi, inner)
        fitted = _fit(trial, ts, ps, tf, pf)
        if fitted is None:
            off_spans = np.arange(len(np.unique(trial)) - 1)
        else:
            at_ts = BSpline(trial, fitted, 3)(ts)
            off = np.linalg.norm(at_ts - ps, axis=1) > tolerance
            off |= ((at_ts < box[0]) | (at_ts > box[1])).any(axis=1)
            if not off.any():
                return trial, fitted
            edges = np.unique(trial)
            span = np.clip(np.searchsorted(edges, ts, side="right") - 1, 0, len(edges) - 2)
            off_spans = np.unique(span[off])
        edges = np.unique(trial)
        added = []
        for s in off_spans:
            a, b = edges[s], edges[s + 1]
            inside = candidates[(candidates > a) & (candidates < b)]
            if len(inside):
                added.append(inside[np.argmin(np.abs(inside - 0.5 * (a + b)))])
        if not added:
            break
        inner = np.union1d(inner, added)
    return knots, poles


def lean_curve(
    knots: np.ndarray,
    poles: np.ndarray,
    fixed: Sequence[float],
    at: np.ndarray,
    tolerance: float,
    box: Box = OPEN,
) -> tuple[np.ndarray, np.ndarray]:
    """Flat knots and poles of a cubic curve (C0 breaks where knots are triple) made lean run
    by run (:func:`lean_run`), through the points ``at`` at the parameters ``fixed``, inside
    ``box``."""
    distinct, mults = np.unique(knots, return_counts=True)
    breaks = [distinct[0], *distinct[1:-1][mults[1:-1] >= 3], distinct[-1]]
    fixed_arr = np.asarray(fixed, float)
    at_arr = np.asarray(at, float).reshape(-1, 3)
    out_knots: list[np.ndarray] = []
    out_poles: list[np.ndarray] = []
    offset = 0
    for a, b in zip(breaks[:-1], breaks[1:], strict=True):
        run_knots = _clamped(a, b, knots[(knots > a) & (knots < b)])
        count = len(run_knots) - 4
        run_poles = poles[offset : offset + count]
        offset += count - 1
        mask = (fixed_arr > a) & (fixed_arr < b)
        k, p = lean_run(run_knots, run_poles, fixed_arr[mask], at_arr[mask], tolerance, box)
        if out_poles:
            out_knots.append(k[4:])
            out_poles.append(p[1:])
        else:
            out_knots.append(k)
            out_poles.append(p)
    flat = np.concatenate(out_knots)
    # joined runs: the shared break keeps multiplicity 3 (C0), as in the interpolant
    return _joined(flat), np.concatenate(out_poles)


def _joined(flat: np.ndarray) -> np.ndarray:
    """Knots of runs laid end to end (each clamped, the break listed 4 + 4 times less one
    pole's worth): every inner break at multiplicity 3."""
    distinct, counts = np.unique(flat, return_counts=True)
    counts[1:-1] = np.minimum(counts[1:-1], 3)
    return np.repeat(distinct, counts)
