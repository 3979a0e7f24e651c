"""What we write is read as we meant it: the design intent in our IGES and STEP files.

Every file ``convert`` writes (every fixture, with and without ``--mirror`` and ``--close``,
IGES and STEP) passes ``hullcad check`` at the strict gate with no other argument: the file
says which edges are chines, knuckles or designed corners and which faces it holds. The
check sees a face that is missing, grades the distance to the network when it has one, and
answers a damaged file with one line. Faces carry designer's names that build123d and gmsh
show, and gmsh reads the IGES as one sewn shell.
"""

from __future__ import annotations

import ctypes
import json
import re
import subprocess
from dataclasses import dataclass, replace
from pathlib import Path

import pytest
from conftest import conversion_of, run_hullcad
from OCP.BRepBuilderAPI import BRepBuilderAPI_Transform
from OCP.gp import gp_Trsf, gp_Vec

from hullcad.check.file_check import check_file
from hullcad.check.gates import gate_failures
from hullcad.convert import Conversion, convert, write
from hullcad.exchange import ExchangeError, read_names, write_iges, write_step
from hullcad.exchange.design import iges_design, in_child, read_design
from hullcad.exchange.intent import HEADER, from_json
from hullcad.exchange.topology import shape_faces
from hullcad.intent import design_intent
from hullcad.network import read_network
from hullcad.tolerance import FIT_MM, G1_DEG

ROOT = Path(__file__).resolve().parents[1]
FIXTURES = ROOT / "fixtures"
HULLS = sorted(p.stem for p in FIXTURES.glob("*.hcn"))
#: (mirror, close) variants of every conversion (the half hull alone: tests/test_check.py)
VARIANTS = {"mirror": (True, False), "close": (False, True), "mirror-close": (True, True)}
#: the two big hulls take 25 to 50 s per variant: they are checked mirrored and closed at
#: once (starboard chines from the mirrored intent, centre-plane corners and caps together)
BIG = {"type_b", "type_c"}
CASES = [(n, v) for n in HULLS for v in VARIANTS if n not in BIG or v == "mirror-close"]


@dataclass(frozen=True)
class Written:
    """One conversion and the IGES and STEP written from it."""

    conversion: Conversion
    iges: Path
    step: Path


def convert_and_write(folder: Path, name: str, mirror: bool, close: bool) -> Written:
    """``name`` converted (mirrored, closed) and written to ``folder``."""
    conversion = conversion_of(name, mirror=mirror, close=close)
    files = Written(conversion, folder / "hull.igs", folder / "hull.stp")
    write(conversion, iges=files.iges, step=files.step)
    return files


@pytest.fixture(scope="module")
def type_a(tmp_path_factory: pytest.TempPathFactory) -> Written:
    """type_a converted and written."""
    return convert_and_write(tmp_path_factory.mktemp("type_a"), "type_a", False, False)


def one_line_error(result: subprocess.CompletedProcess[str]) -> str:
    """The one line a failed command printed, which must be all it printed."""
    assert result.returncode == 2, (result.returncode, result.stderr[-500:])
    assert result.stdout == "" and "Traceback" not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, lines
    return lines[0]


# ------------------------------------------------------------------------------------------
# our own files pass with no other argument


@pytest.mark.parametrize(("name", "variant"), CASES)
def test_every_file_convert_writes_passes_the_check_alone(
    tmp_path: Path, name: str, variant: str
) -> None:
    files = convert_and_write(tmp_path, name, *VARIANTS[variant])
    for path in (files.iges, files.step):
        report = check_file(path)
        assert report.sharp_edges_from == "file"
        assert report.expected_faces == len(files.conversion.names) == report.faces
        assert report.missing_faces == 0
        assert report.passed, (path.suffix, report.failures)


def test_the_demo_output_passes_the_check_alone(tmp_path: Path) -> None:
    demo = run_hullcad("demo", "-o", tmp_path)
    assert demo.returncode == 0, demo.stderr[-500:]
    for name in ("hull.stp", "hull.igs"):
        result = run_hullcad("check", tmp_path / name, "--json")
        assert result.returncode == 0, result.stdout[-800:]
        assert json.loads(result.stdout)["g1_smooth_max_deg"] <= G1_DEG


def test_the_file_says_where_it_is_sharp(type_a: Written) -> None:
    intent = design_intent(type_a.conversion)
    assert sorted(s.curve for s in intent.sharp) == ["CH1", "KN1"]  # type_a's two chines
    assert {s.kind for s in intent.sharp} == {"chine"}
    step = type_a.step.read_text()
    assert "EDGE_CURVE('chine CH1'" in step and "EDGE_CURVE('chine KN1'" in step
    assert "'hullcad design intent'" in step  # a user-defined attribute of the product
    lines = [line[:72].rstrip() for line in type_a.iges.read_text().splitlines()]
    assert HEADER in lines  # in the start section, where people read it too
    for path in (type_a.iges, type_a.step):
        design = read_design(path)
        assert design.intent == from_json(intent.to_json())
        assert sorted(design.names) == sorted(type_a.conversion.names)


