"""The honeycomb: the dual of the triangle lattice, a hexagon around every lattice point.

Each triangle gives one node (its centroid, taken on the surface: the surface point at the
mean of its corners' parameters); each lattice point gets the cell whose corners are the
centroids of its triangles in turn. Along a shell edge the cells are clipped: a point on an
edge gets one cell per face, closed by the edge point itself and the midpoints (on the edge
curve) of its two edge segments, which both faces share, so cells meet across the edge.
"""

from __future__ import annotations

import numpy as np

from hullcad.mesh.geometry import MeshError, ShellGeometry
from hullcad.mesh.model import INNER, ON_EDGE, HexMesh, Triangulation

#: longest fan walked around one point (triangles)
MAX_FAN = 64


def _fans(tri: Triangulation) -> tuple[np.ndarray, np.ndarray]:
    """Triangle corners around each point of each face in counter-clockwise order.

    Returns a (chains, MAX_FAN) array of corner ids (triangle * 3 + k, -1 padded) and whether
    each chain is open (the point is on the face's boundary).
    """
    t = tri.triangles
    m = np.int64(len(tri.points))
    a = t.ravel().astype(np.int64)
    b = t[:, [1, 2, 0]].ravel().astype(np.int64)
    c = t[:, [2, 0, 1]].ravel().astype(np.int64)
    f = np.repeat(tri.tri_face, 3).astype(np.int64)
    out_key = (f * m + a) * m + b
    order = np.argsort(out_key, kind="stable")
    sorted_keys = out_key[order]
    if np.any(sorted_keys[1:] == sorted_keys[:-1]):
        raise MeshError("triangulation is not manifold (an edge is used twice the same way)")
    want = (f * m + a) * m + c
    pos = np.minimum(np.searchsorted(sorted_keys, want), len(order) - 1)
    following = np.where(sorted_keys[pos] == want, order[pos], -1)
    previous = np.full(len(a), -1)
    has = following >= 0
    previous[following[has]] = np.flatnonzero(has)
    group = f * m + a
    open_start = previous < 0
    closed_groups = np.setdiff1d(np.unique(group), group[open_start])
    # one start per closed fan: its smallest corner
    in_closed = np.isin(group, closed_groups)
    first_corner = np.full(len(a), False)
    idx = np.flatnonzero(in_closed)
    _, first = np.unique(group[idx], return_index=True)
    first_corner[idx[first]] = True
    starts = np.flatnonzero(open_start | first_corner)
    chains = np.full((len(starts), MAX_FAN), -1)
    chains[:, 0] = starts
    cur = starts.copy()
    for k in range(1, MAX_FAN):
        cur = np.where(cur >= 0, following[np.maximum(cur, 0)], -1)
        cur = np.where(cur == starts, -1, cur)
        if not (cur >= 0).any():
            break
        chains[:, k] = cur
    else:
        raise MeshError(f"a lattice point has more than {MAX_FAN} triangles")
    return chains, open_start[starts]


def honeycomb(tri: Triangulation, geometry: ShellGeometry) -> HexMesh:
    """The dual polygon mesh of ``tri``; cells oriented by the faces' outer sides."""
    t = tri.triangles
    corner_uv = tri.corner_uv()
    centroid_uv = corner_uv.mean(axis=1)
    centroids = np.empty((len(t), 3))
    for f, surface in enumerate(geometry.surfaces):
        sel = tri.tri_face == f
        centroids[sel] = surface.points(centroid_uv[sel])
    on_shell = np.flatnonzero(tri.kind != INNER)
    point_node = np.full(len(tri.points), -1)
    point_node[on_shell] = np.arange(len(on_shell))
    mids = np.empty((len(tri.segments), 3))
    for e in np.unique(tri.seg_edge):
        sel = tri.seg_edge == e
        mids[sel] = geometry.curves[e].points(tri.seg_params[sel].mean(axis=1))
    n_shell, n_mid = len(on_shell), len(mids)
    nodes = np.vstack([tri.points[on_shell], mids, centroids])
    node_kind = np.concatenate(
        [tri.kind[on_shell], np.full(n_mid, ON_EDGE), np.full(len(t), INNER)]
    ).astype(np.int8)
    node_edge = np.concatenate([tri.edge[on_shell], tri.seg_edge, np.full(len(t), -1)])
    m = np.int64(len(tri.points))
    seg = np.sort(tri.segments, axis=1).astype(np.int64)
    seg_key = seg[:, 0] * m + seg[:, 1]
    seg_order = np.argsort(seg_key)

    def midpoint(p: np.ndarray, q: np.ndarray) -> np.ndarray:
        key = np.minimum(p, q).astype(np.int64) * m + np.maximum(p, q)
        pos = np.minimum(np.searchsorted(seg_key[seg_order], key), len(seg_key) - 1)
        found = seg_key[seg_order][pos] == key
        if not found.all():
            raise MeshError("a face's boundary leaves the shell's edges")
        return n_shell + seg_order[pos]

    chains, is_open = _fans(tri)
    valid = chains >= 0
    length = valid.sum(axis=1)
    first = chains[:, 0]
    last = chains[np.arange(len(chains)), length - 1]
    centre = t.ravel()[first]
    face = tri.tri_face[first // 3]
    if np.any(is_open & (tri.kind[centre] == INNER)):
        raise MeshError("a face's triangulation has a hole")
    body = np.where(valid, n_shell + n_mid + np.maximum(chains, 0) // 3, -1)
    width = MAX_FAN + 3
    cells = np.full((len(chains), width), -1)
    openings = np.flatnonzero(is_open)
    closed = np.flatnonzero(~is_open)
    cells[closed, :MAX_FAN] = body[closed]
    if len(openings):
        a = centre[openings]
        b_first = t.ravel()[(first[openings] // 3) * 3 + (first[openings] % 3 + 1) % 3]
        c_last = t.ravel()[(last[openings] // 3) * 3 + (last[openings] % 3 + 2) % 3]
        cells[openings, 0] = point_node[a]
        cells[openings, 1] = midpoint(a, b_first)
        cells[openings, 2 : MAX_FAN + 2] = body[openings]
        cells[openings, length[openings] + 2] = midpoint(a, c_last)
    reverse = np.array([s.reversed for s in geometry.surfaces])[face]
    sides = (cells >= 0).sum(axis=1)
    flat = cells.copy()
    if reverse.any():
        for r in np.flatnonzero(reverse):
            flat[r, : sides[r]] = flat[r, : sides[r]][::-1]
    cell_nodes = flat[flat >= 0]
    cell_start = np.concatenate([[0], np.cumsum(sides)])
    centre_uv = corner_uv.reshape(-1, 2)[first]
    normals = np.empty((len(chains), 3))
    for f, surface in enumerate(geometry.surfaces):
        sel = face == f
        normals[sel] = surface.normals(centre_uv[sel])
    return HexMesh(
        nodes=nodes,
        node_kind=node_kind,
        node_edge=node_edge,
        cell_nodes=cell_nodes,
        cell_start=cell_start,
        cell_face=face,
        cell_interior=tri.kind[centre] == INNER,
        cell_centre=tri.points[centre],
        cell_normal=normals,
        triangulation=tri,
        geometry=geometry,
        size=tri.size,
    )
