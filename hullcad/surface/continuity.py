"""Where patches meet along a smooth side, and the one tangent plane both must share there.

Every side of every patch is a piece of a named curve (a polycurve of the network, or a
spoke inside a region that was cut into quads) between two of that curve's parameters. Two
patch sides on the same curve whose intervals overlap form a :class:`Seam`. Along a smooth
seam the normal field is defined once, from the two patches' first fits: their normals'
mean, except near a corner of one of them, where that patch cannot turn its normal (its
corner is fixed by its two sides), so the field turns to that corner's normal. Both patches
are then refitted with the field as hard tangent-plane conditions, which makes them meet
with one tangent plane (G1) up to how closely each follows the field between conditions.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable, Hashable
from dataclasses import dataclass

import numpy as np

from hullcad.network.faces import Faces
from hullcad.surface.bspline import SurfaceNet

#: within this (of a curve's parameter range) two ends are one point
SAME = 1e-9
#: where a patch's parameter lines meet at less than this sine (a degenerate corner),
#: its normal is not defined well enough to count
MIN_SINE = 0.1
#: how strongly a fixed corner pulls the field to its normal, against the other patch's
CORNER_PULL = 1e3


@dataclass(frozen=True)
class SideKey:
    """A patch side: the curve it lies on and that curve's parameter at its two ends."""

    curve: Hashable
    start: float
    end: float


def is_sharp(faces: Faces, edge: int) -> bool:
    """A chine, or a piece of a knuckle line: the curves crossing it break at both its ends."""
    g = faces.graph
    e = g.edges[edge]
    if e.chine:
        return True
    return all(any(c != e.curve for c in g.knuckles[n]) for n in (e.start, e.end))


#: boundary b of a patch on [0, 1]^2: v = 0, u = 1, v = 1, u = 0 (the side curves' order)
ACROSS = ("v", "u", "v", "u")


