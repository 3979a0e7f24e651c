"""Benchmark: reading and face extraction per fixture; prints a table and writes JSON."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from benchout import print_table, save

from hullcad.network import build_graph, find_faces, read_network

ROOT = Path(__file__).resolve().parent.parent


def bench(path: Path) -> dict[str, object]:
    """Seconds to read, build the graph and find faces (best of three), and the counts."""
    best: dict[str, float] = {}
    for _ in range(3):
        t0 = time.perf_counter()
        network = read_network(path)
        t1 = time.perf_counter()
        graph = build_graph(network)
        t2 = time.perf_counter()
        faces = find_faces(graph)
        t3 = time.perf_counter()
        for key, value in (("read", t1 - t0), ("graph", t2 - t1), ("faces", t3 - t2)):
            best[key] = min(best.get(key, value), value)
    return {
        "fixture": path.stem,
        "polycurves": len(network.polycurves),
        "points": network.point_count,
        "nodes": graph.node_count,
        "edges": len(graph.edges),
        "faces": len(faces),
        **{f"{k}_s": round(v, 4) for k, v in best.items()},
        "total_s": round(sum(best.values()), 4),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--json", type=Path, default=ROOT / "bench-results" / "faces.json")
    args = parser.parse_args()
    rows = [bench(p) for p in sorted((ROOT / "fixtures").glob("*.hcn"))]
    print_table("read + faces per fixture (best of 3)", list(rows[0]), rows)
    save(args.json, {"rows": rows})


if __name__ == "__main__":
    main()
