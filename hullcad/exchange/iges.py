"""IGES 5.3 through XCAF: the sewn shell as OCC writes it in brep mode 1, each patch named.

Brep mode 1 writes the topology: a 514 shell (in a 186 manifold solid B-rep object for a
solid) of 510 faces on 128 B-spline surfaces, their edges in one 504 edge list and vertices
in one 502 vertex list, so that a reader gets the faces sewn along shared edges, as they
were written (brep mode 0, a 144 trimmed surface per face, leaves every face its own
edges). The XCAF writer puts each named sub-shape's name in its entity's label (first 8
characters) and a 406 form 15 name property (the whole name): faces on their 510, sharp
edges on their curve. The design intent goes in the start section. The document's length
unit is the model unit, and so is ``write.iges.unit``, so coordinates reach the file
unscaled; the plain ``IGESControl_Writer("M")`` would instead treat the shape as
millimetres and divide it by 1000.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

from OCP.IGESCAFControl import IGESCAFControl_Writer
from OCP.IGESControl import IGESControl_Controller
from OCP.TopoDS import TopoDS_Shape
from OCP.XSControl import XSControl_WorkSession

from hullcad.atomic import write_with
from hullcad.exchange.intent import Intent
from hullcad.exchange.read import (
    OCCT_UNITS,
    ExchangeError,
    quiet,
    static_values,
)
from hullcad.exchange.step import named_document
from hullcad.tolerance import Unit, mm_per_unit

#: ``write.iges.brep.mode``: 1 writes faces, edges and shells (MSBO), 0 trimmed surfaces
BREP_MODE = 1


def write_iges(
    shape: TopoDS_Shape,
    path: str | os.PathLike[str],
    units: Unit,
    names: Sequence[str] | None = None,
    *,
    product: str = "hull",
    intent: Intent | None = None,
) -> None:
    """Write ``shape`` (in ``units``) to IGES 5.3, faces named by ``names``, with the
    design ``intent`` in the start section if given, atomically."""
    mm_per_unit(units)  # validates
    doc = named_document(shape, units, names, product, intent)

    def writer(tmp: Path) -> None:
        IGESControl_Controller.Init_s()  # defines the write.iges.* parameters
        params: dict[str, str | int] = {
            "write.iges.brep.mode": BREP_MODE,
            "write.iges.unit": OCCT_UNITS[units.upper()],
        }
        with quiet(), static_values(params):
            # the session must outlive the writer: a temporary one leaves a broken global
            # section (unit flag 0, infinite coordinates). This constructor takes the unit
            # and the brep mode from the parameters above.
            session = XSControl_WorkSession()
            iges = IGESCAFControl_Writer(session, True)
            iges.SetNameMode(True)
            if not iges.Transfer(doc):
                raise ExchangeError(path, "IGES transfer failed")
            for line in intent.start_lines() if intent is not None else ():
                iges.Model().AddStartLine(line, 0)
            if not iges.Write(str(tmp)):
                raise ExchangeError(path, "IGES writer failed")

    write_with(path, writer)
