"""The lines' envelope: the box their curves span, which a hull's patches keep to.

Below the lowest curve, beyond the largest half-breadth, across the centre plane of a half
hull, above the highest curve, aft or forward of the curves' ends: a patch that goes there
is not the designer's hull. The fit keeps the patch at or above the lowest curve, within
the largest half-breadth and, for a half hull, off the far side of the centre plane; and
below the highest curve and within the curves' ends, each but for a margin
(ENVELOPE_ENDS_SHARE of the box: a patch may round a stem a little). It checks the patch at
BOUND_SAMPLES a knot span (:func:`keep_to`) and, in the spans that leave the box, holds the
interior poles beyond it at its bounds, so those spans keep inside (their poles' convex
hull); elsewhere the poles may stand off the surface, beyond the box, as a curved hull's
do. A patch past the margin is not one region's patch (:mod:`feasible`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np
from scipy.sparse import csc_matrix

from hullcad.surface.bspline import SurfaceNet, span_samples
from hullcad.surface.curves import SideCurves
from hullcad.tolerance import ENVELOPE_ENDS_SHARE

#: per coordinate (x, y, z), the lowest and the highest a pole may be (None: free)
Bounds = tuple[tuple[float | None, float | None], ...]
#: no bounds on any coordinate
FREE: Bounds = ((None, None), (None, None), (None, None))

#: surface samples per knot span (each way) at which a fit checks that the patch keeps to
#: its bounds: a multiple of the shape check's (``check.shape.ENVELOPE_SAMPLES``, 6), so
#: it sees every sample the check sweeps
BOUND_SAMPLES = 12
#: a sample counts as beyond a bound past this share of the patch's size (rounding)
BOUND_EPS = 1e-9


@dataclass(frozen=True)
class Envelope:
    """The lines' box (model units): their lowest point, largest half-breadth, and whether
    they are a half hull (none across the centre plane), and how far a patch may leave it;
    their highest point and their extent along the hull."""

    lowest: float
    widest: float
    half: bool
    slack: float
    highest: float = float("inf")
    aft: float = -float("inf")
    fore: float = float("inf")
    #: how far beyond the top and the ends a patch may go (ENVELOPE_ENDS_SHARE of the box)
    ends_margin: float = 0.0

    @property
    def bounds(self) -> Bounds:
        """Where a pole may be: x within the curves' ends and z at most the highest curve,
        each with the ends' margin; y within the largest half-breadth (and at or above 0
        for a half hull); z at or above the lowest curve."""
        m = self.ends_margin
        return (
            (self.aft - m, self.fore + m),
            (0.0 if self.half else None, self.widest),
            (self.lowest, self.highest + m),
        )

    def left_by(self, net: SurfaceNet) -> float:
        """How far a patch leaves the box (0 inside; beyond the top and the ends, past their
        margin)."""
        p = net.sweep()
        out = max(
            self.lowest - float(p[:, 2].min()),
            float(p[:, 1].max()) - self.widest,
            self._past_ends(p),
            0.0,
        )
        if self.half:
            out = max(out, -float(p[:, 1].min()))
        return out

    def _past_ends(self, p: np.ndarray) -> float:
        """How far points go above the highest curve or beyond the curves' ends, past the
        margin (may be negative)."""
        ends = max(
            float(p[:, 2].max()) - self.highest,
            self.aft - float(p[:, 0].min()),
            float(p[:, 0].max()) - self.fore,
        )
        return ends - self.ends_margin


def far_out(box: Envelope, net: SurfaceNet) -> bool:
    """Whether a patch goes above the highest curve or beyond the curves' ends by more than
    the margin (and the slack): not a patch of the hull (a folded fit metres out, a bulge
    over the deck), whatever its distances to the curves. (Below, beyond and across, the
    fit's pole bounds keep it in.)"""
    return box._past_ends(net.sweep()) > box.slack


def envelope(sides: SideCurves, slack: float) -> Envelope:
    """The box of the network's curves (their designer's splines, sampled densely)."""
    p = sides.designed_samples()
    half = bool(p[:, 1].min() >= -slack)
    return Envelope(
        float(p[:, 2].min()),
        float(p[:, 1].max()),
        half,
        slack,
        float(p[:, 2].max()),
        float(p[:, 0].min()),
        float(p[:, 0].max()),
        ends_margin(p),
    )


def ends_margin(points: np.ndarray) -> float:
    """How far beyond the top and the ends of the curves' ``points`` a shell may go."""
    return ENVELOPE_ENDS_SHARE * float(np.linalg.norm(np.ptp(points, axis=0)))


@dataclass(frozen=True, eq=False)
class Samples:
    """A patch's surface at its bound samples as a function of its interior poles: the
    samples are ``at @ interior + base``; a sample beyond a bound by more than ``eps``
    leaves it. Made when first asked (most fits keep to their bounds without it)."""

    key: tuple[bytes, bytes, int, int, int, int]
    inner: np.ndarray
    fixed: np.ndarray
    eps: float

    @cached_property
    def _parts(self) -> tuple[csc_matrix, np.ndarray]:
        b = _bound_basis(*self.key)
        return b[:, self.inner], b[:, ~self.inner] @ self.fixed

    def near(
        self, interior: np.ndarray, c: int, low: float | None, high: float | None
    ) -> np.ndarray:
        """The interior poles (mask) of the spans whose samples leave the bounds in
        coordinate ``c``: the poles those samples depend on."""
        at, base = self._parts
        values = at @ interior[:, c] + base[:, c]
        leave = np.zeros(len(values), dtype=bool)
        if low is not None:
            leave |= values < low - self.eps
        if high is not None:
            leave |= values > high + self.eps
        if not leave.any():
            return np.zeros(at.shape[1], dtype=bool)
        return np.asarray(abs(at).T @ leave.astype(float)).ravel() > 0


@lru_cache(maxsize=2)
def _bound_basis(
    uknots: bytes, vknots: bytes, udegree: int, vdegree: int, nu: int, nv: int
) -> csc_matrix:
    """The basis at BOUND_SAMPLES per knot span each way (the same for every fit of a
    patch's knots, so made once for them; by columns, which the interior poles pick)."""
    ku, kv = np.frombuffer(uknots), np.frombuffer(vknots)
    gu = span_samples(ku, BOUND_SAMPLES)
    gv = span_samples(kv, BOUND_SAMPLES)
    uu, vv = np.meshgrid(gu, gv, indexing="ij")
    net = SurfaceNet(np.zeros((nu, nv, 3)), ku, kv, udegree, vdegree)
    return net.basis(uu.ravel(), vv.ravel()).tocsc()


def keep_to(
    net: SurfaceNet, inner: np.ndarray, fixed: np.ndarray, bounds: Bounds
) -> Samples | None:
    """The patch's samples as a function of its interior poles (``inner``, the rest
    ``fixed``), or None without bounds."""
    if all(low is None and high is None for low, high in bounds):
        return None
    nu, nv, _ = net.poles.shape
    key = (net.uknots.tobytes(), net.vknots.tobytes(), net.udegree, net.vdegree, nu, nv)
    size = float(np.ptp(net.poles.reshape(-1, 3), axis=0).max())
    return Samples(key, inner, fixed, BOUND_EPS * max(size, 1e-300))
