"""Constrained equalisation of the cells near a shell's edges: the SOM's last stage.

Where lattice rows meet an edge at a slant, the triangles stitched next to it are stretched,
and the honeycomb cells built on them have uneven sides, which the Kohonen map (it evens out
the cells' areas, not their sides) leaves. Here those cells are fitted directly: the lattice
points within a few rings of an edge move on their face (their parameters), the edge points
slide along their edge (one parameter, shared by both faces, so the mesh stays conforming),
shell vertices stay fixed, and scipy's sparse least squares (finite differences over the
known sparsity) makes the sides of the interior cells equal to their common mean and the
hexagons' corners 120 degrees. A barrier keeps every triangle the same way round in its
face's parameters, and each edge point between its neighbours.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.optimize import least_squares
from scipy.sparse import coo_matrix, csr_matrix
from scipy.spatial import cKDTree

from hullcad.mesh.geometry import ShellGeometry
from hullcad.mesh.model import INNER, ON_EDGE, HexMesh, Triangulation

#: lattice points at most this many steps from a constraint move (farther in, the marched
#: lattice is regular already)
RINGS = 4
#: weight of a hexagon corner's deviation from 120 degrees (per radian), against a side's
#: relative deviation from the mean
ANGLE_WEIGHT = 0.5
#: triangles may not shrink below this share of their area in the parameters before the fit
MIN_AREA = 0.2
#: iterations of each trust-region step's sparse solve (lsmr; its default, the number of
#: variables, costs minutes and gains nothing here)
LSMR_ITERATIONS = 50
#: samples per edge segment of the splines that stand for an edge curve during the fit
SAMPLES = 16


@dataclass(frozen=True)
class Fit:
    """How the fit went: variables, residuals, cost (half the sum of squares) before and after,
    and residual evaluations."""

    variables: int
    residuals: int
    cost_before: float
    cost_after: float
    evaluations: int


@dataclass(frozen=True, eq=False)
class _Problem:
    """What the residuals need, over the triangles the fitted cells are built on."""

    tris: np.ndarray
    corner_uv: np.ndarray
    uv_var: np.ndarray
    t_var: np.ndarray
    edge_groups: list[tuple[np.ndarray, CubicSpline]]
    face_groups: list[tuple[np.ndarray, int]]
    pairs: np.ndarray
    corners: np.ndarray
    normals: np.ndarray
    area: np.ndarray
    n_uv: int


def equalise(mesh: HexMesh, ring: np.ndarray, evaluations: int = 60) -> tuple[Triangulation, Fit]:
    """``mesh``'s lattice with the points near the constraints (``ring``: lattice steps from the
    nearest constrained point) moved so that the interior cells have equal sides and
    120-degree corners."""
    tri, geometry = mesh.triangulation, mesh.geometry
    inner = np.flatnonzero((tri.kind == INNER) & (ring <= RINGS))
    sliding = np.flatnonzero(tri.kind == ON_EDGE)
    _, centre = cKDTree(tri.points).query(mesh.cell_centre)
    cells = np.flatnonzero(mesh.cell_interior & (ring[centre] <= RINGS + 1))
    if not len(cells) or not len(inner) + len(sliding):
        return tri, Fit(0, 0, 0.0, 0.0, 0)
    problem = _problem(mesh, cells, inner, sliding)
    x0 = np.concatenate([tri.uv[inner].ravel(), tri.param[sliding], [0.0]])
    c0 = _centroids(problem, geometry, _corner_uv(problem, x0))
    x0[-1] = float(np.linalg.norm(c0[problem.pairs[:, 0]] - c0[problem.pairs[:, 1]], 1).mean())
    low, high = _bounds(tri, geometry, inner, sliding)
    x0 = np.clip(x0, low, high)
    r0 = _residuals(problem, geometry, x0)
    result = least_squares(
        lambda x: _residuals(problem, geometry, x),
        x0,
        jac_sparsity=_sparsity(problem, len(x0)),
        bounds=(low, high),
        method="trf",
        x_scale="jac",
        max_nfev=evaluations,
        tr_options={"maxiter": LSMR_ITERATIONS},
    )
    fit = Fit(len(x0), len(r0), 0.5 * float(r0 @ r0), float(result.cost), int(result.nfev))
    uv, t = tri.uv.copy(), tri.param.copy()
    uv[inner] = result.x[: problem.n_uv].reshape(-1, 2)
    t[sliding] = result.x[problem.n_uv : -1]
    return _exact(tri, geometry, uv, t, inner, sliding), fit


def _problem(mesh: HexMesh, cells: np.ndarray, inner: np.ndarray, sliding: np.ndarray) -> _Problem:
    tri, geometry = mesh.triangulation, mesh.geometry
    base = int(np.count_nonzero(tri.kind != INNER)) + len(tri.segments)  # first centroid node
    sides, owner = mesh.cell_edges()
    pairs = np.unique(np.sort(sides[np.isin(owner, cells)], axis=1), axis=0) - base
    hexagons = cells[mesh.sides[cells] == 6]
    nodes = mesh.cell_nodes[mesh.cell_start[hexagons][:, None] + np.arange(6)] - base
    corners = np.stack([np.roll(nodes, 1, axis=1), nodes, np.roll(nodes, -1, axis=1)], 2)
    corners = corners.reshape(-1, 3)
    tris = np.unique(np.concatenate([pairs.ravel(), corners.ravel()]))
    local = np.full(len(tri.triangles), -1)
    local[tris] = np.arange(len(tris))
    points = tri.triangles[tris]
    uv_var = np.full(len(tri.points), -1)
    uv_var[inner] = np.arange(len(inner))
    t_var = np.full(len(tri.points), -1)
    t_var[sliding] = np.arange(len(sliding))
    corner_face = np.repeat(tri.tri_face[tris][:, None], 3, axis=1)
    edge_groups = []
    for e in np.unique(tri.edge[sliding]).tolist():
        curve = geometry.curves[e]
        segments = max(1, int(np.count_nonzero(tri.seg_edge == e)))
        t = np.linspace(curve.first, curve.last, SAMPLES * segments + 1)
        on_e = (t_var[points] >= 0) & (tri.edge[points] == e)
        for f in geometry.edge_faces[e]:
            where = np.flatnonzero((on_e & (corner_face == f)).ravel())
            if len(where):
                edge_groups.append((where, CubicSpline(t, curve.uv(geometry.faces[f], t))))
    faces = tri.tri_face[tris]
    corner_uv = tri.corner_uv()[tris]
    return _Problem(
        tris=points,
        corner_uv=corner_uv,
        uv_var=uv_var[points],
        t_var=t_var[points],
        edge_groups=edge_groups,
        face_groups=[(np.flatnonzero(faces == f), int(f)) for f in np.unique(faces)],
        pairs=local[pairs],
        corners=local[corners],
        normals=np.repeat(mesh.cell_normal[hexagons], 6, axis=0),
        area=_uv_areas(corner_uv),
        n_uv=2 * len(inner),
    )


def _corner_uv(problem: _Problem, x: np.ndarray) -> np.ndarray:
    """Parameters of every corner of the fitted triangles at variables ``x``."""
    out = problem.corner_uv.copy()
    moved = problem.uv_var >= 0
    out[moved] = x[: problem.n_uv].reshape(-1, 2)[problem.uv_var[moved]]
    flat = out.reshape(-1, 2)
    t = x[problem.n_uv : -1][problem.t_var.ravel()]
    for where, spline in problem.edge_groups:
        flat[where] = spline(t[where])
    return out


def _centroids(problem: _Problem, geometry: ShellGeometry, corner_uv: np.ndarray) -> np.ndarray:
    """The honeycomb's nodes: each triangle's surface point at its corners' mean parameters."""
    mean = corner_uv.mean(axis=1)
    out = np.empty((len(mean), 3))
    for rows, f in problem.face_groups:
        out[rows] = geometry.surfaces[f].points(mean[rows])
    return out


