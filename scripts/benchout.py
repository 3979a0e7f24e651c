"""What every benchmark does at the end: print a table and write its JSON with the machine."""

from __future__ import annotations

import json
import platform
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.table import Table


def print_table(title: str, keys: Sequence[str], rows: Sequence[dict[str, Any]]) -> None:
    """One row per benchmark row, the given keys as right-aligned columns."""
    table = Table(title=title)
    for key in keys:
        table.add_column(key, justify="right")
    for row in rows:
        table.add_row(*(str(row.get(k, "")) for k in keys))
    Console(width=200).print(table)


def save(path: Path, body: dict[str, Any]) -> None:
    """Write ``body`` with the machine it ran on as JSON, and say where."""
    machine = f"{platform.machine()}, {platform.node()}, Python {platform.python_version()}"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"machine": machine, **body}, indent=2) + "\n")
    print(f"machine: {machine}; JSON: {path}")
