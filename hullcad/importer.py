"""``hullcad import``: networks from what designers have, by the files' suffixes.

CAD curves (IGES, STEP, Rhino ``.3dm``, DXF) are read exact, brought to one unit, sampled by
the rule of :mod:`hullcad.exchange.wireframe` and assembled by :mod:`hullcad.network.assemble`
(names, chines, crossings). Several CAD files make one network (sections in one, the
centreline and the deck edge in others). An offsets table (``.csv``,
:mod:`hullcad.network.offsets`) is a network on its own.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hullcad.errors import HullcadError, NetworkError
from hullcad.network.model import Network
from hullcad.options import RULES
from hullcad.tolerance import (
    IMPORT_RELATIVE_TOLERANCE,
    MM_PER_UNIT,
    SAMPLE_SAG,
    UNIT_NAMES,
    Unit,
)

CAD_SUFFIXES = {
    ".igs": "IGES",
    ".iges": "IGES",
    ".stp": "STEP",
    ".step": "STEP",
    ".3dm": "Rhino 3DM",
    ".dxf": "DXF",
}
TABLE_SUFFIXES = {".csv": "offsets table (CSV)"}
FORMATS = "IGES (.igs/.iges), STEP (.stp/.step), Rhino (.3dm), DXF (.dxf), offsets (.csv)"


@dataclass(frozen=True)
class Imported:
    """The network and what was read: per file the curves taken and the entities left."""

    network: Network
    files: list[dict[str, Any]] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)

    def summary(self) -> dict[str, Any]:
        net = self.network
        return {
            "files": self.files,
            "units": net.units,
            "tolerance": net.tolerance,
            "polycurves": len(net.polycurves),
            "chines": sum(c.chine for c in net.polycurves),
            "points": net.point_count,
            "crossings": sum(len(x) for c in net.polycurves for x in c.crossings) // 2,
        }


def _unit_of(mm: float) -> Unit | None:
    """The unit of ours that is ``mm`` millimetres, if any."""
    for name, value in MM_PER_UNIT.items():
        if abs(value - mm) <= 1e-9 * value:
            return name  # type: ignore[return-value]
    return None


def _reader(path: Path) -> Callable[[Path], Any]:
    suffix = path.suffix.lower()
    if suffix in (".igs", ".iges"):
        from hullcad.exchange.curve_files import read_iges_curves

        return read_iges_curves
    if suffix in (".stp", ".step"):
        from hullcad.exchange.curve_files import read_step_curves

        return read_step_curves
    if suffix == ".3dm":
        from hullcad.exchange.rhino import read_3dm_curves

        return read_3dm_curves
    if suffix == ".dxf":
        from hullcad.exchange.dxf import read_dxf_curves

        return read_dxf_curves
    raise NetworkError(
        f"unknown file type {suffix or '(none)'}: hullcad import reads {FORMATS}", source=str(path)
    )


def _occt_guarded(path: Path, read: Callable[[Path], Any]) -> Any:
    """``read(path)``, an OCCT failure on the file's content made a one-line error."""
    from OCP.Standard import Standard_Failure

    from hullcad.exchange.read import ExchangeError

    try:
        return read(path)
    except Standard_Failure as exc:
        raise ExchangeError(path, f"OCCT cannot read it: {str(exc).splitlines()[0]}") from None


def import_files(
    paths: Sequence[str | os.PathLike[str]],
    *,
    units: Unit | None = None,
    source_units: Unit | None = None,
    tolerance: float | None = None,
    chines: Sequence[str] = (),
) -> Imported:
    """The network of the curves in ``paths`` (CAD files), or of one offsets table.

    ``units``: of the network (default: the first file's, or M when it is none of ours);
    ``source_units``: of files that declare none; ``tolerance`` in ``units`` (default
    ``IMPORT_RELATIVE_TOLERANCE`` of the curves' bounding-box diagonal).
    """
    files = [Path(p) for p in paths]
    if not files:
        raise HullcadError("hullcad import: no input file")
    for unit in (units, source_units):
        if unit is not None and unit not in MM_PER_UNIT:
            raise HullcadError(f"unknown unit {unit!r} ({UNIT_NAMES})")
    problem = RULES["tolerance"].problem(tolerance)
    if problem is not None:
        raise HullcadError(f"--tolerance {problem}")
    tables = [f for f in files if f.suffix.lower() in TABLE_SUFFIXES]
    if tables:
        if len(files) > 1:
            raise NetworkError(
                "an offsets table is a network on its own: import it alone", source=str(tables[0])
            )
        from hullcad.network.offsets import read_offsets

        network = read_offsets(files[0], units=units, tolerance=tolerance)
        return Imported(network, [{"file": str(files[0]), "kind": "offsets table"}])
    return _import_cad(files, units, source_units, tolerance, chines)


def _import_cad(
    files: list[Path],
    units: Unit | None,
    source_units: Unit | None,
    tolerance: float | None,
    chines: Sequence[str],
) -> Imported:
    from hullcad.exchange.wireframe import in_units, rough_points, sample
    from hullcad.network.assemble import SampledCurve, assemble

    frames = [_occt_guarded(f, _reader(f)) for f in files]
    file_mm = []
    for frame in frames:
        mm = frame.file_mm
        if mm is None:
            if source_units is None:
                raise NetworkError(
                    f"declares no length unit: give --source-units ({UNIT_NAMES})",
                    source=frame.source,
                )
            mm = MM_PER_UNIT[source_units]
        file_mm.append(mm)
    out: Unit = units or _unit_of(file_mm[0]) or "M"
    scaled = [
        [in_units(c, mm / MM_PER_UNIT[out]) for c in frame.curves]
        for frame, mm in zip(frames, file_mm, strict=True)
    ]
    rough = np.vstack([rough_points(c) for curves in scaled for c in curves])
    diagonal = float(np.linalg.norm(np.ptp(rough, axis=0)))
    if not np.isfinite(diagonal) or diagonal <= 0:
        raise NetworkError("the curves span no length", source=frames[0].source)
    tol = tolerance if tolerance is not None else IMPORT_RELATIVE_TOLERANCE * diagonal
    sampled = []
    for frame, curves in zip(frames, scaled, strict=True):
        for curve in curves:
            points, knuckles = _occt_guarded(
                Path(frame.source), lambda _, c=curve: sample(c, SAMPLE_SAG * tol, 2.0 * tol)
            )
            sampled.append(
                SampledCurve(curve.name, curve.layer, points, knuckles, frame.source, curve.where)
            )
    network, warnings = assemble(
        sampled, units=out, tolerance=tol, chines=chines, source=frames[0].source
    )
    summary = [
        {
            "file": frame.source,
            "kind": CAD_SUFFIXES[Path(frame.source).suffix.lower()],
            "unit_mm": mm,
            "curves": len(frame.curves),
            "skipped": frame.skipped,
        }
        for frame, mm in zip(frames, file_mm, strict=True)
    ]
    return Imported(network, summary, warnings)
