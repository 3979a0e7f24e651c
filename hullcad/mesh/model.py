"""The mesh's two typed results: the triangle lattice over a shell and its honeycomb dual.

:class:`Triangulation` is what marching and the SOM work on: points on the faces (interior),
on the shell's edges (sliding) and at its vertices (fixed), triangles per face, and the
parameters of every point on its face(s). :class:`HexMesh` is its dual, the graphene-like
mesh handed on: polygon cells (hexagons inside, clipped cells along the edges).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from hullcad.mesh.geometry import ShellGeometry

#: point kinds of a :class:`Triangulation`, node kinds of a :class:`HexMesh`
INNER, ON_EDGE, AT_VERTEX = 0, 1, 2


@dataclass(frozen=True, eq=False)
class Triangulation:
    """Triangles over a shell: shared points on shared edges, parameters per face use.

    Points of kind ``ON_EDGE`` lie on shell edge ``edge`` at parameter ``param``; kind
    ``AT_VERTEX`` are the shell's vertices. Each triangle corner on an edge or vertex points to
    an occurrence (``corner_use`` >= 0), which holds its parameters on that triangle's face.
    """

    points: np.ndarray
    kind: np.ndarray
    face: np.ndarray
    uv: np.ndarray
    edge: np.ndarray
    param: np.ndarray
    triangles: np.ndarray
    tri_face: np.ndarray
    corner_use: np.ndarray
    occ_node: np.ndarray
    occ_face: np.ndarray
    occ_edge: np.ndarray
    occ_uv: np.ndarray
    segments: np.ndarray
    seg_edge: np.ndarray
    seg_params: np.ndarray
    size: float

    def corner_uv(self) -> np.ndarray:
        """Parameters (t, 3, 2) of each triangle corner on the triangle's face."""
        inner = self.uv[self.triangles]
        shared = self.occ_uv[np.maximum(self.corner_use, 0)]
        return np.where((self.corner_use >= 0)[..., None], shared, inner)

    def moved(self, **changes: np.ndarray) -> Triangulation:
        """A copy with some arrays replaced (positions after relaxation)."""
        return replace(self, **changes)


@dataclass(frozen=True, eq=False)
class HexMesh:
    """Polygon cells over a shell, conforming across shared edges.

    Cells are stored flat: cell ``c`` has nodes ``cell_nodes[cell_start[c]:cell_start[c+1]]``,
    ordered counter-clockwise seen from the face's outer side. A cell is interior when its
    centre is a point inside a face (none of its nodes on an edge); boundary cells are the
    lattice's cells clipped at the face's edges. ``node_kind`` says which nodes are
    constrained: on a shell edge (``ON_EDGE``, edge id in ``node_edge``) or at a vertex.
    """

    nodes: np.ndarray
    node_kind: np.ndarray
    node_edge: np.ndarray
    cell_nodes: np.ndarray
    cell_start: np.ndarray
    cell_face: np.ndarray
    cell_interior: np.ndarray
    cell_centre: np.ndarray
    cell_normal: np.ndarray
    triangulation: Triangulation
    geometry: ShellGeometry
    size: float

    @property
    def cell_count(self) -> int:
        return len(self.cell_face)

    @property
    def sides(self) -> np.ndarray:
        """Number of nodes of each cell."""
        return np.diff(self.cell_start)

    @property
    def constrained(self) -> np.ndarray:
        """Nodes on the shell's edges or vertices."""
        return self.node_kind != INNER

    @property
    def cells(self) -> list[np.ndarray]:
        """Each cell's node indices."""
        return np.split(self.cell_nodes, self.cell_start[1:-1])

    def cell_edges(self) -> tuple[np.ndarray, np.ndarray]:
        """Every cell side as a node pair (k, 2), and the cell it belongs to (k,)."""
        cell = np.repeat(np.arange(self.cell_count), self.sides)
        following = np.arange(len(self.cell_nodes)) + 1
        following[self.cell_start[1:] - 1] = self.cell_start[:-1]
        return np.stack([self.cell_nodes, self.cell_nodes[following]], axis=1), cell
