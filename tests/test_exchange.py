"""Sewing B-spline patches, and IGES, STEP and BREP out and back (also through gmsh)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from OCP.Bnd import Bnd_Box
from OCP.BRepBndLib import BRepBndLib
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace, BRepBuilderAPI_MakePolygon
from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox
from OCP.collections import Array2_gp_Pnt
from OCP.Geom import Geom_BSplineSurface
from OCP.GeomAbs import GeomAbs_C2
from OCP.GeomAPI import GeomAPI_PointsToBSplineSurface
from OCP.gp import gp_Pnt
from OCP.Interface import Interface_Static
from OCP.TopoDS import TopoDS_Face, TopoDS_Shape

from hullcad.errors import HullcadError
from hullcad.exchange import (
    ExchangeError,
    build123d_shell,
    check_valid,
    faces_from_surfaces,
    mirror_y,
    read_brep,
    read_names,
    read_shape,
    sew,
    shell_volume,
    write_brep,
    write_iges,
    write_step,
)
from hullcad.exchange.topology import free_edges, shape_faces

TOL = 1e-6
NAMES = [f"region_{i}" for i in range(4)]


def sheet() -> Geom_BSplineSurface:
    """A bicubic fit of z = 0.1 x^2 + 0.05 y^2 over [0, 2] x [0, 2]."""
    n = 9
    points = Array2_gp_Pnt(1, n, 1, n)
    for i in range(n):
        for j in range(n):
            x, y = 2.0 * i / (n - 1), 2.0 * j / (n - 1)
            points.SetValue(i + 1, j + 1, gp_Pnt(x, y, 0.1 * x * x + 0.05 * y * y))
    return GeomAPI_PointsToBSplineSurface(points, 3, 3, GeomAbs_C2, 1e-7).Surface()


def tiling() -> list[Geom_BSplineSurface]:
    """The sheet cut into 2 x 2 patches with ``Segment``, so neighbours share sides exactly."""
    whole = sheet()
    u0, u1, v0, v1 = whole.Bounds()
    um, vm = 0.5 * (u0 + u1), 0.5 * (v0 + v1)
    patches = []
    for a, b in ((u0, um), (um, u1)):
        for c, d in ((v0, vm), (vm, v1)):
            patch = whole.Copy()
            patch.Segment(a, b, c, d)
            patches.append(patch)
    return patches


@pytest.fixture(scope="module")
def faces() -> list[TopoDS_Face]:
    return faces_from_surfaces(tiling(), TOL)


@pytest.fixture(scope="module")
def shell(faces: list[TopoDS_Face]) -> TopoDS_Shape:
    return sew(faces, TOL).shape


def bounds(shape: TopoDS_Shape) -> tuple[float, ...]:
    box = Bnd_Box()
    BRepBndLib.Add_s(shape, box)
    lo, hi = box.CornerMin(), box.CornerMax()  # Bnd_Box.Get() is unbound in OCP 8
    return lo.X(), lo.Y(), lo.Z(), hi.X(), hi.Y(), hi.Z()


def quad(*corners: tuple[float, float, float]) -> TopoDS_Face:
    polygon = BRepBuilderAPI_MakePolygon()
    for corner in corners:
        polygon.Add(gp_Pnt(*corner))
    polygon.Close()
    return BRepBuilderAPI_MakeFace(polygon.Wire(), True).Face()


def iges_global(path: Path) -> list[str]:
    """The fields of an IGES file's global section (Hollerith strings unwrapped)."""
    lines = path.read_text(encoding="latin-1").splitlines()
    text = "".join(line[:72] for line in lines if len(line) >= 73 and line[72] == "G")
    fields, i = [], 0
    while i < len(text):
        hollerith = re.match(r"\s*(\d+)H", text[i:])
        if hollerith:
            start = i + hollerith.end()
            end = start + int(hollerith.group(1))
        else:
            start = end = i
            while end < len(text) and text[end] not in ",;":
                end += 1
        fields.append(text[start:end].strip())
        i = end
        if i >= len(text) or text[i] == ";":
            break
        i += 1
    return fields


# --- sewing -----------------------------------------------------------------------------


def test_sewing_the_tiling_gives_one_valid_shell(faces: list[TopoDS_Face]) -> None:
    result = sew(faces, TOL)
    assert result.is_shell
    assert len(shape_faces(result.shape)) == 4
    assert result.free == 8
    assert len(free_edges(result.shape)) == 8
    assert result.multiple == 0
    assert check_valid(result.shape)
    assert sorted(result.faces) == [0, 1, 2, 3]
    assert len({id(f) for f in result.faces.values()}) == 4


def test_free_edges_lie_on_the_outer_boundary(shell: TopoDS_Shape) -> None:
    for edge in free_edges(shell):
        x0, y0, _, x1, y1, _ = bounds(edge)
        on_x = abs(x1 - x0) < 1e-6 and min(abs(x0), abs(x0 - 2.0)) < 1e-6
        on_y = abs(y1 - y0) < 1e-6 and min(abs(y0), abs(y0 - 2.0)) < 1e-6
        assert on_x or on_y


