"""Read IGES, STEP and BREP files back, and the pieces every exchange module shares.

Shared here: :class:`ExchangeError`, the ``Unit`` of a file, :func:`quiet` (OCCT's messenger
prints to stdout) and :func:`static_values` (OCCT's global translation parameters, restored
afterwards). Every reader checks the reader's status before going on (OCCT crashes when a
failed read is transferred), that STEP and IGES files end with their closing record (a
truncated file can otherwise still give some faces) and that at least one face came back.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from pathlib import Path

from OCP.BRep import BRep_Builder
from OCP.BRepTools import BRepTools
from OCP.collections import (
    IndexedMap_TopoDS_Shape_TopTools_ShapeMapHasher,
    Sequence_TCollection_AsciiString,
)
from OCP.IFSelect import IFSelect_ReturnStatus
from OCP.IGESControl import IGESControl_Reader
from OCP.Interface import Interface_Static
from OCP.Message import Message
from OCP.STEPControl import STEPControl_Reader
from OCP.TDataStd import TDataStd_Name
from OCP.TDF import TDF_Label
from OCP.TopAbs import TopAbs_FACE
from OCP.TopExp import TopExp
from OCP.TopoDS import TopoDS_Shape

from hullcad.errors import HullcadError
from hullcad.tolerance import Unit, mm_per_unit

#: ``write.step.unit`` and ``write.iges.unit`` for each model unit (OCCT spells the inch out)
OCCT_UNITS: dict[str, str] = {"M": "M", "MM": "MM", "FT": "FT", "IN": "INCH"}
# length unit names as STEPControl_Reader.FileUnits reports them, in millimetres
_STEP_UNIT_MM: dict[str, float] = {
    "metre": 1000.0,
    "millimetre": 1.0,
    "centimetre": 10.0,
    "decimetre": 100.0,
    "kilometre": 1.0e6,
    "micrometre": 1.0e-3,
    "inch": 25.4,
    "foot": 304.8,
}
STEP_SUFFIXES = (".stp", ".step")
IGES_SUFFIXES = (".igs", ".iges")
BREP_SUFFIXES = (".brep", ".brp")


class ExchangeError(HullcadError):
    """A file that cannot be read or written, as one line naming the file."""

    def __init__(self, path: str | os.PathLike[str], message: str) -> None:
        super().__init__(f"{path}: {message}")
        self.path = str(path)
        self.message = message


@contextlib.contextmanager
def quiet() -> Iterator[None]:
    """Silence OCCT's default messenger (transfer statistics, parser errors) in the block."""
    messenger = Message.DefaultMessenger_s()
    printers = list(messenger.Printers())
    for printer in printers:
        messenger.RemovePrinter(printer)
    try:
        yield
    finally:
        for printer in printers:
            messenger.AddPrinter(printer)


@contextlib.contextmanager
def static_values(values: dict[str, str | int]) -> Iterator[None]:
    """Set OCCT ``Interface_Static`` parameters for the block, then restore them."""
    saved: dict[str, str | int] = {}
    try:
        for name, value in values.items():
            if isinstance(value, int):
                saved[name] = Interface_Static.IVal_s(name)
                ok = Interface_Static.SetIVal_s(name, value)
            else:
                saved[name] = Interface_Static.CVal_s(name)
                ok = Interface_Static.SetCVal_s(name, value)
            if not ok:
                raise ValueError(f"OCCT refused parameter {name}={value!r}")
        yield
    finally:
        for name, value in saved.items():
            if isinstance(value, int):
                Interface_Static.SetIVal_s(name, value)
            else:
                Interface_Static.SetCVal_s(name, value)


def face_count(shape: TopoDS_Shape) -> int:
    """Distinct faces in ``shape``."""
    faces = IndexedMap_TopoDS_Shape_TopTools_ShapeMapHasher()
    TopExp.MapShapes_s(shape, TopAbs_FACE, faces)
    return faces.Extent()


def checked_path(path: str | os.PathLike[str]) -> Path:
    """``path`` as a Path, which must be a non-empty file."""
    p = Path(path)
    if not p.is_file():
        raise ExchangeError(p, "no such file")
    if p.stat().st_size == 0:
        raise ExchangeError(p, "empty file")
    return p


def _tail(path: Path, size: int = 512) -> str:
    """The last non-blank characters of ``path``, at most ``size`` bytes of them."""
    with path.open("rb") as f:
        f.seek(max(0, path.stat().st_size - size))
        return f.read().decode("latin-1").rstrip()


def check_step_end(path: Path) -> None:
    """A STEP file must close with ``END-ISO-10303-21;``."""
    if not _tail(path).upper().endswith("END-ISO-10303-21;"):
        raise ExchangeError(path, "STEP file is truncated (no END-ISO-10303-21;)")


def check_iges_end(path: Path) -> None:
    """An IGES file must close with its terminate record (``T`` in column 73)."""
    tail = _tail(path)
    last = tail.splitlines()[-1] if tail else ""
    if len(last) < 73 or last[72] != "T":
        raise ExchangeError(path, "IGES file is truncated (no terminate section)")


