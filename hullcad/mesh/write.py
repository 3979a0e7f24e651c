"""A hexagonal mesh to files: VTU (meshio, polygon cells with face, side count and interior
flags) and Wavefront OBJ; both written atomically."""

from __future__ import annotations

import os
from pathlib import Path

import meshio
import numpy as np

from hullcad.atomic import write_text, write_with
from hullcad.mesh.model import HexMesh


def _blocks(mesh: HexMesh) -> list[tuple[int, np.ndarray]]:
    """Cells grouped by side count: (sides, cell indices), fewest sides first."""
    sides = mesh.sides
    return [(int(k), np.flatnonzero(sides == k)) for k in np.unique(sides)]


def to_meshio(mesh: HexMesh) -> meshio.Mesh:
    """The mesh as a meshio Mesh: one polygon block per side count, with cell data."""
    blocks = _blocks(mesh)
    cells, face, interior, sides = [], [], [], []
    for k, idx in blocks:
        nodes = mesh.cell_nodes[mesh.cell_start[idx][:, None] + np.arange(k)]
        kind = {3: "triangle", 4: "quad"}.get(k, "polygon")
        cells.append(meshio.CellBlock(kind, nodes))
        face.append(mesh.cell_face[idx].astype(np.int32))
        interior.append(mesh.cell_interior[idx].astype(np.int32))
        sides.append(np.full(len(idx), k, np.int32))
    return meshio.Mesh(
        mesh.nodes,
        cells,
        point_data={"constrained": mesh.constrained.astype(np.int32)},
        cell_data={"face": face, "interior": interior, "sides": sides},
    )


def write_vtu(mesh: HexMesh, path: str | os.PathLike[str]) -> None:
    """Write ``mesh`` as a VTK unstructured grid (.vtu), atomically."""
    body = to_meshio(mesh)
    write_with(path, lambda tmp: meshio.write(tmp, body, file_format="vtu"))


def write_obj(mesh: HexMesh, path: str | os.PathLike[str]) -> None:
    """Write ``mesh`` as Wavefront OBJ (one polygon face per cell), atomically."""
    vertices = "\n".join(f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in mesh.nodes)
    faces = "\n".join("f " + " ".join(str(i + 1) for i in cell) for cell in mesh.cells)
    header = f"# hullcad hexmesh: {len(mesh.nodes)} nodes, {mesh.cell_count} cells\n"
    write_text(path, header + vertices + "\n" + faces + "\n")


def obj_path(vtu: str | os.PathLike[str]) -> Path:
    """The OBJ written beside a VTU file."""
    return Path(vtu).with_suffix(".obj")