def test_without_the_intent_chines_read_as_broken_seams(type_a: Written, tmp_path: Path) -> None:
    # the same shell without its intent: type_a's 10 to 18 degree chines are smooth seams
    # to a check that only has the angles, so the intent is what makes the check pass
    bare = tmp_path / "bare.stp"
    write_step(type_a.conversion.shape, bare, "M", type_a.conversion.names)
    report = check_file(bare)
    assert report.sharp_edges_from == "angle"
    assert report.g1_smooth_max_deg > 10.0 and not report.passed
    assert check_file(type_a.step).passed


# ------------------------------------------------------------------------------------------
# the check is reliable both ways


def translated(path: Path, dz: float) -> object:
    """The shape of ``path`` (mm) moved by ``dz`` mm along z."""
    trsf = gp_Trsf()
    trsf.SetTranslation(gp_Vec(0.0, 0.0, dz))
    return BRepBuilderAPI_Transform(read_design(path).shape, trsf, True).Shape()


def test_the_strict_gate_grades_the_distance_to_the_network(
    type_a: Written, tmp_path: Path
) -> None:
    network = FIXTURES / "type_a.hcn"
    assert check_file(type_a.step, network).passed
    moved = tmp_path / "moved.stp"
    write_step(translated(type_a.step, 20.0), moved, "MM", type_a.conversion.names)
    report = check_file(moved, network)
    assert report.network_max_mm is not None and report.network_max_mm > 10.0
    assert any(f.startswith("network_max_mm") for f in report.failures)
    # not measured, not graded
    values = {**report.as_dict(), "network_max_mm": None}
    assert not any(f.startswith("network_max_mm") for f in gate_failures(values, "strict"))
    # the limits are the network's Tolerances' (FIT_MM unless given): looser ones pass
    # the moved file's distances (its free edges, off the open boundary, are gaps still)
    assert report.tolerances.fit_mm == FIT_MM
    looser = replace(report.tolerances, fit_mm=100.0, envelope_mm=100.0)
    loose = check_file(moved, network, tolerances=looser)
    assert loose.tolerances == looser and loose.network_max_mm == report.network_max_mm
    distances = {"network_max_mm", "curve_max_mm", "envelope_mm"}
    assert "network_max_mm" in {f.split()[0] for f in report.failures}
    assert not distances & {f.split()[0] for f in loose.failures}


def without_a_face(text: str, name: str) -> str:
    """A STEP file's text with the ADVANCED_FACE called ``name`` taken out of it and out of
    its shell's list of faces."""
    match = re.search(rf"#(\d+) = ADVANCED_FACE\('{re.escape(name)}'.*?;\n", text, re.S)
    assert match, name
    text = text[: match.start()] + text[match.end() :]
    ref = f"#{match.group(1)}"
    text, count = re.subn(rf",\s*{ref}(?=[,)])|{ref}\s*,\s*", "", text, count=1)
    assert count == 1
    return text


def test_a_face_taken_out_of_a_step_file_is_missing(type_a: Written, tmp_path: Path) -> None:
    name = type_a.conversion.names[1]
    damaged = tmp_path / "two_faces.stp"
    damaged.write_text(without_a_face(type_a.step.read_text(), name))
    result = run_hullcad("check", damaged)
    assert result.returncode == 4, result.stdout[-800:]
    failing = [line for line in result.stdout.splitlines() if "missing_faces =" in line]
    assert failing and name in failing[0]
    report = check_file(damaged)
    assert (report.faces, report.expected_faces, report.missing_faces) == (2, 3, 1)
    assert report.missing_face_names == (name,)


def test_a_face_left_out_of_an_iges_file_is_missing(type_a: Written, tmp_path: Path) -> None:
    # the IGES of a shell with one face less that still carries the whole hull's intent
    conversion = type_a.conversion
    faces = shape_faces(conversion.shape)
    keep = [0, 2]
    from hullcad.exchange.shell import sew

    shell = sew([faces[k] for k in keep], 1e-7).shape
    names = [conversion.names[k] for k in keep]
    path = tmp_path / "one_less.igs"
    write_iges(shell, path, "M", names, intent=design_intent(conversion))
    report = check_file(path)
    assert (report.faces, report.missing_faces) == (2, 1)
    assert report.missing_face_names == (conversion.names[1],)
    assert not report.passed


