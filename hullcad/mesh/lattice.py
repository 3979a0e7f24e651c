"""The paper's marching: a regular triangular lattice laid on one face in its parameter domain.

From a start point the lattice grows by steps in the local tangent frame: along a row by
(s, 0), to the next row by (s/2, sqrt(3) s/2), the frame's first axis along the row.
Each step is mapped back to parameters through the first fundamental form (G^-1 J^T d)
and then made exact by Newton (where the parametrisation varies within a step), so the
lattice's edges are close to ``s`` on the surface however the face is parametrised. The
growth goes front by front (every node of a front steps to its six neighbours at once),
which covers faces of any shape, bent strips included.
Node (i, j) has the flat coordinates ((i + j/2) s, (j sqrt(3)/2) s): the ideal lattice it
approximates, which :mod:`hullcad.mesh.conform` uses as a chart of the face. Beyond the
parameter box the surface is continued by its tangent planes at the boundary, so the lattice
covers the face fully and ends one node outside it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hullcad.mesh.geometry import FaceSurface, MeshError, tangent_step

SQRT3_2 = np.sqrt(3.0) / 2.0


@dataclass(frozen=True, eq=False)
class Lattice:
    """Nodes of a marched lattice: indices (i, j), parameters, points and tangent frames."""

    ij: np.ndarray
    uv: np.ndarray
    points: np.ndarray
    e1: np.ndarray
    e2: np.ndarray
    inside: np.ndarray
    size: float

    @property
    def flat(self) -> np.ndarray:
        """The ideal planar positions (n, 2) of the nodes."""
        i, j = self.ij[:, 0].astype(float), self.ij[:, 1].astype(float)
        return np.stack([(i + 0.5 * j) * self.size, j * SQRT3_2 * self.size], axis=1)


def _frame(
    su: np.ndarray, sv: np.ndarray, along: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unit normal, and the unit tangents e1 (``along`` in the tangent plane) and e2 = n x e1."""
    n = np.cross(su, sv)
    n /= np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-300)
    e1 = along - np.einsum("ij,ij->i", along, n)[:, None] * n
    e1 /= np.maximum(np.linalg.norm(e1, axis=-1, keepdims=True), 1e-300)
    return n, e1, np.cross(n, e1)


class _Box:
    """The face's parameter box, and whether parameters lie in it."""

    def __init__(self, surface: FaceSurface) -> None:
        self.low, self.high = surface.bounds
        self.tol = 1e-9 * float(np.max(self.high - self.low))

    def inside(self, uv: np.ndarray) -> np.ndarray:
        uv = np.atleast_2d(uv)
        return np.all((uv >= self.low - self.tol) & (uv <= self.high + self.tol), axis=1)


#: the six lattice neighbours: index offsets (di, dj) and flat steps in units of ``s``
_OFFSETS = np.array([(1, 0), (0, 1), (-1, 1), (-1, 0), (0, -1), (1, -1)])
_STEPS = np.stack([_OFFSETS[:, 0] + 0.5 * _OFFSETS[:, 1], SQRT3_2 * _OFFSETS[:, 1]], axis=1)
_KEY = 1 << 21


def _keys(ij: np.ndarray) -> np.ndarray:
    return (ij[:, 0].astype(np.int64) + _KEY) * (2 * _KEY) + (ij[:, 1] + _KEY)


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.einsum("ij,ij->i", a, b)


def step(
    surface: FaceSurface,
    uv: np.ndarray,
    origin: np.ndarray,
    e1: np.ndarray,
    e2: np.ndarray,
    ab: np.ndarray,
    iterations: int = 5,
) -> tuple[np.ndarray, np.ndarray]:
    """Parameters of the surface points whose projections on the tangent planes at ``origin``
    (frames ``e1``, ``e2``) are ``ab`` (n, 2), and whether each was found.

    The paper's step, the linear map G^-1 J^T d, is the first guess; Newton iterations
    (each at most as long as that first step) then make it exact where the parametrisation
    varies within one step. A step is not found when Newton does not converge or lands
    far from ``|ab|`` (a fold, or a parametrisation too degenerate to follow).
    """
    _, su, sv = surface.extended(uv)
    d = ab[:, :1] * e1 + ab[:, 1:] * e2
    first = tangent_step(su, sv, d)
    reach = np.linalg.norm(first, axis=1)
    out = uv + first
    active = np.arange(len(uv))
    for _ in range(iterations):
        p, su, sv = surface.extended(out[active])
        r = d[active] - (p - origin[active])
        a1, a2 = e1[active], e2[active]
        ra, rb = _dot(r, a1), _dot(r, a2)
        m11, m12, m21, m22 = _dot(su, a1), _dot(sv, a1), _dot(su, a2), _dot(sv, a2)
        det = m11 * m22 - m12 * m21
        ok = np.abs(det) > 1e-12 * (np.abs(m11 * m22) + np.abs(m12 * m21) + 1e-300)
        det = np.where(ok, det, 1.0)
        delta = np.stack(
            [
                np.where(ok, (m22 * ra - m12 * rb) / det, 0.0),
                np.where(ok, (m11 * rb - m21 * ra) / det, 0.0),
            ],
            axis=1,
        )
        length = np.linalg.norm(delta, axis=1)
        delta *= np.minimum(1.0, reach[active] / np.maximum(length, 1e-300))[:, None]
        out[active] += delta
        # converged: the last correction is a tiny part of the step
        active = active[length > 1e-9 * np.maximum(reach[active], 1e-300)]
        if not len(active):
            break
    p, _, _ = surface.extended(out)
    r = d - (p - origin)
    target = np.linalg.norm(ab, axis=1)
    residual = np.abs(np.stack([np.einsum("ij,ij->i", r, e1), np.einsum("ij,ij->i", r, e2)], 1))
    distance = np.linalg.norm(p - origin, axis=1)
    found = (residual.max(axis=1) < 0.02 * target) & (distance < 1.5 * target)
    return out, found


