"""``hullcad slice`` and ``repatch``: surfaces made here (and public hulls when present) cut
into lines plans whose faces lay out, with every crossing tagged on both curves."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from OCP.GC import GC_MakeArcOfCircle
from OCP.GeomAdaptor import GeomAdaptor_Curve
from OCP.gp import gp_Pnt
from surfaces import bspline_face, chined_faces, rhino_3dm, wigley_points, wigley_step

from hullcad.exchange.brep import write_brep
from hullcad.exchange.hull import hull_of, load_hull
from hullcad.exchange.sections import Piece, trace_of
from hullcad.exchange.shell import sew
from hullcad.network import faces_of, read_network
from hullcad.network.hcn import parse_hcn
from hullcad.network.intersect import find_intersections
from hullcad.slicing import even_planes, slice_hull

PUBLIC = Path("/work/public-data")
HULLCAD = [sys.executable, "-m", "hullcad"]


@pytest.fixture(scope="module")
def wigley(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return wigley_step(tmp_path_factory.mktemp("wigley") / "wigley.stp")


@pytest.mark.parametrize("counts", [(5, 3, 0), (11, 7, 3), (21, 7, 3), (41, 15, 7)])
def test_sliced_wigley_lays_out_with_every_crossing_tagged(wigley: Path, counts: tuple) -> None:
    hull = load_hull(wigley)
    network = slice_hull(hull, even_planes(hull, *counts))
    stations, waterlines, buttocks = counts
    names = set(network.names)
    assert {f"ST{k}" for k in range(1, stations + 1)} <= names
    assert {f"WL{k}" for k in range(1, waterlines + 1)} <= names
    assert {f"BT{k}" for k in range(1, buttocks + 1)} <= names
    assert "PROFILE" in names and "SHEER" in names
    # every crossing tagged on both curves: the geometric search adds nothing
    assert find_intersections(network) == network
    faces = faces_of(network)  # Euler's count and simple orbits are checked in there
    graph = faces.graph
    assert graph.node_count - len(graph.edges) + len(faces) + len(faces.boundaries) == 2
    assert len(faces.boundaries) == 1
    # stations x waterlines on a smooth hull: a grid of quads inside the boundary
    assert faces.side_histogram().get(4, 0) >= (stations - 1) * (waterlines - 1)


def test_a_curve_grazing_a_plane_between_two_samples_crosses_it_twice() -> None:
    # an arc of radius 10 whose samples all fall short of a plane x = c that the arc itself
    # passes (a waterline grazing a buttock at the hull's widest point): two roots, not none
    def at(deg: float) -> gp_Pnt:
        t = np.radians(deg)
        return gp_Pnt(10 * np.cos(t), 10 * np.sin(t), 0.0)

    curve = GeomAdaptor_Curve(GC_MakeArcOfCircle(at(-20), at(7), at(33)).Value())
    piece = Piece(curve, curve.FirstParameter(), curve.LastParameter())
    trace = trace_of([piece], "cut", np.radians(5.0), 0.05)
    level = 0.5 * (trace.points[:, 0].max() + 10.0)
    roots = np.array(trace.roots(0, level))
    assert roots.shape == (2, 3)
    assert np.allclose(roots[:, 0], level, atol=1e-12)
    assert np.allclose(np.sort(roots[:, 1]), np.array([-1, 1]) * np.sqrt(100 - level**2), atol=1e-9)


def test_slice_points_lie_on_the_surface(wigley: Path) -> None:
    hull = load_hull(wigley)
    network = slice_hull(hull, even_planes(hull, 11, 7, 3))
    points = np.concatenate([c.points for c in network.polycurves])
    assert hull.distance(points).max() < 1e-6 * hull.length


def test_knuckle_line_between_faces_is_a_chine(tmp_path: Path) -> None:
    shape = sew(chined_faces(), 1e-6).shape
    path = tmp_path / "chined.brep"
    write_brep(shape, path)
    hull = load_hull(path)
    network = slice_hull(hull, even_planes(hull, 7, 3, 1))
    chines = [c for c in network.polycurves if c.chine]
    assert len(chines) == 1
    faces = faces_of(network)
    assert faces.graph.nx_graph.number_of_edges() > 0
    # the stations cross the chine: one tagged point on each
    for k in range(1, 8):
        assert any(chines[0].name in x for x in network[f"ST{k}"].crossings)


def test_whole_hull_is_cut_to_its_port_half(wigley: Path) -> None:
    from hullcad.exchange.shell import mirror_y
    from hullcad.exchange.topology import shape_faces

    half = load_hull(wigley)
    both = sew([*shape_faces(half.shape), *shape_faces(mirror_y(half.shape))], 1e-6).shape
    whole = hull_of(both, "M")
    assert whole.bounds[0][1] >= -1e-6
    a = slice_hull(half, even_planes(half, 5, 3, 1))
    b = slice_hull(whole, even_planes(whole, 5, 3, 1))
    assert len(faces_of(a)) == len(faces_of(b))


def test_benign_variants_of_a_sliced_lines_plan_load(wigley: Path, tmp_path: Path) -> None:
    # the real lines plan: 21 stations, 7 waterlines, 3 buttocks, profile and sheer
    out = tmp_path / "net.hcn"
    subprocess.run(
        [
            *HULLCAD,
            "slice",
            str(wigley),
            "-o",
            str(out),
            "--stations",
            "21",
            "--waterlines",
            "7",
            "--buttocks",
            "3",
        ],
        check=True,
        capture_output=True,
    )
    text = out.read_text()
    count = len(faces_of(read_network(out)))
    commented = "".join(f"# note\n{line}  # end\n" for line in text.splitlines())
    variants = {
        "comments": commented,
        "crlf": text.replace("\n", "\r\n"),
        "tabs": text.replace(" ", "\t"),
    }
    for name, body in variants.items():
        assert len(faces_of(parse_hcn(body, name))) == count, name


@pytest.mark.parametrize(
    "content", [b"", b"\x00\x01\x02garbage" * 50, b"ISO-10303-21;\nHEADER;\n", None]
)
def test_bad_surfaces_exit_2_with_one_line_and_no_output(
    wigley: Path, tmp_path: Path, content: bytes | None
) -> None:
    bad = tmp_path / "bad.stp"
    if content is None:  # truncated: the real file cut in half
        data = wigley.read_bytes()
        bad.write_bytes(data[: len(data) // 2])
    else:
        bad.write_bytes(content)
    for command, out in (("slice", tmp_path / "out.hcn"), ("repatch", tmp_path / "out.igs")):
        run = subprocess.run([*HULLCAD, command, str(bad), "-o", str(out)], capture_output=True)
        assert run.returncode == 2, command
        lines = run.stderr.decode().strip().splitlines()
        assert len(lines) == 1 and "bad.stp" in lines[0], command
        assert not out.exists(), command


def test_not_a_hull_surface_is_refused(tmp_path: Path) -> None:
    bad = tmp_path / "net.txt"
    bad.write_text("hello\n")
    run = subprocess.run(
        [*HULLCAD, "slice", str(bad), "-o", str(tmp_path / "o.hcn")], capture_output=True
    )
    assert run.returncode == 2 and len(run.stderr.decode().strip().splitlines()) == 1


@pytest.mark.skipif(not (PUBLIC / "kcs/ship_kcs.igs").is_file(), reason="public hulls absent")
@pytest.mark.parametrize(
    ("name", "counts"),
    [
        ("hullmod/test_1_hull_exported.igs", (21, 7, 3)),
        ("kcs/ship_kcs.igs", (21, 7, 3)),
        ("kcs/ship_kcs.igs", (5, 3, 0)),  # a stern-post node's normal first guessed inward
    ],
)
def test_public_hulls_slice_and_lay_out(name: str, counts: tuple[int, int, int]) -> None:
    hull = load_hull(PUBLIC / name)
    network = slice_hull(hull, even_planes(hull, *counts))
    assert find_intersections(network) == network
    faces = faces_of(network)
    assert len(faces.boundaries) == 1 and len(faces) >= 2 * counts[0]


@pytest.mark.parametrize("units", ["MM", "M"])
def test_a_3dm_surface_reads_as_the_surface_written(tmp_path: Path, units: str) -> None:
    from OCP.BRep import BRep_Tool

    face = bspline_face(wigley_points())
    path = rhino_3dm(face, tmp_path / "wigley.3dm", "Millimeters", 1000.0)
    hull = load_hull(path, units)  # type: ignore[arg-type]
    assert hull.units == units
    surface = BRep_Tool.Surface_s(face)
    u, v = np.meshgrid(np.linspace(0.05, 0.95, 7), np.linspace(0.05, 0.95, 5))
    u0, u1, v0, v1 = surface.Bounds()
    points = np.array(
        [
            surface.Value(u0 + a * (u1 - u0), v0 + b * (v1 - v0)).Coord()
            for a, b in zip(u.ravel(), v.ravel(), strict=True)
        ]
    )
    scale = 1000.0 if units == "MM" else 1.0
    assert hull.distance(points * scale).max() < 1e-9 * hull.length
    assert abs(hull.length - 100.0 * scale) < 1e-6 * scale


def test_lines_ending_at_one_point_of_a_third_tag_each_other() -> None:
    # a waterline at the height where a chine ends on the transom, closing in on it: both end
    # at one point of the transom, so they must tag each other there (type_a's shell at 15
    # waterlines was refused: "CH1 crosses WL3 ... tagged on neither curve")
    from hullcad.network.slice import Line, Meeting, lines_plan

    x = np.linspace(0.0, 4.0, 9)
    transom = Line("TRANSOM", np.array([[0.0, 1.0, 0.0], [0.0, 1.0, 0.5], [0.0, 1.0, 1.0]]))
    waterline = Line("WL", np.c_[x, np.ones_like(x), np.full_like(x, 0.5)], number=1)
    chine = Line("CH", np.c_[x, np.ones_like(x), 0.5 + 1e-3 * x**2], chine=True)
    end = np.array([0.0, 1.0, 0.5])
    network = lines_plan(
        [transom, waterline, chine],
        [Meeting(1, 0, end), Meeting(2, 0, end)],
        tolerance=1e-6,
        gap=1e-3,
        units="M",
        source="test",
    )
    assert "CH1" in network["WL1"].crossings[0] and "WL1" in network["CH1"].crossings[0]
    assert set(network["TRANSOM"].crossings[1]) == {"WL1", "CH1"}