def damaged_iges(path: Path, out: Path) -> Path:
    """``path`` with a letter put in the back pointer of the 15th parameter line of the
    second B-spline surface, among its poles (OCCT's reader crashes on such a file)."""
    lines = path.read_text().splitlines()
    entries = [line for line in lines if line[72] == "D"]
    second = [int(e[73:]) for e in entries[::2] if int(e[:8]) == 128][1]
    owned = [i for i, line in enumerate(lines) if line[72] == "P" and int(line[64:72]) == second]
    line = lines[owned[14]]
    lines[owned[14]] = line[:68] + "m" + line[69:]
    out.write_text("\n".join(lines) + "\n")
    return out


def overflowing_iges(path: Path, out: Path) -> Path:
    """``path`` with its first long number made one that overflows (9.9D999...)."""
    lines = path.read_text().splitlines()
    k, match = next(
        (k, m)
        for k, line in enumerate(lines)
        if line[72] == "P" and (m := re.search(r"(?<=,)\d\.\d{6,}(?=,)", line[:64]))
    )
    size = len(match.group(0))
    line = lines[k]
    lines[k] = line[: match.start()] + "9.9D" + "9" * (size - 4) + line[match.end() :]
    out.write_text("\n".join(lines) + "\n")
    return out


def test_a_damaged_iges_file_is_one_line_and_exit_2(type_a: Written, tmp_path: Path) -> None:
    damaged = damaged_iges(type_a.iges, tmp_path / "flipped.igs")
    assert "line" in one_line_error(run_hullcad("check", damaged))
    overflow = overflowing_iges(type_a.iges, tmp_path / "overflow.igs")
    assert "finite" in one_line_error(run_hullcad("check", overflow))


def crash(path: Path) -> object:
    """A reader that dies as OCCT's does on some damaged files."""
    ctypes.string_at(0)  # reads address 0: SIGSEGV
    raise AssertionError("unreachable")


def test_a_reader_crash_costs_a_child_process_not_the_check(
    type_a: Written, tmp_path: Path
) -> None:
    with pytest.raises(ExchangeError, match="crashed"):
        in_child(type_a.iges, crash)  # type: ignore[arg-type]
    # OCCT's own reader, without the record check, on a file it crashes on
    damaged = damaged_iges(type_a.iges, tmp_path / "flipped.igs")
    with pytest.raises(ExchangeError, match="crashed"):
        in_child(damaged, iges_design)
    assert len(shape_faces(in_child(type_a.iges, iges_design).shape)) == 3


# ------------------------------------------------------------------------------------------
# names


def test_faces_are_named_after_their_curves(tmp_path: Path) -> None:
    plain = conversion_of("type_a")
    assert sorted(plain.names) == [
        "CH1-KN1-TRANSOM-STEM",
        "KEEL-CH1-TRANSOM-STEM",
        "KN1-SHEER-TRANSOM-STEM",
    ]
    closed = conversion_of("type_a", close=True, mirror=True)
    assert len(set(closed.names)) == len(closed.names)
    assert "deck" in closed.names and "KEEL-CH1-TRANSOM-STEM_stbd" in closed.names
    # every face its own patch: the pentagon's five quads and four bottom caps numbered
    split = convert(read_network(FIXTURES / "tiny_pentagon.hcn"), method="split", close=True)
    assert len(set(split.names)) == len(split.names) == len(shape_faces(split.shape))
    assert {n for n in split.names if n.startswith("bottom")} == {
        f"bottom[{k}]" for k in (1, 2, 3, 4)
    }
    assert sum(n.startswith("KEEL-SKEG-SHEER-TRANSOM-STEM[") for n in split.names) == 5


def test_single_patch_iges_names_are_the_same_every_run(tmp_path: Path) -> None:
    conversion = conversion_of("wigley")
    seen = set()
    for k in range(5):
        path = tmp_path / f"wigley_{k}.igs"
        write(conversion, iges=path)
        seen.add(tuple(read_names(path)))
    assert seen == {("KEEL-SHEER-STERN-STEM",)}


def test_face_names_show_in_build123d_and_gmsh(type_a: Written, tmp_path: Path) -> None:
    build123d = pytest.importorskip("build123d")
    gmsh = pytest.importorskip("gmsh")
    parts = tmp_path / "parts.stp"
    write(type_a.conversion, step=parts, parts=True)
    names = sorted(type_a.conversion.names)
    hull = build123d.import_step(str(parts))
    assert hull.label == "hull"
    assert sorted(child.label for child in hull.children) == names
    assert check_file(parts).passed  # the check sews the parts' faces
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    try:
        gmsh.open(str(parts))
        labels = [
            gmsh.model.getEntityName(2, t).split("/")[-1] for _, t in gmsh.model.getEntities(2)
        ]
        assert sorted(labels) == names
        gmsh.clear()
        gmsh.open(str(type_a.iges))  # the IGES comes in as one sewn shell: shared curves
        assert len(gmsh.model.getEntities(2)) == 3
        assert len(gmsh.model.getEntities(1)) == 10  # 12 with each face its own edges
    finally:
        gmsh.finalize()
