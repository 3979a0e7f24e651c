"""``hullcad check``: our own IGES/STEP read back and measured, and files damaged on purpose.

Our files are converted once per module, every fixture, and must pass the strict gate in
both formats (the CI gate); a clean tiling of one smooth sheet checks the pass side of the
gates on a shell we did not make.
"""

from __future__ import annotations

import json
import math
import subprocess
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pytest
from conftest import conversion_of, run_hullcad
from OCP.BRep import BRep_Builder, BRep_Tool
from OCP.BRepAdaptor import BRepAdaptor_Surface
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace, BRepBuilderAPI_Transform
from OCP.BRepLProp import BRepLProp_SLProps
from OCP.collections import Array2_gp_Pnt
from OCP.Geom import Geom_BSplineSurface
from OCP.GeomAbs import GeomAbs_C2
from OCP.GeomAPI import GeomAPI_PointsToBSplineSurface
from OCP.gp import gp_Pnt, gp_Trsf, gp_Vec
from OCP.TopAbs import TopAbs_REVERSED
from OCP.TopoDS import TopoDS_Compound, TopoDS_Face, TopoDS_Shape

from hullcad.check.file_check import check_file, inspect_file
from hullcad.check.gates import FIELDS, GATES, CheckReport, gate_failures
from hullcad.convert import write
from hullcad.errors import HullcadError
from hullcad.exchange import ExchangeError, faces_from_surfaces, read_shape, write_step
from hullcad.exchange.topology import shape_faces
from hullcad.network import read_network
from hullcad.surface.bspline import from_net, to_net
from hullcad.tolerance import FIT_MM, G1_DEG, GAP_MM, SHARP_DEG, Tolerances

ROOT = Path(__file__).resolve().parents[1]
FIXTURES = ROOT / "fixtures"
HULLS = ["series60_cb070"] + sorted(
    p.stem for p in FIXTURES.glob("*.hcn") if p.stem != "series60_cb070"
)
MOVE_MM = 0.05


@dataclass(frozen=True)
class Converted:
    """One network converted and written: the files and the network's path."""

    network: Path
    iges: Path
    step: Path
    brep: Path


@pytest.fixture(scope="module")
def converted(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Converted | str]:
    """Every hull converted once and written as IGES, STEP and BREP (or why it could not be)."""
    out: dict[str, Converted | str] = {}
    for name in HULLS:
        folder = tmp_path_factory.mktemp(name)
        network = FIXTURES / f"{name}.hcn"
        files = Converted(network, folder / "hull.igs", folder / "hull.stp", folder / "hull.brep")
        try:
            conversion = conversion_of(name)
            write(conversion, iges=files.iges, step=files.step, brep=files.brep)
        except (HullcadError, ValueError) as exc:
            out[name] = f"{name} could not be converted and written: {exc}"
        else:
            out[name] = files
    return out


def written(converted: dict[str, Converted | str], name: str) -> Converted:
    """The hull's files; the test fails, naming the error, when they could not be made (every
    fixture must convert: this is the CI gate)."""
    files = converted[name]
    if isinstance(files, str):
        pytest.fail(files)
    return files


@pytest.fixture(scope="module")
def reports(converted: dict[str, Converted | str]) -> dict[tuple[str, str], CheckReport]:
    """check_file with the network on the IGES and STEP of every hull that was written."""
    return {
        (name, kind): check_file(getattr(files, kind), files.network)
        for name, files in converted.items()
        if isinstance(files, Converted)
        for kind in ("iges", "step")
    }


def compound(faces: list[TopoDS_Shape]) -> TopoDS_Compound:
    """The faces in one compound."""
    out = TopoDS_Compound()
    builder = BRep_Builder()
    builder.MakeCompound(out)
    for face in faces:
        builder.Add(out, face)
    return out


def read_faces(path: Path) -> list[TopoDS_Face]:
    """The faces of a file, in mm."""
    return shape_faces(read_shape(path, "MM"))


