"""IGES 5.3 through XCAF: B-spline faces as OCC writes them, each patch named.

Brep mode 0: each face is a 144 trimmed surface on a 128 B-spline surface. The XCAF writer
puts each named face sub-shape's name in the entity label (first 8 characters) and a 406
form 15 name property (the whole name). The document's length unit is the model unit, so
coordinates reach the file unscaled; the plain ``IGESControl_Writer("M")`` would instead
treat the shape as millimetres and divide it by 1000.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

from OCP.IGESCAFControl import IGESCAFControl_Writer
from OCP.TopoDS import TopoDS_Shape
from OCP.XSControl import XSControl_WorkSession

from hullcad.atomic import write_with
from hullcad.exchange.read import ExchangeError, Units, mm_per_unit, quiet
from hullcad.exchange.step import named_document


def write_iges(
    shape: TopoDS_Shape,
    path: str | os.PathLike[str],
    units: Units,
    names: Sequence[str] | None = None,
    *,
    product: str = "hull",
) -> None:
    """Write ``shape`` (in ``units``) to IGES 5.3, faces named by ``names``, atomically."""
    mm_per_unit(units)  # validates
    doc = named_document(shape, units, names, product)

    def writer(tmp: Path) -> None:
        with quiet():
            # the session must outlive the writer: a temporary one leaves a broken global
            # section (unit flag 0, infinite coordinates). This constructor writes brep mode 0.
            session = XSControl_WorkSession()
            iges = IGESCAFControl_Writer(session, units.upper())
            iges.SetNameMode(True)
            if not iges.Transfer(doc):
                raise ExchangeError(path, "IGES transfer failed")
            if not iges.Write(str(tmp)):
                raise ExchangeError(path, "IGES writer failed")

    write_with(path, writer)
