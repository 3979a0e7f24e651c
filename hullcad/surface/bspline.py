"""B-spline surfaces as numpy arrays: vectorised evaluation, derivatives, knot insertion.

Fitting, projection, the checks and the mesher evaluate thousands of points at a time, so the
basis functions and their derivatives are computed for whole arrays of parameters at once
(the algorithms A2.1 and A2.3 of Piegl and Tiller's NURBS Book), rational surfaces in
homogeneous form (A4.4); OCP holds only the result.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import comb, factorial

import numpy as np
from OCP.collections import Array1_double, Array1_int, Array2_double, Array2_gp_Pnt
from OCP.Geom import Geom_BSplineSurface
from OCP.gp import gp_Pnt
from scipy.sparse import csr_matrix


def find_spans(knots: np.ndarray, degree: int, x: np.ndarray) -> np.ndarray:
    """The knot span index of each parameter (clamped knots; the last span holds the end)."""
    n = len(knots) - degree - 1
    spans = np.searchsorted(knots, x, side="right") - 1
    return np.clip(spans, degree, n - 1)


def basis_ders(
    knots: np.ndarray, degree: int, x: np.ndarray, nder: int = 0
) -> tuple[np.ndarray, np.ndarray]:
    """Spans (m,) and the non-zero basis functions and derivatives (m, nder + 1, degree + 1)
    at parameters ``x`` (clamped into the domain)."""
    # the point index is the last axis throughout, so that every slice is contiguous
    p = degree
    x = np.clip(np.asarray(x, float), knots[p], knots[-p - 1])
    m = len(x)
    span = find_spans(knots, p, x)
    ndu = np.empty((p + 1, p + 1, m))
    ndu[0, 0] = 1.0
    left = np.empty((p + 1, m))
    right = np.empty((p + 1, m))
    for j in range(1, p + 1):
        left[j] = x - knots[span + 1 - j]
        right[j] = knots[span + j] - x
        saved = np.zeros(m)
        for r in range(j):
            ndu[j, r] = right[r + 1] + left[j - r]
            temp = ndu[r, j - 1] / ndu[j, r]
            ndu[r, j] = saved + right[r + 1] * temp
            saved = left[j - r] * temp
        ndu[j, j] = saved
    ders = np.zeros((nder + 1, p + 1, m))
    ders[0] = ndu[:, p]
    for r in range(p + 1 if nder else 0):
        a = np.zeros((2, p + 1, m))
        a[0, 0] = 1.0
        s1, s2 = 0, 1
        for k in range(1, min(nder, p) + 1):
            d = np.zeros(m)
            rk, pk = r - k, p - k
            if r >= k:
                a[s2, 0] = a[s1, 0] / ndu[pk + 1, rk]
                d = a[s2, 0] * ndu[rk, pk]
            j1 = 1 if rk >= -1 else -rk
            j2 = k - 1 if r - 1 <= pk else p - r
            for j in range(j1, j2 + 1):
                a[s2, j] = (a[s1, j] - a[s1, j - 1]) / ndu[pk + 1, rk + j]
                d = d + a[s2, j] * ndu[rk + j, pk]
            if r <= pk:
                a[s2, k] = -a[s1, k - 1] / ndu[pk + 1, r]
                d = d + a[s2, k] * ndu[r, pk]
            ders[k, r] = d
            s1, s2 = s2, s1
    for k in range(1, nder + 1):
        ders[k] *= factorial(p) / factorial(p - k) if k <= p else 0.0
    return span, np.ascontiguousarray(ders.transpose(2, 0, 1))


def span_samples(knots: np.ndarray, per_span: int) -> np.ndarray:
    """Parameters ``per_span`` to each distinct knot span (from its start), and the end."""
    k = np.unique(knots)
    pairs = zip(k[:-1], k[1:], strict=True)
    steps = [np.linspace(a, b, per_span, endpoint=False) for a, b in pairs]
    return np.concatenate([*steps, k[-1:]])


def greville(knots: np.ndarray, degree: int) -> np.ndarray:
    """The Greville abscissae: where each basis function peaks, roughly (linear precision)."""
    n = len(knots) - degree - 1
    return np.array([knots[i + 1 : i + degree + 1].mean() for i in range(n)])


def insert_knot(
    knots: np.ndarray, degree: int, poles: np.ndarray, t: float, axis: int = 0
) -> tuple[np.ndarray, np.ndarray]:
    """Knots and poles with ``t`` inserted once (Boehm), along ``axis`` of the pole array."""
    p = degree
    k = int(find_spans(knots, p, np.array([t]))[0])
    moved = np.moveaxis(poles, axis, 0)
    new = np.empty((moved.shape[0] + 1, *moved.shape[1:]))
    new[: k - p + 1] = moved[: k - p + 1]
    new[k + 1 :] = moved[k:]
    for i in range(k - p + 1, k + 1):
        alpha = (t - knots[i]) / (knots[i + p] - knots[i])
        new[i] = alpha * moved[i] + (1.0 - alpha) * moved[i - 1]
    return np.insert(knots, k + 1, t), np.moveaxis(new, 0, axis)


#: points evaluated at a time (each takes the (p + 1) (q + 1) poles near it, 384 bytes bicubic)
CHUNK = 1 << 16


@dataclass(frozen=True, eq=False)
class SurfaceNet:
    """A B-spline surface as arrays: poles (nu, nv, 3), knots with multiplicity, and weights
    (nu, nv) when it is rational (None: polynomial, which fitting needs)."""

    poles: np.ndarray
    uknots: np.ndarray
    vknots: np.ndarray
    udegree: int
    vdegree: int
    weights: np.ndarray | None = None

    @property
    def rational(self) -> bool:
        return self.weights is not None

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        p, q = self.udegree, self.vdegree
        return (
            float(self.uknots[p]),
            float(self.uknots[-p - 1]),
            float(self.vknots[q]),
            float(self.vknots[-q - 1]),
        )

    def _bases(self, u: np.ndarray, v: np.ndarray, nder: int) -> tuple[np.ndarray, ...]:
        su, bu = basis_ders(self.uknots, self.udegree, np.atleast_1d(u), nder)
        sv, bv = basis_ders(self.vknots, self.vdegree, np.atleast_1d(v), nder)
        return su, bu, sv, bv

    def derivatives(self, u: np.ndarray, v: np.ndarray, nder: int = 1) -> np.ndarray:
        """``d[k, l]`` (m, 3): the k-th u and l-th v derivative at each (u, v), k + l <= nder;
        CHUNK points at a time, so that memory stays bounded however many are asked for."""
        u, v = np.broadcast_arrays(np.atleast_1d(u), np.atleast_1d(v))
        if len(u) > CHUNK:
            parts = [
                self._derivatives(u[k : k + CHUNK], v[k : k + CHUNK], nder)
                for k in range(0, len(u), CHUNK)
            ]
            return np.concatenate(parts, axis=2)
        return self._derivatives(u, v, nder)

    def _derivatives(self, u: np.ndarray, v: np.ndarray, nder: int) -> np.ndarray:
        bases = self._bases(u, v, nder)
        flat = self.poles.reshape(-1, 3)
        if self.weights is not None:  # homogeneous poles (w P, w)
            w = self.weights.reshape(-1, 1)
            flat = np.hstack([flat * w, w])
        layout = self._layout(bases)
        out = np.zeros((nder + 1, nder + 1, len(bases[0]), flat.shape[1]))
        for k in range(nder + 1):
            for ll in range(nder + 1 - k):
                out[k, ll] = self._sparse(bases, k, ll, layout) @ flat
        return out if self.weights is None else _rational(out, nder)

    def _layout(self, bases: tuple[np.ndarray, ...]) -> tuple[np.ndarray, np.ndarray]:
        """The CSR column indices and row starts of the basis matrices at the points of
        ``bases``: every row holds the (p + 1)(q + 1) poles near its point, in order (the
        same for every derivative, so made once)."""
        su, _, sv, _ = bases
        p, q = self.udegree, self.vdegree
        nv = self.poles.shape[1]
        width = (p + 1) * (q + 1)
        iu = (su - p).astype(np.int32)[:, None] + np.arange(p + 1, dtype=np.int32)[None, :]
        iv = (sv - q).astype(np.int32)[:, None] + np.arange(q + 1, dtype=np.int32)[None, :]
        cols = (iu[:, :, None] * np.int32(nv) + iv[:, None, :]).reshape(-1)
        return cols, np.arange(0, len(su) * width + 1, width, dtype=np.int32)

    def _sparse(
        self,
        bases: tuple[np.ndarray, ...],
        du: int,
        dv: int,
        layout: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> csr_matrix:
        """The basis matrix of the du-th u and dv-th v derivative at the points of ``bases``
        (:meth:`_bases`), built as CSR directly (far faster than products of tiny matrices
        per point), on ``layout`` (:meth:`_layout`) when given."""
        _, bu, _, bv = bases
        cols, starts = self._layout(bases) if layout is None else layout
        vals = (bu[:, du, :, None] * bv[:, dv, None, :]).reshape(-1)
        nu, nv, _ = self.poles.shape
        return csr_matrix((vals, cols, starts), shape=(len(bu), nu * nv))

    def evaluate(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Points (m, 3) at parameters (u, v)."""
        return self.derivatives(u, v, 0)[0, 0]

    def sweep(self, per_span: int = 6) -> np.ndarray:
        """Points on a grid of ``per_span`` samples per knot span each way (flattened)."""
        u0, u1, v0, v1 = self.bounds
        gu = span_samples(self.uknots[(self.uknots >= u0) & (self.uknots <= u1)], per_span)
        gv = span_samples(self.vknots[(self.vknots >= v0) & (self.vknots <= v1)], per_span)
        uu, vv = np.meshgrid(gu, gv, indexing="ij")
        return self.evaluate(uu.ravel(), vv.ravel())

    def normals(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Unit normals S_u x S_v (m, 3); zero where the surface is degenerate."""
        d = self.derivatives(u, v, 1)
        n = np.cross(d[1, 0], d[0, 1])
        size = np.linalg.norm(n, axis=1, keepdims=True)
        return np.divide(n, size, out=np.zeros_like(n), where=size > 0)

    def basis(self, u: np.ndarray, v: np.ndarray, du: int = 0, dv: int = 0) -> csr_matrix:
        """Sparse B with d^(du+dv) S / du^du dv^dv (u_k, v_k) = B[k] @ poles.reshape(-1, 3)
        (linear in the poles: polynomial surfaces only)."""
        if self.weights is not None:
            raise ValueError("a rational surface is not linear in its poles")
        return self._sparse(self._bases(u, v, max(du, dv)), du, dv)

    def with_poles(self, poles: np.ndarray) -> SurfaceNet:
        return SurfaceNet(poles, self.uknots, self.vknots, self.udegree, self.vdegree, self.weights)

    def scaled(self, factor: float) -> SurfaceNet:
        """The same surface scaled about the origin (the weights are unchanged)."""
        return self.with_poles(self.poles * factor)

    def insert(self, direction: str, t: float) -> SurfaceNet:
        """The same surface with knot ``t`` inserted once in ``direction`` ("u" or "v")."""
        axis = 0 if direction == "u" else 1
        knots = self.uknots if axis == 0 else self.vknots
        degree = self.udegree if axis == 0 else self.vdegree
        net = self.poles
        if self.weights is not None:  # inserted in homogeneous form
            net = np.concatenate([self.poles * self.weights[..., None], self.weights[..., None]], 2)
        knots, net = insert_knot(knots, degree, net, t, axis=axis)
        poles, weights = (
            (net, None) if self.weights is None else (net[..., :3] / net[..., 3:], net[..., 3])
        )
        uk, vk = (knots, self.vknots) if axis == 0 else (self.uknots, knots)
        return SurfaceNet(poles, uk, vk, self.udegree, self.vdegree, weights)


def _rational(hom: np.ndarray, nder: int) -> np.ndarray:
    """Derivatives of a rational surface from those of its homogeneous form (A4.4): ``hom``
    (k, l, m, 4) holds d^(k+l) (w S, w) / du^k dv^l."""
    a, w = hom[..., :3], hom[..., 3:]
    out = np.zeros_like(a)
    for k in range(nder + 1):
        for ll in range(nder + 1 - k):
            v = a[k, ll].copy()
            for j in range(1, ll + 1):
                v -= comb(ll, j) * w[0, j] * out[k, ll - j]
            for i in range(1, k + 1):
                v -= comb(k, i) * w[i, 0] * out[k - i, ll]
                for j in range(1, ll + 1):
                    v -= comb(k, i) * comb(ll, j) * w[i, j] * out[k - i, ll - j]
            out[k, ll] = v / w[0, 0]
    return out


def to_net(surface: Geom_BSplineSurface) -> SurfaceNet:
    """The surface's poles, flat knot vectors and weights (when rational)."""
    nu, nv = surface.NbUPoles(), surface.NbVPoles()
    poles = np.empty((nu, nv, 3))
    weights = np.ones((nu, nv))
    for i in range(nu):
        for j in range(nv):
            p = surface.Pole(i + 1, j + 1)
            poles[i, j] = (p.X(), p.Y(), p.Z())
            weights[i, j] = surface.Weight(i + 1, j + 1)
    rational = surface.IsURational() or surface.IsVRational()
    return SurfaceNet(
        poles,
        _flat(surface, "U"),
        _flat(surface, "V"),
        surface.UDegree(),
        surface.VDegree(),
        weights if rational else None,
    )


def _flat(surface: Geom_BSplineSurface, direction: str) -> np.ndarray:
    n = surface.NbUKnots() if direction == "U" else surface.NbVKnots()
    knot = surface.UKnot if direction == "U" else surface.VKnot
    mult = surface.UMultiplicity if direction == "U" else surface.VMultiplicity
    return np.repeat([knot(i) for i in range(1, n + 1)], [mult(i) for i in range(1, n + 1)])


def _unflat(flat: np.ndarray) -> tuple[Array1_double, Array1_int]:
    values, counts = np.unique(flat, return_counts=True)
    knots, mults = Array1_double(1, len(values)), Array1_int(1, len(values))
    for i, (k, m) in enumerate(zip(values, counts, strict=True)):
        knots.SetValue(i + 1, float(k))
        mults.SetValue(i + 1, int(m))
    return knots, mults


def from_net(net: SurfaceNet) -> Geom_BSplineSurface:
    """An OCP B-spline surface from arrays."""
    nu, nv, _ = net.poles.shape
    poles = Array2_gp_Pnt(1, nu, 1, nv)
    for i in range(nu):
        for j in range(nv):
            poles.SetValue(i + 1, j + 1, gp_Pnt(*map(float, net.poles[i, j])))
    uk, um = _unflat(net.uknots)
    vk, vm = _unflat(net.vknots)
    if net.weights is None:
        return Geom_BSplineSurface(poles, uk, vk, um, vm, net.udegree, net.vdegree)
    weights = Array2_double(1, nu, 1, nv)
    for i in range(nu):
        for j in range(nv):
            weights.SetValue(i + 1, j + 1, float(net.weights[i, j]))
    return Geom_BSplineSurface(poles, weights, uk, vk, um, vm, net.udegree, net.vdegree)
