"""Benchmark: seconds and peak memory per conversion stage on every fixture; table and JSON.

Stages: read, faces, partition, surfaces, sew, close (with ``--close``: caps and the solid's
volume), check (the report's figures), IGES, STEP. Memory is the process's peak resident
size after each stage (it only grows), in MB. The STEP written is read back in mm and
measured against the fixture's true surface (:mod:`hullcad.hulls`, both ways, max and RMS),
with the poles, the files' sizes and the curvature sign changes along the network's own
cuts (ours and the true surface's). ``--tradeoff``: split, exact without and with the fit
limits, per fixture.

Threads: ``convert`` runs its numerics on one BLAS thread (:mod:`hullcad.threads`); each
fixture is converted a second time in the same run without that limit (the BLAS libraries'
default thread count), and its surfaces stage is shown beside the limited one, with whether
the patches came out bit-identical.
"""

from __future__ import annotations

import argparse
import resource
import tempfile
import time
from pathlib import Path

import numpy as np
from benchout import print_table, save
from threadpoolctl import threadpool_info

from hullcad.check.cuts import parametric_cuts
from hullcad.check.file_check import read_mm
from hullcad.check.lines import cuts_of, fairness, plan_levels
from hullcad.check.truth import NetsSurface, ParametricSurface, measure
from hullcad.convert import STAGES, convert, write
from hullcad.exchange.topology import shape_faces
from hullcad.hulls import HULL_NAMES, hull
from hullcad.network import Network, read_network

ROOT = Path(__file__).resolve().parent.parent
HULLS = ("type_a", "type_a_plus", "type_b", "type_c", "wigley", "series60_cb070")
#: samples of each surface measuring the shell against its fixture's true surface
SAMPLES = 40_000


def peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def truth_figures(name: str, network: Network, shell: Path) -> dict[str, object]:
    """The written shell against the fixture's parametric surface (mm): both ways, max and
    RMS, and curvature sign changes along the network's cuts, ours and the truth's."""
    if name not in HULL_NAMES:
        return {}
    mm = network.tolerances.mm_per_unit
    ours = NetsSurface.of_faces(shape_faces(read_mm(shell, network)))
    truth = ParametricSurface(hull(name).surface, mm)
    d = measure(ours, truth, SAMPLES)
    levels = plan_levels(ours.nets, network, mm)
    size = float(np.ptp(np.concatenate([n.sweep(2) for n in ours.nets]), axis=0).max())
    true_cuts = {
        a: parametric_cuts(hull(name).surface, a, [v / mm for v in levels[a]]) for a in levels
    }
    return {
        "surface_max_mm": round(d.max, 3),
        "surface_rms_mm": round(d.rms, 4),
        "surface_worst_at_mm": [round(c, 1) for c in d.worst_at],
        "sign_changes": fairness(cuts_of(ours.nets, levels), size),
        "true_sign_changes": fairness(true_cuts, size / mm),
    }


