"""Hexagonal (graphene-like) meshes of a shell's faces, after the second source document.

:func:`hexagonal` marches a regular triangular lattice over every face in its parameter
domain (steps in the tangent frame, metric from the first fundamental form), stitches it to
edge points shared by the faces on each edge, flips edges toward valence six, and returns
the honeycomb dual as a :class:`HexMesh`: one conforming mesh over the hull. :func:`som`
lets it self-organise (Kohonen, constrained nodes first), then fits the cells' nodes
within their lattice triangles; :func:`quality` measures it; :func:`write_vtu` and
:func:`write_obj` write it.
"""

from __future__ import annotations

from typing import Any

from hullcad.mesh.conform import triangulate
from hullcad.mesh.flips import flip_to_valence
from hullcad.mesh.geometry import MeshError, ShellGeometry
from hullcad.mesh.honeycomb import honeycomb
from hullcad.mesh.model import HexMesh, Triangulation
from hullcad.mesh.quality import Quality, quality
from hullcad.mesh.som import Schedule, som
from hullcad.mesh.write import write_obj, write_vtu
from hullcad.options import RULES
from hullcad.threads import one_blas_thread

#: refuse sizes that would give more cells than this
MAX_CELLS = 5_000_000

__all__ = [
    "MAX_CELLS",
    "HexMesh",
    "MeshError",
    "Quality",
    "Schedule",
    "Triangulation",
    "hexagonal",
    "quality",
    "som",
    "write_obj",
    "write_vtu",
]


def expected_cells(geometry: ShellGeometry, size: float) -> float:
    """About how many cells spacing ``size`` gives: area over a hexagon's sqrt(3)/2 s^2."""
    from hullcad.exchange.topology import face_area

    return face_area(geometry.shape) / (0.75**0.5 * size * size)


@one_blas_thread
def hexagonal(shape: Any, size: float) -> HexMesh:
    """The honeycomb mesh of ``shape``'s faces (a TopoDS_Shape or build123d shape) with
    lattice spacing ``size`` (model units): hexagons about ``size`` across their flats, sides
    about size / sqrt(3), nodes shared along the shell's edges."""
    problem = RULES["size"].problem(size)
    if problem is not None:
        raise MeshError(f"size {problem}")
    geometry = ShellGeometry(shape)
    expected = expected_cells(geometry, size)
    if expected > MAX_CELLS:
        raise MeshError(
            f"size {size:g} gives about {expected:.3g} cells, more than {MAX_CELLS:,}; "
            "use a larger size"
        )
    return honeycomb(flip_to_valence(triangulate(geometry, size)), geometry)
