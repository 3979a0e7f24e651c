"""STEP AP214 or AP242 through XCAF, each face a named sub-shape label.

Face names are ``TDataStd_Name`` attributes on sub-shape labels of the one top-level shape;
``write.stepcaf.subshapes.name`` makes the writer put them on the ``ADVANCED_FACE`` entities
(and sharp edges' names on their ``EDGE_CURVE``). The design intent is a ``TDataStd_NamedData``
string of the product, which the writer makes a user-defined attribute
(``PROPERTY_DEFINITION`` with a ``DESCRIPTIVE_REPRESENTATION_ITEM``).
The document's length unit is the model unit and so is ``write.step.unit``, so coordinates
reach the file unscaled and the file declares the unit they are in.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Literal

from OCP.BRep import BRep_Tool
from OCP.BRepAdaptor import BRepAdaptor_Curve
from OCP.GCPnts import GCPnts_AbscissaPoint
from OCP.IFSelect import IFSelect_ReturnStatus
from OCP.STEPCAFControl import STEPCAFControl_Writer
from OCP.STEPControl import STEPControl_StepModelType
from OCP.TCollection import TCollection_ExtendedString
from OCP.TDataStd import TDataStd_Name, TDataStd_NamedData
from OCP.TDF import TDF_Label
from OCP.TDocStd import TDocStd_Document
from OCP.TopLoc import TopLoc_Location
from OCP.TopoDS import TopoDS_Edge, TopoDS_Face, TopoDS_Shape
from OCP.XCAFDoc import XCAFDoc_DocumentTool

from hullcad.atomic import write_with
from hullcad.exchange.intent import KEY, Intent, Stretches
from hullcad.exchange.read import (
    OCCT_UNITS,
    ExchangeError,
    quiet,
    static_values,
)
from hullcad.exchange.topology import as_topods, edge_face_map, edges_of, face_index, shape_faces
from hullcad.tolerance import ON_EDGE_MM, Unit, mm_per_unit

Schema = Literal["AP214", "AP242"]
SCHEMAS: dict[str, str] = {"AP214": "AP214IS", "AP242": "AP242DIS"}


def named_document(
    shape: TopoDS_Shape,
    units: Unit,
    names: Sequence[str] | None,
    product: str = "hull",
    intent: Intent | None = None,
    parts: bool = False,
) -> TDocStd_Document:
    """An XCAF document holding ``shape`` named ``product``, its faces named by ``names``;
    with ``intent``, its sharp edges named after what they are (``chine CH1``, ``corner``)
    and the intent itself a user-defined attribute of the product (:data:`intent.KEY`).
    With ``parts`` the product is an assembly of one part per face, named like the face
    (readers that name only products show them), and the faces no longer share edges.

    ``names`` go with :func:`shape_faces` ``(shape)`` in order; empty names are left out.
    """
    shape = as_topods(shape)
    faces = shape_faces(shape)
    if names is not None and len(names) != len(faces):
        raise ValueError(f"{len(names)} names for {len(faces)} faces")
    doc = TDocStd_Document(TCollection_ExtendedString("XmlXCAF"))
    XCAFDoc_DocumentTool.SetLengthUnit_s(doc, mm_per_unit(units) / 1000.0)
    tool = XCAFDoc_DocumentTool.ShapeTool_s(doc.Main())
    face_names = list(names) if names is not None else [""] * len(faces)
    edge_names = _edge_names(shape, intent, mm_per_unit(units)) if intent is not None else []
    if parts:
        top = tool.NewShape()
        holders = []
        for face, name in zip(faces, face_names, strict=True):
            part = tool.AddShape(face, False, False)
            _name(part, name)
            _name(tool.AddComponent(top, part, TopLoc_Location()), name)
            holders.append(part)
        tool.UpdateAssemblies()
        users = _edge_faces(shape, faces)
        subs = [(holders[k], e, n) for e, n in edge_names for k in users(e)]
    else:
        top = tool.AddShape(shape, False, False)
        subs = [(top, sub, n) for sub, n in [*zip(faces, face_names, strict=True), *edge_names]]
    _name(top, product)
    for holder, sub, name in subs:
        if not name:
            continue
        label = tool.AddSubShape(holder, sub)
        if label.IsNull():
            raise ValueError(f"shape for {name!r} is not a sub-shape of the shape")
        _name(label, name)
    if intent is not None:
        data = TDataStd_NamedData.Set_s(top)
        data.SetString(
            TCollection_ExtendedString(KEY), TCollection_ExtendedString(intent.to_json())
        )
    return doc


def _name(label: TDF_Label, name: str) -> None:
    """Name ``label``, unless ``name`` is empty."""
    if name:
        TDataStd_Name.Set_s(label, TCollection_ExtendedString(name))


def _edge_faces(shape: TopoDS_Shape, faces: list[TopoDS_Face]) -> Callable[[TopoDS_Edge], list]:
    """For an edge of ``shape``, the indices (into ``faces``) of the faces using it."""
    index = face_index(faces)
    ancestors = edge_face_map(shape)

    def users(edge: TopoDS_Edge) -> list[int]:
        return sorted({index.FindIndex(f) - 1 for f in ancestors.FindFromKey(edge)})

    return users


def _edge_names(shape: TopoDS_Shape, intent: Intent, mm: float) -> list[tuple[TopoDS_Edge, str]]:
    """Each edge of ``shape`` (in model units, ``mm`` per unit) on a sharp stretch of the
    intent, with what the stretches along it are."""
    found = Stretches([s.scaled(1.0 / mm) for s in intent.sharp], ON_EDGE_MM / mm)
    out = []
    for edge in edges_of(shape):
        curve = BRepAdaptor_Curve(edge)
        a, b = curve.FirstParameter(), curve.LastParameter()
        piece = (BRep_Tool.Curve_s(edge, 0.0, 0.0), a, b)
        if piece[0] is None:
            continue
        reach = 0.5 * GCPnts_AbscissaPoint.Length_s(curve)
        labels = dict.fromkeys(s.label for s, _, _ in found.on(piece, reach))
        if labels:
            out.append((edge, " + ".join(labels)))
    return out


def write_step(
    shape: TopoDS_Shape,
    path: str | os.PathLike[str],
    units: Unit,
    names: Sequence[str] | None = None,
    schema: Schema = "AP214",
    *,
    product: str = "hull",
    intent: Intent | None = None,
    parts: bool = False,
) -> None:
    """Write ``shape`` (in ``units``) to STEP ``schema``, faces named by ``names``, with the
    design ``intent`` if given, one part per face with ``parts`` (see
    :func:`named_document`), atomically."""
    if schema not in SCHEMAS:
        raise ValueError(f"schema must be one of {', '.join(SCHEMAS)}, not {schema!r}")
    mm_per_unit(units)  # validates
    doc = named_document(shape, units, names, product, intent, parts)

    def writer(tmp: Path) -> None:
        step = STEPCAFControl_Writer()  # defines the write.step.* parameters
        step.SetNameMode(True)
        params: dict[str, str | int] = {
            "write.step.schema": SCHEMAS[schema],
            "write.step.unit": OCCT_UNITS[units.upper()],
            "write.stepcaf.subshapes.name": 1,
        }
        with quiet(), static_values(params):
            if not step.Transfer(doc, STEPControl_StepModelType.STEPControl_AsIs):
                raise ExchangeError(path, "STEP transfer failed")
            if step.Write(str(tmp)) != IFSelect_ReturnStatus.IFSelect_RetDone:
                raise ExchangeError(path, "STEP writer failed")

    write_with(path, writer)
