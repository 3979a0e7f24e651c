"""Benchmark: seconds of ``check_file`` per fixture, on its IGES and STEP; table and JSON.

Each fixture (every ``fixtures/*.hcn`` that is not a tiny one, or those named by ``--hulls``)
is converted once and written to a temporary folder; then ``check_file`` runs on the IGES and
the STEP, with the network and without (then the file's design intent says which edges are
sharp), best of ``--repeat``. The STEP report with the network goes into the JSON as well,
and whether both files pass the strict gate without it.

Usage: ``python scripts/bench_check.py [--hulls NAME ...] [--repeat N] [--json PATH]``.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from benchout import save
from rich.console import Console
from rich.table import Table

from hullcad.check.file_check import check_file
from hullcad.convert import convert, write
from hullcad.errors import HullcadError
from hullcad.network import Network, read_network

ROOT = Path(__file__).resolve().parent.parent
FIXTURES = ROOT / "fixtures"


def default_hulls() -> list[str]:
    """Every fixture network that is not a tiny one."""
    return sorted(p.stem for p in FIXTURES.glob("*.hcn") if not p.stem.startswith("tiny"))


def best_seconds(path: Path, network: Network | None, repeat: int) -> float:
    """The fastest of ``repeat`` runs of ``check_file``."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        check_file(path, network)
        best = min(best, time.perf_counter() - t0)
    return round(best, 3)


def bench(name: str, repeat: int) -> dict[str, object]:
    """Seconds per check of one fixture's files, and its STEP report with the network (or
    the error that stopped the fixture being converted, written or checked)."""
    try:
        return _bench(name, repeat)
    except (HullcadError, ValueError) as exc:
        return {"fixture": name, "error": f"{type(exc).__name__}: {exc}"}


def _bench(name: str, repeat: int) -> dict[str, object]:
    network = read_network(FIXTURES / f"{name}.hcn")
    t0 = time.perf_counter()
    conversion = convert(network)
    row: dict[str, object] = {
        "fixture": name,
        "patches": conversion.report["patches"],
        "convert_s": round(time.perf_counter() - t0, 3),
    }
    with tempfile.TemporaryDirectory() as tmp:
        files = {"iges": Path(tmp) / "hull.igs", "step": Path(tmp) / "hull.stp"}
        write(conversion, **files)
        for kind, path in files.items():
            row[f"{kind}_network_s"] = best_seconds(path, network, repeat)
            row[f"{kind}_alone_s"] = best_seconds(path, None, repeat)
        row["report"] = check_file(files["step"], network).as_dict()
        # without the network the file's design intent decides which edges are sharp
        row["passed_alone"] = all(check_file(p).passed for p in files.values())
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--json", type=Path, default=ROOT / "bench-results" / "check.json")
    parser.add_argument("--hulls", nargs="*", default=None, help="fixture names (no .hcn)")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    hulls = args.hulls or default_hulls()
    missing = [h for h in hulls if not (FIXTURES / f"{h}.hcn").is_file()]
    if missing:
        parser.error(f"no fixture for {', '.join(missing)}")
    rows = [bench(name, args.repeat) for name in hulls]
    keys = ["fixture", "patches", "convert_s"]
    keys += [f"{k}_{m}_s" for k in ("iges", "step") for m in ("network", "alone")]
    figures = ["max_gap_mm", "g1_smooth_max_deg", "network_max_mm", "passed"]
    keys_after = ["passed_alone"]
    table = Table(title=f"check_file: seconds (best of {args.repeat}); STEP figures")
    for key in keys + figures + keys_after:
        table.add_column(key, justify="right")
    for row in rows:
        if "error" in row:
            table.add_row(str(row["fixture"]), f"error: {row['error']}")
            continue
        report = row["report"]
        assert isinstance(report, dict)
        cells = [str(row[k]) for k in keys]
        cells += [
            f"{report[k]:.3g}" if isinstance(report[k], float) else str(report[k]) for k in figures
        ]
        table.add_row(*cells, *(str(row[k]) for k in keys_after))
    Console(width=200).print(table)
    save(args.json, {"repeat": args.repeat, "rows": rows})


if __name__ == "__main__":
    main()
