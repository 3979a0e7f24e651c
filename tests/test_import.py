"""``hullcad import``: offsets tables and IGES/STEP/3DM/DXF lines plans to networks that have
the designer's faces, chines and knuckles, convert, and pass the strict check; every bad file
a one-line error with exit code 2 and no output."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from OCP.BRep import BRep_Builder
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge
from OCP.GeomAPI import GeomAPI_ProjectPointOnCurve
from OCP.gp import gp_Pnt
from OCP.TopoDS import TopoDS_Compound

from hullcad.check.file_check import inspect_file
from hullcad.convert import convert, write
from hullcad.exchange.wireframe import Piece, WireCurve, sample
from hullcad.importer import import_files
from hullcad.network import Network, faces_of, read_network
from hullcad.network.offsets import read_offsets
from hullcad.surface.curves import polycurve_spline, to_numpy
from hullcad.tolerance import FIT_MM

ROOT = Path(__file__).parent.parent
FIXTURES = ROOT / "fixtures"
PUBLIC = Path("/work/public-data/hullmod")
HULLMOD = [PUBLIC / n for n in ("test_1_hull_sections.igs", "test_1_simetry_line.igs")]
HULLMOD_DECK = PUBLIC / "test_1_deck.igs"


def passes_strict(network: Network, tmp_path: Path) -> None:
    """Convert, write IGES and STEP, and check both against the network at the strict gate."""
    iges, step = tmp_path / "hull.igs", tmp_path / "hull.stp"
    write(convert(network), iges=iges, step=step)
    for path in (iges, step):
        report = inspect_file(path, network).report("strict")
        assert report.passed, (path.name, report.failures)
        assert report.network_max_mm is not None and report.network_max_mm <= FIT_MM


def exact(network: Network) -> list[tuple[str, bool, object]]:
    """Each polycurve as the exact B-spline through its points (breaks at knuckles)."""
    return [
        (c.name, c.chine, polycurve_spline(c.points, c.knuckles).spline) for c in network.polycurves
    ]


def flat(spline: object) -> tuple[np.ndarray, np.ndarray, int]:
    poles, knots, mults, degree = to_numpy(spline)  # type: ignore[arg-type]
    return poles, np.repeat(knots, mults), degree


# -- offsets tables ----------------------------------------------------------------------------


def test_series60_table_gives_the_fixture_exactly() -> None:
    """The CSV holds the numbers of the published table, and imports to the fixture network."""
    published = [
        [float(v) for v in line.split()]
        for line in (FIXTURES / "real" / "series60_cb070.txt").read_text().splitlines()
        if line.strip() and not line.startswith("#")
    ]
    rows = (FIXTURES / "real" / "series60_cb070.csv").read_text().splitlines()
    typed = [[float(v) for v in r.split(",")[1:]] for r in rows if r[:1].isdigit()]
    assert typed == published
    assert read_offsets(FIXTURES / "real" / "series60_cb070.csv") == read_network(
        FIXTURES / "series60_cb070.hcn"
    )


def test_wigley_table_in_feet(tmp_path: Path) -> None:
    """17 x 9 offsets in feet: 16 bays of 8 four-sided faces, each point on the analytic hull
    within the table's rounding, and the hull converts and passes the strict check."""
    network = read_offsets(FIXTURES / "offsets" / "wigley_ft.csv")
    assert network.units == "FT"
    found = faces_of(network)
    assert len(found.faces) == 16 * 8
    assert all(len(f.darts) == 4 for f in found.faces)
    pts = np.vstack([c.points for c in network.polycurves])
    x, z = pts[:, 0] - 150.0, pts[:, 2] - 18.75
    y = 15.0 * (1 - (2 * x / 300.0) ** 2) * (1 - (z / 18.75) ** 2)
    assert np.abs(pts[:, 1] - y).max() <= 0.0005 + 1e-12
    passes_strict(network, tmp_path)


