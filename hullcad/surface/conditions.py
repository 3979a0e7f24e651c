"""A seam's shared normal field as conditions on one patch's side, and how well it follows.

Along each side with a seam the derivative across the side is asked to stay near the patch's
first fit's, turned about the side into the field's tangent plane, and to lie exactly in
that plane at the Greville abscissae (:class:`hullcad.surface.fit.Planes`); except where the
seam is sharp, near a node where the network has no tangent plane (followed as nearly as
the patch can), or near a degenerate corner of the patch (where its normal is undefined).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from hullcad.surface.bspline import SurfaceNet, greville
from hullcad.surface.continuity import ACROSS, MIN_SINE, Field, SideKey, boundary_uv, key_range
from hullcad.surface.fit import Planes

#: how far along a side (of its length) a degenerate corner keeps it from following a field
DEGENERATE_ZONE = 0.1
#: samples per knot span measuring how a patch follows a seam's field
FIELD_SAMPLES = 6


@dataclass(frozen=True)
class Condition:
    """Part [lo, hi] of boundary ``side`` of a patch that must follow ``normal(s)``."""

    side: int
    lo: float
    hi: float
    normal: Callable[[np.ndarray], np.ndarray]
    #: where the seam is a chine or knuckle line: no field there
    sharp: Callable[[np.ndarray], np.ndarray]
    #: where it is followed only as nearly as the patch can, not exactly: near a node where
    #: the network has no tangent plane
    loose: Callable[[np.ndarray], np.ndarray]


def as_condition(field: Field, patch: int, side: int, keys: list[tuple[SideKey, ...]]) -> Condition:
    """The field as a condition on one patch's side, in that side's own parameter."""
    seam = field.seam
    t0, t1 = key_range(keys[patch][side], side)
    s_lo, s_hi = sorted(((seam.lo - t0) / (t1 - t0), (seam.hi - t0) / (t1 - t0)))

    def at(s: np.ndarray) -> np.ndarray:
        return t0 + np.asarray(s, float) * (t1 - t0)

    return Condition(
        side,
        s_lo,
        s_hi,
        lambda s: field.normal(at(s)),
        lambda s: seam.sharp(at(s)),
        lambda s: field.loose(at(s)),
    )


def plane_conditions(
    net: SurfaceNet, first: SurfaceNet, conditions: list[Condition]
) -> Planes | None:
    """Conditions along every side that has a seam to follow: at the Greville abscissae
    and halfway between them, the derivative across the side near the first fit's; at the
    Greville abscissae inside a seam (not where it is sharp, near a singular node or where
    the patch's normal is ill defined), that derivative in the field's tangent plane."""
    by_side: dict[int, list[Condition]] = {}
    for c in conditions:
        by_side.setdefault(c.side, []).append(c)
    parts = []
    for side, conds in sorted(by_side.items()):
        along_u = ACROSS[side] == "v"
        knots, degree = (net.uknots, net.udegree) if along_u else (net.vknots, net.vdegree)
        g = greville(knots, degree)[1:-1]
        s = np.concatenate([g, 0.5 * (g[1:] + g[:-1])])
        hard = np.concatenate([np.ones(len(g), dtype=bool), np.zeros(len(g) - 1, dtype=bool)])
        u, v = boundary_uv(side, s)
        d = first.derivatives(u, v, 1)
        target = d[0, 1] if along_u else d[1, 0]
        normals = np.zeros((len(s), 3))
        follow = np.zeros(len(s), dtype=bool)
        exact = np.zeros(len(s), dtype=bool)
        for c in conds:
            on = (s > c.lo + 1e-9) & (s < c.hi - 1e-9)
            on[on] = ~c.sharp(s[on])
            normals[on] = c.normal(s[on])
            follow |= on
            exact[on] |= ~c.loose(s[on])
        hard &= exact & ~ill_defined(first, side, s)
        along = d[1, 0] if along_u else d[0, 1]
        target[follow] = _turned(target[follow], along[follow], normals[follow])
        scale = np.linalg.norm(d[0, 1] if along_u else d[1, 0], axis=1)
        parts.append((np.full(len(s), side), u, v, target, scale, hard, normals))
    if not parts:
        return None
    return Planes(*(np.concatenate(arrays) for arrays in zip(*parts, strict=True)))


def field_angles(net: SurfaceNet, first: SurfaceNet, c: Condition) -> tuple[np.ndarray, np.ndarray]:
    """Boundary parameters along a condition's part and the angle (degrees) between the
    patch's outward normal and the field there (a fold reads as up to 180), where the
    patch's first fit has a well defined normal."""
    knots = net.uknots if ACROSS[c.side] == "v" else net.vknots
    values = np.unique(knots)
    s = np.concatenate(
        [
            np.linspace(a, b, FIELD_SAMPLES, endpoint=False)[1:]
            for a, b in zip(values[:-1], values[1:], strict=True)
        ]
    )
    s = s[(s > c.lo) & (s < c.hi)]
    s = s[~(c.sharp(s) | c.loose(s))]
    if not len(s):
        return s, s
    s = s[~ill_defined(first, c.side, s)]
    u, v = boundary_uv(c.side, s)
    cos = np.einsum("ij,ij->i", net.normals(u, v), c.normal(s))
    return s, np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def _turned(cross: np.ndarray, along: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """Derivatives across a side turned about the side's tangent into the planes normal to
    ``normals``: the same length and the same part along the side, still pointing into
    the patch (a projection could point it out of it, folding the patch)."""
    t = along / np.maximum(np.linalg.norm(along, axis=1, keepdims=True), 1e-300)
    a = np.einsum("ij,ij->i", cross, t)
    perp = cross - a[:, None] * t
    w = np.cross(normals, t)
    w /= np.maximum(np.linalg.norm(w, axis=1, keepdims=True), 1e-300)
    w *= np.where(np.einsum("ij,ij->i", w, perp) < 0, -1.0, 1.0)[:, None]
    return a[:, None] * t + np.linalg.norm(perp, axis=1)[:, None] * w


def ill_defined(net: SurfaceNet, side: int, s: np.ndarray) -> np.ndarray:
    """Where along a side the patch's normal is not defined well enough to be asked to
    follow a field: its parameter lines meet at a sine below MIN_SINE, or it is within
    DEGENERATE_ZONE of a corner whose sides do (a triangle's straight corner, a cusp)."""
    u, v = boundary_uv(side, s)
    out = _sine(net.derivatives(u, v, 1)) < MIN_SINE
    for end in (0.0, 1.0):
        u, v = boundary_uv(side, np.array([end]))
        if _sine(net.derivatives(u, v, 1))[0] < MIN_SINE:
            out |= np.abs(s - end) < DEGENERATE_ZONE
    return out


def _sine(d: np.ndarray) -> np.ndarray:
    """Sine of the angle between the parameter lines, from first derivatives ``d``."""
    size = np.linalg.norm(d[1, 0], axis=1) * np.linalg.norm(d[0, 1], axis=1)
    return np.linalg.norm(np.cross(d[1, 0], d[0, 1]), axis=1) / np.maximum(size, 1e-300)