def _residuals(problem: _Problem, geometry: ShellGeometry, x: np.ndarray) -> np.ndarray:
    corner_uv = _corner_uv(problem, x)
    c = _centroids(problem, geometry, corner_uv)
    lengths = np.linalg.norm(c[problem.pairs[:, 0]] - c[problem.pairs[:, 1]], axis=1)
    a, b, d = (c[problem.corners[:, k]] for k in range(3))
    after, before = d - b, a - b
    sine = np.einsum("ij,ij->i", np.cross(after, before), problem.normals)
    cosine = np.einsum("ij,ij->i", after, before)
    angle = np.arctan2(sine, cosine) % (2 * np.pi)
    shrink = _uv_areas(corner_uv) / problem.area
    return np.concatenate(
        [
            lengths / x[-1] - 1.0,
            ANGLE_WEIGHT * (angle - 2 * np.pi / 3),
            10.0 * np.maximum(0.0, MIN_AREA - shrink),
        ]
    )


def _uv_areas(corner_uv: np.ndarray) -> np.ndarray:
    a, b, c = corner_uv[:, 0], corner_uv[:, 1], corner_uv[:, 2]
    return (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])


def _sparsity(problem: _Problem, n: int) -> csr_matrix:
    """Which variables each residual depends on: residual -> triangles -> corners -> variables
    (the sides also on their mean, the last variable)."""
    blocks = [problem.pairs, problem.corners, np.arange(len(problem.tris))[:, None]]
    offsets = np.cumsum([0] + [len(b) for b in blocks])
    rows = np.concatenate(
        [
            np.repeat(np.arange(len(b)), b.shape[1]) + o
            for b, o in zip(blocks, offsets[:-1], strict=True)
        ]
    )
    cols = np.concatenate([b.ravel() for b in blocks])
    uses = coo_matrix((np.ones(len(rows)), (rows, cols)), (offsets[-1], len(problem.tris)))
    t_rows, t_cols = [], []
    uv = problem.uv_var >= 0
    for k in (0, 1):
        t_rows.append(np.nonzero(uv)[0])
        t_cols.append(2 * problem.uv_var[uv] + k)
    slid = problem.t_var >= 0
    t_rows.append(np.nonzero(slid)[0])
    t_cols.append(problem.n_uv + problem.t_var[slid])
    t_rows.append(np.arange(len(problem.tris)))
    t_cols.append(np.full(len(problem.tris), n - 1))
    r, c = np.concatenate(t_rows), np.concatenate(t_cols)
    depends = coo_matrix((np.ones(len(r)), (r, c)), (len(problem.tris), n))
    pattern = (uses.tocsr() @ depends.tocsr()).tocsr()
    pattern.data[:] = 1.0
    return pattern


