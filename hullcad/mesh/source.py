"""What ``hullcad hexmesh`` meshes: a network (converted first) or a STEP, IGES or BREP file.

Faces read from a file are sewn into one shell when they are not one already, so that their
shared edges are shared in the mesh too.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from OCP.TopoDS import TopoDS_Shape

from hullcad.exchange.read import (
    BREP_SUFFIXES,
    IGES_SUFFIXES,
    STEP_SUFFIXES,
    ExchangeError,
    read_shape,
)
from hullcad.formats import NETWORK_SUFFIXES


def shell_of(shape: TopoDS_Shape) -> TopoDS_Shape:
    """``shape`` itself when it is one shell, else its faces sewn (the sewing rule of
    :func:`hullcad.tolerance.sewing_tolerance`)."""
    from hullcad.exchange.shell import sew
    from hullcad.exchange.topology import diagonal, one_shell, shape_faces
    from hullcad.tolerance import sewing_tolerance

    if one_shell(shape) is not None:
        return shape
    return sew(shape_faces(shape), sewing_tolerance(diagonal(shape))).shape


def load_shape(
    path: str | os.PathLike[str], convert: Callable[[Any], Any] | None = None
) -> TopoDS_Shape:
    """The shell to mesh from ``path``: a network converted (by ``convert``, default
    :func:`hullcad.convert.convert`) or a STEP/IGES/BREP file read and sewn."""
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix in NETWORK_SUFFIXES:
        from hullcad.network import read_network

        network = read_network(p)
        if convert is None:
            from hullcad.convert import convert as convert_network

            convert = convert_network
        return convert(network).shape
    if suffix in STEP_SUFFIXES + IGES_SUFFIXES + BREP_SUFFIXES:
        return shell_of(read_shape(p))
    raise ExchangeError(p, f"unknown file type {suffix or '(none)'}: a network or STEP/IGES/BREP")
