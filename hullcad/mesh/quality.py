"""How regular a hexagonal mesh is: the figures the issue asks for, before and after SOM.

Measured over the interior cells (those not clipped by a face's edges): the share that are
hexagons; the coefficient of variation (std / mean) of their side lengths; the deviation of
the hexagons' interior angles from 120 degrees (95th percentile); the CV of cell areas; and
the minimum and maximum of each.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from hullcad.mesh.model import HexMesh


@dataclass(frozen=True)
class Quality:
    """Regularity of a :class:`HexMesh` over its interior cells (lengths in model units)."""

    cells: int
    interior_cells: int
    hexagon_share: float
    edge_cv: float
    edge_mean: float
    edge_min: float
    edge_max: float
    angle_p95_deg: float
    angle_min_deg: float
    angle_max_deg: float
    area_cv: float
    area_min: float
    area_max: float

    def summary(self) -> dict[str, float | int]:
        """The figures ``hullcad hexmesh --json`` prints (without ``seconds``)."""
        keys = ("cells", "hexagon_share", "edge_cv", "angle_p95_deg", "area_cv")
        return {k: _rounded(getattr(self, k)) for k in keys}

    def as_dict(self) -> dict[str, float | int]:
        return {k: _rounded(v) for k, v in asdict(self).items()}


def _rounded(value: float | int) -> float | int:
    return value if isinstance(value, int) else round(float(value), 6)


def _cv(values: np.ndarray) -> float:
    return float(values.std() / values.mean()) if len(values) and values.mean() > 0 else 0.0


def interior_angles(mesh: HexMesh, cells: np.ndarray) -> np.ndarray:
    """Interior angles (degrees, 0..360) at every corner of ``cells`` (all of one side count),
    measured about each cell's surface normal."""
    if not len(cells):
        return np.zeros((0, 0))
    k = int(mesh.sides[cells[0]])
    index = mesh.cell_start[cells][:, None] + np.arange(k)
    p = mesh.nodes[mesh.cell_nodes[index]]  # (c, k, 3)
    after = np.roll(p, -1, axis=1) - p
    before = np.roll(p, 1, axis=1) - p
    n = mesh.cell_normal[cells][:, None, :]
    sine = np.einsum("ckj,ckj->ck", np.cross(after, before), np.broadcast_to(n, p.shape))
    cosine = np.einsum("ckj,ckj->ck", after, before)
    return np.degrees(np.arctan2(sine, cosine)) % 360.0


def cell_areas(mesh: HexMesh) -> np.ndarray:
    """Area of every cell: the fan of triangles from its centre point, signed by its normal."""
    edges, cell = mesh.cell_edges()
    c = mesh.cell_centre[cell]
    cross = np.cross(mesh.nodes[edges[:, 0]] - c, mesh.nodes[edges[:, 1]] - c)
    signed = 0.5 * np.einsum("ij,ij->i", cross, mesh.cell_normal[cell])
    return np.bincount(cell, signed, minlength=mesh.cell_count)


def quality(mesh: HexMesh) -> Quality:
    """The regularity figures of ``mesh`` over its interior cells."""
    interior = np.flatnonzero(mesh.cell_interior)
    sides = mesh.sides
    hexagons = interior[sides[interior] == 6]
    edges, cell = mesh.cell_edges()
    inner_edges = np.unique(np.sort(edges[mesh.cell_interior[cell]], axis=1), axis=0)
    lengths = np.linalg.norm(mesh.nodes[inner_edges[:, 0]] - mesh.nodes[inner_edges[:, 1]], axis=1)
    deviation = np.abs(interior_angles(mesh, hexagons) - 120.0).ravel()
    angles = 120.0 + deviation if len(deviation) else np.array([np.nan])
    areas = cell_areas(mesh)[interior]
    return Quality(
        cells=mesh.cell_count,
        interior_cells=len(interior),
        hexagon_share=len(hexagons) / len(interior) if len(interior) else 0.0,
        edge_cv=_cv(lengths),
        edge_mean=float(lengths.mean()) if len(lengths) else 0.0,
        edge_min=float(lengths.min()) if len(lengths) else 0.0,
        edge_max=float(lengths.max()) if len(lengths) else 0.0,
        angle_p95_deg=float(np.percentile(deviation, 95)) if len(deviation) else 0.0,
        angle_min_deg=float(np.nanmin(interior_angles(mesh, hexagons))) if len(hexagons) else 0.0,
        angle_max_deg=float(np.nanmax(angles)) if len(hexagons) else 0.0,
        area_cv=_cv(areas),
        area_min=float(areas.min()) if len(areas) else 0.0,
        area_max=float(areas.max()) if len(areas) else 0.0,
    )
