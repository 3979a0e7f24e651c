"""Benchmark: the recursive merge (max_combs = 3, file order and seed 1) on the big fixtures.

Each run is timed (best of ``--repeat``, the machine is shared) and, where the full-merge
reference's regions were recorded (tests/data/recursive_*.json, written by
tests/make_recursive_expected.py), compared with them region by region: faces, loop, corners.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from benchout import print_table, save

from hullcad.network import faces_of, read_network
from hullcad.partition import recursive

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data"
sys.path.insert(0, str(ROOT / "tests"))
from recursive_reference import regions_json  # noqa: E402


def recorded() -> dict[str, list[dict[str, list[int]]]]:
    """Every recorded reference result, by case name."""
    cases: dict[str, list[dict[str, list[int]]]] = {}
    for path in sorted(DATA.glob("recursive_*.json")):
        cases.update(json.loads(path.read_text()))
    return cases


def run(name: str, seed: int | None, repeat: int, reference: dict) -> dict[str, object]:
    faces = faces_of(read_network(ROOT / "fixtures" / f"{name}.hcn"))
    best, result = float("inf"), None
    for _ in range(repeat):
        start = time.perf_counter()
        result = recursive(faces, max_combs=3, seed=seed)
        best = min(best, time.perf_counter() - start)
    assert result is not None
    got = regions_json(result)
    expected = reference.get(f"{name} seed={seed} max_combs=3")
    return {
        "fixture": name,
        "seed": seed,
        "faces": len(faces),
        "regions": len(result.regions),
        "patches": result.patches,
        "seconds": round(best, 3),
        "same_as_reference": None if expected is None else got == expected,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--json", type=Path, default=ROOT / "bench-results" / "recursive.json")
    parser.add_argument("--hulls", nargs="*", default=["type_b", "type_c"])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    reference = recorded()
    rows = [run(name, seed, args.repeat, reference) for name in args.hulls for seed in (None, 1)]
    keys = ["fixture", "seed", "faces", "regions", "patches", "seconds", "same_as_reference"]
    print_table("recursive merge, max_combs = 3", keys, rows)
    save(args.json, {"rows": rows})


if __name__ == "__main__":
    main()
