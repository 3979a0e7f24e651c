"""What ``hullcad hexmesh`` meshes: a network (converted first) or a STEP, IGES or BREP file.

Faces read from a file are sewn into one shell when they are not one already, so that their
shared edges are shared in the mesh too.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from OCP.TopAbs import TopAbs_COMPOUND, TopAbs_SHELL
from OCP.TopoDS import TopoDS_Iterator, TopoDS_Shape

from hullcad.exchange.read import (
    BREP_SUFFIXES,
    IGES_SUFFIXES,
    STEP_SUFFIXES,
    ExchangeError,
    read_shape,
)

NETWORK_SUFFIXES = (".hcn", ".json")


def _one_shell(shape: TopoDS_Shape) -> bool:
    """Whether ``shape`` is a shell, or a compound holding just one."""
    while shape.ShapeType() == TopAbs_COMPOUND:
        it = TopoDS_Iterator(shape)
        children = []
        while it.More():
            children.append(it.Value())
            it.Next()
        if len(children) != 1:
            return False
        shape = children[0]
    return shape.ShapeType() == TopAbs_SHELL


def shell_of(shape: TopoDS_Shape) -> TopoDS_Shape:
    """``shape`` itself when it is one shell, else its faces sewn (1e-7 of its size)."""
    from OCP.Bnd import Bnd_Box
    from OCP.BRepBndLib import BRepBndLib

    from hullcad.exchange.shell import faces_of, sew

    if _one_shell(shape):
        return shape
    box = Bnd_Box()
    BRepBndLib.Add_s(shape, box)
    diagonal = box.CornerMin().Distance(box.CornerMax())
    return sew(faces_of(shape), max(1e-7 * diagonal, 1e-9)).shape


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
