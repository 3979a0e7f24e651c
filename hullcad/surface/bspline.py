"""B-spline surfaces between OCP and numpy: poles, flat knot vectors, evaluation matrices.

Fitting is done in numpy (scipy's B-spline design matrices); OCP holds the result.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from OCP.collections import Array1_double, Array1_int, Array2_gp_Pnt
from OCP.Geom import Geom_BSplineSurface
from OCP.gp import gp_Pnt
from scipy.interpolate import BSpline
from scipy.sparse import csr_matrix


@dataclass(frozen=True, eq=False)
class SurfaceNet:
    """A non-rational B-spline surface as arrays: poles (nu, nv, 3), knots with multiplicity."""

    poles: np.ndarray
    uknots: np.ndarray
    vknots: np.ndarray
    udegree: int
    vdegree: int

    def basis(self, u: np.ndarray, v: np.ndarray) -> csr_matrix:
        """Sparse matrix B with S(u_k, v_k) = B[k] @ poles.reshape(-1, 3)."""
        bu = _design(u, self.uknots, self.udegree)
        bv = _design(v, self.vknots, self.vdegree)
        nv = self.poles.shape[1]
        # row-wise Kronecker product; every row of a design matrix has degree + 1 entries
        n, a, b = len(bu.indptr) - 1, self.udegree + 1, self.vdegree + 1
        iu, du = bu.indices.reshape(n, a), bu.data.reshape(n, a)
        iv, dv = bv.indices.reshape(n, b), bv.data.reshape(n, b)
        cols = (iu[:, :, None] * nv + iv[:, None, :]).reshape(n, -1)
        vals = (du[:, :, None] * dv[:, None, :]).reshape(n, -1)
        rows = np.repeat(np.arange(n), a * b)
        return csr_matrix((vals.ravel(), (rows, cols.ravel())), shape=(n, self.poles.shape[0] * nv))

    def evaluate(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        return self.basis(u, v) @ self.poles.reshape(-1, 3)


def _design(x: np.ndarray, knots: np.ndarray, degree: int) -> csr_matrix:
    """B-spline basis values at ``x`` (clamped into the domain), one row per value."""
    low, high = knots[degree], knots[-degree - 1]
    x = np.clip(np.asarray(x, float), low, high)
    return csr_matrix(BSpline.design_matrix(x, knots, degree, extrapolate=False))


def to_net(surface: Geom_BSplineSurface) -> SurfaceNet:
    """The surface's poles and flat knot vectors (it must not be rational)."""
    nu, nv = surface.NbUPoles(), surface.NbVPoles()
    poles = np.empty((nu, nv, 3))
    for i in range(nu):
        for j in range(nv):
            p = surface.Pole(i + 1, j + 1)
            poles[i, j] = (p.X(), p.Y(), p.Z())
    return SurfaceNet(
        poles, _flat(surface, "U"), _flat(surface, "V"), surface.UDegree(), surface.VDegree()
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
    return Geom_BSplineSurface(poles, uk, vk, um, vm, net.udegree, net.vdegree)