def test_keel_deck_and_profile_blocks(tmp_path: Path) -> None:
    """A table with a rising keel, a deck edge above the waterlines and a raked stem."""
    table = tmp_path / "boat.csv"
    table.write_text(
        "HULLCAD OFFSETS 1\nunits,MM\n"
        "half-breadths\nz,0,100,200\n"
        "0,0,0,0\n500,0,300,400\n1000,0,350,450\n1500,0,200,300\n"
        "stations\nx,name,keel_z,deck_y,deck_z\n500,MID1,,420,300\n1000,,,470,300\n"
        "1500,FWD,,320,300\n"
        "profile\nz,fore_x\n100,1800\n200,1900\n"
        "end\n"
    )
    network = read_offsets(table)
    assert {"KEEL", "STERN", "STEM", "MID1", "ST1000", "FWD", "WL100", "DECK"} <= set(network.names)
    assert network["STEM"].points[:, 0].max() == 1900.0 and network["DECK"].points[0, 2] == 300
    # the first station lies in the centre plane (the stern) and WL0 on the keel: not curves
    assert "ST0" not in network and "WL0" not in network
    # the aft bay has no deck edge (the stern stops at z = 200): 2 faces; the next two bays 3
    # each (keel-WL100, WL100-WL200, WL200-DECK); 2 before the raked stem (below WL100 a
    # triangle on the rising keel, above it a quad on the stem)
    assert len(faces_of(network).faces) == 2 + 3 + 3 + 2


# -- CAD lines plans -------------------------------------------------------------------------


def test_sampling_keeps_every_chord_within_the_sag() -> None:
    spline = polycurve_spline(
        np.array([[0, 0, 0], [1, 2, 0], [3, 2.5, 1], [6, 0, 2.0]]), (False,) * 4
    ).spline
    curve = WireCurve("A", "", (Piece(spline, spline.FirstParameter(), spline.LastParameter()),))
    points, knuckles = sample(curve, sag=1e-3, gap=2e-3)
    assert not any(knuckles) and len(points) > 20
    mids = 0.5 * (points[1:] + points[:-1])
    off = [GeomAPI_ProjectPointOnCurve(gp_Pnt(*m), spline).LowerDistance() for m in mids]
    assert max(off) <= 1e-3
    assert np.linalg.norm(np.diff(points, axis=0), axis=1).min() > 2e-3


def test_dxf_lines_plan_with_chines_by_glob(tmp_path: Path) -> None:
    """type_a as DXF splines, one layer per curve: its 62 faces, its chines (by --chine
    globs) and every knuckle come back, and it converts and checks strictly."""
    import ezdxf

    fixture = read_network(FIXTURES / "type_a.hcn")
    doc = ezdxf.new()
    doc.header["$INSUNITS"] = 6
    msp = doc.modelspace()
    for name, _, spline in exact(fixture):
        poles, knots, degree = flat(spline)
        msp.add_open_spline(poles, degree=degree, knots=knots, dxfattribs={"layer": name})
    msp.add_text("lines plan", dxfattribs={"layer": "NOTES"})
    path = tmp_path / "type_a.dxf"
    doc.saveas(path)
    imported = import_files([path], chines=("CH*", "KN*"))
    network = imported.network
    assert sorted(network.names) == sorted(fixture.names)
    assert {c.name for c in network.polycurves if c.chine} == {"CH1", "KN1"}
    assert imported.files[0]["skipped"] == {"TEXT": 1}
    for c in fixture.polycurves:  # interior knuckles (at the ends a K says nothing new)
        got = network[c.name]
        for p in c.points[1:-1][list(c.knuckles[1:-1])]:
            gaps = np.linalg.norm(got.points - p, axis=1)
            assert got.knuckles[int(np.argmin(gaps))] and gaps.min() <= network.tolerance
    assert len(faces_of(network).faces) == len(faces_of(fixture).faces) == 62
    passes_strict(network, tmp_path)


def test_3dm_lines_plan_names_and_layers(tmp_path: Path) -> None:
    """type_a as exact NURBS curves in a 3DM in feet: names, chines by their layer's name,
    faces, the strict check."""
    import rhino3dm

    fixture = read_network(FIXTURES / "type_a.hcn")
    model = rhino3dm.File3dm()
    model.Settings.ModelUnitSystem = rhino3dm.UnitSystem.Feet
    for layer_name in ("Stations", "Lines", "Chines"):
        layer = rhino3dm.Layer()
        layer.Name = layer_name
        model.Layers.Add(layer)
    for name, chine, spline in exact(fixture):
        poles, knots, degree = flat(spline)
        curve = rhino3dm.NurbsCurve(3, False, degree + 1, len(poles))
        for i, (x, y, z) in enumerate(poles / 0.3048):
            curve.Points[i] = rhino3dm.Point4d(x, y, z, 1.0)
        for i, u in enumerate(knots[1:-1]):
            curve.Knots[i] = float(u)
        attributes = rhino3dm.ObjectAttributes()
        attributes.Name = name
        attributes.LayerIndex = 0 if name.startswith("ST") else 2 if chine else 1
        model.Objects.AddCurve(curve, attributes)
    path = tmp_path / "type_a.3dm"
    model.Write(str(path), 7)
    network = import_files([path]).network
    assert network.units == "FT"
    assert sorted(network.names) == sorted(fixture.names)
    assert [c.name for c in network.polycurves if c.chine] == ["CH1", "KN1"]  # layer 'Chines'
    assert len(faces_of(network).faces) == len(faces_of(fixture).faces) == 62
    passes_strict(network, tmp_path)