def bench(
    name: str, close: bool = False, method: str = "exact", limits: bool = True
) -> dict[str, object]:
    row: dict[str, object] = {"fixture": name, "method": method, "fit_limits": limits}
    t0 = time.perf_counter()
    network = read_network(ROOT / "fixtures" / f"{name}.hcn")
    row["read_s"] = round(time.perf_counter() - t0, 3)
    peaks: dict[str, float] = {}
    running = ["read"]

    def stage(starts: str) -> None:
        # called as each stage starts: the one before it has just finished
        peaks[running[0]] = peak_mb()
        running[0] = starts

    result = convert(network, method, close=close, stage=stage, fit_limits=limits)  # type: ignore[arg-type]
    peaks[running[0]] = peak_mb()
    unlimited = convert.__wrapped__(network, method, close=close, fit_limits=limits)  # type: ignore[arg-type]  # the BLAS default thread count
    row["surfaces_s_default_threads"] = unlimited.report["seconds"]["surfaces"]
    row["threads_ratio"] = round(
        row["surfaces_s_default_threads"] / max(result.report["seconds"]["surfaces"], 1e-9), 2
    )
    row["same_bits"] = all(
        np.array_equal(a.net.poles, b.net.poles)
        for a, b in zip(result.patches, unlimited.patches, strict=True)
    )
    for key, value in result.report["seconds"].items():
        row[f"{key}_s"] = value
    with tempfile.TemporaryDirectory() as tmp:
        written = write(result, iges=Path(tmp) / "h.igs", step=Path(tmp) / "h.stp")
        peaks["write"] = peak_mb()
        row["iges_bytes"] = (Path(tmp) / "h.igs").stat().st_size
        row["step_bytes"] = (Path(tmp) / "h.stp").stat().st_size
        row.update(truth_figures(name, network, Path(tmp) / "h.stp"))
    row["iges_s"], row["step_s"] = written["iges"], written["step"]
    row["total_s"] = round(sum(v for k, v in row.items() if k.endswith("_s")), 3)  # type: ignore[misc]
    row["blas_threads_default"] = max(i["num_threads"] for i in threadpool_info())
    row["peak_mb"] = round(max(peaks.values()), 1)
    row["peak_mb_by_stage"] = {k: round(v, 1) for k, v in peaks.items()}
    row["patches"] = result.report["patches"]
    row["poles"] = result.report["poles"]
    row["layouts"] = result.report["fit_limits"]["layouts"]
    row["unfitted"] = len(result.report["fit_limits"]["unfitted_regions"])
    row["network_max_mm"] = round(result.report["network_max_mm"], 4)
    row["max_gap_mm"] = result.report["max_gap_mm"]
    row["g1_smooth_max_deg"] = result.report["g1_smooth_max_deg"]
    row["g1_smooth_p95_deg"] = result.report["g1_smooth_p95_deg"]
    row["g1_singular_nodes"] = len(result.report["g1_singular_nodes"])
    if close:
        row["volume_m3"] = round(result.report["volume_m3"], 3)
        row["solid_valid"] = result.report["solid_valid"]
        row["solid_free_edges"] = result.report["solid_free_edges"]
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--json", type=Path, default=ROOT / "bench-results" / "convert.json")
    parser.add_argument("--hulls", nargs="*", default=list(HULLS))
    parser.add_argument("--close", action="store_true", help="close each hull into a solid")
    parser.add_argument(
        "--tradeoff",
        action="store_true",
        help="per fixture: split, exact without and with the fit limits (patches, poles, error)",
    )
    args = parser.parse_args()
    if args.tradeoff:
        runs = [("split", True), ("exact", False), ("exact", True)]
        rows = [bench(n, False, m, lim) for n in args.hulls for m, lim in runs]
        keys = ["fixture", "method", "fit_limits", "patches", "poles", "layouts", "unfitted"]
        keys += ["surface_max_mm", "surface_rms_mm", "g1_smooth_max_deg", "network_max_mm"]
        keys += ["step_bytes", "total_s"]
        print_table(
            "convert: the layout's trade-off, split and exact without and with fit limits",
            keys,
            rows,
        )
        save(args.json.with_name("convert_tradeoff.json"), {"rows": rows})
        return
    rows = [bench(name, args.close) for name in args.hulls]
    keys = [
        "fixture",
        "patches",
        "read_s",
        *(f"{s}_s" for s in STAGES if s != "close" or args.close),
        "iges_s",
        "step_s",
        "total_s",
        "surfaces_s_default_threads",
        "blas_threads_default",
        "threads_ratio",
        "same_bits",
        "peak_mb",
        "network_max_mm",
        "g1_smooth_max_deg",
        "g1_smooth_p95_deg",
        "poles",
        "surface_max_mm",
        "surface_rms_mm",
        "sign_changes",
        "true_sign_changes",
        "iges_bytes",
        "step_bytes",
        *(["volume_m3", "solid_valid", "solid_free_edges"] if args.close else []),
    ]
    print_table("convert: seconds per stage and peak memory", keys, rows)
    save(args.json, {"rows": rows})


if __name__ == "__main__":
    main()
