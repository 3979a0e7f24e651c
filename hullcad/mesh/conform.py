"""One conforming triangulation over a shell: shared edge points, each face's lattice stitched
to them.

Every edge of the shell is divided once, evenly by arc length at a spacing near ``s``, and
those points are the boundary of both faces that share the edge, so the faces' meshes meet
point for point. Each face's marched lattice serves as its chart: the boundary points get
flat coordinates from the nearest lattice node's tangent frame (the paper's step inverted),
lattice nodes too close to the boundary are dropped, and a Delaunay triangulation in the
flat chart (where the kept lattice is exactly equilateral) stitches the two together.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from matplotlib.path import Path as PolyPath
from OCP.BRepTools import BRepTools_WireExplorer
from OCP.TopAbs import TopAbs_REVERSED, TopAbs_WIRE
from OCP.TopExp import TopExp, TopExp_Explorer
from OCP.TopoDS import TopoDS
from scipy.spatial import Delaunay, cKDTree

from hullcad.mesh.covering import covering_lattice, spacing_factors
from hullcad.mesh.geometry import MeshError, ShellGeometry
from hullcad.mesh.lattice import Lattice
from hullcad.mesh.model import AT_VERTEX, INNER, ON_EDGE, Triangulation

#: lattice nodes nearer the boundary than this (in units of s) are dropped before stitching
CLEARANCE = 0.5
#: rounds of dropping lattice nodes near a boundary segment that Delaunay did not make
RECOVERY_ROUNDS = 4


@dataclass(frozen=True, eq=False)
class EdgePoints:
    """The shell's edges divided once: points, their kind, edge and parameter; per edge the
    point ids and parameters from its first vertex to its last."""

    points: np.ndarray
    kind: np.ndarray
    edge: np.ndarray
    param: np.ndarray
    chains: list[np.ndarray]
    params: list[np.ndarray]


def divide_edges(
    geometry: ShellGeometry, size: float, factors: np.ndarray | None = None
) -> EdgePoints:
    """Shell vertices, then each edge's inner points at even arc length, spacing near
    ``size`` times the edge's factor (at least two segments, three on a closed edge, so
    segments are told apart)."""
    from OCP.BRep import BRep_Tool

    vertex_points = [
        BRep_Tool.Pnt_s(TopoDS.Vertex(geometry.vertices.FindKey(i))).Coord()
        for i in range(1, geometry.vertices.Extent() + 1)
    ]
    points = [np.array(vertex_points, float).reshape(-1, 3)]
    count = len(points[0])
    kind = [np.full(count, AT_VERTEX)]
    edge_of = [np.full(count, -1)]
    param_of = [np.full(count, np.nan)]
    chains, params = [], []
    for curve in geometry.curves:
        e = curve.edge
        first = geometry.vertex_index(TopExp.FirstVertex_s(e))
        last = geometry.vertex_index(TopExp.LastVertex_s(e))
        if curve.degenerate:
            chains.append(np.array([first, last]))
            params.append(np.array([curve.first, curve.last]))
            continue
        spacing = size * (1.0 if factors is None else factors[curve.index])
        segments = max(3 if first == last else 2, int(round(curve.length / spacing)))
        t = curve.uniform(segments)
        inner = np.arange(count, count + segments - 1)
        count += segments - 1
        points.append(curve.points(t[1:-1]))
        kind.append(np.full(segments - 1, ON_EDGE))
        edge_of.append(np.full(segments - 1, curve.index))
        param_of.append(t[1:-1])
        chains.append(np.concatenate([[first], inner, [last]]))
        params.append(t)
    return EdgePoints(
        np.vstack(points),
        np.concatenate(kind),
        np.concatenate(edge_of),
        np.concatenate(param_of),
        chains,
        params,
    )


@dataclass(frozen=True, eq=False)
class Loop:
    """One wire of a face as boundary points: ids, parameters on the face, and each point's
    edge (the edge of the segment that starts there)."""

    nodes: np.ndarray
    uv: np.ndarray
    edge: np.ndarray

    def reversed(self) -> Loop:
        # the segment that started at a point now ends there: shift edges by one
        return Loop(self.nodes[::-1], self.uv[::-1], np.roll(self.edge[::-1], -1))

    @property
    def area(self) -> float:
        u, v = self.uv[:, 0], self.uv[:, 1]
        return 0.5 * float(np.sum(u * np.roll(v, -1) - np.roll(u, -1) * v))


def face_loops(geometry: ShellGeometry, index: int, divided: EdgePoints) -> list[Loop]:
    """The face's wires as loops of shared edge points, outer counter-clockwise in the
    parameters, holes clockwise."""
    face = geometry.faces[index]
    loops = []
    wires = TopExp_Explorer(face, TopAbs_WIRE)
    while wires.More():
        walker = BRepTools_WireExplorer(TopoDS.Wire(wires.Current()), face)
        nodes, uvs, edges = [], [], []
        while walker.More():
            oriented = walker.Current()
            k = geometry.edge_index(oriented)
            curve = geometry.curves[k]
            if not curve.degenerate:
                chain, t = divided.chains[k], divided.params[k]
                uv = curve.uv(face, t, oriented)
                if walker.Orientation() == TopAbs_REVERSED:
                    chain, t, uv = chain[::-1], t[::-1], uv[::-1]
                nodes.append(chain[:-1])
                uvs.append(uv[:-1])
                edges.append(np.full(len(chain) - 1, k))
            walker.Next()
        if nodes:
            loops.append(Loop(np.concatenate(nodes), np.vstack(uvs), np.concatenate(edges)))
        wires.Next()
    if not loops:
        raise MeshError(f"face {index}: no boundary")
    outer = int(np.argmax([abs(loop.area) for loop in loops]))
    return [
        loop.reversed() if (loop.area > 0) != (k == outer) else loop for k, loop in enumerate(loops)
    ]


def _inside(loops: list[np.ndarray], points: np.ndarray) -> np.ndarray:
    """Even-odd containment of ``points`` in the polygons ``loops``."""
    inside = np.zeros(len(points), bool)
    for loop in loops:
        inside ^= PolyPath(loop).contains_points(points)
    return inside


@dataclass(frozen=True, eq=False)
class FaceTriangles:
    """One face's triangles over its kept lattice nodes (first) and boundary occurrences."""

    kept: np.ndarray
    boundary_nodes: np.ndarray
    boundary_uv: np.ndarray
    triangles: np.ndarray


