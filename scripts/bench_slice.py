"""Benchmark: ``slice`` sweep over stations x waterlines x buttocks on real and fixture hulls.

For every hull and every combination of 5..61 stations, 3..15 waterlines and 0..7 buttocks
(45 combinations), the surface is sliced, the faces are found (Euler's count and simple
orbits are checked by the face finder) and every crossing is checked tagged on both curves
(``find_intersections`` adds nothing); with ``--convert`` the lines plan is converted too
(exit state and patches reported, not worked around). Hulls: the public ones listed in
``/work/public-data/INDEX.md`` when present (``--data``), and a fixture hull's surface written
to STEP here, and the shells ``convert`` makes of fixture lines plans (type_a, Series 60) as
BREP. Prints a table, writes ``bench-results/slice.json`` (``--out``).
"""

from __future__ import annotations

import argparse
import itertools
import sys
import tempfile
import time
from pathlib import Path

from benchout import print_table, save

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from hullcad.exchange.hull import load_hull  # noqa: E402
from hullcad.network import faces_of  # noqa: E402
from hullcad.network.intersect import find_intersections  # noqa: E402
from hullcad.slicing import even_planes, slice_hull  # noqa: E402
from hullcad.tolerance import HULL_SEW_SHARE  # noqa: E402

STATIONS = (5, 11, 21, 41, 61)
WATERLINES = (3, 7, 15)
BUTTOCKS = (0, 3, 7)
#: report figures kept per converted plan
CONVERT_FIGURES = ("patches", "valid", "max_gap_mm", "g1_smooth_max_deg", "network_max_mm")
#: the strict gate's network distance (README), millimetres
NETWORK_MM = 0.5
PUBLIC = {
    "hullmod-160m": "hullmod/test_1_hull_exported.igs",
    "hullmod-160m-3dm": "hullmod/test_1_hull.3dm",
    "kcs": "kcs/ship_kcs.igs",
    "kvlcc2": "kvlcc2/ship_kvlcc2.igs",
}


#: fixture lines plans whose converted shells are sliced again (our own shells as surfaces)
FIXTURE_SHELLS = ("type_a", "series60_cb070")
#: sewing tolerance per hull (fraction of the diagonal) where the default 1e-4 leaves gaps
SEW = {"kvlcc2": 3e-3}


def fixture_surfaces(folder: Path) -> dict[str, Path]:
    """Wigley's fixture surface as one bicubic B-spline face in a STEP file, and the shells
    ``convert`` makes of fixture lines plans, as BREP files."""
    sys.path.insert(0, str(ROOT / "tests"))
    from surfaces import wigley_step  # type: ignore[import-not-found]

    from hullcad.convert import convert, write
    from hullcad.network import read_network

    out = {"wigley-bspline": wigley_step(folder / "wigley.stp")}
    for name in FIXTURE_SHELLS:
        path = folder / f"{name}.brep"
        write(convert(read_network(ROOT / "fixtures" / f"{name}.hcn")), brep=path)
        out[f"{name}-shell"] = path
    return out


def one(hull, s: int, w: int, b: int, convert: bool) -> dict[str, object]:
    row: dict[str, object] = {"stations": s, "waterlines": w, "buttocks": b}
    t0 = time.perf_counter()
    try:
        network = slice_hull(hull, even_planes(hull, s, w, b))
        row["curves"] = len(network.polycurves)
        row["slice_s"] = round(time.perf_counter() - t0, 2)
        found = faces_of(network)
        row["faces"] = len(found)
        row["tagged"] = find_intersections(network) == network
        row["ok"] = bool(row["tagged"])
    except Exception as exc:  # a failure is a result here: reported, not raised
        row["ok"] = False
        row["error"] = str(exc)[:160]
        return row
    if convert:
        row.update(converted(network))
    return row


def converted(network) -> dict[str, object]:
    """``convert`` of a sliced plan: its exit state and the figures the strict gate grades
    (reported, never worked around: the surface fitting is another developer's)."""
    from hullcad.convert import convert as run
    from hullcad.tolerance import G1_DEG, Tolerances

    t0 = time.perf_counter()
    try:
        report = run(network, time_limit=20.0).report
    except Exception as exc:  # a failure is a result here
        return {"convert": f"error: {str(exc)[:120]}", "convert_s": _since(t0)}
    figures = {k: report.get(k) for k in CONVERT_FIGURES}
    strict = (
        bool(report.get("valid"))
        and (report.get("max_gap_mm") or 0.0) <= Tolerances.gap_mm
        and (report.get("g1_smooth_max_deg") or 0.0) <= G1_DEG
        and (report.get("network_max_mm") or 0.0) <= NETWORK_MM
    )
    return {"convert": "ok", **figures, "strict": strict, "convert_s": _since(t0)}


def _since(t0: float) -> float:
    return round(time.perf_counter() - t0, 1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--data", type=Path, default=Path("/work/public-data"))
    parser.add_argument("--hull", action="append", help="only these hulls (names below)")
    parser.add_argument("--convert", action="store_true", help="convert every lines plan too")
    parser.add_argument("--stations", type=int, nargs="+", default=list(STATIONS))
    parser.add_argument("--waterlines", type=int, nargs="+", default=list(WATERLINES))
    parser.add_argument("--buttocks", type=int, nargs="+", default=list(BUTTOCKS))
    parser.add_argument("--out", type=Path, default=ROOT / "bench-results" / "slice.json")
    args = parser.parse_args()
    combos = list(itertools.product(args.stations, args.waterlines, args.buttocks))
    wanted = (lambda name: name in args.hull) if args.hull else (lambda name: True)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        paths = {}
        if any(wanted(n) for n in ("wigley-bspline", *(f"{f}-shell" for f in FIXTURE_SHELLS))):
            paths.update(fixture_surfaces(Path(tmp)))
        for name, rel in PUBLIC.items():
            if (args.data / rel).is_file():
                paths[name] = args.data / rel
        for name, path in paths.items():
            if not wanted(name):
                continue
            hull = load_hull(path, sew_relative=SEW.get(name, HULL_SEW_SHARE))
            for s, w, b in combos:
                row = {"hull": name, **one(hull, s, w, b, args.convert)}
                print(row, flush=True)
                rows.append(row)
    keys = ["hull", "stations", "waterlines", "buttocks", "curves", "faces", "ok", "slice_s"]
    if args.convert:
        keys += ["convert", *CONVERT_FIGURES, "strict", "convert_s"]
    print_table("slice sweep", keys, rows)
    summary: dict[str, dict[str, int]] = {}
    for name in dict.fromkeys(r["hull"] for r in rows):
        mine = [r for r in rows if r["hull"] == name]
        summary[name] = {"combinations": len(mine), "ok": sum(bool(r["ok"]) for r in mine)}
        if args.convert:
            summary[name]["converted"] = sum(r.get("convert") == "ok" for r in mine)
            summary[name]["strict"] = sum(bool(r.get("strict")) for r in mine)
    print(summary)
    save(args.out, {"summary": summary, "rows": rows})


if __name__ == "__main__":
    main()
