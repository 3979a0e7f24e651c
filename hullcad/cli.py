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
def faces(
    network: NetworkArg,
    json_out: Annotated[bool, typer.Option("--json")] = False,
    find_intersections: FindOpt = False,
) -> None:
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


@app.command("partition")
def partition_cmd(
    network: NetworkArg,
    method: Annotated[str, typer.Option(help="split, recursive, ga, joint or exact")] = "exact",
    max_combs: Annotated[int, typer.Option(help="recursive: depth of combinations")] = 3,
    seed: Annotated[int | None, typer.Option(help="face order / GA seed")] = None,
    time_limit: Annotated[float, typer.Option(help="exact: seconds")] = 30.0,
    triangles: Annotated[str, typer.Option(help="split or degenerate")] = "split",
    json_out: Annotated[bool, typer.Option("--json")] = False,
    plot_path: Annotated[Path | None, typer.Option("--plot", help="PNG of the regions")] = None,
    find_intersections: FindOpt = False,
) -> None:
    """Partition the faces into four-sided regions and count the patches."""
    from hullcad.partition import METHODS, partition

    if method not in METHODS:
        raise typer.BadParameter(
            f"{method!r} is not one of {', '.join(METHODS)}", param_hint="--method"
        )
    if triangles not in ("split", "degenerate"):
        raise typer.BadParameter(f"{triangles!r}: split or degenerate", param_hint="--triangles")
    found = faces_of(load(network, find_intersections))
    result = partition(
        found,
        method,
        max_combs=max_combs,
        seed=seed,  # type: ignore[arg-type]
        time_limit=time_limit,
        triangles=triangles,
    )  # type: ignore[arg-type]
    if plot_path is not None:
        from hullcad.plot import plot_layout

        plot_layout(
            found,
            [sorted(r.faces) for r in result.regions],
            plot_path,
            title=f"{network.name}: {method}, {len(result.regions)} regions, "
            f"{result.patches} patches",
            outlines=[r.loop for r in result.regions],
        )
    if json_out:
        _print_json(result.summary())
    else:
        _table(f"{network} ({method})", result.summary())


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