def stitch(index: int, lattice: Lattice, loops: list[Loop], points: np.ndarray) -> FaceTriangles:
    """Clip ``lattice`` to the face's ``loops`` and stitch it to their points (3D ``points``
    indexed by the loops' node ids) by a Delaunay triangulation in the lattice's flat chart."""
    s = lattice.size
    uv_loops = [loop.uv for loop in loops]
    in_uv = lattice.inside & _inside(uv_loops, lattice.uv)
    usable = np.flatnonzero(in_uv)
    if len(usable) == 0:
        usable = np.flatnonzero(lattice.inside)
    tree = cKDTree(lattice.points[usable])
    flat = lattice.flat
    flat_loops = []
    for loop in loops:
        p = points[loop.nodes]
        _, near = tree.query(p)
        n = usable[near]
        d = p - lattice.points[n]
        offset = np.stack(
            [np.einsum("ij,ij->i", d, lattice.e1[n]), np.einsum("ij,ij->i", d, lattice.e2[n])], 1
        )
        flat_loops.append(flat[n] + offset)
    boundary = np.vstack(flat_loops)
    starts = np.cumsum([0] + [len(x) for x in flat_loops])
    seg_a = np.concatenate([np.arange(a, b) for a, b in zip(starts[:-1], starts[1:], strict=True)])
    seg_b = np.concatenate(
        [np.roll(np.arange(a, b), -1) for a, b in zip(starts[:-1], starts[1:], strict=True)]
    )
    mid = 0.5 * (boundary[seg_a] + boundary[seg_b])
    half = 0.5 * np.linalg.norm(boundary[seg_b] - boundary[seg_a], axis=1)
    dense = np.vstack(
        [
            boundary[a]
            + np.linspace(0, 1, max(2, int(np.ceil(8 * 2 * h / s))))[:, None]
            * (boundary[b] - boundary[a])
            for a, b, h in zip(seg_a, seg_b, half, strict=True)
        ]
    )
    near_boundary, _ = cKDTree(dense).query(flat)
    mid_tree = cKDTree(mid)
    k = min(4, len(mid))
    dist_mid, which = mid_tree.query(flat, k=k)
    dist_mid, which = dist_mid.reshape(len(flat), k), which.reshape(len(flat), k)
    gabriel = np.all(dist_mid > 1.02 * half[which], axis=1)
    # the chart and the parameters agree on what is inside except near the boundary
    inside = in_uv.copy()
    near = np.flatnonzero(near_boundary < 2 * s)
    inside[near] = lattice.inside[near] & _inside(flat_loops, flat[near])
    keep = inside & (near_boundary > CLEARANCE * s) & gabriel
    for _ in range(RECOVERY_ROUNDS + 1):
        kept = np.flatnonzero(keep)
        local = np.vstack([flat[kept], boundary])
        triangles = _delaunay(local)
        base = len(kept)
        # triangles of kept lattice nodes only are inside; test those touching the boundary
        edgy = np.flatnonzero((triangles >= base).any(axis=1))
        out = edgy[~_inside(flat_loops, local[triangles[edgy]].mean(axis=1))]
        triangles = np.delete(triangles, out, axis=0)
        present = set(
            (triangles[:, [0, 1, 2]] * (len(local) + 1) + triangles[:, [1, 2, 0]]).ravel().tolist()
        )
        wanted = (seg_a + base) * (len(local) + 1) + (seg_b + base)
        missing = np.array([w not in present for w in wanted.tolist()], bool)
        if not missing.any():
            break
        drop = cKDTree(flat[kept]).query_ball_point(mid[missing], 2.0 * half[missing] + 1e-12)
        gone = {kept[i] for group in drop for i in group}
        if not gone:
            x, y, z = points[np.concatenate([loop.nodes for loop in loops])[seg_a[missing][0]]]
            raise MeshError(
                f"face {index}: the boundary cannot be stitched near ({x:.4g}, {y:.4g}, {z:.4g}); "
                "its edges cross in the face's chart (the surface folds there?)"
            )
        keep[list(gone)] = False
    else:
        raise MeshError(f"face {index}: boundary segments missing after stitching")
    uv = np.vstack([loop.uv for loop in loops])
    nodes = np.concatenate([loop.nodes for loop in loops])
    following = np.empty(len(boundary), int)
    following[seg_a] = seg_b
    triangles = _closed(index, triangles, base, following, points[nodes])
    return FaceTriangles(kept, nodes, uv, triangles)