def test_face_names_follow_the_sewn_faces(faces: list[TopoDS_Face]) -> None:
    result = sew(faces, TOL)
    names = result.face_names(NAMES)
    for i, face in result.faces.items():
        assert names[[f.IsSame(face) for f in shape_faces(result.shape)].index(True)] == NAMES[i]
    with pytest.raises(ValueError):
        result.face_names(NAMES[:2])


@pytest.mark.parametrize("non_manifold", [False, True])
def test_three_faces_on_one_edge_count_as_multiple(non_manifold: bool) -> None:
    fin = [
        quad((0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)),
        quad((0, 0, 0), (0, 1, 0), (-1, 1, 0), (-1, 0, 0)),
        quad((0, 0, 0), (0, 1, 0), (0, 1, 1), (0, 0, 1)),
    ]
    result = sew(fin, TOL, non_manifold=non_manifold)
    assert result.multiple == 1


def test_mirror_doubles_the_faces(faces: list[TopoDS_Face], shell: TopoDS_Shape) -> None:
    mirrored = mirror_y(shell)
    assert len(shape_faces(mirrored)) == 4
    _, y0, _, _, y1, _ = bounds(mirrored)
    assert y0 == pytest.approx(-2.0, abs=1e-6) and y1 == pytest.approx(0.0, abs=1e-6)
    both = sew([*shape_faces(shell), *shape_faces(mirrored)], TOL)
    assert both.is_shell and len(shape_faces(both.shape)) == 8
    assert both.free == 12  # the 4 edge pieces on y = 0 are sewn to their mirror images
    assert check_valid(both.shape)


def test_volume_of_a_sewn_box() -> None:
    box = sew(shape_faces(BRepPrimAPI_MakeBox(1.0, 2.0, 3.0).Shape()), TOL)
    assert box.is_shell and box.free == 0 and box.multiple == 0
    assert shell_volume(box.shape) == pytest.approx(6.0, rel=1e-9)


def test_build123d_wraps_the_shell(shell: TopoDS_Shape) -> None:
    wrapped = build123d_shell(shell)
    assert len(wrapped.faces()) == 4
    assert wrapped.is_valid


# --- files ------------------------------------------------------------------------------


def resewn_free_edges(path: Path) -> int:
    return sew(shape_faces(read_shape(path)), TOL).free


def test_brep_round_trip(shell: TopoDS_Shape, tmp_path: Path) -> None:
    path = tmp_path / "hull.brep"
    write_brep(shell, path)
    back = read_brep(path)
    assert len(shape_faces(back)) == 4
    assert resewn_free_edges(path) == 8
    assert list(tmp_path.iterdir()) == [path]  # no temporary left behind


@pytest.mark.parametrize("units", ["M", "MM"])
@pytest.mark.parametrize("schema", ["AP214", "AP242"])
def test_step_round_trip(shell: TopoDS_Shape, tmp_path: Path, schema: str, units: str) -> None:
    path = tmp_path / f"hull_{schema}.stp"
    sewn = sew(shape_faces(shell), TOL)
    write_step(sewn.shape, path, units, sewn.face_names(NAMES), schema=schema)
    text = path.read_text()
    assert ("AUTOMOTIVE_DESIGN" in text) == (schema == "AP214")
    assert ("AP242" in text) == (schema == "AP242")
    unit = "SI_UNIT($,.METRE.)" if units == "M" else "SI_UNIT(.MILLI.,.METRE.)"
    assert unit in text
    back = read_shape(path)
    assert len(shape_faces(back)) == 4
    assert bounds(back)[3] == pytest.approx(2.0, abs=1e-5)  # unscaled, in the file's unit
    assert resewn_free_edges(path) == 8
    assert sorted(read_names(path)) == NAMES


@pytest.mark.parametrize(("units", "flag"), [("M", "6"), ("MM", "2")])
def test_iges_round_trip(shell: TopoDS_Shape, tmp_path: Path, units: str, flag: str) -> None:
    path = tmp_path / "hull.igs"
    write_iges(shell, path, units, NAMES)
    fields = iges_global(path)
    assert fields[13] == flag and fields[14] == units  # unit flag, unit name
    assert fields[22] == "11"  # version flag 11: IGES 5.3
    assert float(fields[19]) == pytest.approx(2.0, abs=1e-5)  # max coordinate, unscaled
    entries = [line for line in path.read_text().splitlines() if line[72:73] == "D"][::2]
    types = sorted(int(line[:8]) for line in entries)
    # brep mode 1: a shell of faces on B-spline surfaces, edges and vertices listed once
    assert types.count(514) == 1 and types.count(510) == 4 and types.count(128) == 4
    assert types.count(504) == 1 and types.count(502) == 1 and 144 not in types
    back = read_shape(path)
    assert len(shape_faces(back)) == 4
    assert free_edges(back) and len(free_edges(back)) == 8  # read back sewn, as written
    assert bounds(back)[3] == pytest.approx(2.0, abs=1e-5)
    assert resewn_free_edges(path) == 8
    assert sorted(read_names(path)) == NAMES


