"""The generated fixtures: they read, they are sound lines plans, and they regenerate exactly.

Made by ``scripts/make_fixtures.py``; see its docstring for how the hulls are built.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from hullcad.network.crossings import closest_on_polyline
from hullcad.network.io import read_network

ROOT = Path(__file__).resolve().parents[1]
FIXTURES = ROOT / "fixtures"
SCRIPT = ROOT / "scripts" / "make_fixtures.py"

#: face counts each fixture must have (inclusive ranges)
FACES = {
    "type_a": (60, 70),
    "type_a_plus": (300, 370),
    "type_b": (1450, 1600),
    "type_c": (1800, 1950),
    "wigley": (200, 500),
    "tiny_quad": (1, 1),
    "tiny_triangle": (1, 1),
    "tiny_pentagon": (1, 1),
    "tiny_merge": (2, 2),
    "tiny_chine": (2, 2),
}
HULLS = ["type_a", "type_a_plus", "type_b", "type_c", "wigley"]
NAMES = list(FACES)


def path(name: str) -> Path:
    return FIXTURES / f"{name}.hcn"


def raw_blocks(name: str) -> dict[str, list[tuple[str, bool, tuple[str, ...]]]]:
    """Each polycurve's points as written: (coordinate text, knuckle, crossing names)."""
    blocks: dict[str, list[tuple[str, bool, tuple[str, ...]]]] = {}
    current: list | None = None
    for line in path(name).read_text().splitlines():
        tokens = line.split("#", 1)[0].split()
        if not tokens:
            continue
        if tokens[0] == "POLYCURVE":
            current = blocks.setdefault(tokens[1], [])
        elif tokens[0] == "END":
            current = None
        elif current is not None:
            tags = next((t[2:].split(",") for t in tokens[3:] if t.startswith("X=")), [])
            current.append((" ".join(tokens[:3]), "K" in tokens[3:], tuple(tags)))
    return blocks


def chines(name: str) -> set[str]:
    text = path(name).read_text()
    return set(re.findall(r"^POLYCURVE (\S+) CHINE$", text, flags=re.MULTILINE))


@pytest.mark.parametrize("name", NAMES)
def test_fixture_reads(name: str) -> None:
    net = read_network(path(name))
    assert net.units == "M"
    assert net.tolerance == 0.0005
    assert len(net.polycurves) >= 3


@pytest.mark.parametrize("name", NAMES)
def test_points_far_apart(name: str) -> None:
    net = read_network(path(name))
    for curve in net.polycurves:
        steps = np.linalg.norm(np.diff(curve.points, axis=0), axis=1)
        assert steps.min() > 10 * net.tolerance, curve.name


@pytest.mark.parametrize("name", HULLS)
def test_half_hull_in_metres(name: str) -> None:
    lo, hi = read_network(path(name)).bbox()
    assert lo[1] >= 0.0
    assert 10.0 <= hi[0] - lo[0] <= 200.0


@pytest.mark.parametrize("name", NAMES)
def test_crossings_written_identically_on_both_curves(name: str) -> None:
    blocks = raw_blocks(name)
    for curve, points in blocks.items():
        for xyz, _, tags in points:
            for other in tags:
                assert (xyz, curve) in {(p, t) for p, _, ts in blocks[other] for t in ts}, (
                    f"{curve} crosses {other} at {xyz}, untagged or moved on {other}"
                )


@pytest.mark.parametrize("name", NAMES)
def test_knuckles_where_curves_cross_chines(name: str) -> None:
    sharp = chines(name)
    for curve, points in raw_blocks(name).items():
        for xyz, knuckle, tags in points:
            if sharp.intersection(tags):
                assert knuckle, f"{curve} at {xyz} crosses a chine but is not a knuckle"


@pytest.mark.parametrize("name", ["type_a", "type_a_plus", "type_b", "type_c", "tiny_chine"])
def test_has_chines(name: str) -> None:
    assert chines(name)


def test_wigley_is_smooth() -> None:
    net = read_network(path("wigley"))
    assert not any(c.chine or any(c.knuckles) for c in net.polycurves)


