"""What every command shares: the typer app, its console, option types, reading a network,
and printing and writing results."""

from __future__ import annotations

import sys
from importlib import resources
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.table import Table

from hullcad import __version__
from hullcad.cli_support import (
    rule,
)
from hullcad.network import Network, read_network
from hullcad.outputs import FIGURES, Output, output
from hullcad.partition import METHODS

app = typer.Typer(
    add_completion=False,
    pretty_exceptions_enable=False,
    no_args_is_help=True,
    rich_markup_mode="markdown",
    help="Hull curve networks to four-sided B-spline patches, IGES and STEP.",
)
console = Console()
#: path options are checked by hullcad itself (one line, naming the file), not by click
NetworkArg = Annotated[
    Path, typer.Argument(help="network file (.hcn or .json)", readable=False, metavar="NETWORK")
]
FindOpt = Annotated[
    bool, typer.Option("--find-intersections", help="find untagged crossings geometrically")
]
JsonOpt = Annotated[bool, typer.Option("--json", help="print the figures as JSON on stdout")]
PlotOpt = Annotated[
    Path | None,
    typer.Option("--plot", help="picture to write (.png, .pdf or .svg)", readable=False),
]
MethodOpt = Annotated[
    str,
    typer.Option(
        help=", ".join(METHODS[:-1]) + " or " + METHODS[-1],
        callback=rule("method"),
    ),
]
TimeLimitOpt = Annotated[float, typer.Option(help="exact: seconds", callback=rule("time_limit"))]
FitTolOpt = Annotated[
    float,
    typer.Option(
        help="every network point and curve sample within this (mm)",
        callback=rule("fit_tol_mm"),
    ),
]
MaxPolesOpt = Annotated[
    int, typer.Option(help="poles one patch may have at most", callback=rule("max_poles"))
]
FitLimitsOpt = Annotated[
    bool,
    typer.Option(
        help="exact: a region whose patch misses --fit-tol-mm within --max-poles (or "
        "folds) is not one patch; the layout is solved again without it"
    ),
]
TrianglesOpt = Annotated[str, typer.Option(help="split or degenerate", callback=rule("triangles"))]


def _version(value: bool) -> None:
    if value:
        sys.stdout.write(f"hullcad {__version__}\n")
        raise typer.Exit()


@app.callback()
def _main(
    version: Annotated[
        bool,
        typer.Option(
            "--version", callback=_version, is_eager=True, help="print the version and exit"
        ),
    ] = False,
) -> None:
    """Hull curve networks to four-sided B-spline patches, IGES and STEP."""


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


def figure(option: str, path: Path | None) -> Output | None:
    return None if path is None else output(option, path, FIGURES)


def print_json(data: dict[str, Any]) -> None:
    from hullcad.finite import dumps

    sys.stdout.write(dumps(data) + "\n")


def table(title: str, rows: dict[str, Any]) -> None:
    table = Table(title=title, show_header=False)
    for key, value in rows.items():
        table.add_row(key, str(value))
    console.print(table)


def exit_on_gate(source: Path, report: dict[str, Any]) -> None:
    """Exit 4, each failing figure on a line of stderr, when the result fails its gate."""
    failures = report["gate_failures"]
    if failures:
        for line in failures:
            sys.stderr.write(f"hullcad: {source}: fails the {report['gate']} gate: {line}\n")
        raise typer.Exit(4)


def staged(tmp: dict[Path, Path], path: Path | None) -> Path | None:
    return None if path is None else tmp[path]
