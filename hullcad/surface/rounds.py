"""Fit rounds: fit the interior, reproject the points, add knots where they are missed.

A patch starts as the Coons patch of its sides with its points projected on it; each round
refits the interior (:func:`hullcad.surface.fit.fit_interior`), reprojects the points from
their last parameters, and splits the knot spans that hold a point farther than the
tolerance or, along a seam, a place where the patch turns away from the field. Knots are
added only while the patch stays within its pole budget (:func:`fit.within_budget`): where
the budget stops them, or a solve fails, the patch says so (``stopped``) instead of growing
or crashing.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from hullcad.surface.bspline import SurfaceNet
from hullcad.surface.conditions import Condition, field_angles, plane_conditions
from hullcad.surface.continuity import ACROSS
from hullcad.surface.coons import coons
from hullcad.surface.fairness import BUBBLE
from hullcad.surface.fit import fit_interior, within_budget
from hullcad.surface.project import project
from hullcad.tolerance import FIELD_DEG

#: knot spans a patch gets at least in each direction
MIN_SPANS = 4
#: fit rounds: refit, reproject, add knots where points (or the field) are missed
ROUNDS = 14
#: knot spans shorter than this (of the domain) are not split again
MIN_SPAN = 1e-4
#: knots stop being added for the field after this many rounds in which the worst angle to
#: it did not fall below IMPROVING of the best so far (a fold, or a place it cannot follow)
STALLED = 4
IMPROVING = 0.98
#: why a fit stopped short: its pole budget reached, or a solve that failed
POLE_BUDGET = "pole budget"
SINGULAR = "singular solve"
#: or its rounds used up with points still missed
OUT_OF_ROUNDS = "rounds"


@dataclass(frozen=True, eq=False)
class Fitted:
    """A patch's surface, the parameters of its interior points and their distances."""

    net: SurfaceNet
    u: np.ndarray
    v: np.ndarray
    distance: np.ndarray
    #: why its fit stopped short of what it still wanted (points or field missed): ""
    #: (it did not), "pole budget", "singular solve" or "rounds" (points still missed)
    stopped: str = ""
    #: the thin-plate share of its fairness energy (:func:`fairness.curvature_variation`)
    bubble: float = BUBBLE

    def deviation_of(self, count: int) -> float:
        """The largest distance of the first ``count`` points (the network's own)."""
        return float(self.distance[:count].max()) if count else 0.0


def _insert(fitted: Fitted, direction: str, values: np.ndarray) -> Fitted:
    """Knots at ``values`` added to the surface (which keeps its shape)."""
    net = fitted.net
    for t in np.unique(values):
        net = net.insert(direction, float(t))
    return replace(fitted, net=net)


def _mid_spans(knots: np.ndarray, params: np.ndarray) -> np.ndarray:
    """The middle of every knot span holding one of ``params``, unless the span is already
    shorter than MIN_SPAN of the domain (refining further would not help)."""
    values = np.unique(knots)
    spans = np.unique(
        np.clip(np.searchsorted(values, params, side="right") - 1, 0, len(values) - 2)
    )
    wide = values[spans + 1] - values[spans] > MIN_SPAN * (values[-1] - values[0])
    spans = spans[wide]
    return 0.5 * (values[spans] + values[spans + 1])


def _at_least(fitted: Fitted, spans: int) -> Fitted:
    """Split the longest knot spans until each direction has ``spans``."""
    for direction in ("u", "v"):
        while True:
            knots = np.unique(fitted.net.uknots if direction == "u" else fitted.net.vknots)
            if len(knots) - 1 >= spans:
                break
            k = int(np.argmax(np.diff(knots)))
            fitted = _insert(fitted, direction, np.array([0.5 * (knots[k] + knots[k + 1])]))
    return fitted


def start_fit(curves: tuple, interior: np.ndarray) -> Fitted:
    """The Coons patch of the four sides, with the interior points projected on it."""
    net = coons(curves)
    fitted = _at_least(Fitted(net, np.zeros(0), np.zeros(0), np.zeros(0)), MIN_SPANS)
    proj = project(fitted.net, interior)
    return replace(fitted, u=proj.u, v=proj.v, distance=proj.distance)


def refit(
    fitted: Fitted,
    points: np.ndarray,
    tolerance: float,
    conditions: list[Condition],
    rounds: int = ROUNDS,
) -> tuple[Fitted, float]:
    """Fit, reproject, and add knots where a point or the field is missed, for ``rounds``
    or until the pole budget is reached; the worst angle to the field at the end."""
    worst = best = np.inf
    stalled = 0
    first = fitted.net
    fitted = replace(fitted, stopped="")
    for round_ in range(rounds):
        if not _fits(fitted.net, 0, 0):  # its sides alone are beyond the budget: not fitted
            fitted = replace(fitted, stopped=POLE_BUDGET)
            break
        planes = plane_conditions(fitted.net, first, conditions) if conditions else None
        try:
            net = fit_interior(fitted.net, points, fitted.u, fitted.v, planes)
        except np.linalg.LinAlgError:
            fitted = replace(fitted, stopped=SINGULAR)  # the last fit stands
            break
        proj = project(net, points, start=(fitted.u, fitted.v)) if len(points) else None
        fitted = replace(fitted, net=net)
        if proj is not None:
            fitted = replace(fitted, u=proj.u, v=proj.v, distance=proj.distance)
        bad = fitted.distance > tolerance
        add_u = [_mid_spans(net.uknots, fitted.u[bad])] if bad.any() else []
        add_v = [_mid_spans(net.vknots, fitted.v[bad])] if bad.any() else []
        worst = max(
            (float(field_angles(net, first, c)[1].max(initial=0.0)) for c in conditions),
            default=0.0,
        )
        stalled = stalled + 1 if worst > IMPROVING * best else 0
        best = min(best, worst)
        for c in conditions if stalled < STALLED else ():
            s, angle = field_angles(net, first, c)
            off = angle > FIELD_DEG
            if off.any():
                along = ACROSS[c.side] == "v"
                (add_u if along else add_v).append(
                    _mid_spans(net.uknots if along else net.vknots, s[off])
                )
        new_u = np.unique(np.concatenate(add_u)) if add_u else np.zeros(0)
        new_v = np.unique(np.concatenate(add_v)) if add_v else np.zeros(0)
        # knots are only worth adding for a fit that follows them
        if round_ == rounds - 1 or not (len(new_u) or len(new_v)):
            break
        if not _fits(fitted.net, len(new_u), len(new_v)):
            fitted = replace(fitted, stopped=POLE_BUDGET)
            break
        fitted = _insert(fitted, "u", new_u)
        fitted = _insert(fitted, "v", new_v)
    if not fitted.stopped and len(fitted.distance) and fitted.distance.max() > tolerance:
        fitted = replace(fitted, stopped=OUT_OF_ROUNDS)
    return fitted, float(worst) if np.isfinite(worst) else 0.0


def _fits(net: SurfaceNet, more_u: int, more_v: int) -> bool:
    """Whether the net with ``more_u`` and ``more_v`` knots added is within the budget."""
    nu, nv, _ = net.poles.shape
    return within_budget((nu + more_u, nv + more_v), (net.udegree, net.vdegree))
