"""Benchmark: real hull surfaces sliced into lines plans, converted, measured against the
surface they were cut from, side by side with OCC's loft through the same stations.

Each case is a surface file (IGES/STEP: the truth) and a network sliced from it (by
``hullcad slice``; the public hulls are not in the repository, see /work/public-data or
``--case``). The conversion (exact, fit limits on) is written to STEP, read back in mm and
measured both ways (:mod:`hullcad.check.truth`, :mod:`hullcad.check.trimmed`): over the
whole surface, and over the stations' span, where ``BRepOffsetAPI_ThruSections`` through
the stations alone is measured too. Figures in mm and as shares of the hull's length.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
from benchout import print_table, save

from hullcad.check.file_check import read_mm
from hullcad.check.trimmed import ModelSurface
from hullcad.check.truth import NetsSurface, measure
from hullcad.convert import convert, write
from hullcad.exchange import read_shape
from hullcad.exchange.loft import loft_stations, station_span
from hullcad.exchange.topology import shape_faces
from hullcad.network import read_network

ROOT = Path(__file__).resolve().parent.parent
DATA = Path("/work/public-data")
#: (name, surface file, network file): networks sliced with `hullcad slice` into /tmp
CASES = (
    ("hullmod 21x7x3", DATA / "hullmod/test_1_hull_exported.igs", Path("/tmp/hullmod_21_7_3.hcn")),
    ("kcs 21x7x3", DATA / "kcs/ship_kcs.igs", Path("/tmp/kcs_21_7_3.hcn")),
)
SAMPLES = 20_000


def bench(name: str, surface: Path, plan: Path) -> dict[str, object]:
    network = read_network(plan)
    mm = network.tolerances.mm_per_unit
    truth = ModelSurface(shape_faces(read_shape(surface, "MM")))
    t0 = time.perf_counter()
    result = convert(network)
    seconds = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as tmp:
        write(result, step=Path(tmp) / "h.stp")
        ours = NetsSurface.of_faces(shape_faces(read_mm(Path(tmp) / "h.stp", network)))
    loft = NetsSurface.of_faces(shape_faces(loft_stations(network)), mm)
    lo, hi = (x * mm for x in station_span(network))

    def span(points: np.ndarray) -> np.ndarray:
        return (points[:, 0] >= lo) & (points[:, 0] <= hi)

    whole = measure(ours, truth, SAMPLES)
    ours_span = measure(ours, truth, SAMPLES, within=span)
    loft_span = measure(loft, truth, SAMPLES, within=span)
    length = float(np.ptp(truth.sample(2000).points[:, 0]))
    report = result.report
    return {
        "case": name,
        "length_mm": round(length, 1),
        "patches": report["patches"],
        "poles": report["poles"],
        "network_max_mm": round(report["network_max_mm"], 4),
        "g1_smooth_max_deg": report["g1_smooth_max_deg"],
        "convert_s": round(seconds, 1),
        "surface_max_mm": round(whole.max, 3),
        "surface_rms_mm": round(whole.rms, 3),
        "surface_max_per_L": float(f"{whole.max / length:.3g}"),
        "surface_rms_per_L": float(f"{whole.rms / length:.3g}"),
        "worst_at_mm": [round(c, 1) for c in whole.worst_at],
        "span_max_mm": round(ours_span.max, 3),
        "span_rms_mm": round(ours_span.rms, 3),
        "loft_span_max_mm": round(loft_span.max, 3),
        "loft_span_rms_mm": round(loft_span.rms, 3),
        "ratio_max": round(ours_span.max / max(loft_span.max, 1e-300), 3),
        "ratio_rms": round(ours_span.rms / max(loft_span.rms, 1e-300), 3),
        "unfitted_regions": len(report["fit_limits"]["unfitted_regions"]),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--json", type=Path, default=ROOT / "bench-results" / "real.json")
    parser.add_argument(
        "--case", nargs=3, action="append", metavar=("NAME", "SURFACE", "NETWORK"), default=None
    )
    args = parser.parse_args()
    cases = [(n, Path(s), Path(p)) for n, s, p in args.case] if args.case else CASES
    rows = [bench(*case) for case in cases if case[1].exists() and case[2].exists()]
    keys = [
        "case",
        "length_mm",
        "patches",
        "poles",
        "network_max_mm",
        "surface_max_mm",
        "surface_rms_mm",
        "surface_max_per_L",
        "surface_rms_per_L",
        "span_max_mm",
        "loft_span_max_mm",
        "ratio_max",
        "span_rms_mm",
        "loft_span_rms_mm",
        "ratio_rms",
        "convert_s",
    ]
    print_table("real hulls: conversion and loft against the surface sliced", keys, rows)
    save(args.json, {"rows": rows})


if __name__ == "__main__":
    main()
