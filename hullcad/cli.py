"""The ``hullcad`` command line: a thin layer over the pipeline's functions.

Every :class:`~hullcad.errors.HullcadError` becomes one line on stderr and exit code 2.
"""

from __future__ import annotations

import json
import sys
from importlib import resources
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.table import Table

from hullcad.errors import HullcadError
from hullcad.network import Faces, Network, faces_of, read_network
from hullcad.network.summary import faces_summary

app = typer.Typer(
    add_completion=False,
    pretty_exceptions_enable=False,
    no_args_is_help=True,
    help="Hull curve networks to four-sided B-spline patches, IGES and STEP.",
)
console = Console()

NetworkArg = Annotated[Path, typer.Argument(help="network file (.hcn or .json)")]
FindOpt = Annotated[
    bool, typer.Option("--find-intersections", help="find untagged crossings geometrically")
]


def load(path: Path, find_intersections: bool = False) -> Network:
    """Read a network, completing untagged crossings when asked."""
    network = read_network(path)
    if find_intersections:
        from hullcad.network.intersect import find_intersections as complete

        network = complete(network)
    return network


def default_hull() -> Path:
    """The hull shipped inside the package (the Type A fixture)."""
    return Path(str(resources.files("hullcad") / "data" / "type_a.hcn"))


def _print_json(data: dict[str, Any]) -> None:
    sys.stdout.write(json.dumps(data, indent=2) + "\n")


def _table(title: str, rows: dict[str, Any]) -> None:
    table = Table(title=title, show_header=False)
    for key, value in rows.items():
        table.add_row(key, str(value))
    console.print(table)


@app.command()
def faces(network: NetworkArg, json_out: Annotated[bool, typer.Option("--json")] = False,
          find_intersections: FindOpt = False) -> None:
    """Polycurves, nodes, edges, faces, removable edges and faces by side count."""
    summary = faces_summary(faces_of(load(network, find_intersections)))
    if json_out:
        _print_json(summary)
    else:
        _table(f"{network}", summary)


@app.command()
def plot(
    network: NetworkArg,
    output: Annotated[Path, typer.Option("-o", "--output", help="PNG to write")],
    find_intersections: FindOpt = False,
) -> None:
    """Draw the network: faces coloured, chines bold, a 3D view and a body plan."""
    from hullcad.plot import plot_layout

    found = faces_of(load(network, find_intersections))
    plot_layout(found, None, output, title=f"{network.name}: {len(found)} faces")


def run_demo(out: Path) -> dict[str, Any]:
    """The main job on the embedded default hull: faces, pictures and reports in ``out``."""
    from hullcad.atomic import write_text
    from hullcad.plot import plot_layout

    found: Faces = faces_of(read_network(default_hull()))
    summary = faces_summary(found)
    out.mkdir(parents=True, exist_ok=True)
    write_text(out / "faces.json", json.dumps(summary, indent=2) + "\n")
    plot_layout(found, None, out / "network.png", title=f"default hull: {len(found)} faces")
    return summary


@app.command()
def demo(
    out: Annotated[Path, typer.Option("-o", "--out", help="folder to write")] = Path(
        "hullcad-demo"
    ),
) -> None:
    """Run the pipeline on the embedded default hull into ./hullcad-demo/."""
    summary = run_demo(out)
    _table(f"default hull -> {out}/", summary)


def main() -> None:
    """Entry point: run the app, turning hullcad errors into one line and exit code 2."""
    try:
        app()
    except HullcadError as exc:
        sys.stderr.write(f"hullcad: {exc}\n")
        sys.exit(2)
