"""The lattice that covers a face: started at the middle of its longest edge, reaching past
its sides, and the spacing factors that make neighbouring faces' lattices agree."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from hullcad.mesh.geometry import MeshError, ShellGeometry
from hullcad.mesh.lattice import Lattice, march

#: boundary points must lie within this many s of the lattice to be placed in its chart
REACH = 3.0


def _start(geometry: ShellGeometry, index: int) -> tuple[np.ndarray, np.ndarray]:
    """Where a face's lattice starts: the middle of the face's longest edge, rows along that
    edge, so that the lattice lines up with it."""
    curves = [geometry.curves[e] for e in geometry.face_edges[index]]
    curve = max(curves, key=lambda c: c.length)
    t = curve.uniform(2)[1:2]
    return curve.uv(geometry.faces[index], t)[0], curve.tangents(t)[0]


def _edge_samples(geometry: ShellGeometry, index: int, size: float) -> np.ndarray:
    """Points along the face's edges, at most ``size`` apart."""
    out = [
        c.points(c.uniform(max(2, int(np.ceil(c.length / size)))))
        for c in (geometry.curves[e] for e in geometry.face_edges[index])
        if not c.degenerate
    ]
    return np.vstack(out)


def _reach(lattice: Lattice, samples: np.ndarray) -> tuple[float, np.ndarray]:
    """Farthest distance from a boundary sample to the lattice (inside nodes), and where."""
    inside = lattice.points[lattice.inside]
    if not len(inside):
        return float("inf"), samples[0]
    dist, _ = cKDTree(inside).query(samples)
    k = int(np.argmax(dist))
    return float(dist[k]), samples[k]


def covering_lattice(geometry: ShellGeometry, index: int, size: float) -> Lattice:
    """The face's lattice, started on its longest edge, or from the middle of the face when
    that reaches the boundary better (growth stops where steps cannot be solved: a fold, a
    degenerate parametrisation). Boundary points farther than ``REACH`` s from the lattice
    could not be placed in its chart: then the face cannot be meshed at this size."""
    surface = geometry.surfaces[index]
    samples = _edge_samples(geometry, index, size)
    lattice = march(surface, size, *_start(geometry, index))
    gap, where = _reach(lattice, samples)
    if gap > 1.5 * size:
        middle = march(surface, size)
        gap_middle, where_middle = _reach(middle, samples)
        if gap_middle < gap:
            lattice, gap, where = middle, gap_middle, where_middle
    if gap <= REACH * size:
        return lattice
    x, y, z = where
    raise MeshError(
        f"face {index}: the lattice stops {gap:.3g} short of the boundary at "
        f"({x:.4g}, {y:.4g}, {z:.4g}); the surface folds or its parametrisation degenerates there"
    )


def spacing_factors(geometry: ShellGeometry, lattices: list[Lattice]) -> np.ndarray:
    """Per edge, the edge-point spacing (in units of s) that matches the faces' lattices.

    A lattice meets a boundary at angle theta from its nearest lattice direction (they are
    60 degrees apart) with rows s cos(theta) apart along it: s along a row, sqrt(3)/2 s
    across the rows. The factor is the mean of cos(theta) over the edge and its faces.
    """
    trees = [cKDTree(lat.points[lat.inside]) for lat in lattices]
    inside = [np.flatnonzero(lat.inside) for lat in lattices]
    factors = np.ones(len(geometry.curves))
    for e, curve in enumerate(geometry.curves):
        if curve.degenerate or not geometry.edge_faces[e]:
            continue
        t = curve.uniform(8)[1:-1]
        p, tangent = curve.points(t), curve.tangents(t)
        cosines = []
        for f in geometry.edge_faces[e]:
            lat = lattices[f]
            if not len(inside[f]):
                continue
            _, near = trees[f].query(p)
            n = inside[f][near]
            phi = np.arctan2(
                np.einsum("ij,ij->i", tangent, lat.e2[n]), np.einsum("ij,ij->i", tangent, lat.e1[n])
            )
            theta = (phi + np.pi / 6) % (np.pi / 3) - np.pi / 6
            cosines.append(np.cos(theta))
        if cosines:
            factors[e] = float(np.mean(np.concatenate(cosines)))
    return factors