def test_type_a_plus_contains_type_a() -> None:
    coarse, fine = read_network(path("type_a")), read_network(path("type_a_plus"))
    assert len(fine.polycurves) > len(coarse.polycurves)
    for curve in coarse.polycurves:
        assert curve.name in fine
        other = fine[curve.name]
        assert other.chine == curve.chine
        for p in curve.points:
            assert closest_on_polyline(p, other.points)[0] <= coarse.tolerance, curve.name


def test_type_a_is_the_default_hull() -> None:
    data = ROOT / "hullcad" / "data" / "type_a.hcn"
    assert data.read_bytes() == path("type_a").read_bytes()


def faces_of(name: str):
    graph = pytest.importorskip("hullcad.network.graph")
    faces = pytest.importorskip("hullcad.network.faces")
    return faces.find_faces(graph.build_graph(read_network(path(name))))


@pytest.mark.parametrize("name", NAMES)
def test_face_counts(name: str) -> None:
    found = len(faces_of(name).faces)
    lo, hi = FACES[name]
    assert lo <= found <= hi
    header = re.search(r"^# faces: (\d+)", path(name).read_text(), flags=re.MULTILINE)
    assert header is not None and int(header.group(1)) == found


@pytest.mark.parametrize(
    "name, sides",
    [
        ("tiny_quad", [4]),
        ("tiny_triangle", [3]),
        ("tiny_pentagon", [5]),
        ("tiny_merge", [4, 4]),
        ("tiny_chine", [4, 4]),
    ],
)
def test_tiny_face_sides(name: str, sides: list[int]) -> None:
    assert sorted(f.sides for f in faces_of(name).faces) == sides


def test_tiny_merge_shared_edge_removable_but_not_chine() -> None:
    assert int(faces_of("tiny_merge").removable.sum()) == 1
    assert int(faces_of("tiny_chine").removable.sum()) == 0


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """The script run twice, side by side, into two fresh directories."""
    dirs = (tmp_path_factory.mktemp("run1"), tmp_path_factory.mktemp("run2"))
    runs = [
        subprocess.Popen(
            [sys.executable, str(SCRIPT), "--out", str(d)],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
        )
        for d in dirs
    ]
    for run in runs:
        _, err = run.communicate()
        assert run.returncode == 0, err.decode()
    return dirs


def test_script_is_deterministic(two_runs: tuple[Path, Path]) -> None:
    first, second = two_runs
    for name in NAMES:
        assert (first / f"{name}.hcn").read_bytes() == (second / f"{name}.hcn").read_bytes(), name


@pytest.mark.parametrize("name", NAMES)
def test_fixtures_are_up_to_date(two_runs: tuple[Path, Path], name: str) -> None:
    fresh, kept = read_network(two_runs[0] / f"{name}.hcn"), read_network(path(name))
    assert fresh.names == kept.names
    for a, b in zip(fresh.polycurves, kept.polycurves, strict=True):
        assert (a.chine, a.knuckles, a.crossings) == (b.chine, b.knuckles, b.crossings), a.name
        np.testing.assert_allclose(a.points, b.points, rtol=0, atol=1e-9, err_msg=a.name)


def test_points_are_added_where_the_spline_strays_from_the_true_curve() -> None:
    """A quarter circle of radius 1 m through 4 points strays (its spline is about 0.8 mm
    off between them); through 32 it keeps within SAMPLE_FIT of the circle."""
    from hullcad.hulls.plan import SAMPLE_FIT, spline_strays

    def arc(n: int) -> tuple[np.ndarray, list[np.ndarray]]:
        t = np.linspace(0.0, np.pi / 2, n)
        points = np.c_[np.cos(t), np.sin(t), np.zeros(n)]
        mids = 0.5 * (t[:-1] + t[1:])
        return points, [np.array([[np.cos(m), np.sin(m), 0.0]]) for m in mids]

    coarse, probes = arc(4)
    assert spline_strays(coarse, [False] * 4, probes).any()
    fine, probes = arc(32)
    assert not spline_strays(fine, [False] * 32, probes).any()
    assert SAMPLE_FIT <= 1e-4  # m: a tenth of a millimetre at most