def march(
    surface: FaceSurface,
    size: float,
    start: np.ndarray | None = None,
    along: np.ndarray | None = None,
) -> Lattice:
    """The triangular lattice of spacing ``size`` covering ``surface``'s parameter box.

    Grows front by front from ``start`` (parameters; default the middle of the box), rows
    along the 3D direction ``along`` (default the parameter direction that is longer on the
    surface). Each node inside the box steps to its six neighbours in its own tangent frame;
    a node reached from several parents takes the mean of their steps; the frame is carried
    along (projected onto the new tangent plane). Nodes beyond the box end the growth there.
    """
    box = _Box(surface)
    low, high = surface.bounds
    start = (low + high) / 2 if start is None else np.asarray(start, float)
    _, su, sv = surface.evaluate(start[None])
    if along is None:
        longer_v = surface.line_length(1, start) > surface.line_length(0, start)
        along = (sv if longer_v else su)[0]
    _, e1, _ = _frame(su, sv, np.asarray(along, float).reshape(1, 3))
    ij, uv, frames = [np.zeros((1, 2), int)], [start[None]], [e1]
    seen = {int(_keys(ij[0])[0])}
    front_ij, front_uv, front_e1 = ij[0], uv[0], e1
    # a lattice needs about area / (sqrt(3)/2 s^2) nodes, and a ring beyond the edges
    perimeter = 2 * (surface.line_length(0) + surface.line_length(1))
    limit = int(3 * surface.area / (SQRT3_2 * size * size) + 8 * perimeter / size) + 64
    total = 1
    while len(front_ij):
        p0, su, sv = surface.extended(front_uv)
        n = np.cross(su, sv)
        n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
        e2 = np.cross(n, front_e1)
        cand_ij = (front_ij[:, None, :] + _OFFSETS[None]).reshape(-1, 2)
        keys = _keys(cand_ij)
        fresh = np.flatnonzero([int(k) not in seen for k in keys.tolist()])
        if not len(fresh):
            break
        parent = fresh // 6
        cand_uv, found = step(
            surface,
            front_uv[parent],
            p0[parent],
            front_e1[parent],
            e2[parent],
            size * _STEPS[fresh % 6],
        )
        cand_e1 = front_e1[parent]
        # a step that failed beyond the box still gives an overhang node (never a mesh node)
        new = found | ~box.inside(cand_uv)
        if not new.any():
            break
        keys, cand_ij = keys[fresh], cand_ij[fresh]
        keys, cand_ij, cand_uv, cand_e1 = keys[new], cand_ij[new], cand_uv[new], cand_e1[new]
        unique, first, group = np.unique(keys, return_index=True, return_inverse=True)
        count = np.bincount(group)[:, None]
        node_uv = np.stack([np.bincount(group, cand_uv[:, k]) for k in range(2)], 1) / count
        node_e1 = np.stack([np.bincount(group, cand_e1[:, k]) for k in range(3)], 1)
        node_ij = cand_ij[first]
        _, su, sv = surface.extended(node_uv)
        n = np.cross(su, sv)
        n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
        node_e1 -= np.einsum("ij,ij->i", node_e1, n)[:, None] * n
        node_e1 /= np.maximum(np.linalg.norm(node_e1, axis=1, keepdims=True), 1e-300)
        seen.update(int(k) for k in unique)
        ij.append(node_ij)
        uv.append(node_uv)
        frames.append(node_e1)
        total += len(node_ij)
        if total > limit:
            raise MeshError(
                f"face {surface.index}: the lattice needs more than {limit} nodes for an area "
                f"of {surface.area:.4g}: the surface folds (or its parametrisation degenerates)"
            )
        keep = box.inside(node_uv)
        front_ij, front_uv, front_e1 = node_ij[keep], node_uv[keep], node_e1[keep]
    ij_all, uv_all, e1_all = np.vstack(ij), np.vstack(uv), np.vstack(frames)
    points, su, sv = surface.extended(uv_all)
    n = np.cross(su, sv)
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    return Lattice(ij_all, uv_all, points, e1_all, np.cross(n, e1_all), box.inside(uv_all), size)
