"""Read and write network files by their suffix: ``.hcn`` text or ``.json``."""

from __future__ import annotations

import os
from pathlib import Path

from hullcad.atomic import write_text
from hullcad.errors import NetworkError
from hullcad.network.hcn import format_hcn, parse_hcn
from hullcad.network.jsonio import format_json, parse_json
from hullcad.network.model import Network


def read_text(path: str | os.PathLike[str]) -> str:
    """The file's text; empty, binary or unreadable files raise :class:`NetworkError`."""
    source = str(path)
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise NetworkError(f"cannot read: {exc.strerror}", source=source) from None
    if not data.strip():
        raise NetworkError("empty file", source=source)
    if b"\x00" in data:
        raise NetworkError("binary file, not network text", source=source)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise NetworkError("binary file: not UTF-8 text", source=source, line=line) from None


def read_network(path: str | os.PathLike[str]) -> Network:
    """Read a ``.hcn`` or ``.json`` network file."""
    text = read_text(path)
    if str(path).lower().endswith(".json"):
        return parse_json(text, str(path))
    return parse_hcn(text, str(path))


def write_network(network: Network, path: str | os.PathLike[str], header: str = "") -> None:
    """Write a network atomically, as JSON for ``.json`` and as ``.hcn`` otherwise."""
    if str(path).lower().endswith(".json"):
        write_text(path, format_json(network))
    else:
        write_text(path, format_hcn(network, header))
