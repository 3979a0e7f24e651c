"""The pipeline's core never runs away, never crashes, and says when its own result fails.

Each test here failed on main before the fix it names (issue 12): unbounded growth of a
patch's fit, a traceback from a numerical failure, a quadratic graph build, a collinear
network taken for a surface, non-finite figures in a report, a failing result passed.
"""

from __future__ import annotations

import json
import re
import signal
import subprocess
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from hullcad.network.graph import build_graph
from hullcad.network.model import Network, Polycurve
from hullcad.tolerance import FIT_MM

FIXTURES = Path(__file__).resolve().parent.parent / "fixtures"


def hullcad(*args: str, cwd: Path, timeout: float = 300) -> subprocess.CompletedProcess:
    """Run the command line in a child process."""
    return subprocess.run(
        [sys.executable, "-m", "hullcad", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def one_line_error(result: subprocess.CompletedProcess, name: str) -> str:
    """The single stderr line of an exit-2 run that names ``name``, nothing on stdout."""
    assert "Traceback" not in result.stderr, result.stderr
    assert result.returncode == 2, (result.returncode, result.stderr)
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert name in lines[0], lines[0]
    return lines[0]


@contextmanager
def at_most(seconds: int) -> Iterator[None]:
    """Fail (instead of hanging) when the block takes longer than ``seconds``: a guard
    against run-away work, far above the time the block needs."""

    def stop(signum: int, frame: object) -> None:
        raise TimeoutError(f"still running after {seconds} s")

    previous = signal.signal(signal.SIGALRM, stop)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def two_point_grid(n: int) -> Network:
    """An n x n grid of nodes on a gently curved sheet, every grid edge its own two-point
    polycurve (2 n (n - 1) of them), the ends meeting within TOLERANCE untagged."""
    curves = []
    for i in range(n):
        for j in range(n):
            for di, dj in ((1, 0), (0, 1)):
                if i + di < n and j + dj < n:
                    ends = np.array([(i, j), (i + di, j + dj)], float) * 0.1
                    z = 0.01 * (ends**2).sum(axis=1)
                    pts = np.column_stack([ends, z])
                    name = f"C{len(curves)}"
                    curves.append(Polycurve(name, pts, (False, False), ((), ())))
    return Network(tuple(curves), tolerance=5e-4)


def test_graph_of_100k_two_point_curves_is_near_linear() -> None:
    # main: every polycurve scanned the node points of all others (curves x nodes): more
    # than 300 s for 100,000 curves; now about 5 s (a guard, not a speed target)
    network = two_point_grid(225)
    assert len(network.polycurves) == 100_800
    with at_most(120):
        graph = build_graph(network)
    assert graph.node_count == 225 * 225
    assert len(graph.edges) == 100_800
    # every edge joins the nodes at its curve's two ends
    first = graph.edges[0]
    assert np.allclose(graph.nodes[first.start], network.polycurves[0].points[0])
    assert np.allclose(graph.nodes[first.end], network.polycurves[0].points[1])


def pentagon_with_a_knot_beside_its_middle() -> tuple[list, list, np.ndarray]:
    """Five side curves on the sheet z = 0.04 y^2, the first (straight, along y = 0) with an
    inner knot 1e-7 of its range past its middle, their keys, and points inside."""
    from hullcad.surface.continuity import SideKey
    from hullcad.surface.curves import polycurve_spline

    def lift(xy: np.ndarray) -> np.ndarray:
        return np.column_stack([xy, 0.04 * xy[:, 1] ** 2])

    corners = np.array([(0.0, 0.0), (10.0, 0.0), (12.0, 5.0), (5.0, 9.0), (-2.0, 5.0)])
    curves, keys = [], []
    for k in range(5):
        a, b = corners[k], corners[(k + 1) % 5]
        shares = np.array([0.0, 0.25, 0.5 + 1e-7, 0.75, 1.0]) if k == 0 else np.linspace(0, 1, 5)
        spline = polycurve_spline(lift(a + shares[:, None] * (b - a)), [False] * 5).spline
        curves.append(spline)
        keys.append(SideKey(("curve", k), spline.FirstParameter(), spline.LastParameter()))
    s, t = np.meshgrid(np.linspace(0.1, 0.9, 12), np.linspace(0.1, 0.9, 12))
    inside = corners.mean(axis=0) + np.column_stack([s.ravel() - 0.5, t.ravel() - 0.5]) * 8.0
    return curves, keys, lift(inside)


def test_a_side_halved_beside_a_knot_still_fits() -> None:
    # main: the half of the first side began with a knot span 1e-7 long, whose thin-plate
    # energy (~1e21) swamped the fairness weight, and the fit's Cholesky factorisation
    # failed ("not positive definite"): type_c --method ga ended in a LinAlgError traceback
    from hullcad.surface.rounds import refit, start_fit
    from hullcad.surface.split import split_around_point

    curves, keys, inside = pentagon_with_a_knot_beside_its_middle()
    quads = split_around_point(curves, keys, inside, np.zeros((0, 3)), "spoke")
    assert len(quads) == 5
    for quad in quads:
        for side in quad.curves:
            knots = np.array(list(side.Knots()))
            assert np.diff(knots).min() > 1e-3 * (knots[-1] - knots[0])
        fitted, _ = refit(start_fit(quad.curves, quad.data), quad.data, 2e-4, [])
        if len(quad.interior):
            assert fitted.deviation_of(len(quad.interior)) <= 2e-4


def test_spokes_pass_through_the_curves_they_cross() -> None:
    # main: type_c's five-sided bottom was split by spokes lifted from the points alone; one
    # passed 1.4 mm beside BT3 where it crossed it, so neither quad along it could meet BT3
    # there (whatever their poles) and the region was forbidden: 14 patches, not 11
    from hullcad.surface.curves import sample
    from hullcad.surface.split import split_around_point

    curves, keys, _ = pentagon_with_a_knot_beside_its_middle()
    y = np.linspace(0.5, 8.0, 400)
    line = np.column_stack([np.full_like(y, 4.0), y, 0.04 * y**2 + 0.02])  # 20 mm above

    def misses(lines: list[np.ndarray]) -> list[float]:
        quads = split_around_point(curves, keys, np.zeros((0, 3)), np.zeros((0, 3)), "s", lines)
        out = []
        for quad in quads:
            pts = sample(quad.curves[3], 4000)  # spoke k - 1, shared with the quad before
            k = np.flatnonzero(np.diff(np.sign(pts[:, 0] - 4.0)) != 0)
            for i in k:
                w = (4.0 - pts[i, 0]) / (pts[i + 1, 0] - pts[i, 0])
                at = pts[i] + w * (pts[i + 1] - pts[i])
                out.append(abs(at[2] - (0.04 * at[1] ** 2 + 0.02)))
        return out

    through, beside = misses([line]), misses([])
    assert len(through) >= 2 and len(beside) >= 2
    assert max(through) < 1e-4
    assert min(beside) > 5e-3  # without the curve the spokes stay on the sheet


HEADER = "HULLCAD NETWORK 1\nUNITS M\nTOLERANCE 0.0005\n"


def polycurve(name: str, *points: tuple[float, float, float]) -> str:
    return f"POLYCURVE {name}\n" + "".join(f"  {x} {y} {z}\n" for x, y, z in points) + "END\n"


COLLINEAR = {
    # every point on the x axis: two curves between the same ends, and a chain of four
    "line-two.hcn": HEADER
    + polycurve("A", (0, 0, 0), (4, 0, 0), (10, 0, 0))
    + polycurve("B", (10, 0, 0), (6, 0, 0), (0, 0, 0)),
    "line-chain.hcn": HEADER
    + polycurve("A", (0, 0, 0), (5, 0, 0), (10, 0, 0))
    + polycurve("B", (10, 0, 0), (15, 0, 0), (20, 0, 0))
    + polycurve("C", (20, 0, 0), (30, 0, 0))
    + polycurve("D", (30, 0, 0), (10, 0, 0)),
    # a good quad, and apart from it two curves along one line
    "quad-and-rails.hcn": (FIXTURES / "tiny_quad.hcn").read_text()
    + polycurve("RAIL", (20, 0, 0), (22, 0, 0), (25, 0, 0))
    + polycurve("RAIL2", (20, 0, 0), (23, 0, 0), (25, 0, 0)),
}


@pytest.mark.parametrize("name", sorted(COLLINEAR))
def test_curves_along_one_line_are_one_line_error(name: str, tmp_path: Path) -> None:
    # main: two (or three) faces of no area, and convert went on to patches
    (tmp_path / name).write_text(COLLINEAR[name])
    line = one_line_error(hullcad("faces", name, "--json", cwd=tmp_path), name)
    assert "one line" in line
    if name == "quad-and-rails.hcn":  # and convert stops as faces does, writing nothing
        assert "RAIL, RAIL2" in line
        out = one_line_error(hullcad("convert", name, "-o", "out.igs", cwd=tmp_path), name)
        assert out == line
        assert not (tmp_path / "out.igs").exists()


def quad_sides() -> tuple:
    """The four side curves of fixtures/tiny_quad.hcn, counter-clockwise."""
    from hullcad.network import faces_of, read_network
    from hullcad.network.graph import snapped
    from hullcad.surface.curves import SideCurves

    network = read_network(FIXTURES / "tiny_quad.hcn")
    sides = SideCurves(snapped(faces_of(network).graph))
    last = [len(c) - 1 for c in network.polycurves]  # KEEL, STEM, SHEER, TRANSOM
    return (
        sides.side(0, 0, last[0]),
        sides.side(1, 0, last[1]),
        sides.side(2, last[2], 0),
        sides.side(3, last[3], 0),
    )


@pytest.mark.parametrize("budget", [40_000, None])
def test_points_that_cannot_be_met_stop_at_the_pole_budget(
    budget: int | None, monkeypatch: pytest.MonkeyPatch
) -> None:
    # 3000 pairs of points 20 mm apart at the same place: no surface meets both within
    # 0.2 mm, and every round split every span holding one. main grew the patch to
    # 281 x 240 poles (and, with seams to follow, to 2,197 x 290 and 66 GiB); now it
    # stops within PATCH_POLES (a smaller budget, or the default) and says so: the budget
    # reached, or its rounds used up with points still missed
    import hullcad.surface.fit
    from hullcad.surface.rounds import OUT_OF_ROUNDS, POLE_BUDGET, refit, start_fit
    from hullcad.tolerance import PATCH_POLES

    if budget is not None:
        monkeypatch.setattr(hullcad.surface.fit, "PATCH_POLES", budget)
    limit = budget or PATCH_POLES

    curves = quad_sides()
    net = start_fit(curves, np.zeros((0, 3))).net
    u0, u1, v0, v1 = net.bounds
    rng = np.random.default_rng(0)
    u, v = u0 + (u1 - u0) * rng.random(3000), v0 + (v1 - v0) * rng.random(3000)
    on = net.evaluate(u, v)
    off = np.array([0.0, 0.01, 0.0])
    points = np.concatenate([on + off, on - off])
    fitted, _ = refit(start_fit(curves, points), points, 2e-4, [])
    nu, nv, _ = fitted.net.poles.shape
    assert nu * nv <= limit
    if budget is not None:
        assert fitted.stopped == POLE_BUDGET
    else:
        assert fitted.stopped in (POLE_BUDGET, OUT_OF_ROUNDS)
    assert fitted.distance.max() > 2e-4  # it says so because it still misses them


def dense_keel(points: int) -> str:
    """fixtures/tiny_quad.hcn with a keel of ``points`` points (TOLERANCE 10 microns)."""
    x = np.linspace(0.0, 10.0, points)
    y = 0.75 + 0.888888 * (x / 10.0) * (1.0 - x / 10.0)
    rows = [f"  {a!r} {b!r} 0.0" for a, b in zip(x.tolist(), y.tolist(), strict=True)]
    rows[0] += " X=TRANSOM"
    rows[-1] += " X=STEM"
    rest = (FIXTURES / "tiny_quad.hcn").read_text().split("END\n", 1)[1]
    return (
        HEADER.replace("0.0005", "0.00001")
        + "POLYCURVE KEEL\n"
        + "\n".join(rows)
        + "\nEND\n"
        + rest
    )


def test_a_dense_keel_converts_in_bounded_memory() -> None:
    # main: the patch of a 20,000-point keel (20,000 x 7 poles) was fitted whole: 1,194 MB
    # of numpy arrays at the peak, 1.65 GB resident (200,000 points: 3 GB, then a LinAlgError
    # traceback); now the fit is skipped beyond the pole budget (the Coons patch of the sides
    # stands, and the report says so): 49 MB
    import tracemalloc

    from hullcad.convert import convert
    from hullcad.network.hcn import parse_hcn

    network = parse_hcn(dense_keel(20_000), "keel.hcn")
    tracemalloc.start()
    try:
        report = convert(network).report
        peak = tracemalloc.get_traced_memory()[1] / 2**20
    finally:
        tracemalloc.stop()
    # now the keel is a lean side (a few knots within LEAN_MM of its interpolant): the
    # patch is small and fitted, not stopped
    from hullcad.tolerance import REGION_POLES

    assert peak < 300.0
    assert report["fit_stopped"] == {}
    nu, nv = report["per_patch"][0]["poles"]
    assert nu * nv <= REGION_POLES and nu < 1000
    assert report["network_max_mm"] < FIT_MM
    assert report["gate_failures"] == []


def test_a_moved_patch_fails_the_gate_by_name() -> None:
    # the report's own figures graded by check/gates.py's GATES: one patch moved 0.01 mm
    # off its neighbours leaves gaps along its sides and free edges that are not open
    # boundary, and both are named
    from conftest import conversion_of
    from OCP.gp import gp_Trsf, gp_Vec

    from hullcad.check.self_check import conversion_figures, self_failures
    from hullcad.convert import sewing_tolerance
    from hullcad.exchange import faces_from_surfaces, sew
    from hullcad.network import read_network
    from hullcad.surface.bspline import to_net

    network = read_network(FIXTURES / "type_a.hcn")
    conversion = conversion_of("type_a")
    assert conversion.report["gate_failures"] == []
    moved = conversion.patches[0].surface.Copy()
    shift = gp_Trsf()
    shift.SetTranslation(gp_Vec(0.0, 1e-5, 0.0))  # 0.01 mm in metres
    moved.Transform(shift)
    first = conversion.patches[0]
    patches = [
        type(first)(**{**first.__dict__, "surface": moved, "net": to_net(moved)}),
        *conversion.patches[1:],
    ]
    tol = sewing_tolerance(network)
    port = faces_from_surfaces([p.surface for p in patches], tol)
    sewn = sew(port, tol)
    figures = conversion_figures(network, conversion.faces, patches, port, sewn, conversion.sides)
    failures = self_failures(figures)
    named = {line.split(" ")[0] for line in failures}
    assert named == {"max_gap_mm", "free_edges_gaps"}, failures
    # the seams' points measured to the nearest point of the moved patch: at most 0.01 mm
    assert 0.001 < figures["max_gap_mm"] <= 0.01 + 1e-9


def strict_failures(report: dict) -> set[str]:
    """The strict gate's failing figures, computed here from the report's raw figures."""
    from hullcad.tolerance import ENVELOPE_MM, FIT_MM, G1_DEG, GAP_MM

    closed = "solid_free_edges" in report
    failing = {
        "network_max_mm": report["network_max_mm"] > FIT_MM,
        "curve_max_mm": (report.get("curve_max_mm") or 0.0) > FIT_MM,
        "envelope_mm": (report.get("envelope_mm") or 0.0) > ENVELOPE_MM,
        "max_gap_mm": report["max_gap_mm"] > GAP_MM,
        "g1_smooth_max_deg": report["g1_smooth_max_deg"] > G1_DEG,
        "overused_edges": report["solid_multiple_edges" if closed else "multiple_edges"] > 0,
        "free_edges_gaps": report["solid_free_edges" if closed else "free_edges_gaps"] > 0,
        "brepcheck_errors": not report["solid_valid" if closed else "valid"],
    }
    return {name for name, bad in failing.items() if bad}


@pytest.mark.parametrize(
    ("network", "options", "fails"),
    [
        (FIXTURES / "type_a.hcn", ["--close", "--mirror"], False),
        # a pole budget too small for the hull, and no new layout for it: the patches
        # stray from the curves (exit 4)
        (FIXTURES / "type_a.hcn", ["--no-fit-limits", "--max-poles", "16"], True),
    ],
    ids=["type_a-close-mirror", "type_a-16-poles"],
)
def test_convert_exits_4_exactly_when_its_figures_fail(
    network: Path, options: list[str], fails: bool, tmp_path: Path
) -> None:
    # exit 4 exactly when a figure fails the strict gate, naming each, and the files written
    import json

    fixture = network.stem
    result = hullcad(
        "convert",
        str(network),
        "-o",
        "h.igs",
        "--report",
        "r.json",
        *options,
        cwd=tmp_path,
    )
    assert "Traceback" not in result.stderr, result.stderr
    report = json.loads((tmp_path / "r.json").read_text())  # written either way
    failing = strict_failures(report)
    assert bool(failing) == fails, failing
    assert result.returncode == (4 if failing else 0), result.stderr
    lines = result.stderr.splitlines()
    assert len(lines) == len(failing)
    assert {line.split(": ")[-1].split(" ")[0] for line in lines} == failing
    for line in lines:
        assert f"{fixture}.hcn" in line and "strict gate" in line, line
    assert (tmp_path / "h.igs").exists()


def strict_json(text: str) -> object:
    """JSON as the standard has it: Infinity and NaN are not numbers."""

    def refuse(name: str) -> None:
        raise ValueError(f"{name} is not JSON")

    return json.loads(text, parse_constant=refuse)


def without_tags_of(text: str, name: str) -> str:
    """A network's text with every crossing tag of polycurve ``name`` removed, both ways."""
    out, inside = [], False
    for line in text.splitlines():
        if line.startswith("POLYCURVE"):
            inside = line.split()[1] == name
        fields = []
        for field in line.split(" "):
            if field.startswith("X="):
                names = [n for n in field[2:].split(",") if n != name and not inside]
                field = "X=" + ",".join(names) if names else ""
            fields.append(field)
        out.append(" ".join(fields).rstrip())
    return "\n".join(out) + "\n"


def test_reports_hold_no_infinity(tmp_path: Path) -> None:
    # main: type_a with station ST4's crossing tags removed wrote network_max_mm: Infinity
    # (not JSON). Either the network is refused (one line, exit 2), or every figure of the
    # report is finite or null
    text = without_tags_of((FIXTURES / "type_a.hcn").read_text(), "ST4")
    assert "X=ST4" not in text and "X=" in text
    (tmp_path / "st4.hcn").write_text(text)
    result = hullcad("convert", "st4.hcn", "-o", "s.igs", "--report", "s.json", cwd=tmp_path)
    assert "Traceback" not in result.stderr, result.stderr
    if result.returncode == 2:
        one_line_error(result, "st4.hcn")
        return
    assert result.returncode in (0, 4), result.stderr
    report = strict_json((tmp_path / "s.json").read_text())
    assert isinstance(report, dict)
    assert report["network_max_mm"] is None or np.isfinite(report["network_max_mm"])


def test_the_json_writer_makes_non_finite_figures_null() -> None:
    from hullcad.finite import dumps

    body = {"a": float("inf"), "b": [np.nan, np.float64(2.5), (np.int64(3), np.bool_(True))]}
    assert strict_json(dumps(body)) == {"a": None, "b": [None, 2.5, [3, True]]}


def test_a_numerical_failure_is_one_line(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    # the safety net under the fixes above: a LinAlgError left anywhere in a stage ends
    # the command with one line naming the file and the stage, exit 2, no output
    import hullcad.convert
    from hullcad.cli import main

    def singular(*args: object, **kwargs: object) -> None:
        raise np.linalg.LinAlgError("3-th leading minor not positive definite")

    monkeypatch.setattr(hullcad.convert, "build_patches", singular)
    source = str(FIXTURES / "tiny_quad.hcn")
    out = tmp_path / "q.igs"
    monkeypatch.setattr(sys, "argv", ["hullcad", "convert", source, "-o", str(out)])
    with pytest.raises(SystemExit) as stop:
        main()
    assert stop.value.code == 2
    err = capsys.readouterr().err.splitlines()
    assert err == [
        f"hullcad: {source}: the surfaces stage failed: LinAlgError: 3-th leading minor "
        "not positive definite"
    ]
    assert not out.exists()


def test_a_layout_beyond_max_patches_stops_before_surfacing(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # 100,000 two-point curves lay out as 50,176 single-face patches: main set out to
    # surface them all (hours); now the conversion stops with one line once the layout is
    # known (here a 12 x 12 grid, 121 patches, against a limit of 100)
    import hullcad.surface.feasible
    from hullcad.convert import ConversionError, convert

    monkeypatch.setattr(hullcad.surface.feasible, "MAX_PATCHES", 100)
    network = replace(two_point_grid(12), source="grid.hcn")
    with pytest.raises(ConversionError, match=r"^grid.hcn: the layout needs 121 patches, "):
        convert(network, "split")


def test_exact_candidates_of_many_curves_in_bounded_memory() -> None:
    # main: a dense chains x chains table of same-curve junctions, 392 MB for the 19,800
    # curves here (10 GB for 100,000); now the pairs are keys, and the candidates of the
    # grid take a few tens of MB
    import tracemalloc

    from hullcad.network import faces_of
    from hullcad.partition.candidates import Candidates
    from hullcad.partition.regions import domains

    faces = faces_of(two_point_grid(100))
    assert len(faces) == 99 * 99
    dom = np.zeros(len(faces), dtype=int)
    for k, group in enumerate(domains(faces)):
        dom[list(group)] = k
    tracemalloc.start()
    try:
        cands = Candidates(faces, dom, "split")
        peak = tracemalloc.get_traced_memory()[1] / 2**20
    finally:
        tracemalloc.stop()
    assert peak < 100.0
    assert int(cands.alive.sum()) == 99 * 99  # every cell a loop of four curves


def test_two_dense_sides_are_one_line_error(tmp_path: Path) -> None:
    # a keel and a stem of 2,500 points each make a Coons patch of 2,500 x 2,500 poles
    # (main: built whole, then fitted; 20,000 points each would take 9.6 GB for the
    # poles alone): now one line, exit 2, no output. The points zigzag 0.2 mm out of the
    # curve's plane (noise no lean side approximates within LEAN_MM: every knot is kept)
    base = (FIXTURES / "tiny_quad.hcn").read_text()
    keel = base[base.index("POLYCURVE KEEL") : base.index("POLYCURVE STEM")]
    stem = base[base.index("POLYCURVE STEM") : base.index("POLYCURVE SHEER")]
    rest = base[base.index("POLYCURVE SHEER") :]

    def dense(block: str, n: int) -> str:
        lines = block.splitlines()
        first, last = (np.array(line.split()[:3], float) for line in (lines[1], lines[-2]))
        mid = np.array(lines[2].split()[:3], float)
        t = np.linspace(0.0, 1.0, n)[:, None]
        pts = (1 - t) ** 2 * first + 2 * t * (1 - t) * (2 * mid - 0.5 * (first + last))
        pts = pts + t**2 * last
        flat = int(np.argmin(np.ptp([first, mid, last], axis=0)))  # out of its plane
        pts[1:-1, flat] += 2e-4 * (-1.0) ** np.arange(n - 2)
        rows = [" ".join(repr(float(c)) for c in p) for p in pts]
        rows[0] += " " + lines[1].split()[3]
        rows[-1] += " " + lines[-2].split()[3]
        return lines[0] + "\n" + "\n".join(f"  {r}" for r in rows) + "\nEND\n"

    text = HEADER + dense(keel, 2500) + dense(stem, 2500) + rest
    (tmp_path / "dense.hcn").write_text(text)
    result = hullcad("convert", "dense.hcn", "-o", "d.igs", cwd=tmp_path)
    line = one_line_error(result, "dense.hcn")
    size = re.search(r"make (\d+) x (\d+) poles", line)
    assert "stage failed" in line and size, line
    assert min(int(size[1]), int(size[2])) >= 2500, line  # a pole at least per point
    assert not (tmp_path / "d.igs").exists()
