"""``--close``: caps make the half hull a closed, valid solid whose volume is right.

The volume is checked three ways: against the flux of the hull patches alone (the caps are
ruled along y or lie in y = 0, so they add nothing to the integral of y n_y: this checks
the closure exactly), against the lines plan's section areas (``sections.py``: no surface,
no OCCT) and, for the Wigley hull, against its analytic volume. type_b and type_c are left
out: they convert too slowly for the suite.
"""

from __future__ import annotations

import json
import subprocess
import sys
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
import sections
from conftest import conversion_of
from OCP.BRep import BRep_Tool
from OCP.BRepAlgoAPI import BRepAlgoAPI_Common
from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox
from OCP.collections import IndexedMap_TopoDS_Shape_TopTools_ShapeMapHasher as ShapeMap
from OCP.gp import gp_Pnt, gp_Vec
from OCP.TopAbs import TopAbs_FACE, TopAbs_REVERSED, TopAbs_SOLID
from OCP.TopExp import TopExp_Explorer
from OCP.TopoDS import TopoDS, TopoDS_Shape

from hullcad.check.file_check import Inspection, inspect_file
from hullcad.check.gates import gate_failures
from hullcad.convert import Conversion, convert, sewing_tolerance, write
from hullcad.exchange import (
    CloseError,
    check_valid,
    close_shell,
    read_names,
    read_shape,
    sew,
    shell_volume,
)
from hullcad.exchange.topology import free_edges, shape_faces
from hullcad.hulls.library import WIGLEY_B, WIGLEY_L, WIGLEY_T
from hullcad.network import Network, Polycurve, read_network, write_network
from hullcad.tolerance import FIT_MM

ROOT = Path(__file__).resolve().parents[1]
FIXTURES = ROOT / "fixtures"
HULLS = ["type_a", "type_a_plus", "type_b", "type_c", "wigley", "series60_cb070"]
CAPS = {"deck", "bottom", "transom", "bow", "centre_plane"}
#: the caps each hull must get (at least)
EXPECTED_CAPS = {
    "type_a": {"deck", "transom", "centre_plane"},
    "type_a_plus": {"deck", "transom", "centre_plane"},
    "type_b": {"deck", "centre_plane"},
    "type_c": {"deck", "transom", "bow", "centre_plane"},
    "wigley": {"deck", "centre_plane"},
    "series60_cb070": {"deck", "transom", "bow", "centre_plane"},
}
#: Gauss-Legendre points per knot span, each way, for the flux integral
GAUSS = 6


@pytest.fixture(scope="module")
def closed() -> dict[str, Conversion]:
    return {name: conversion_of(name, close=True) for name in HULLS}


def hull_flux(solid: TopoDS_Shape, names: list[str]) -> float:
    """Sum over the hull patches of the solid of the integral of y n_y (n outwards)."""
    index = ShapeMap()
    for face in shape_faces(solid):
        index.Add(face)
    nodes, weights = np.polynomial.legendre.leggauss(GAUSS)
    total = 0.0
    explorer = TopExp_Explorer(solid, TopAbs_FACE)
    while explorer.More():
        face = TopoDS.Face(explorer.Current())
        explorer.Next()
        if names[index.FindIndex(face) - 1] in CAPS:
            continue
        surface = BRep_Tool.Surface_s(face)
        sign = -1.0 if face.Orientation() == TopAbs_REVERSED else 1.0
        us = [surface.UKnot(i) for i in range(1, surface.NbUKnots() + 1)]
        vs = [surface.VKnot(i) for i in range(1, surface.NbVKnots() + 1)]
        p, du, dv = gp_Pnt(), gp_Vec(), gp_Vec()
        for u0, u1 in zip(us[:-1], us[1:], strict=True):
            for v0, v1 in zip(vs[:-1], vs[1:], strict=True):
                for a, wa in zip(nodes, weights, strict=True):
                    u = 0.5 * (u0 + u1) + 0.5 * (u1 - u0) * a
                    for b, wb in zip(nodes, weights, strict=True):
                        v = 0.5 * (v0 + v1) + 0.5 * (v1 - v0) * b
                        surface.D1(u, v, p, du, dv)
                        normal_y = du.Z() * dv.X() - du.X() * dv.Z()
                        area = 0.25 * (u1 - u0) * (v1 - v0) * wa * wb
                        total += sign * p.Y() * normal_y * area
    return total


