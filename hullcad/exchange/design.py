"""A hull file read whole, in millimetres: its shape, each face's name and its design intent.

STEP is read through XCAF (face names from the sub-shape labels of ``ADVANCED_FACE`` names,
the intent from the product's user-defined attribute), IGES through its model (names of
the entities each face came from, the intent from the start section) once its records have
been checked (:mod:`iges_records`). The reading runs in a child process where the system
has ``fork``: a reader that crashes on a damaged file (OCCT does, on some) then costs the
child, and the file is reported as damaged in one line.
"""

from __future__ import annotations

import faulthandler
import json
import os
import signal
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from OCP.BinTools import BinTools
from OCP.Bnd import Bnd_Box
from OCP.BRep import BRep_Builder
from OCP.BRepBndLib import BRepBndLib
from OCP.collections import IndexedMap_TopoDS_Shape_TopTools_ShapeMapHasher as ShapeMap
from OCP.collections import Sequence_TDF_Label
from OCP.IGESData import IGESData_IGESEntity
from OCP.Standard import Standard_Failure
from OCP.STEPCAFControl import STEPCAFControl_Reader
from OCP.TCollection import TCollection_ExtendedString
from OCP.TDataStd import TDataStd_NamedData
from OCP.TDF import TDF_Label
from OCP.TDocStd import TDocStd_Document
from OCP.TopAbs import TopAbs_FACE
from OCP.TopoDS import TopoDS_Compound, TopoDS_Shape
from OCP.XCAFDoc import XCAFDoc_DocumentTool, XCAFDoc_ShapeTool

from hullcad.errors import HullcadError
from hullcad.exchange.iges_records import check_iges_records
from hullcad.exchange.intent import KEY, Intent, IntentError, from_json, from_start_lines
from hullcad.exchange.read import (
    BREP_SUFFIXES,
    IGES_SUFFIXES,
    STEP_SUFFIXES,
    ExchangeError,
    check_iges_end,
    check_step_end,
    checked_path,
    is_done,
    label_name,
    quiet,
    require_faces,
    static_values,
    transferred_iges,
)
from hullcad.exchange.topology import shape_faces


@dataclass(frozen=True, eq=False)
class Design:
    """A file's shape (mm), the name of each of its faces (in :func:`shape_faces` order, ""
    where it has none) and the design intent it carries, if any."""

    shape: TopoDS_Shape
    names: tuple[str, ...]
    intent: Intent | None


def _finite(path: Path, shape: TopoDS_Shape) -> TopoDS_Shape:
    """``shape``, whose bounding box must be finite (damaged numbers can make it not)."""
    box = Bnd_Box()
    BRepBndLib.Add_s(shape, box)
    corners = [*box.CornerMin().Coord(), *box.CornerMax().Coord()]
    if box.IsVoid() or not np.all(np.isfinite(corners)):
        raise ExchangeError(path, "coordinates are not finite numbers (damaged file)")
    return shape


def _intent(path: Path, read: Callable[[], Intent | None]) -> Intent | None:
    """The intent ``read`` finds, as a one-line error when it is damaged."""
    try:
        return read()
    except IntentError as exc:
        raise ExchangeError(path, f"the design intent is damaged ({exc})") from None


def _step_intent(label: TDF_Label) -> Intent | None:
    data = TDataStd_NamedData()
    key = TCollection_ExtendedString(KEY)
    if not label.FindAttribute(TDataStd_NamedData.GetID_s(), data) or not data.HasString(key):
        return None
    return from_json(data.GetString(key).ToExtString())


def _read_step(path: Path) -> Design:
    check_step_end(path)
    doc = TDocStd_Document(TCollection_ExtendedString("XmlXCAF"))
    XCAFDoc_DocumentTool.SetLengthUnit_s(doc, 0.001)  # read in millimetres
    reader = STEPCAFControl_Reader()
    reader.SetNameMode(True)
    with quiet(), static_values({"read.stepcaf.subshapes.name": 1}):
        if not is_done(reader.ReadFile(str(path))):
            raise ExchangeError(path, "not a readable STEP file")
        if not reader.Transfer(doc):
            raise ExchangeError(path, "STEP file has no shape to transfer")
    tool = XCAFDoc_DocumentTool.ShapeTool_s(doc.Main())
    labels = Sequence_TDF_Label()
    tool.GetFreeShapes(labels)
    tops = [labels.Value(i) for i in range(1, labels.Length() + 1)]
    shapes = [XCAFDoc_ShapeTool.GetShape_s(label) for label in tops]
    if len(shapes) == 1:
        shape = shapes[0]
    else:
        shape = TopoDS_Compound()
        builder = BRep_Builder()
        builder.MakeCompound(shape)
        for s in shapes:
            builder.Add(shape, s)
    shape = _finite(path, require_faces(path, shape))
    index = ShapeMap()
    for face in shape_faces(shape):
        index.Add(face)
    names = [""] * index.Extent()
    intent = None
    for top in tops:
        for sub, name in _face_labels(top):
            if k := index.FindIndex(sub):
                names[k - 1] = name
        intent = intent or _intent(path, lambda top=top: _step_intent(top))
    return Design(shape, tuple(names), intent)