def require_faces(path: Path, shape: TopoDS_Shape | None) -> TopoDS_Shape:
    """``shape``, which must have a face."""
    if shape is None or shape.IsNull() or face_count(shape) == 0:
        raise ExchangeError(path, "no faces in file")
    return shape


def is_done(status: IFSelect_ReturnStatus) -> bool:
    """Whether an OCCT reader status means success."""
    return status == IFSelect_ReturnStatus.IFSelect_RetDone


def step_file_mm(reader: STEPControl_Reader) -> float | None:
    """Millimetres in the length unit the STEP file declares, if known."""
    lengths = Sequence_TCollection_AsciiString()
    angles = Sequence_TCollection_AsciiString()
    solid = Sequence_TCollection_AsciiString()
    reader.FileUnits(lengths, angles, solid)
    names = {lengths.Value(i).ToCString().lower() for i in range(1, lengths.Length() + 1)}
    known = {_STEP_UNIT_MM[n] for n in names if n in _STEP_UNIT_MM}
    return known.pop() if len(known) == 1 else None


def open_step(path: Path) -> STEPControl_Reader:
    """A reader holding the (complete) STEP file, not yet transferred."""
    check_step_end(path)
    reader = STEPControl_Reader()
    with quiet():
        if not is_done(reader.ReadFile(str(path))):
            raise ExchangeError(path, "not a readable STEP file")
    return reader


def read_step(path: str | os.PathLike[str], units: Unit | None = None) -> TopoDS_Shape:
    """The shape in a STEP file, in ``units`` (default: the unit the file declares)."""
    p = checked_path(path)
    reader = open_step(p)
    with quiet():
        mm = mm_per_unit(units) if units else step_file_mm(reader)
        if mm is not None:
            reader.SetSystemLengthUnit(mm)
        if reader.TransferRoots() == 0:
            raise ExchangeError(p, "STEP file has no shape to transfer")
        return require_faces(p, reader.OneShape())


def open_iges(
    path: Path, cascade_mm: float | None = None, *, trust_records: bool = False
) -> IGESControl_Reader:
    """A reader holding the (complete) IGES file, its records checked first unless trusted
    (:mod:`iges_records`: OCCT's reader trusts them, and may crash), its model to come out
    in ``cascade_mm`` millimetres per unit (default: the file's own unit)."""
    from hullcad.exchange.iges_records import check_iges_records  # it imports this module

    check_iges_end(path)
    if not trust_records:
        check_iges_records(path)
    reader = IGESControl_Reader()
    with quiet():
        if not is_done(reader.ReadFile(str(path))):
            raise ExchangeError(path, "not a readable IGES file")
    model = reader.IGESModel()
    section = model.GlobalSection()
    section.SetCascadeUnit(cascade_mm or section.UnitValue())
    model.SetGlobalSection(section)
    return reader


def read_iges(path: str | os.PathLike[str], units: Unit | None = None) -> TopoDS_Shape:
    """The shape in an IGES file, in ``units`` (default: the unit the file declares)."""
    p = checked_path(path)
    return require_faces(p, transferred_iges(p, mm_per_unit(units) if units else None).OneShape())


def transferred_iges(
    path: Path, mm: float | None, *, trust_records: bool = False
) -> IGESControl_Reader:
    """An IGES reader that has read and transferred ``path``, in a unit of ``mm``
    millimetres (None: the unit the file declares); see :func:`open_iges`."""
    reader = open_iges(path, mm, trust_records=trust_records)
    with quiet():
        if reader.TransferRoots() == 0:
            raise ExchangeError(path, "IGES file has no shape to transfer")
    return reader


def read_brep(path: str | os.PathLike[str]) -> TopoDS_Shape:
    """The shape in an OCCT BREP file (no units: the numbers as written)."""
    p = checked_path(path)
    shape = TopoDS_Shape()
    with quiet():
        try:
            ok = BRepTools.Read_s(shape, str(p), BRep_Builder())
        except Exception as exc:  # OCCT raises Standard_Failure on malformed input
            raise ExchangeError(p, f"not a readable BREP file ({exc})") from None
    if not ok:
        raise ExchangeError(p, "not a readable BREP file")
    return require_faces(p, shape)


def read_shape(path: str | os.PathLike[str], units: Unit | None = None) -> TopoDS_Shape:
    """The shape in a ``.igs/.iges/.stp/.step/.brep`` file; ``units`` as in the readers."""
    suffix = Path(path).suffix.lower()
    if suffix in STEP_SUFFIXES:
        return read_step(path, units)
    if suffix in IGES_SUFFIXES:
        return read_iges(path, units)
    if suffix in BREP_SUFFIXES:
        return read_brep(path)
    raise ExchangeError(path, f"unknown file type {suffix or '(none)'}")


def label_name(label: TDF_Label) -> str:
    """The ``TDataStd_Name`` of an XCAF label, or "" if it has none."""
    name = TDataStd_Name()
    return name.Get().ToExtString() if label.FindAttribute(TDataStd_Name.GetID_s(), name) else ""


def read_names(path: str | os.PathLike[str]) -> list[str]:
    """Names of the faces in a STEP (XCAF sub-shape labels, or one part per face) or IGES
    (the faces' entity names) file, the faces that have one."""
    from hullcad.exchange.design import read_design  # it reads through this module

    return [name for name in read_design(path).names if name]