@pytest.mark.parametrize("name", HULLS)
def test_closed_solid_is_valid_and_watertight(closed: dict[str, Conversion], name: str) -> None:
    result = closed[name]
    report = result.report
    assert result.shape.ShapeType() == TopAbs_SOLID
    assert result.solid.is_valid and result.solid.wrapped.IsSame(result.shape)  # build123d
    assert report["solid_valid"] and check_valid(result.shape)
    assert report["solid_free_edges"] == 0 == len(free_edges(result.shape))
    assert report["solid_multiple_edges"] == 0
    assert report["volume_m3"] > 0
    # every patch and every cap is one named face of the solid
    names = result.names
    assert len(names) == len(shape_faces(result.shape)) == report["solid_faces"]
    assert sorted(n for n in names if n not in CAPS) == sorted(p.name for p in result.patches)
    assert EXPECTED_CAPS[name] <= set(report["caps"]) <= CAPS
    assert Counter(n for n in names if n in CAPS) == report["caps"]
    # the hull shell itself is untouched: its open boundary is still there
    assert report["free_edges"] > 0 and report["valid"]


@pytest.mark.parametrize("name", HULLS)
def test_hull_stays_inside_its_caps(closed: dict[str, Conversion], name: str) -> None:
    # a hull crossing the centre plane or the end, base and deck planes of its lines plan
    # makes the closed solid self-intersecting (valid to BRepCheck, but booleans fail on it)
    result = closed[name]
    slack = result.network.tolerances.from_mm(FIT_MM)
    low, high = result.network.bbox()
    for patch in result.patches:
        u0, u1, v0, v1 = patch.surface.Bounds()
        points = np.array(
            [
                patch.surface.Value(float(u), float(v)).Coord()
                for u in np.linspace(u0, u1, 80)
                for v in np.linspace(v0, v1, 80)
            ]
        )
        assert points[:, 1].min() >= -slack, f"{patch.name} crosses the centre plane"
        assert points[:, 1].max() <= high[1] + slack, f"{patch.name} beyond the half-breadth"
        for axis in (0, 2):
            assert points[:, axis].min() >= low[axis] - slack, f"{patch.name} axis {axis}"
            assert points[:, axis].max() <= high[axis] + slack, f"{patch.name} axis {axis}"


@pytest.mark.parametrize("name", HULLS)
def test_volume_is_the_flux_of_the_hull_patches(closed: dict[str, Conversion], name: str) -> None:
    result = closed[name]
    volume = result.closed.volume
    assert hull_flux(result.shape, result.names) == pytest.approx(volume, rel=1e-6)


@pytest.mark.parametrize("name", HULLS)
def test_volume_matches_the_lines_plan(closed: dict[str, Conversion], name: str) -> None:
    result = closed[name]
    assert result.closed.volume == pytest.approx(sections.volume(result.network), rel=0.01)


def test_wigley_volume_is_the_analytic_one(closed: dict[str, Conversion]) -> None:
    # y = B/2 (1 - (2x/L)^2) (1 - (z/T)^2): a half hull of 2/9 L B T
    analytic = 2.0 / 9.0 * WIGLEY_L * WIGLEY_B * WIGLEY_T
    assert sections.volume(closed["wigley"].network) == pytest.approx(analytic, rel=1e-4)
    assert closed["wigley"].report["volume_m3"] == pytest.approx(analytic, rel=0.01)


def test_series60_sections_give_its_block_coefficient(closed: dict[str, Conversion]) -> None:
    # the estimate itself, on the published figure: Cb = 0.70 below the design waterline
    network = closed["series60_cb070"].network
    low, high = network.bbox()
    length, breadth = high[0] - low[0], 2 * high[1]
    draught = breadth / 2.5  # the Series 60 parent's B/T (see the fixture's header)
    half = sections.volume(network, z_top=low[2] + draught)
    assert 2 * half / (length * breadth * draught) == pytest.approx(0.70, abs=0.005)