def _face_labels(top: TDF_Label) -> list[tuple[TopoDS_Shape, str]]:
    """Faces under a top-level label with their names: its named face sub-shapes, or for
    an assembly (one part per face) every face of each component, named by its part."""
    out = []
    labels = Sequence_TDF_Label()
    if XCAFDoc_ShapeTool.IsAssembly_s(top):
        XCAFDoc_ShapeTool.GetComponents_s(top, labels, False)
        for j in range(1, labels.Length() + 1):
            component, part = labels.Value(j), TDF_Label()
            XCAFDoc_ShapeTool.GetReferredShape_s(component, part)
            name = label_name(part) or label_name(component)
            out += [(f, name) for f in shape_faces(XCAFDoc_ShapeTool.GetShape_s(component))]
        return out
    XCAFDoc_ShapeTool.GetSubShapes_s(top, labels)
    for j in range(1, labels.Length() + 1):
        sub = XCAFDoc_ShapeTool.GetShape_s(labels.Value(j))
        if sub.ShapeType() == TopAbs_FACE:
            out.append((sub, label_name(labels.Value(j))))
    return out


def _read_iges(path: Path) -> Design:
    check_iges_end(path)
    check_iges_records(path)
    return iges_design(path)


def iges_design(path: Path) -> Design:
    """The design of an IGES file whose records are trusted (OCCT may crash if not)."""
    reader = transferred_iges(path, 1.0, trust_records=True)  # in millimetres
    model = reader.IGESModel()
    shape = _finite(path, require_faces(path, reader.OneShape()))
    results = reader.WS().TransferReader()
    # a face comes from its 510 face (brep mode 1) or from the 128 surface of a 144 trimmed
    # surface (brep mode 0): either way the name is on the face's entity
    by_surface = {}
    for i in range(1, model.NbEntities() + 1):
        entity = model.Entity(i)
        if entity.TypeNumber() in (144, 510) and entity.HasName():
            by_surface[model.DNum(entity.Surface())] = _entity_name(entity)
    names = []
    for face in shape_faces(shape):
        entity = results.EntityFromShapeResult(face, -1)
        if entity is None:
            names.append("")
        elif entity.HasName() and entity.TypeNumber() in (144, 510):
            names.append(_entity_name(entity))
        else:
            names.append(by_surface.get(model.DNum(entity), ""))
    lines = [model.StartLine(i) for i in range(1, model.NbStartLines() + 1)]
    return Design(shape, tuple(names), _intent(path, lambda: from_start_lines(lines)))


def _entity_name(entity: IGESData_IGESEntity) -> str:
    """An IGES entity's name: its 406 form 15 name, else its label."""
    return entity.NameValue().ToCString().strip()


def _read(path: Path) -> Design:
    suffix = path.suffix.lower()
    if suffix in STEP_SUFFIXES:
        return _read_step(path)
    if suffix in IGES_SUFFIXES:
        return _read_iges(path)
    if suffix in BREP_SUFFIXES:
        raise ExchangeError(path, "BREP files carry no face names or design intent")
    raise ExchangeError(path, f"unknown file type {suffix or '(none)'}")


def in_child(path: Path, read: Callable[[Path], Design]) -> Design:
    """``read(path)`` in a forked child; the shape comes back as binary BREP (OCCT's
    ``BinTools``, 20 times faster than the text form), the rest as JSON."""
    with tempfile.TemporaryDirectory(prefix="hullcad-read-") as folder:
        brep, meta = Path(folder, "shape.bbrep"), Path(folder, "design.json")
        pid = os.fork()
        if pid == 0:  # the child: report in files, never return
            faulthandler.disable()  # a crash is answered by the parent, without a dump
            code = 3
            try:
                design = read(path)
                with quiet():
                    BinTools.Write_s(design.shape, str(brep))
                intent = design.intent.to_json() if design.intent is not None else None
                meta.write_text(json.dumps({"names": design.names, "intent": intent}))
                code = 0
            except ExchangeError as exc:
                meta.write_text(json.dumps({"error": exc.message}))
            except HullcadError as exc:
                meta.write_text(json.dumps({"error": str(exc), "whole": True}))
            except Standard_Failure as exc:  # OCCT's exception on malformed input
                meta.write_text(json.dumps({"error": f"not readable ({exc})"}))
            except BaseException as exc:  # a defect of ours: the parent raises it again
                meta.write_text(json.dumps({"defect": f"{type(exc).__name__}: {exc}"}))
            finally:
                os._exit(code)
        _, status = os.waitpid(pid, 0)
        if os.WIFSIGNALED(status):
            name = signal.Signals(os.WTERMSIG(status)).name
            raise ExchangeError(path, f"the reader crashed on it ({name}): a damaged file")
        if not meta.is_file():
            raise ExchangeError(path, f"the reader stopped with exit status {status}")
        body = json.loads(meta.read_text())
        if "defect" in body:
            raise RuntimeError(f"reading {path} failed: {body['defect']}")
        if "error" in body:
            raise (
                HullcadError(body["error"])
                if "whole" in body
                else ExchangeError(path, body["error"])
            )
        shape = TopoDS_Shape()
        BinTools.Read_s(shape, str(brep))
        shape = require_faces(path, shape)
        intent = from_json(body["intent"]) if body["intent"] is not None else None
        return Design(shape, tuple(body["names"]), intent)


def read_design(path: str | os.PathLike[str]) -> Design:
    """The shape (mm), face names and design intent of an IGES or STEP file; one-line
    errors (ExchangeError) for files that are not readable, damaged or crash the reader."""
    p = checked_path(path)
    return in_child(p, _read) if hasattr(os, "fork") else _read(p)
