"""Fit a patch with the fewest knots: parameters corrected first, knots only where needed.

Each round fits the interior poles to the points at their parameters and moves every point's
parameters to its foot on the new surface (parameter correction), until the fit stops
improving; only then are knots added, in the spans that hold a point still farther than
the tolerance. A surface that can follow the points with the knots it has (Wigley's one
span) is not refined because its first parameters were poor.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from hullcad.surface.bspline import SurfaceNet, span_samples
from hullcad.surface.conditions import Condition, field_angles, plane_conditions
from hullcad.surface.continuity import ACROSS
from hullcad.surface.envelope import FREE, Bounds
from hullcad.surface.fairness import WEAK_BUBBLE
from hullcad.surface.fit import FitBudgetError, fit_interior, solve_mb
from hullcad.surface.project import project
from hullcad.surface.rounds import (
    POLE_BUDGET,
    SINGULAR,
    Fitted,
    _fits,
    _insert,
    _mid_spans,
)
from hullcad.tolerance import FIELD_DEG, PATCH_POLES, REGION_POLES, SOLVE_MB

#: parameter corrections at most per round of knots
CORRECTIONS = 12
#: corrections stop when the RMS distance falls by less than this share
SETTLED = 0.02
#: rounds of knot insertion at most
KNOT_ROUNDS = 12
#: the weight of a curve sample between two network points, against a point's: the points
#: are the designer's, the samples an interpolant's estimate between them
SAMPLE_WEIGHT = 0.1
#: the weight of a point inside a face (its Coons patch's): enough to hold the surface
#: between the curves where nothing else does, little against the curves themselves
FILLER_WEIGHT = 0.02
#: rounds in which knots are added along a seam where the patch turns from its field
FIELD_ROUNDS = 6
#: a parameter line turning more than this (degrees) between neighbouring samples is a fold
FOLD_DEG = 30.0


def corrected(
    fitted: Fitted,
    points: np.ndarray,
    first: Fitted,
    conditions: list[Condition],
    weights: np.ndarray | None = None,
    bounds: Bounds = FREE,
) -> Fitted:
    """Fit and correct parameters until the RMS distance settles: point-distance steps
    (robust from a rough start) until they stop gaining, then tangent-distance steps
    (Gauss-Newton on poles and parameters together: fast near the answer) while they gain."""
    tangent = False
    for _ in range(CORRECTIONS):
        planes = plane_conditions(fitted.net, first.net, conditions) if conditions else None
        normals = fitted.net.normals(fitted.u, fitted.v) if tangent and len(points) else None
        trial = _step(fitted, points, planes, normals, weights, bounds)
        before, now = _rms(fitted), _rms(trial)
        if tangent and now > before:
            return fitted  # the tangent step overshoots: the point-distance fit is settled
        fitted = trial
        if now >= (1.0 - SETTLED) * before:
            if tangent:
                break
            tangent = True  # point-distance steps have settled: finish with tangent steps
    return fitted


def _rms(fitted: Fitted) -> float:
    return float(np.sqrt(np.mean(fitted.distance**2))) if len(fitted.distance) else 0.0


def _step(
    fitted: Fitted,
    points: np.ndarray,
    planes: object,
    normals: np.ndarray | None,
    weights: np.ndarray | None,
    bounds: Bounds = FREE,
) -> Fitted:
    """One fit (tangent distance with ``normals``, else point distance) and the points'
    projections onto it from their last parameters."""
    net = fit_interior(
        fitted.net,
        points,
        fitted.u,
        fitted.v,
        planes,
        normals=normals,
        weights=weights,
        bounds=bounds,
        bubble=fitted.bubble,
    )
    proj = project(net, points, start=(fitted.u, fitted.v))
    return Fitted(net, proj.u, proj.v, proj.distance, bubble=fitted.bubble)


def adapt(
    fitted: Fitted,
    points: np.ndarray,
    tolerance: float,
    conditions: list[Condition] | None = None,
    count: int | None = None,
    budget: int = REGION_POLES,
    checked: int | None = None,
    bounds: Bounds = FREE,
) -> Fitted:
    """Corrected fits, knots added where points are missed, within ``budget`` poles. The first
    ``count`` points are the network's own, weighing 1; up to ``checked`` (all by default)
    samples of its curves between them, SAMPLE_WEIGHT each; the rest (points inside the
    faces, :mod:`hullcad.surface.filler`) FILLER_WEIGHT each, estimates that are fitted but
    not held to the tolerance. Knots go where points are missed, in u, in v or both, which
    ever a trial fit shows gains the most per pole added: a bilge missed everywhere along
    the hull wants knots across it, not along it. Before any knot, a patch that misses
    points is fitted once more with WEAK_BUBBLE of thin-plate energy, and taken so if that
    alone makes it meet them (the full share's bend was what missed: Wigley's one bicubic
    span). Along sides with ``conditions`` (a seam's tangent planes), knots are also added
    where the patch turns away from the field."""
    conditions = conditions or []
    first = fitted
    checked = len(points) if checked is None else checked
    weights = np.full(len(points), FILLER_WEIGHT)
    weights[:checked] = SAMPLE_WEIGHT
    weights[: len(points) if count is None else count] = 1.0
    held = np.arange(len(points)) < checked
    if not _fits(fitted.net, 0, 0):  # its sides alone are beyond the budget: nothing fits
        nu, nv, _ = fitted.net.poles.shape
        need = solve_mb((nu - 2, nv - 2), (fitted.net.udegree, fitted.net.vdegree))
        raise FitBudgetError(
            f"a patch of {nu} x {nv} poles (its solve {need:.0f} MB) is beyond the budget of "
            f"{PATCH_POLES} poles and {SOLVE_MB} MB: its sides alone have that many"
        )
    fitted = replace(fitted, stopped="")
    for round_ in range(KNOT_ROUNDS):
        try:
            fitted = corrected(fitted, points, first, conditions, weights, bounds)
            bad = held & (fitted.distance > tolerance)
            if round_ == 0 and bad.any() and fitted.bubble > WEAK_BUBBLE:
                # less thin-plate energy, where that alone makes the patch meet its points
                weak = replace(fitted, bubble=WEAK_BUBBLE)
                weak = corrected(weak, points, first, conditions, weights, bounds)
                if not (held & (weak.distance > tolerance)).any():
                    fitted, bad = weak, np.zeros_like(bad)
            along = _off_field(fitted.net, first.net, conditions) if round_ < FIELD_ROUNDS else []
            if not bad.any() and not along:
                break
            refined = (
                _refined(fitted, points, bad, tolerance, conditions, first, weights, budget, bounds)
                if bad.any()
                else fitted
            )
        except np.linalg.LinAlgError:
            return replace(fitted, stopped=SINGULAR)  # the last fit stands
        if refined is None:  # no knots fit the budget, and points are still missed
            return replace(fitted, stopped=POLE_BUDGET)
        for direction, values in along:
            nu, nv, _ = refined.net.poles.shape
            present = refined.net.uknots if direction == "u" else refined.net.vknots
            values = values[~np.isin(values, present)]  # split once: no knot made multiple
            grows = len(values) * (nv if direction == "u" else nu)
            if nu * nv + grows <= budget:
                refined = _insert(refined, direction, values)
        if refined is fitted:
            break
        fitted = refined
    return fitted


def _off_field(
    net: SurfaceNet, first: SurfaceNet, conditions: list[Condition]
) -> list[tuple[str, np.ndarray]]:
    """Knots to add along conditioned sides where the patch turns from the field by more
    than FIELD_DEG: (direction, values)."""
    out = []
    for c in conditions:
        s, angle = field_angles(net, first, c)
        off = angle > FIELD_DEG
        if off.any():
            along = ACROSS[c.side] == "v"
            direction = "u" if along else "v"
            values = _mid_spans(net.uknots if along else net.vknots, s[off])
            if len(values):
                out.append((direction, values))
    return out


def _excess(fitted: Fitted, tolerance: float) -> float:
    """How far the points are beyond the tolerance, squared and summed."""
    return float(np.sum(np.maximum(fitted.distance - tolerance, 0.0) ** 2))


def _refined(
    fitted: Fitted,
    points: np.ndarray,
    bad: np.ndarray,
    tolerance: float,
    conditions: list[Condition],
    first: Fitted,
    weights: np.ndarray,
    budget: int,
    bounds: Bounds = FREE,
) -> Fitted | None:
    """The surface with knots added in the spans of the points missed: in u, v or both,
    by the most gain per pole in a trial fit; None when no split fits the pole budget."""
    new_u = _mid_spans(fitted.net.uknots, fitted.u[bad])
    new_v = _mid_spans(fitted.net.vknots, fitted.v[bad])
    nu, nv, _ = fitted.net.poles.shape
    before = _excess(fitted, tolerance)
    best, best_gain = None, -np.inf
    for add_u, add_v in ((new_u, new_v[:0]), (new_u[:0], new_v), (new_u, new_v)):
        added = (nu + len(add_u)) * (nv + len(add_v)) - nu * nv
        if not added or nu * nv + added > budget:
            continue
        trial = _insert(_insert(fitted, "u", add_u), "v", add_v)
        planes = plane_conditions(trial.net, first.net, conditions) if conditions else None
        net = fit_interior(
            trial.net,
            points,
            trial.u,
            trial.v,
            planes,
            weights=weights,
            bounds=bounds,
            bubble=fitted.bubble,
        )
        at = np.linalg.norm(net.evaluate(trial.u, trial.v) - points, axis=1)
        gain = (before - _excess(Fitted(net, trial.u, trial.v, at), tolerance)) / added
        if gain > best_gain:
            best, best_gain = trial, gain
    return best


def fold_deg(net: SurfaceNet, per_span: int = 4) -> float:
    """The largest turn (degrees) of a parameter line's tangent between neighbouring samples
    (``per_span`` per knot span each way): a fold or kink in the patch shows as a turn far
    beyond what its shape needs between samples that close."""
    gu, gv = span_samples(net.uknots, per_span), span_samples(net.vknots, per_span)
    uu, vv = np.meshgrid(gu, gv, indexing="ij")
    d = net.derivatives(uu.ravel(), vv.ravel(), 1)
    worst = 1.0
    for tangent, along in ((d[1, 0], 0), (d[0, 1], 1)):
        t = tangent.reshape(len(gu), len(gv), 3)
        t = t / np.maximum(np.linalg.norm(t, axis=2, keepdims=True), 1e-300)
        a, b = (t[1:], t[:-1]) if along == 0 else (t[:, 1:], t[:, :-1])
        worst = min(worst, float(np.einsum("ijk,ijk->ij", a, b).min(initial=1.0)))
    return float(np.degrees(np.arccos(np.clip(worst, -1.0, 1.0))))