def _closed(
    index: int, triangles: np.ndarray, base: int, following: np.ndarray, where: np.ndarray
) -> np.ndarray:
    """``triangles`` checked to cover the face once: no directed edge twice, and every edge
    with one triangle a boundary segment. A chord between boundary points whose other side
    is left empty (a sliver along the boundary the chart could not resolve) gets the fan of
    triangles that fills it; anything else is an error located at the place."""
    n = np.int64(triangles.max() + 2)

    def directed(t: np.ndarray) -> np.ndarray:
        return (t * n + np.roll(t, -1, axis=1)).ravel()

    def fail(local: int) -> MeshError:
        x, y, z = where[local - base] if local >= base else where[0]
        return MeshError(
            f"face {index}: the stitched triangles overlap near ({x:.4g}, {y:.4g}, {z:.4g}); "
            "the surface folds or degenerates there"
        )

    for _ in range(3):
        edges = directed(triangles)
        unique, count = np.unique(edges, return_counts=True)
        if (count > 1).any():
            raise fail(int(unique[count > 1][0] // n))
        twin = (edges % n) * n + edges // n
        open_ = edges[~np.isin(twin, edges)]
        a, b = open_ // n, open_ % n
        segment = (a >= base) & (b >= base)
        segment[segment] = following[a[segment] - base] == b[segment] - base
        chords = np.flatnonzero(~segment)
        if not len(chords):
            return triangles
        fans = []
        for c in chords:
            x, y = int(a[c]), int(b[c])  # the empty side is to the right of x -> y
            if x < base or y < base:
                raise fail(x)
            path = [x - base]
            while path[-1] != y - base and len(path) <= 8:
                path.append(int(following[path[-1]]))
            if path[-1] != y - base:
                raise fail(x)
            fans += [[x, p + base, q + base] for p, q in zip(path[1:-1], path[2:], strict=False)]
        if not fans:
            raise fail(int(a[chords[0]]))
        triangles = np.vstack([triangles, np.array(fans, dtype=triangles.dtype)])
    raise fail(int(triangles[0, 0]))


def _delaunay(points: np.ndarray) -> np.ndarray:
    """Delaunay triangles of planar ``points``, counter-clockwise."""
    tri = Delaunay(points).simplices.astype(np.int64)
    a, b, c = (points[tri[:, k]] for k in range(3))
    area = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    tri[area < 0] = tri[area < 0][:, [0, 2, 1]]
    return tri[np.abs(area) > 0]


def triangulate(geometry: ShellGeometry, size: float) -> Triangulation:
    """Every face marched and stitched to the shared edge points: one triangulation."""
    lattices = [covering_lattice(geometry, f, size) for f in range(len(geometry.faces))]
    divided = divide_edges(geometry, size, spacing_factors(geometry, lattices))
    m = len(divided.points)
    points = [divided.points]
    kind, face, uv = [divided.kind], [np.full(m, -1)], [np.full((m, 2), np.nan)]
    tris, tri_face, corner = [], [], []
    occ_node, occ_face, occ_edge, occ_uv = [], [], [], []
    count, occurrences = m, 0
    for f in range(len(geometry.surfaces)):
        loops = face_loops(geometry, f, divided)
        lattice = lattices[f]
        part = stitch(f, lattice, loops, divided.points)
        k = len(part.kept)
        points.append(lattice.points[part.kept])
        kind.append(np.full(k, INNER))
        face.append(np.full(k, f))
        uv.append(lattice.uv[part.kept])
        local = part.triangles
        is_inner = local < k
        ids = np.where(is_inner, local + count, part.boundary_nodes[np.maximum(local - k, 0)])
        use = np.where(is_inner, -1, local - k + occurrences)
        tris.append(ids)
        tri_face.append(np.full(len(ids), f))
        corner.append(use)
        occ_node.append(part.boundary_nodes)
        occ_face.append(np.full(len(part.boundary_nodes), f))
        occ_edge.append(np.concatenate([loop.edge for loop in loops]))
        occ_uv.append(part.boundary_uv)
        count += k
        occurrences += len(part.boundary_nodes)
    segments, seg_edge, seg_params = [], [], []
    for e, (chain, t) in enumerate(zip(divided.chains, divided.params, strict=True)):
        if geometry.curves[e].degenerate:
            continue
        segments.append(np.stack([chain[:-1], chain[1:]], axis=1))
        seg_edge.append(np.full(len(chain) - 1, e))
        seg_params.append(np.stack([t[:-1], t[1:]], axis=1))
    return Triangulation(
        points=np.vstack(points),
        kind=np.concatenate(kind).astype(np.int8),
        face=np.concatenate(face),
        uv=np.vstack(uv),
        edge=np.concatenate([divided.edge, np.full(count - m, -1)]),
        param=np.concatenate([divided.param, np.full(count - m, np.nan)]),
        triangles=np.vstack(tris),
        tri_face=np.concatenate(tri_face),
        corner_use=np.vstack(corner),
        occ_node=np.concatenate(occ_node),
        occ_face=np.concatenate(occ_face),
        occ_edge=np.concatenate(occ_edge),
        occ_uv=np.vstack(occ_uv),
        segments=np.vstack(segments),
        seg_edge=np.concatenate(seg_edge),
        seg_params=np.vstack(seg_params),
        size=size,
    )