def test_iges_names_longer_than_eight(shell: TopoDS_Shape, tmp_path: Path) -> None:
    path = tmp_path / "long.iges"
    names = [f"port_region_{i}" for i in range(4)]
    write_iges(shell, path, "M", names)
    assert sorted(read_names(path)) == names


def test_reading_in_other_units(shell: TopoDS_Shape, tmp_path: Path) -> None:
    step, iges = tmp_path / "hull.step", tmp_path / "hull.iges"
    write_step(shell, step, "M")
    write_iges(shell, iges, "M")
    for path in (step, iges):
        assert bounds(read_shape(path, units="MM"))[3] == pytest.approx(2000.0, abs=1e-2)


def test_wrong_number_of_names_writes_nothing(shell: TopoDS_Shape, tmp_path: Path) -> None:
    path = tmp_path / "hull.stp"
    with pytest.raises(ValueError):
        write_step(shell, path, "M", NAMES[:3])
    assert not path.exists()


WRITERS = {
    ".stp": lambda shape, path: write_step(shape, path, "M"),
    ".igs": lambda shape, path: write_iges(shape, path, "M"),
    ".brep": write_brep,
}


@pytest.mark.parametrize("suffix", list(WRITERS))
def test_truncated_file_is_an_error(shell: TopoDS_Shape, tmp_path: Path, suffix: str) -> None:
    whole = tmp_path / f"whole{suffix}"
    WRITERS[suffix](shell, whole)
    data = whole.read_bytes()
    half = tmp_path / f"half{suffix}"
    half.write_bytes(data[: len(data) // 2])
    readers = (read_shape, read_names) if suffix != ".brep" else (read_shape,)
    for read in readers:
        with pytest.raises(ExchangeError, match="half") as err:
            read(half)
        assert "\n" not in str(err.value)


def test_writers_keep_stdout_clean_and_restore_parameters(
    shell: TopoDS_Shape, tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    schema = Interface_Static.CVal_s("write.step.schema")
    write_step(shell, tmp_path / "hull.stp", "M", NAMES, schema="AP242")
    write_iges(shell, tmp_path / "hull.igs", "M", NAMES)
    read_shape(tmp_path / "hull.stp")
    read_shape(tmp_path / "hull.igs")
    assert capfd.readouterr().out == ""  # OCCT's messenger prints to stdout otherwise
    assert Interface_Static.CVal_s("write.step.schema") == schema


@pytest.mark.parametrize("suffix", [".stp", ".step", ".igs", ".iges", ".brep"])
def test_empty_file_is_an_error(tmp_path: Path, suffix: str) -> None:
    path = tmp_path / f"empty{suffix}"
    path.write_bytes(b"")
    with pytest.raises(ExchangeError, match="empty"):
        read_shape(path)


@pytest.mark.parametrize("suffix", [".stp", ".igs", ".brep"])
def test_garbage_is_an_error(tmp_path: Path, suffix: str) -> None:
    path = tmp_path / f"garbage{suffix}"
    path.write_text("this is not a CAD file\n" * 20)
    with pytest.raises(ExchangeError, match="garbage") as err:
        read_shape(path)
    assert isinstance(err.value, HullcadError)


def test_missing_and_unknown_files_are_errors(tmp_path: Path) -> None:
    with pytest.raises(ExchangeError, match="no such file"):
        read_shape(tmp_path / "missing.stp")
    other = tmp_path / "hull.obj"
    other.write_text("v 0 0 0\n")
    with pytest.raises(ExchangeError, match="unknown file type"):
        read_shape(other)


# --- gmsh ---------------------------------------------------------------------------------


@pytest.mark.parametrize("suffix", [".stp", ".igs"])
def test_gmsh_reads_and_meshes(shell: TopoDS_Shape, tmp_path: Path, suffix: str) -> None:
    gmsh = pytest.importorskip("gmsh")
    path = tmp_path / f"hull{suffix}"
    if suffix == ".stp":
        write_step(shell, path, "M", NAMES)
    else:
        write_iges(shell, path, "M", NAMES)
    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("hull")
        gmsh.model.occ.importShapes(str(path))
        gmsh.model.occ.synchronize()
        assert len(gmsh.model.getEntities(2)) == 4
        gmsh.model.mesh.generate(2)
        types, tags, _ = gmsh.model.mesh.getElements(2)
        triangles = sum(len(t) for kind, t in zip(types, tags, strict=True) if kind == 2)
        assert triangles > 0
    finally:
        gmsh.finalize()
