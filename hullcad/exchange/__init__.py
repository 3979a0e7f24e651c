"""Shapes out to IGES, STEP and BREP, and back: sewing, naming, checking, reading.

Shapes are in model units (metres, millimetres, feet or inches); writers take ``units``
``"M"``, ``"MM"``, ``"FT"`` or ``"IN"`` and write coordinates unscaled with that unit declared.
Face names go with :func:`shape_faces` order; :meth:`SewResult.face_names` reorders names given
per input patch.
"""

from hullcad.exchange.brep import read_brep, write_brep
from hullcad.exchange.close import Cap, Closed, CloseError, caps_of, starboard
from hullcad.exchange.close import close as close_shell
from hullcad.exchange.iges import write_iges
from hullcad.exchange.read import (
    ExchangeError,
    face_count,
    read_iges,
    read_names,
    read_shape,
    read_step,
)
from hullcad.exchange.shell import (
    SewResult,
    build123d_shell,
    check_valid,
    faces_from_surfaces,
    mirror_y,
    overused_edges,
    sew,
    shell_volume,
)
from hullcad.exchange.step import named_document, write_step
from hullcad.exchange.topology import as_topods, edges_of, free_edges, shape_faces

__all__ = [
    "Cap",
    "CloseError",
    "Closed",
    "ExchangeError",
    "SewResult",
    "as_topods",
    "build123d_shell",
    "caps_of",
    "check_valid",
    "close_shell",
    "edges_of",
    "face_count",
    "faces_from_surfaces",
    "shape_faces",
    "free_edges",
    "mirror_y",
    "named_document",
    "overused_edges",
    "read_brep",
    "read_iges",
    "read_names",
    "read_shape",
    "read_step",
    "sew",
    "shell_volume",
    "starboard",
    "write_brep",
    "write_iges",
    "write_step",
]
