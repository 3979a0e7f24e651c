"""OCCT's native BREP format: exact, unitless, for caching shapes between runs and for
handing them to another OCCT (cadquery's 7.9 reads the format version 3 written here)."""

from __future__ import annotations

import os
from pathlib import Path

from OCP.BRepTools import BRepTools
from OCP.TopoDS import TopoDS_Shape
from OCP.TopTools import TopTools_FormatVersion

from hullcad.atomic import write_with
from hullcad.exchange.read import ExchangeError, quiet, read_brep
from hullcad.exchange.topology import as_topods

__all__ = ["read_brep", "write_brep"]

#: BREP format version written (no triangulation): OCCT 7.x and 8 read it
VERSION = TopTools_FormatVersion.TopTools_FormatVersion_VERSION_3


def write_brep(shape: TopoDS_Shape, path: str | os.PathLike[str]) -> None:
    """Write ``shape`` to a BREP file, atomically."""
    shape = as_topods(shape)

    def writer(tmp: Path) -> None:
        with quiet():
            if not BRepTools.Write_s(shape, str(tmp), False, False, VERSION):
                raise ExchangeError(path, "BREP writer failed")

    write_with(path, writer)
