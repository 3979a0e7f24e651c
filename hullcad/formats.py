"""Which files each command reads, told by their names and first bytes.

A network command (faces, plot, partition, convert, ...) reads ``.hcn`` and ``.json``
networks; ``hullcad check`` and ``hexmesh`` read IGES, STEP and BREP shapes; ``hullcad
import`` turns IGES, STEP, 3DM and DXF curves and CSV offsets tables into a network. A file
given to the wrong command, or named with an extension that is not its format's, gets one line
saying what it looks like, which formats are read and which command takes it.
"""

from __future__ import annotations

import codecs
import os
from pathlib import Path

from hullcad.errors import HullcadError

NETWORK_FORMATS = {".hcn": "hcn", ".json": "JSON"}
#: the suffixes of network files
NETWORK_SUFFIXES = tuple(NETWORK_FORMATS)
SHAPE_FORMATS = {
    ".igs": "IGES",
    ".iges": "IGES",
    ".stp": "STEP",
    ".step": "STEP",
    ".brep": "BREP",
    ".brp": "BREP",
}
IMPORT_FORMATS = {
    ".igs": "IGES",
    ".iges": "IGES",
    ".stp": "STEP",
    ".step": "STEP",
    ".3dm": "3DM",
    ".dxf": "DXF",
    ".csv": "CSV",
}
#: what each kind of file is, for messages
DESCRIPTIONS = {
    "hcn": ".hcn network text",
    "JSON": "JSON text",
    "IGES": "an IGES file",
    "STEP": "a STEP file",
    "BREP": "an OCCT BREP file",
    "3DM": "a Rhino 3DM file",
    "DXF": "a DXF file",
    "CSV": "a CSV table",
}
WHO_READS = (
    "network commands read .hcn and .json; `hullcad import` takes .igs .iges .stp .step .3dm "
    ".dxf .csv curves and offsets tables; `hullcad check` and `hexmesh` take .igs .iges .stp "
    ".step .brep shapes"
)
#: bytes of a file looked at to tell its format
HEAD_BYTES = 4096


def head_of(path: str | os.PathLike[str]) -> bytes:
    """The first :data:`HEAD_BYTES` of a file, or nothing when it cannot be read."""
    try:
        with open(path, "rb") as f:
            return f.read(HEAD_BYTES)
    except OSError:
        return b""


def _head_text(head: bytes) -> str:
    for bom, codec in ((codecs.BOM_UTF16_LE, "utf-16-le"), (codecs.BOM_UTF16_BE, "utf-16-be")):
        if head.startswith(bom):
            return head[len(bom) :].decode(codec, errors="ignore")
    return head.removeprefix(codecs.BOM_UTF8).decode("utf-8", errors="ignore")


def sniff(head: bytes) -> str | None:
    """The format the first bytes of a file show (a key of :data:`DESCRIPTIONS`), if any."""
    if head.startswith(b"3D Geometry File Format"):
        return "3DM"
    text = _head_text(head)
    stripped = text.lstrip()
    if stripped.startswith("ISO-10303-21"):
        return "STEP"
    if stripped.startswith(("DBRep_DrawableShape", "CASCADE Topology")):
        return "BREP"
    if stripped.startswith(("{", "[")):
        return "JSON"
    lines = text.splitlines()
    first = lines[0] if lines else ""
    if len(first) >= 73 and first[72] in "SG" and first[73:80].strip().isdigit():
        return "IGES"
    if [line.strip() for line in lines[:2]] == ["0", "SECTION"]:
        return "DXF"
    for line in lines:
        tokens = line.split("#", 1)[0].split()
        if tokens:
            return "hcn" if tokens[:2] == ["HULLCAD", "NETWORK"] else None
    return None


def _unknown(suffix: str, looks: str | None) -> str:
    seen = f" (it looks like {DESCRIPTIONS[looks]})" if looks else ""
    return f"unknown extension {suffix or '(none)'!r}{seen}; {WHO_READS}"


def _mismatch(expected: str, looks: str | None) -> str | None:
    """Why a file named as ``expected`` is not read, when its content shows another format."""
    if looks is None or looks == expected:
        return None
    return f"{DESCRIPTIONS[looks]}, not {DESCRIPTIONS[expected]}; {WHO_READS}"


def network_problem(path: str | os.PathLike[str]) -> str | None:
    """Why a network command cannot read ``path`` as a network, or None when it can try."""
    suffix, looks = Path(path).suffix.lower(), sniff(head_of(path))
    if suffix in NETWORK_FORMATS:
        return _mismatch(NETWORK_FORMATS[suffix], looks)
    kind = IMPORT_FORMATS.get(suffix) or SHAPE_FORMATS.get(suffix)
    if kind is not None:
        return f"{DESCRIPTIONS[kind]} is not a network; {WHO_READS}"
    return _unknown(suffix, looks)


def shape_problem(path: str | os.PathLike[str], *, networks: bool = False) -> str | None:
    """Why ``hullcad check`` (or ``hexmesh``, with ``networks``) cannot read ``path``, or None."""
    suffix, looks = Path(path).suffix.lower(), sniff(head_of(path))
    if suffix in SHAPE_FORMATS:
        return _mismatch(SHAPE_FORMATS[suffix], looks)
    if suffix in NETWORK_FORMATS:
        if networks:
            return network_problem(path)
        return f"a network, not a shape (`hullcad convert` makes one); {WHO_READS}"
    if suffix in IMPORT_FORMATS:
        return f"{DESCRIPTIONS[IMPORT_FORMATS[suffix]]} is not a shape; {WHO_READS}"
    return _unknown(suffix, looks)


class InputError(HullcadError):
    """An input file a command does not read, as one line naming it."""

    def __init__(self, path: str | os.PathLike[str], message: str) -> None:
        super().__init__(f"{path}: {message}")


def require_shape(path: Path, *, networks: bool = False) -> None:
    """Refuse, as one line, a file that ``hullcad check`` (or ``hexmesh``, with ``networks``)
    does not read: a folder, a device, an unreadable file or another format."""
    if path.is_dir():
        raise InputError(path, "is a folder, not a file")
    problem = shape_problem(path, networks=networks)
    if problem is not None:
        raise InputError(path, problem)
    if path.exists() and not path.is_file():
        raise InputError(path, "not a regular file (a device or a pipe)")
    if path.exists():
        try:
            with open(path, "rb"):
                pass
        except OSError as exc:
            raise InputError(path, f"cannot read: {exc.strerror or exc}") from None