def boundary_uv(b: int, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Surface parameters of boundary ``b`` at its own parameter ``s`` (u or v along it)."""
    s = np.asarray(s, float)
    fixed = np.full_like(s, 0.0 if b in (0, 3) else 1.0)
    return (s, fixed) if b in (0, 2) else (fixed, s)


def key_range(key: SideKey, b: int) -> tuple[float, float]:
    """The curve parameter at s = 0 and s = 1 of boundary ``b`` holding side ``key``: the
    surface runs sides 2 and 3 backwards (S(u, 1) = c2(1 - u), S(0, v) = c3(1 - v))."""
    return (key.start, key.end) if b in (0, 1) else (key.end, key.start)


@dataclass(frozen=True)
class Seam:
    """Boundaries ``a_side`` of patch ``a`` and ``b_side`` of patch ``b`` along one curve,
    over the curve parameters [lo, hi]; ``sharp(t)`` says where it is a chine or knuckle."""

    curve: Hashable
    a: int
    a_side: int
    b: int
    b_side: int
    lo: float
    hi: float
    sharp: Callable[[np.ndarray], np.ndarray]

    def params(self, patch: int, keys: list[tuple[SideKey, ...]], t: np.ndarray) -> np.ndarray:
        """The boundary parameter s of curve parameters ``t`` on one of the seam's patches."""
        side = self.a_side if patch == self.a else self.b_side
        t0, t1 = key_range(keys[patch][side], side)
        return (np.asarray(t, float) - t0) / (t1 - t0)


def find_seams(
    keys: list[tuple[SideKey, ...]],
    sharp: Callable[[Hashable], Callable[[np.ndarray], np.ndarray]],
) -> list[Seam]:
    """Every pair of patch sides on one curve with overlapping intervals."""
    on_curve: dict[Hashable, list[tuple[int, int, float, float]]] = defaultdict(list)
    for k, sides in enumerate(keys):
        for b, key in enumerate(sides):
            lo, hi = sorted((key.start, key.end))
            on_curve[key.curve].append((k, b, lo, hi))
    seams = []
    for curve, sides in on_curve.items():
        sides.sort(key=lambda s: s[2])
        for i, (k, b, lo, hi) in enumerate(sides):
            for k2, b2, lo2, hi2 in sides[i + 1 :]:
                if lo2 >= hi - SAME * max(abs(hi), 1.0):
                    break
                if k2 == k:
                    continue
                seams.append(Seam(curve, k, b, k2, b2, max(lo, lo2), min(hi, hi2), sharp(curve)))
    return seams


@dataclass(frozen=True)
class Singular:
    """A seam end where both patches have a corner and their normals differ by more than
    G1 allows: the network's curves meeting there span no single tangent plane, so no
    surface through them is G1 at that node. Within ``reach`` (curve parameter) of it the
    seam is not asked to follow the field: the two patches turn to each other there."""

    point: tuple[float, float, float]
    angle: float
    t: float
    reach: float


@dataclass(frozen=True)
class Field:
    """The shared unit normal along a seam, as a function of the curve parameter, and the
    seam's singular ends."""

    seam: Seam
    normal: Callable[[np.ndarray], np.ndarray]
    singular: tuple[Singular, ...] = ()

    def loose(self, t: np.ndarray) -> np.ndarray:
        """Where the seam need not follow the field exactly: near a singular end."""
        t = np.asarray(t, float)
        out = np.zeros(t.shape, dtype=bool)
        for s in self.singular:
            out = out | (np.abs(t - s.t) < s.reach)
        return out


def singular_ends(
    seam: Seam,
    nets: list[SurfaceNet],
    keys: list[tuple[SideKey, ...]],
    limit_deg: float,
    reach: Callable[[float], float],
) -> tuple[Singular, ...]:
    """The seam's ends where both patches have corners whose normals differ by more than
    ``limit_deg``; ``reach(t)`` is how far from end ``t`` the seam is let go."""
    both = set(_corner_ends(seam, seam.a, keys)) & set(_corner_ends(seam, seam.b, keys))
    out = []
    for t in sorted(both):
        normals, point = [], None
        for patch, side in ((seam.a, seam.a_side), (seam.b, seam.b_side)):
            u, v = boundary_uv(side, seam.params(patch, keys, np.array([t])))
            normals.append(nets[patch].normals(u, v)[0])
            point = nets[patch].evaluate(u, v)[0]
        angle = float(np.degrees(np.arccos(np.clip(normals[0] @ normals[1], -1.0, 1.0))))
        if angle > limit_deg and point is not None and not seam.sharp(np.array([t]))[0]:
            out.append(Singular(tuple(map(float, point)), angle, float(t), reach(float(t))))
    return tuple(out)


def _corner_ends(seam: Seam, patch: int, keys: list[tuple[SideKey, ...]]) -> list[float]:
    """The seam's ends that are corners of ``patch`` (ends of its side)."""
    side = seam.a_side if patch == seam.a else seam.b_side
    key = keys[patch][side]
    tol = SAME * max(abs(key.start), abs(key.end), 1.0)
    return [t for t in (seam.lo, seam.hi) if min(abs(t - key.start), abs(t - key.end)) <= tol]


def normal_field(
    seam: Seam,
    nets: list[SurfaceNet],
    keys: list[tuple[SideKey, ...]],
    reach: float,
    singular: tuple[Singular, ...] = (),
) -> Field:
    """The seam's field from the two patches' current surfaces (their outward normals,
    each weighted by the sine between its parameter lines); a patch's corner pulls the
    field to its own normal within ``reach`` of it."""
    ends = {p: _corner_ends(seam, p, keys) for p in (seam.a, seam.b)}

    def weight(patch: int, t: np.ndarray) -> np.ndarray:
        w = np.ones_like(t)
        for e in ends[patch]:
            w += CORNER_PULL * np.clip(1.0 - np.abs(t - e) / reach, 0.0, None) ** 2
        return w

    def normal(t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, float)
        out = np.zeros((len(t), 3))
        tangent = np.zeros((len(t), 3))
        for patch, side in ((seam.a, seam.a_side), (seam.b, seam.b_side)):
            u, v = boundary_uv(side, seam.params(patch, keys, t))
            d = nets[patch].derivatives(u, v, 1)
            n = np.cross(d[1, 0], d[0, 1])
            size = np.linalg.norm(d[1, 0], axis=1) * np.linalg.norm(d[0, 1], axis=1)
            # n / size is the unit normal times the sine between the parameter lines: a
            # patch counts little where its normal is ill defined (a degenerate corner)
            out += (weight(patch, t) / np.maximum(size, 1e-300))[:, None] * n
            if patch == seam.a:
                tangent = d[1, 0] if ACROSS[side] == "v" else d[0, 1]
        tangent /= np.maximum(np.linalg.norm(tangent, axis=1, keepdims=True), 1e-300)
        out -= (out * tangent).sum(1, keepdims=True) * tangent
        return out / np.maximum(np.linalg.norm(out, axis=1, keepdims=True), 1e-300)

    return Field(seam, normal, singular)