def middle(face: TopoDS_Face) -> tuple[BRepAdaptor_Surface, float, float]:
    """The face's surface and the middle (u, v) of its parameter range."""
    s = BRepAdaptor_Surface(face)
    u = 0.5 * (s.FirstUParameter() + s.LastUParameter())
    v = 0.5 * (s.FirstVParameter() + s.LastVParameter())
    return s, u, v


def centre_normal(face: TopoDS_Face) -> np.ndarray:
    """The face's unit normal (orientation-aware) at the middle of its parameter range."""
    n = np.array(BRepLProp_SLProps(*middle(face), 1, 1e-9).Normal().Coord())
    return -n if face.Orientation() == TopAbs_REVERSED else n


def centre(face: TopoDS_Face) -> np.ndarray:
    """The point at the middle of the face's parameter range (mm)."""
    s, u, v = middle(face)
    return np.array(s.Value(u, v).Coord())


def moved(face: TopoDS_Face, distance: float) -> TopoDS_Shape:
    """A copy of the face translated along its centre normal."""
    trsf = gp_Trsf()
    trsf.SetTranslation(gp_Vec(*map(float, distance * centre_normal(face))))
    return BRepBuilderAPI_Transform(face, trsf, True).Shape()


def bent(face: TopoDS_Face, fraction: float) -> TopoDS_Face:
    """The face's surface with its interior poles pushed along the centre normal by
    ``fraction`` of the pole net's size, boundary poles kept (so G0 holds, G1 breaks)."""
    surface = BRep_Tool.Surface_s(face)
    assert isinstance(surface, Geom_BSplineSurface)
    net = to_net(surface)
    poles = net.poles.copy()
    size = float(np.linalg.norm(np.ptp(poles.reshape(-1, 3), axis=0)))
    poles[1:-1, 1:-1] += fraction * size * centre_normal(face)
    return BRepBuilderAPI_MakeFace(from_net(replace(net, poles=poles)), 1e-6).Face()


def shared_edges(path: Path) -> list[int]:
    """How many shared edges each face of the file has."""
    count = [0] * len(read_faces(path))
    for edge in inspect_file(path).edges:
        if edge.kind == "shared":
            for f in edge.faces:
                count[f] += 1
    return count


def shared_face(path: Path) -> int:
    """The index of a face with the most neighbours (the middle one of a strip)."""
    return int(np.argmax(shared_edges(path)))


def sheet_tiling(n: int = 3) -> list[Geom_BSplineSurface]:
    """A smooth bicubic sheet (mm) cut into n x n patches, neighbours sharing sides exactly."""
    grid = 9
    points = Array2_gp_Pnt(1, grid, 1, grid)
    for i in range(grid):
        for j in range(grid):
            x, y = 3000.0 * i / (grid - 1), 3000.0 * j / (grid - 1)
            points.SetValue(i + 1, j + 1, gp_Pnt(x, y, 1e-4 * x * x + 5e-5 * y * y))
    whole = GeomAPI_PointsToBSplineSurface(points, 3, 3, GeomAbs_C2, 1e-7).Surface()
    u0, u1, v0, v1 = whole.Bounds()
    us, vs = np.linspace(u0, u1, n + 1), np.linspace(v0, v1, n + 1)
    out = []
    for i in range(n):
        for j in range(n):
            piece = whole.Copy()
            piece.Segment(float(us[i]), float(us[i + 1]), float(vs[j]), float(vs[j + 1]))
            out.append(piece)
    return out


