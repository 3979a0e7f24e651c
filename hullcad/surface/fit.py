"""Fit a patch's interior to the designer's curves, its boundary poles held fixed.

Least squares on the interior poles: (1) the points of the curves a merge removed from the
layout are matched; (2) along the sides, the surface's cross-boundary derivative is held in
the tangent plane the network gives there (side curve x crossing curve), the same plane for
both neighbours of a smooth side, which is what makes the shell G1; (3) a fairness term
keeps the control net's second differences close to the Coons patch's. Boundary poles
never move: the four sides stay exactly the side curves.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import block_diag, csr_matrix, diags, hstack, identity, kron, vstack
from scipy.sparse.linalg import splu

from hullcad.surface.bspline import SurfaceNet

#: weight of a tangent-plane condition relative to matching one point
TANGENT_WEIGHT = 30.0


@dataclass(frozen=True)
class TangentRows:
    """Tangent-plane conditions: parameters on the boundary, inward step, plane normals."""

    u: np.ndarray
    v: np.ndarray
    du: np.ndarray
    dv: np.ndarray
    normals: np.ndarray

    def __len__(self) -> int:
        return len(self.u)


def second_differences(nu: int, nv: int) -> csr_matrix:
    """Second differences of an (nu, nv) control net along u and along v, stacked."""

    def d2(n: int) -> csr_matrix:
        if n < 3:
            return csr_matrix((0, n))
        return csr_matrix(diags([1.0, -2.0, 1.0], [0, 1, 2], shape=(n - 2, n)))

    return csr_matrix(vstack([kron(d2(nu), identity(nv)), kron(identity(nu), d2(nv))]))


def fit_interior(
    net: SurfaceNet,
    points: np.ndarray,
    u: np.ndarray,
    v: np.ndarray,
    fairness: float,
    tangents: TangentRows | None = None,
) -> SurfaceNet:
    """Move the interior poles to pass near ``points`` at (u, v) and meet ``tangents``."""
    nu, nv, _ = net.poles.shape
    has_tangents = tangents is not None and len(tangents) > 0
    if nu < 3 or nv < 3 or (not len(points) and not has_tangents):
        return net
    flat = net.poles.reshape(-1, 3)
    inner = np.zeros((nu, nv), dtype=bool)
    inner[1:-1, 1:-1] = True
    inner = inner.ravel()
    fixed = flat[~inner]
    m = int(inner.sum())
    blocks, rhs = [], []
    if len(points):
        b = net.basis(u, v)
        blocks.append(block_diag([b[:, inner]] * 3))
        rhs.append((points - b[:, ~inner] @ fixed).T.ravel())
    d = second_differences(nu, nv)
    scale = np.sqrt(fairness * max(len(points), 1) / max(m, 1))
    blocks.append(scale * block_diag([d[:, inner]] * 3))
    rhs.append(scale * (d @ flat - d[:, ~inner] @ fixed).T.ravel())
    if has_tangents:
        assert tangents is not None
        step = net.basis(tangents.u + tangents.du, tangents.v + tangents.dv) - net.basis(
            tangents.u, tangents.v
        )
        n = tangents.normals
        # scale each row by its step so it reads as a derivative, then weight it
        size = np.linalg.norm(step @ flat, axis=1)
        w = TANGENT_WEIGHT * np.sqrt(max(len(points), 1) / len(tangents)) / np.maximum(size, 1e-30)
        blocks.append(hstack([diags(w * n[:, k]) @ step[:, inner] for k in range(3)]))
        rhs.append(-w * np.einsum("ij,ij->i", step[:, ~inner] @ fixed, n))
    a = csr_matrix(vstack(blocks))
    y = np.concatenate(rhs)
    solved = splu((a.T @ a).tocsc()).solve(a.T @ y)
    out = flat.copy()
    out[inner] = solved.reshape(3, m).T
    return SurfaceNet(out.reshape(nu, nv, 3), net.uknots, net.vknots, net.udegree, net.vdegree)
