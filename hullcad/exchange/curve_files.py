"""Curves read from IGES and STEP files as a wireframe, with their level and entity names."""

from __future__ import annotations

import os
from pathlib import Path

from OCP.collections import Sequence_TDF_Label
from OCP.IGESToBRep import IGESToBRep_CurveAndSurface
from OCP.STEPCAFControl import STEPCAFControl_Reader
from OCP.TCollection import TCollection_ExtendedString
from OCP.TDocStd import TDocStd_Document
from OCP.TopAbs import TopAbs_EDGE, TopAbs_WIRE
from OCP.TopoDS import TopoDS_Shape
from OCP.Transfer import Transfer_TransientProcess
from OCP.XCAFDoc import XCAFDoc_DocumentTool, XCAFDoc_ShapeTool

from hullcad.exchange.read import (
    ExchangeError,
    checked_path,
    is_done,
    label_name,
    open_iges,
    open_step,
    quiet,
    static_values,
    step_file_mm,
)
from hullcad.exchange.wireframe import (
    IGES_CURVES,
    IGES_STRUCTURE,
    WireCurve,
    Wireframe,
    no_curves,
    shape_curves,
)


def _level_names(model: object) -> dict[int, str]:
    """IGES level numbers to names, from 406 form 3 (level function) properties."""
    names: dict[int, str] = {}
    for i in range(1, model.NbEntities() + 1):  # type: ignore[attr-defined]
        entity = model.Entity(i)  # type: ignore[attr-defined]
        if entity.TypeNumber() == 406 and entity.FormNumber() == 3:
            description = entity.FuncDescription()
            if description is not None:
                names[int(entity.FuncDescriptionCode())] = description.ToCString().strip()
    return names


def read_iges_curves(path: str | os.PathLike[str]) -> Wireframe:
    """The curve entities of an IGES file (in its unit), with their names and levels."""
    p = checked_path(path)
    reader = open_iges(p)  # kept alive: the model is the reader's
    model = reader.IGESModel()  # in the file's unit
    file_mm = model.GlobalSection().UnitValue()
    with quiet():
        levels = _level_names(model)
        translator = IGESToBRep_CurveAndSurface()
        translator.SetModel(model)  # after the cascade unit: coordinates in the file's unit
        translator.SetTransferProcess(Transfer_TransientProcess())
        curves: list[WireCurve] = []
        skipped: dict[str, int] = {}
        for i in range(1, model.NbEntities() + 1):
            entity = model.Entity(i)
            kind = entity.TypeNumber()
            if entity.SubordinateStatus() % 2 == 1:
                continue  # physically dependent: part of a composite curve or of a surface
            if kind not in IGES_CURVES:
                if kind not in IGES_STRUCTURE:
                    skipped[str(kind)] = skipped.get(str(kind), 0) + 1
                continue
            shape = translator.TransferGeometry(entity)
            if shape.IsNull():
                raise ExchangeError(p, f"IGES entity {kind} (D{2 * i - 1}) cannot be read")
            name = entity.NameValue().ToCString().strip() if entity.HasName() else ""
            level = entity.Level()
            layer = levels.get(level, str(level) if level else "")
            for _, pieces in shape_curves(shape):
                curves.append(WireCurve(name, layer, pieces, f"entity {kind} D{2 * i - 1}"))
    if not curves:
        raise ExchangeError(p, no_curves("IGES", skipped))
    return Wireframe(str(p), tuple(curves), file_mm, skipped)


def read_step_curves(path: str | os.PathLike[str]) -> Wireframe:
    """The wires and free edges of a STEP file (in its unit), named from its XCAF labels."""
    p = checked_path(path)
    reader = open_step(p)
    with quiet():
        file_mm = step_file_mm(reader)
        if file_mm is None:
            raise ExchangeError(p, "STEP file declares no length unit hullcad knows")
        reader.SetSystemLengthUnit(file_mm)
        if reader.TransferRoots() == 0:
            raise ExchangeError(p, "STEP file has no shape to transfer")
        shape = reader.OneShape()
    named = _step_names(p)
    curves = [
        WireCurve(next((n for s, n in named if s.IsSame(item)), ""), "", pieces, f"curve {i + 1}")
        for i, (item, pieces) in enumerate(shape_curves(shape))
    ]
    if not curves:
        raise ExchangeError(p, no_curves("STEP", {}))
    return Wireframe(str(p), tuple(curves), file_mm)


def _step_names(path: Path) -> list[tuple[TopoDS_Shape, str]]:
    """The named shapes of a STEP file's XCAF labels (shapes and sub-shapes)."""
    reader = STEPCAFControl_Reader()
    reader.SetNameMode(True)
    doc = TDocStd_Document(TCollection_ExtendedString("XmlXCAF"))
    with quiet(), static_values({"read.stepcaf.subshapes.name": 1}):
        if not is_done(reader.ReadFile(str(path))) or not reader.Transfer(doc):
            return []
    tool = XCAFDoc_DocumentTool.ShapeTool_s(doc.Main())
    labels = Sequence_TDF_Label()
    tool.GetShapes(labels)
    named: list[tuple[TopoDS_Shape, str]] = []
    for i in range(1, labels.Length() + 1):
        subs = Sequence_TDF_Label()
        XCAFDoc_ShapeTool.GetSubShapes_s(labels.Value(i), subs)
        for label in [labels.Value(i)] + [subs.Value(j) for j in range(1, subs.Length() + 1)]:
            name = label_name(label)
            shape = XCAFDoc_ShapeTool.GetShape_s(label)
            if name and shape.ShapeType() in (TopAbs_WIRE, TopAbs_EDGE):
                named.append((shape, name))
    return named
