"""Write the reference recursive merge's regions for the fixtures into tests/data (JSON).

Run once from the repository root, with the reference (tests/recursive_reference.py), before
the recursive merge is changed: ``python tests/make_recursive_expected.py [--big]``. ``--big``
writes type_b instead (file order and seed 1, about twelve minutes), which
scripts/bench_recursive.py checks (too slow for the tests).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from recursive_reference import reference_recursive, regions_json  # noqa: E402

from hullcad.atomic import write_text  # noqa: E402
from hullcad.network import faces_of, read_network  # noqa: E402

FIXTURES = (
    "type_a",
    "type_a_plus",
    "wigley",
    "series60_cb070",
    "tiny_chine",
    "tiny_merge",
    "tiny_pentagon",
    "tiny_quad",
    "tiny_triangle",
)
SEEDS = (None, 1)
MAX_COMBS = (2, 3)


def expected(names: tuple[str, ...], seeds: tuple, combs: tuple) -> dict[str, object]:
    cases = {}
    for name in names:
        faces = faces_of(read_network(ROOT / "fixtures" / f"{name}.hcn"))
        for seed in seeds:
            for max_combs in combs:
                result = reference_recursive(faces, max_combs=max_combs, seed=seed)
                cases[f"{name} seed={seed} max_combs={max_combs}"] = regions_json(result)
                print(name, seed, max_combs, len(result.regions), f"{result.seconds:.1f} s")
    return cases


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--big", action="store_true", help="type_b only, max_combs 3")
    args = parser.parse_args()
    if args.big:
        out, cases = "recursive_type_b.json", expected(("type_b",), SEEDS, (3,))
    else:
        out, cases = "recursive_expected.json", expected(FIXTURES, SEEDS, MAX_COMBS)
    write_text(ROOT / "tests" / "data" / out, json.dumps(cases, separators=(",", ":")) + "\n")


if __name__ == "__main__":
    main()
