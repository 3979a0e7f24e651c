"""Benchmark: every partition method on every fixture in one run; table and JSON.

GA and joint run with a fixed seed and the thesis's parameters (population 50, mutation 0.1,
at most 3000 generations, 100 stall); recursive with max_combs = 3 in file order and with a
shuffled order. Ratios are each method's patches and seconds over exact's, in this run.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from benchout import print_table, save

from hullcad.network import faces_of, read_network
from hullcad.partition import partition
from hullcad.partition.verify import problems

ROOT = Path(__file__).resolve().parent.parent
HULLS = ("type_a", "type_a_plus", "type_b", "type_c", "wigley", "series60_cb070")
RUNS = (
    ("split", {}),
    ("recursive", {"max_combs": 3}),
    ("recursive", {"max_combs": 3, "seed": 1}),
    ("ga", {"seed": 0}),
    ("joint", {"max_combs": 3, "seed": 0}),
    ("exact", {"time_limit": 30.0}),
)


def run(name: str, methods: set[str]) -> list[dict[str, object]]:
    faces = faces_of(read_network(ROOT / "fixtures" / f"{name}.hcn"))
    rows = []
    for method, options in RUNS:
        if method not in methods:
            continue
        result = partition(faces, method, **options)  # type: ignore[arg-type]
        label = method + (
            f" seed {options['seed']}" if method == "recursive" and "seed" in options else ""
        )
        rows.append(
            {
                "fixture": name,
                **result.summary(),
                "method": label,
                "method_options": options,
                # tiles the faces with disks of the stated corners, no chine inside
                "valid": not problems(faces, result),
                # the thesis's figure: faces merged away (regions against faces)
                "decrease_pct": round(100 * (1 - len(result.regions) / len(faces)), 1),
                "patch_decrease_pct": round(100 * (1 - result.patches / len(faces)), 1),
            }
        )
    exact = next((r for r in rows if r["method"] == "exact"), None)
    for row in rows:
        if exact:
            row["patch_ratio"] = round(row["patches"] / exact["patches"], 3)  # type: ignore[operator]
            row["time_ratio"] = round(row["seconds"] / max(exact["seconds"], 1e-9), 2)  # type: ignore[operator]
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--json", type=Path, default=ROOT / "bench-results" / "partition.json")
    parser.add_argument("--hulls", nargs="*", default=list(HULLS))
    parser.add_argument("--methods", nargs="*", default=[m for m, _ in RUNS])
    args = parser.parse_args()
    rows = [r for name in args.hulls for r in run(name, set(args.methods))]
    keys = [
        "fixture",
        "method",
        "faces",
        "regions",
        "patches",
        "decrease_pct",
        "seconds",
        "lower_bound",
        "optimal",
        "valid",
        "patch_ratio",
        "time_ratio",
    ]
    print_table("partition: every method on every fixture", keys, rows)
    save(args.json, {"rows": rows})


if __name__ == "__main__":
    main()
