"""Benchmark: hexagonal meshing per hull at s = L/100, before and after SOM; and a hull meshed
into about 100k cells, timed. Table and JSON.

Hulls are fixture names (converted once, the STEP cached in ``--cache``) or STEP/IGES/BREP
paths. L is the shell's length (x extent). Cells per second count the meshing only (lattice,
stitching, honeycomb), not reading or converting.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

from benchout import print_table, save

from hullcad.errors import HullcadError
from hullcad.exchange import read_shape, write_step
from hullcad.mesh import expected_cells, hexagonal, quality, som
from hullcad.mesh.geometry import ShellGeometry
from hullcad.mesh.source import shell_of

ROOT = Path(__file__).resolve().parent.parent
HULLS = ("wigley", "type_a", "series60_cb070", "type_b")
FIGURES = ("hexagon_share", "edge_cv", "angle_p95_deg", "area_cv")


def load(name: str, cache: Path) -> tuple[object, float]:
    """The shell of a fixture (STEP cached) or a file, and the seconds it took to get it."""
    t0 = time.perf_counter()
    path = Path(name)
    if path.suffix:
        shape = shell_of(read_shape(path))
    else:
        step = cache / f"{name}.stp"
        if step.exists():
            shape = shell_of(read_shape(step))
        else:
            from hullcad.convert import convert
            from hullcad.network import read_network

            network = read_network(ROOT / "fixtures" / f"{name}.hcn")
            shape = convert(network).shape
            write_step(shape, step, network.units)
    return shape, round(time.perf_counter() - t0, 2)


def length(shape: object) -> float:
    from OCP.Bnd import Bnd_Box
    from OCP.BRepBndLib import BRepBndLib

    box = Bnd_Box()
    BRepBndLib.Add_s(shape, box)
    return box.CornerMax().X() - box.CornerMin().X()


def bench(name: str, shape: object, size: float, relax: bool = True) -> dict[str, object]:
    """One row: cells, meshing seconds and rate, figures before and (with ``relax``) after."""
    row: dict[str, object] = {"hull": Path(name).stem, "size": round(size, 5)}
    t0 = time.perf_counter()
    try:
        mesh = hexagonal(shape, size)
    except HullcadError as exc:
        row["error"] = str(exc)
        return row
    seconds = time.perf_counter() - t0
    before = quality(mesh)
    row.update(
        faces=len(mesh.geometry.faces),
        cells=mesh.cell_count,
        interior=before.interior_cells,
        mesh_s=round(seconds, 2),
        cells_per_s=round(mesh.cell_count / seconds),
    )
    row.update({f"{k}_0": round(getattr(before, k), 4) for k in FIGURES})
    if relax:
        t1 = time.perf_counter()
        relaxed = som(mesh)
        row["som_s"] = round(time.perf_counter() - t1, 2)
        after = quality(relaxed)
        row.update({k: round(getattr(after, k), 4) for k in FIGURES})
        row["before"] = before.as_dict()
        row["after"] = after.as_dict()
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("hulls", nargs="*", default=list(HULLS), help="fixture names or files")
    parser.add_argument("--json", type=Path, default=ROOT / "bench-results" / "mesh.json")
    parser.add_argument("--cache", type=Path, default=Path("/tmp/hullcad-bench-mesh"))
    parser.add_argument("--big", type=int, default=100_000, help="cells of the timed case")
    parser.add_argument("--big-hull", default="wigley")
    parser.add_argument("--big-som", action="store_true", help="time the SOM on it too")
    args = parser.parse_args()
    args.cache.mkdir(parents=True, exist_ok=True)
    rows = []
    for name in args.hulls:
        shape, load_s = load(name, args.cache)
        row = bench(name, shape, length(shape) / 100)
        row["load_s"] = load_s
        rows.append(row)
        print(row.get("error", f"{name}: {row.get('cells')} cells"), flush=True)
    big_rows = []
    if args.big:
        shape, _ = load(args.big_hull, args.cache)
        at_one = expected_cells(ShellGeometry(shape), 1.0)
        size = math.sqrt(at_one / args.big)
        big_rows.append(bench(args.big_hull, shape, size, relax=args.big_som))
    keys = [
        "hull",
        "faces",
        "size",
        "cells",
        "interior",
        "mesh_s",
        "cells_per_s",
        *(f"{k}_0" for k in FIGURES),
        "som_s",
        *FIGURES,
    ]
    print_table("hexagonal mesh at s = L/100: figures before (_0) and after SOM", keys, rows)
    for row in rows:
        if "error" in row:
            print(f"{row['hull']}: {row['error']}")
    if big_rows:
        print_table(f"about {args.big} cells", keys, big_rows)
    save(args.json, {"rows": rows, "big": big_rows})


if __name__ == "__main__":
    main()