@pytest.fixture(scope="module")
def clean(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A STEP file (mm) of the 3 x 3 tiling of a smooth sheet: passes every gate."""
    path = tmp_path_factory.mktemp("clean") / "sheet.stp"
    write_step(compound(faces_from_surfaces(sheet_tiling(), 1e-6)), path, "MM")
    return path


# ------------------------------------------------------------------------------------------
# the report itself


def test_report_fields_and_json() -> None:
    values = dict.fromkeys(FIELDS[:-2], 0)
    values.update(max_gap_mm=0.0, g1_smooth_max_deg=0.0, g1_sharp_min_deg=None)
    report = CheckReport(**values, gate="strict", passed=True)
    assert list(json.loads(report.to_json())) == list(FIELDS)
    assert report.failures == []


def test_gate_failures_name_the_criteria() -> None:
    values = dict.fromkeys(FIELDS[:-2], 0)
    values.update(max_gap_mm=0.005, g1_smooth_max_deg=2.0, tiny_edges=1)
    assert [f.split()[0] for f in gate_failures(values, "strict")] == [
        "max_gap_mm",
        "g1_smooth_max_deg",
    ]
    assert [f.split()[0] for f in gate_failures(values, "pdq")] == ["tiny_edges"]
    with pytest.raises(ValueError, match="gate"):
        gate_failures(values, "lenient")
    assert set(GATES) == {"strict", "pdq"}
    # the limits are those of the Tolerances given: a looser gap and angle pass, a
    # tighter pdq gap fails
    loose = Tolerances(gap_mm=0.01, g1_deg=2.5)
    assert gate_failures(values, "strict", loose) == []
    assert [f.split()[0] for f in gate_failures(values, "pdq", Tolerances(pdq_gap_mm=1e-3))] == [
        "max_gap_mm",
        "tiny_edges",
    ]


# ------------------------------------------------------------------------------------------
# our files


@pytest.mark.parametrize("kind", ["iges", "step"])
@pytest.mark.parametrize("name", HULLS)
def test_own_files_are_closed_where_they_should_be(
    converted: dict[str, Converted | str],
    reports: dict[tuple[str, str], CheckReport],
    name: str,
    kind: str,
) -> None:
    written(converted, name)
    report = reports[name, kind]
    assert report.faces > 0
    assert report.free_edges_gaps == 0
    assert report.free_edges_open_boundary > 0
    assert report.max_gap_mm <= GAP_MM
    assert report.overused_edges == 0
    assert report.brepcheck_errors == 0
    assert report.tiny_edges == 0
    assert report.network_max_mm is not None and report.network_max_mm <= FIT_MM
    assert report.network_rms_mm is not None and report.network_rms_mm <= report.network_max_mm
    assert 0.0 <= report.g1_smooth_p95_deg <= report.g1_smooth_max_deg <= G1_DEG
    assert report.g1_sharp_min_deg is None or math.isfinite(report.g1_sharp_min_deg)
    assert report.passed, report.failures


@pytest.mark.parametrize("kind", ["iges", "step"])
@pytest.mark.parametrize("name", HULLS)
def test_own_files_pass_without_the_network(
    converted: dict[str, Converted | str], name: str, kind: str
) -> None:
    # the file's design intent says which edges are chines and which faces it holds
    report = check_file(getattr(written(converted, name), kind))
    assert report.sharp_edges_from == "file"
    assert report.missing_faces == 0 and report.expected_faces == report.faces
    assert report.passed, report.failures


@pytest.mark.parametrize("name", HULLS)
def test_iges_and_step_agree(
    converted: dict[str, Converted | str], reports: dict[tuple[str, str], CheckReport], name: str
) -> None:
    written(converted, name)
    iges, step = reports[name, "iges"], reports[name, "step"]
    for key in ("faces", "free_edges_open_boundary", "free_edges_gaps", "overused_edges"):
        assert getattr(iges, key) == getattr(step, key)
    assert iges.network_max_mm == pytest.approx(step.network_max_mm, abs=1e-3)


@pytest.mark.parametrize("name", HULLS)
def test_without_network_free_edges_are_open_boundary(
    converted: dict[str, Converted | str], reports: dict[tuple[str, str], CheckReport], name: str
) -> None:
    report = check_file(written(converted, name).step)
    assert report.free_edges_gaps == 0
    assert report.free_edges_open_boundary == reports[name, "step"].free_edges_open_boundary
    assert report.network_max_mm is None and report.network_rms_mm is None
    assert report.max_gap_mm <= GAP_MM


def test_brep_is_read_in_the_network_unit(
    converted: dict[str, Converted | str], reports: dict[tuple[str, str], CheckReport]
) -> None:
    files = written(converted, HULLS[0])
    report = check_file(files.brep, files.network)
    step = reports[HULLS[0], "step"]
    assert report.faces == step.faces
    assert report.free_edges_gaps == 0
    assert report.network_max_mm == pytest.approx(step.network_max_mm, abs=1e-3)


# ------------------------------------------------------------------------------------------
# damaged files


def test_moved_patch_is_a_gap(converted: dict[str, Converted | str], tmp_path: Path) -> None:
    files = written(converted, HULLS[0])
    faces = read_faces(files.step)
    k = shared_face(files.step)
    faces[k] = moved(faces[k], MOVE_MM)
    path = tmp_path / "moved.stp"
    write_step(compound(faces), path, "MM")
    report = check_file(path, files.network)
    assert report.free_edges_gaps > 0
    assert 0.8 * MOVE_MM <= report.max_gap_mm <= 1.2 * MOVE_MM
    assert not report.passed
    assert any(f.startswith("max_gap_mm") for f in report.failures)
    assert any(f.startswith("free_edges_gaps") for f in report.failures)
    alone = check_file(path)  # without the network: free edges alongside each other
    assert alone.free_edges_gaps > 0
    assert 0.8 * MOVE_MM <= alone.max_gap_mm <= 1.2 * MOVE_MM


def test_deleted_patch_leaves_free_edges_off_the_boundary(
    converted: dict[str, Converted | str], tmp_path: Path
) -> None:
    files = written(converted, HULLS[0])
    faces = read_faces(files.step)
    del faces[shared_face(files.step)]
    path = tmp_path / "deleted.stp"
    write_step(compound(faces), path, "MM")
    report = check_file(path, files.network)
    assert report.faces == len(faces)
    assert report.free_edges_gaps > 0
    assert not report.passed
    assert any(f.startswith("free_edges_gaps") for f in report.failures)


def test_bent_patch_breaks_g1(converted: dict[str, Converted | str], tmp_path: Path) -> None:
    files = written(converted, HULLS[0])
    faces = read_faces(files.step)
    k = shared_face(files.step)
    faces[k] = bent(faces[k], 0.03)
    path = tmp_path / "bent.stp"
    write_step(compound(faces), path, "MM")
    report = check_file(path, files.network)
    assert report.free_edges_gaps == 0  # the boundary poles were kept: still G0
    assert report.max_gap_mm <= GAP_MM
    assert report.g1_smooth_max_deg > G1_DEG
    assert not report.passed


def test_mirrored_closed_hull_passes_and_a_bent_starboard_patch_fails(tmp_path: Path) -> None:
    # a file with both halves and caps: the network (port only) is mirrored for the check,
    # caps and the centre-plane join count as designed corners, and a starboard seam is
    # still judged smooth where the network's mirror image says so
    network = read_network(FIXTURES / "series60_cb070.hcn")
    step = tmp_path / "both.stp"
    write(conversion_of("series60_cb070", mirror=True, close=True), step=step)
    report = check_file(step, network)
    assert report.passed, report.failures
    assert report.free_edges_open_boundary == 0 == report.free_edges_gaps
    faces = read_faces(step)
    count = shared_edges(step)
    starboard = [
        k
        for k, f in enumerate(faces)
        if isinstance(BRep_Tool.Surface_s(f), Geom_BSplineSurface) and centre(f)[1] < 0
    ]
    k = max(starboard, key=count.__getitem__)
    faces[k] = bent(faces[k], 0.03)
    path = tmp_path / "bent.stp"
    write_step(compound(faces), path, "MM")
    bent_report = check_file(path, network)
    assert bent_report.max_gap_mm <= GAP_MM
    assert bent_report.g1_smooth_max_deg > G1_DEG and not bent_report.passed


def test_truncated_file_is_an_exchange_error(converted: dict[str, Converted | str], tmp_path: Path):
    text = written(converted, HULLS[0]).step.read_bytes()
    path = tmp_path / "truncated.stp"
    path.write_bytes(text[: len(text) // 2])
    with pytest.raises(ExchangeError, match="truncated"):
        check_file(path)
    assert issubclass(ExchangeError, HullcadError)


# ------------------------------------------------------------------------------------------
# a clean shell: the pass side of the gates, and G1 measured where it is known


def test_clean_tiling_passes_both_gates(clean: Path) -> None:
    for gate in ("strict", "pdq"):
        report = check_file(clean, gate=gate)
        assert report.passed, report.failures
        assert report.faces == 9
        assert report.free_edges_open_boundary == 12
        assert report.free_edges_gaps == 0
        assert report.g1_smooth_max_deg < 1e-3
        assert report.g1_sharp_min_deg is None


def test_clean_tiling_bent_fails_on_g1_only(clean: Path, tmp_path: Path) -> None:
    faces = read_faces(clean)
    k = shared_face(clean)
    faces[k] = bent(faces[k], 0.03)
    path = tmp_path / "bent.stp"
    write_step(compound(faces), path, "MM")
    report = check_file(path)
    assert report.free_edges_gaps == 0
    assert report.max_gap_mm <= GAP_MM
    assert G1_DEG < report.g1_smooth_max_deg < SHARP_DEG
    assert [f.split()[0] for f in report.failures] == ["g1_smooth_max_deg"]


def test_clean_tiling_moved_patch_gap_is_measured(clean: Path, tmp_path: Path) -> None:
    faces = read_faces(clean)
    faces[4] = moved(faces[4], 0.02)  # the middle patch
    path = tmp_path / "moved.stp"
    write_step(compound(faces), path, "MM")
    report = check_file(path, gate="pdq")
    assert report.free_edges_gaps == 8  # the moved patch's 4 sides and its neighbours' 4
    assert report.max_gap_mm == pytest.approx(0.02, rel=0.05)
    assert not report.passed


# ------------------------------------------------------------------------------------------
# the command line


def run_check(*args: str | Path) -> subprocess.CompletedProcess[str]:
    """``python -m hullcad check ARGS``."""
    return run_hullcad("check", *args, timeout=300)


def test_cli_json_keys_and_exit_code(converted: dict[str, Converted | str]) -> None:
    files = written(converted, HULLS[0])
    result = run_check(files.step, "--network", files.network, "--json")
    data = json.loads(result.stdout)
    assert list(data) == list(FIELDS)
    assert result.returncode == (0 if data["passed"] else 4)
    assert data["gate"] == "strict"
    assert data["free_edges_gaps"] == 0


def test_cli_passes_with_0_and_fails_with_4(clean: Path, tmp_path: Path) -> None:
    picture = tmp_path / "shell.png"
    passed = run_check(clean, "--gate", "pdq", "--plot", picture)
    assert passed.returncode == 0, passed.stderr
    assert "passed" in passed.stdout
    assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    faces = read_faces(clean)
    del faces[4]
    holed = tmp_path / "holed.stp"
    write_step(compound(faces), holed, "MM")
    opened = run_check(holed, "--json")  # without a network, a hole is open boundary
    assert opened.returncode == 0
    assert json.loads(opened.stdout)["free_edges_open_boundary"] == 16
    faces = read_faces(clean)
    faces[4] = moved(faces[4], 0.02)
    write_step(compound(faces), holed, "MM")
    failed = run_check(holed)
    assert failed.returncode == 4
    assert "free_edges_gaps" in failed.stdout


def test_cli_unreadable_input_exits_2_with_one_line(
    converted: dict[str, Converted | str], tmp_path: Path
) -> None:
    text = written(converted, HULLS[0]).step.read_bytes()
    path = tmp_path / "truncated.stp"
    path.write_bytes(text[: len(text) // 2])
    result = run_check(path, "--network", written(converted, HULLS[0]).network)
    assert result.returncode == 2
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "truncated" in lines[0]


def test_network_distances_on_a_trimmed_face() -> None:
    # a face from another tool may use part of its surface only: a point on the surface
    # beyond the face is as far as the face's boundary, not on it
    from OCP.collections import Array2_gp_Pnt
    from OCP.GeomAPI import GeomAPI_PointsToBSplineSurface
    from OCP.gp import gp_Pnt

    from hullcad.check.flaws import network_distances

    grid = Array2_gp_Pnt(1, 6, 1, 6)
    for i in range(6):
        for j in range(6):
            x, y = 200.0 * i, 200.0 * j
            grid.SetValue(i + 1, j + 1, gp_Pnt(x, y, x * x / 4000.0))
    surface = GeomAPI_PointsToBSplineSurface(grid, 3, 3).Surface()
    assert not (surface.IsURational() or surface.IsVRational())
    u0, u1, v0, v1 = surface.Bounds()
    half = BRepBuilderAPI_MakeFace(surface, u0, 0.5 * (u0 + u1), v0, v1, 1e-6).Face()
    whole = BRepBuilderAPI_MakeFace(surface, 1e-6).Face()
    inside = np.array([surface.Value(0.25 * (u0 + u1), 0.5 * (v0 + v1)).Coord()])
    beyond = np.array([surface.Value(u1, 0.5 * (v0 + v1)).Coord()])  # at x = 1000 mm
    points = np.vstack([inside, beyond])
    on_whole = network_distances([whole], points).distance
    on_half = network_distances([half], points).distance
    assert np.allclose(on_whole, 0.0, atol=1e-6)
    assert on_half[0] == pytest.approx(0.0, abs=1e-6)
    edge = np.array(surface.Value(0.5 * (u0 + u1), 0.5 * (v0 + v1)).Coord())
    assert on_half[1] == pytest.approx(np.linalg.norm(beyond[0] - edge), rel=1e-3)
    assert on_half[1] > 400.0


def test_network_distances_on_a_rational_surface() -> None:
    # files from other tools carry NURBS (here a quarter cylinder of radius 1000 mm, exact
    # only with weights): distances must come from the rational surface, not its poles
    from OCP.Geom import Geom_CylindricalSurface, Geom_RectangularTrimmedSurface
    from OCP.GeomConvert import GeomConvert
    from OCP.gp import gp_Ax3

    from hullcad.check.flaws import network_distances

    cylinder = Geom_CylindricalSurface(gp_Ax3(), 1000.0)
    nurbs = GeomConvert.SurfaceToBSplineSurface_s(
        Geom_RectangularTrimmedSurface(cylinder, 0.0, math.pi / 2, 0.0, 500.0)
    )
    assert nurbs.IsURational() or nurbs.IsVRational()
    face = BRepBuilderAPI_MakeFace(nurbs, 1e-6).Face()
    angles = np.linspace(0.1, 1.4, 7)
    on = np.column_stack([1000 * np.cos(angles), 1000 * np.sin(angles), np.full(7, 250.0)])
    off = on * np.array([1.001, 1.001, 1.0])  # 1 mm outside
    nearest = network_distances([face], np.vstack([on, off]))
    distances, touched = nearest.distance, nearest.touched
    assert np.allclose(distances[:7], 0.0, atol=1e-6)
    assert np.allclose(distances[7:], 1.0, atol=1e-6)
    assert touched.all()


def test_truth_samples_a_rational_surface_on_it() -> None:
    # the true-surface measure reads a NURBS model's faces with their weights: samples of a
    # quarter cylinder lie on it, and a point 1 mm off is 1 mm away
    from OCP.Geom import Geom_CylindricalSurface, Geom_RectangularTrimmedSurface
    from OCP.GeomConvert import GeomConvert
    from OCP.gp import gp_Ax3

    from hullcad.check.truth import NetsSurface

    cylinder = Geom_CylindricalSurface(gp_Ax3(), 1000.0)
    nurbs = GeomConvert.SurfaceToBSplineSurface_s(
        Geom_RectangularTrimmedSurface(cylinder, 0.0, math.pi / 2, 0.0, 500.0)
    )
    surface = NetsSurface.of_faces([BRepBuilderAPI_MakeFace(nurbs, 1e-6).Face()], scale=2.0)
    samples = surface.sample(400)
    radius = np.hypot(samples.points[:, 0], samples.points[:, 1])
    assert np.allclose(radius, 2000.0, atol=1e-6)
    assert samples.weights.sum() == pytest.approx(math.pi / 2 * 2000.0 * 1000.0, rel=1e-3)
    off = np.array([[2001.0 * math.cos(0.7), 2001.0 * math.sin(0.7), 500.0]])
    assert surface.distance(off)[0] == pytest.approx(1.0, abs=1e-6)