def write_edges(edges: list[object], path: Path, iges_unit: str) -> Path:
    """A compound of edges to IGES (the numbers as they are, declared ``iges_unit``) or STEP
    (declared mm), by the suffix."""
    from OCP.IGESControl import IGESControl_Writer
    from OCP.STEPControl import STEPControl_StepModelType, STEPControl_Writer

    compound, builder = TopoDS_Compound(), BRep_Builder()
    builder.MakeCompound(compound)
    for edge in edges:
        builder.Add(compound, edge)
    if path.suffix == ".igs":
        writer = IGESControl_Writer(iges_unit, 0)
        writer.AddShape(compound)
        writer.Write(str(path))
    else:
        step = STEPControl_Writer()
        step.Transfer(compound, STEPControl_StepModelType.STEPControl_AsIs)
        step.Write(str(path))
    return path


@pytest.mark.parametrize("kind", ["igs", "stp"])
def test_iges_and_step_curves_named_from_their_planes(kind: str, tmp_path: Path) -> None:
    """Unnamed B-spline curves written by OCCT: each named from its plane, the same faces."""
    fixture = read_network(FIXTURES / "series60_cb070.hcn")
    edges = [BRepBuilderAPI_MakeEdge(spline).Edge() for _, _, spline in exact(fixture)]
    path = write_edges(edges, tmp_path / f"s60.{kind}", "MM")
    network = import_files([path]).network  # both writers declare mm: numbers unscaled
    assert network.units == "MM"
    # named from their planes: ST0.5 is at x = 5, WL0.3 at z = 0.3 T/4 = 0.428571
    assert {"ST5", "ST95", "WL0.428571"} <= set(network.names)
    assert len(faces_of(network).faces) == 96


@pytest.mark.skipif(
    not all(f.is_file() for f in [*HULLMOD, HULLMOD_DECK]),
    reason="public hullmod IGES files not in /work/public-data/hullmod",
)
def test_public_orca3d_sections(tmp_path: Path) -> None:
    """pprebeg/hullmod's IGES section curves (Orca3D, in Rhino) with its centreline and deck
    line: 31 stations, names and layers from the file, the deck's and centreline's bow ends
    (beyond the last station, nothing closes them) left out; converts, checks strictly."""
    imported = import_files([*HULLMOD, HULLMOD_DECK])
    network = imported.network
    stations = [c for c in network.polycurves if c.name.startswith("Station_")]
    assert len(stations) == 31 and "Station_155.000_m" in network
    assert len(faces_of(network).faces) == 31
    assert len(imported.warnings) == 1 and "left out" in imported.warnings[0]
    passes_strict(network, tmp_path)


# -- bad input ---------------------------------------------------------------------------------


def _dxf(tmp: Path, units: int, lines: list[tuple[tuple[float, ...], tuple[float, ...]]]) -> bytes:
    import ezdxf

    doc = ezdxf.new()
    doc.header["$INSUNITS"] = units
    for a, b in lines:
        doc.modelspace().add_line(a, b)
    path = tmp / "x.dxf"
    doc.saveas(path)
    return path.read_bytes()


def _3dm(tmp: Path, unit: str, lines: list[tuple[tuple[float, ...], tuple[float, ...]]]) -> bytes:
    import rhino3dm

    model = rhino3dm.File3dm()
    model.Settings.ModelUnitSystem = getattr(rhino3dm.UnitSystem, unit)
    for a, b in lines:
        model.Objects.AddLine(rhino3dm.Point3d(*a), rhino3dm.Point3d(*b))
    path = tmp / "x.3dm"
    model.Write(str(path), 7)
    return path.read_bytes()


def _occ(tmp: Path, kind: str, lines: list[tuple[tuple[float, ...], tuple[float, ...]]]) -> bytes:
    edges = [BRepBuilderAPI_MakeEdge(gp_Pnt(*a), gp_Pnt(*b)).Edge() for a, b in lines]
    return write_edges(edges, tmp / f"x.{kind}", "M").read_bytes()