def test_series60_solid_has_its_block_coefficient(closed: dict[str, Conversion]) -> None:
    # the surface reproduces the hull: the closed solid cut at the design waterline by an
    # OCCT boolean (which also proves the solid fit for booleans) has the published Cb
    result = closed["series60_cb070"]
    low, high = result.network.bbox()
    length, breadth = high[0] - low[0], 2 * high[1]
    draught = breadth / 2.5
    half_breadth = float(high[1])
    below = BRepPrimAPI_MakeBox(
        gp_Pnt(low[0] - 1, -1, low[2] - 1), gp_Pnt(high[0] + 1, half_breadth + 1, draught)
    ).Shape()
    common = BRepAlgoAPI_Common(result.shape, below)
    assert common.IsDone() and check_valid(common.Shape())
    displaced = 2 * shell_volume(common.Shape())
    assert displaced / (length * breadth * draught) == pytest.approx(0.70, rel=0.01)


@pytest.mark.parametrize("name", HULLS)
def test_mirrored_closed_hull_is_twice_the_half(closed: dict[str, Conversion], name: str) -> None:
    result = closed[name]
    half = result.sewn
    names = half.face_names([p.name for p in result.patches])
    tol = sewing_tolerance(result.network)
    both = close_shell(half.shape, names, tol, mirror=True)
    assert both.valid and both.free == 0 and both.sewn.multiple == 0
    assert both.volume == pytest.approx(2 * result.closed.volume, rel=1e-6)
    assert "centre_plane" not in both.names
    assert sorted(both.names) == sorted(
        [n for n in result.names if n != "centre_plane"]
        + [f"{n}_stbd" for n in result.names if n != "centre_plane"]
    )


WRITTEN = ["type_a", "series60_cb070"]


@pytest.fixture(scope="module")
def files(
    closed: dict[str, Conversion], tmp_path_factory: pytest.TempPathFactory
) -> dict[str, dict[str, Path]]:
    """The closed hulls written as IGES, STEP and BREP."""
    out = {}
    for name in WRITTEN:
        folder = tmp_path_factory.mktemp(name)
        out[name] = {k: folder / f"hull.{k}" for k in ("igs", "stp", "brep")}
        write(closed[name], iges=out[name]["igs"], step=out[name]["stp"], brep=out[name]["brep"])
    return out


@pytest.mark.parametrize("name", WRITTEN)
def test_closed_files_read_back(
    closed: dict[str, Conversion], files: dict[str, dict[str, Path]], name: str
) -> None:
    result = closed[name]
    paths = files[name]
    volume = result.closed.volume
    for kind in ("stp", "brep"):
        shape = read_shape(paths[kind], "M")
        assert shape.ShapeType() == TopAbs_SOLID and check_valid(shape)
        assert not free_edges(shape)
        assert shell_volume(shape) == pytest.approx(volume, rel=1e-6)
    assert sorted(read_names(paths["stp"])) == sorted(result.names)
    # IGES holds faces, not solids: they sew back into a closed shell of the same volume
    faces = shape_faces(read_shape(paths["igs"], "M"))
    assert len(faces) == len(result.names)
    again = sew(faces, sewing_tolerance(result.network))
    assert again.free == 0 and again.multiple == 0
    assert abs(shell_volume(again.shape)) == pytest.approx(volume, rel=1e-6)


@pytest.mark.parametrize("kind", ["stp", "igs"])
@pytest.mark.parametrize("name", WRITTEN)
def test_gmsh_meshes_the_closed_hull_watertight(
    files: dict[str, dict[str, Path]], name: str, kind: str
) -> None:
    gmsh = pytest.importorskip("gmsh")
    from test_outside_readers import boundary_edges, gmsh_mesh

    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    try:
        _, triangles = gmsh_mesh(files[name][kind])
    finally:
        gmsh.finalize()
    assert len(triangles) > 0
    assert boundary_edges(triangles) == []