def _bounds(
    tri: Triangulation, geometry: ShellGeometry, inner: np.ndarray, sliding: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Inner points within their face's box; edge points short of their neighbours' midways."""
    boxes = np.array([s.bounds for s in geometry.surfaces])[tri.face[inner]]
    low_t, high_t = np.empty(len(sliding)), np.empty(len(sliding))
    for e in np.unique(tri.edge[sliding]).tolist():
        sel = np.flatnonzero(tri.edge[sliding] == e)
        curve = geometry.curves[e]
        t = tri.param[sliding[sel]]
        order = np.argsort(t)
        chain = np.concatenate([[curve.first], t[order], [curve.last]])
        low_t[sel[order]] = chain[1:-1] - 0.45 * (chain[1:-1] - chain[:-2])
        high_t[sel[order]] = chain[1:-1] + 0.45 * (chain[2:] - chain[1:-1])
    low = np.concatenate([boxes[:, 0].ravel(), low_t, [0.0]])
    high = np.concatenate([boxes[:, 1].ravel(), high_t, [np.inf]])
    return low, high


def _exact(
    tri: Triangulation,
    geometry: ShellGeometry,
    uv: np.ndarray,
    t: np.ndarray,
    inner: np.ndarray,
    sliding: np.ndarray,
) -> Triangulation:
    """The moved triangulation, points evaluated exactly on their faces and edges (OCCT)."""
    points = tri.points.copy()
    for f in np.unique(tri.face[inner]).tolist():
        sel = inner[tri.face[inner] == f]
        points[sel] = geometry.surfaces[f].points(uv[sel])
    occ_uv = tri.occ_uv.copy()
    for e in np.unique(tri.edge[sliding]).tolist():
        sel = sliding[tri.edge[sliding] == e]
        curve = geometry.curves[e]
        points[sel] = curve.points(t[sel])
        for f in geometry.edge_faces[e]:
            occ = np.flatnonzero(np.isin(tri.occ_node, sel) & (tri.occ_face == f))
            occ_uv[occ] = curve.uv(geometry.faces[f], t[tri.occ_node[occ]])
    seg = tri.seg_params.copy()
    for k in (0, 1):
        slid = tri.kind[tri.segments[:, k]] == ON_EDGE
        seg[slid, k] = t[tri.segments[slid, k]]
    return tri.moved(points=points, uv=uv, param=t, occ_uv=occ_uv, seg_params=seg)