PARALLEL = [((0, 0, 0), (10, 0, 0)), ((0, 1, 0), (10, 1, 0))]
CROSSING = [((0, 0, 0), (10, 0, 0)), ((5, -1, 0), (5, 1, 0)), ((1, -1, 0), (1, 1, 0))]
GARBAGE = bytes(np.random.default_rng(5).integers(0, 256, 4000, dtype=np.uint8))
TABLE = (FIXTURES / "real" / "series60_cb070.csv").read_text()


def bad_files(tmp: Path) -> dict[str, tuple[bytes, tuple[str, ...], str]]:
    """name -> (content, extra arguments, a word the message must hold)."""
    cases: dict[str, tuple[bytes, tuple[str, ...], str]] = {}
    for kind, good, never in (
        ("igs", _occ(tmp, "igs", CROSSING), _occ(tmp, "igs", PARALLEL)),
        ("stp", _occ(tmp, "stp", CROSSING), _occ(tmp, "stp", PARALLEL)),
        ("dxf", _dxf(tmp, 6, CROSSING), _dxf(tmp, 6, PARALLEL)),
        ("3dm", _3dm(tmp, "Meters", CROSSING), _3dm(tmp, "Meters", PARALLEL)),
    ):
        cases[f"empty.{kind}"] = (b"", (), "empty")
        cases[f"garbage.{kind}"] = (GARBAGE, (), "")
        cases[f"truncated.{kind}"] = (good[: len(good) // 2], (), "")
        cases[f"never-cross.{kind}"] = (never, (), "crosses no other curve")
        cases[f"wrong-units.{kind}"] = (good, ("--units", "YD"), "unknown unit")
    cases["no-units.dxf"] = (_dxf(tmp, 0, CROSSING), (), "--source-units")
    cases["no-units.3dm"] = (_3dm(tmp, "None", CROSSING), (), "--source-units")
    cases["empty.csv"] = (b"", (), "empty")
    cases["garbage.csv"] = (GARBAGE, (), "")
    cases["truncated.csv"] = (TABLE[: len(TABLE) // 2].encode(), (), "truncated")
    cases["wrong-units.csv"] = (TABLE.replace("units,M", "units,furlong").encode(), (), "units")
    one = "HULLCAD OFFSETS 1\nunits,M\nhalf-breadths\nz,0,1,2\n0,1,2,3\nend\n"
    cases["never-cross.csv"] = (one.encode(), (), "crosses no other curve")
    hole = TABLE.replace("\n2,0.2652,0.4723,", "\n2,0.2652,,")
    cases["blank-inside.csv"] = (hole.encode(), (), "blank at waterline")
    cases["unknown.xyz"] = (b"1 2 3\n", (), "hullcad import reads")
    return cases


def run_import(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    """``hullcad import ARGS`` in this process, through the entry point's error handling."""
    from hullcad import cli

    old = sys.argv
    sys.argv = ["hullcad", "import", *args]
    try:
        cli.main()
        code = 0
    except SystemExit as exc:
        code = int(exc.code or 0)
    finally:
        sys.argv = old
    return code, capsys.readouterr().err


#: run in a child process too, as the command line runs them (a crash would show there)
IN_A_PROCESS = ("garbage.igs", "truncated.3dm", "garbage.dxf", "truncated.csv")


def test_every_bad_file_is_one_line_exit_2_and_no_output(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    made = tmp_path / "made"
    made.mkdir()
    cases = bad_files(made)
    capsys.readouterr()
    assert len(cases) == 29
    env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
    for name, (content, extra, word) in cases.items():
        path = tmp_path / name
        path.write_bytes(content)
        out = tmp_path / f"{name}.hcn"
        args = [str(path), "-o", str(out), *extra]
        runs = [run_import(args, capsys)]
        if name in IN_A_PROCESS:
            run = subprocess.run(
                [sys.executable, "-m", "hullcad", "import", *args],
                capture_output=True,
                text=True,
                timeout=120,
                env=env,
            )
            runs.append((run.returncode, run.stderr))
        for code, err in runs:
            lines = err.strip().splitlines()
            assert code == 2, (name, code, err[-800:])
            assert len(lines) == 1 and "Traceback" not in err, (name, err)
            assert (name in lines[0] or extra) and word in lines[0], (name, lines[0])
            assert not out.exists(), name