def test_cli_close_mirror_reports_the_volume(closed: dict[str, Conversion], tmp_path: Path) -> None:
    out = tmp_path / "hull.stp"
    run = subprocess.run(
        [sys.executable, "-m", "hullcad", "convert", str(FIXTURES / "type_a.hcn")]
        + ["-o", str(tmp_path / "hull.igs"), "--step", str(out), "--report"]
        + [str(tmp_path / "r.json"), "--close", "--mirror"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr
    report = json.loads((tmp_path / "r.json").read_text())
    assert report["close"] and report["mirror"]
    assert report["solid_valid"] and report["solid_free_edges"] == 0
    assert "centre_plane" not in report["caps"]
    assert report["volume_m3"] == pytest.approx(2 * closed["type_a"].report["volume_m3"], rel=1e-6)
    assert shell_volume(read_shape(out, "M")) == pytest.approx(report["volume_m3"], rel=1e-6)


def in_mm(network: Network) -> Network:
    """The same network with coordinates in millimetres."""
    curves = tuple(
        Polycurve(c.name, c.points * 1000.0, c.knuckles, c.crossings, c.chine)
        for c in network.polycurves
    )
    return Network(curves, "MM", network.tolerance * 1000.0, network.source)


def test_volume_is_reported_in_cubic_metres_whatever_the_units(
    closed: dict[str, Conversion],
) -> None:
    metres = closed["type_a"].report["volume_m3"]
    millimetres = convert(in_mm(read_network(FIXTURES / "type_a.hcn")), close=True)
    assert millimetres.report["units"] == "MM"
    assert millimetres.report["volume_m3"] == pytest.approx(millimetres.closed.volume * 1e-9)
    # the same hull, fitted within 0.5 mm in either unit
    assert millimetres.report["volume_m3"] == pytest.approx(metres, rel=1e-3)


def test_a_closed_shell_has_nothing_to_close(closed: dict[str, Conversion]) -> None:
    result = closed["type_a"]
    with pytest.raises(CloseError, match="no open boundary"):
        close_shell(result.closed.sewn.shape, result.names, 1e-6)


def test_cli_close_of_a_starboard_half_is_one_line(tmp_path: Path) -> None:
    network = read_network(FIXTURES / "tiny_quad.hcn")
    flipped = tuple(
        Polycurve(c.name, c.points * [1.0, -1.0, 1.0], c.knuckles, c.crossings, c.chine)
        for c in network.polycurves
    )
    path = tmp_path / "starboard.hcn"
    write_network(Network(flipped, network.units, network.tolerance), path)
    run = subprocess.run(
        [sys.executable, "-m", "hullcad", "convert", path.name, "-o", "out.igs", "--close"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=300,
    )
    assert run.returncode == 2 and "Traceback" not in run.stderr, run.stderr
    assert run.stderr.count("\n") == 1 and "starboard.hcn" in run.stderr
    assert "y < 0" in run.stderr
    assert not (tmp_path / "out.igs").exists()


@pytest.mark.parametrize("kind", ["stp", "igs"])
@pytest.mark.parametrize("name", WRITTEN)
def test_check_passes_the_closed_hull_with_its_network(
    closed: dict[str, Conversion], files: dict[str, dict[str, Path]], name: str, kind: str
) -> None:
    # the caps meet the hull at a designed angle: with the network, check tells them from
    # its surface (no network point off the open boundary lies on a cap) and counts their
    # joins with the sharp edges, so the smooth-side gate judges the hull's own seams only
    inspection = inspect_file(files[name][kind], closed[name].network)
    report = inspection.figures.as_dict()
    assert report["faces"] == len(closed[name].names)
    assert report["free_edges_open_boundary"] == 0 == report["free_edges_gaps"]
    assert gate_failures(report, "strict") == []
    assert report["network_max_mm"] <= FIT_MM
    # the joins of hull and caps are there, among the sharp edges, at their real angles
    assert report["g1_sharp_min_deg"] is not None
    joins = _sharp_angles(inspection)
    assert len(joins) and max(joins) > 45.0


def _sharp_angles(inspection: Inspection) -> list[float]:
    """Largest normal angle along each shared edge the check did not count as smooth."""
    smooth_max = inspection.figures.g1_smooth_max_deg
    return [
        float(f.angles.max())
        for f in inspection.edges
        if f.kind == "shared" and len(f.angles) and f.angles.max() > smooth_max
    ]


def test_check_passes_the_mirrored_closed_hull(tmp_path: Path) -> None:
    # both halves and caps: the check mirrors the network, so the starboard chines are
    # told by the network's image and the caps' and centre plane's joins are corners
    network = read_network(FIXTURES / "type_a.hcn")
    step = tmp_path / "both.stp"
    write(conversion_of("type_a", close=True, mirror=True), step=step)
    report = inspect_file(step, network).figures.as_dict()
    assert gate_failures(report, "strict") == []
    assert report["free_edges_open_boundary"] == 0 == report["free_edges_gaps"]
