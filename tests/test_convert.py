"""Regions to B-spline patches, a sewn shell, IGES and STEP: exact shared sides, the
designer's points on the surface, every patch one face, files that read back."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import conversion_of

from hullcad.check.locate import locate
from hullcad.check.truth import NetsSurface
from hullcad.convert import Conversion, convert, write
from hullcad.exchange import read_names, read_shape
from hullcad.exchange.topology import shape_faces
from hullcad.network import read_network
from hullcad.network.graph import snapped
from hullcad.surface.curves import SideCurves, sample
from hullcad.tolerance import ENVELOPE_MM, FIT_MM, GAP_MM, LEAN_MM

FIXTURES = Path(__file__).parent.parent / "fixtures"


@pytest.fixture(scope="module")
def series60() -> Conversion:
    return conversion_of("series60_cb070")


def test_sides_are_exactly_the_shared_curves(series60: Conversion) -> None:
    assert series60.sides is not None
    for patch in series60.patches:
        for ref in patch.sides:
            for p in sample(series60.sides.side(*ref), 25):
                assert locate(patch.surface, p)[0] < 1e-9


def test_sides_keep_to_the_designers_curves(series60: Conversion) -> None:
    """The lean sides (fewer knots) stay within LEAN_MM of the interpolants, and pass
    through the corners exactly."""
    assert series60.sides is not None
    designed = SideCurves(snapped(series60.faces.graph), lean=0.0)
    limit = series60.network.tolerances.from_mm(LEAN_MM) * (1 + 1e-9)
    for patch in series60.patches:
        for ref in patch.sides:
            lean, exact = sample(series60.sides.side(*ref), 200), sample(designed.side(*ref), 200)
            assert np.linalg.norm(lean - exact, axis=1).max() <= limit
            assert np.linalg.norm(lean[[0, -1]] - exact[[0, -1]], axis=1).max() < 1e-12


def test_flat_of_bottom_stays_flat(series60: Conversion) -> None:
    """Between the keel and WL0 (z = 0, the flat of bottom's edge), at every station and
    midway between stations, the shell is within 5 mm of z = 0: no hump at the stations, no
    sag between them (an interpolant's overshoot once raised it 0.67 m at midship)."""
    network = series60.network
    mm = network.tolerances.mm_per_unit
    wl0 = network["WL0"].points
    wl0 = wl0[np.argsort(wl0[:, 0])]
    xs = np.unique(wl0[:, 0])
    xs = np.union1d(xs, 0.5 * (xs[1:] + xs[:-1]))
    points = []
    for x in xs:
        # the flat's width at x: WL0's half-breadth there (the narrower neighbour between)
        width = float(np.interp(x, wl0[:, 0], wl0[:, 1]))
        for y in np.linspace(0.0, 0.98 * width, 12):
            points.append((x, y, 0.0))
    shell = NetsSurface([p.net for p in series60.patches], scale=mm)
    off = shell.distance(np.array(points) * mm)
    assert len(points) > 200 and off.max() <= 5.0, f"{off.max():.2f} mm off the flat"


def test_shell_stays_inside_the_lines(series60: Conversion) -> None:
    """Not below the base line or across the centre plane by more than ENVELOPE_MM, nor
    beyond B/2 by more than 1 mm, sampled densely (its poles are kept inside the designer's
    curves' box, and WL1's spline keeps B/2, given at ST5 and ST6, between them)."""
    mm = series60.network.tolerances.mm_per_unit
    low, high = series60.network.bbox()
    for patch in series60.patches:
        p = patch.net.sweep(12)
        assert (low[2] - p[:, 2].min()) * mm <= ENVELOPE_MM, f"{patch.name} below the base"
        assert -p[:, 1].min() * mm <= ENVELOPE_MM, f"{patch.name} across the centre plane"
        assert (p[:, 1].max() - high[1]) * mm <= 1.0, f"{patch.name} beyond B/2"


def test_shell_is_watertight_and_valid(series60: Conversion) -> None:
    report = series60.report
    assert report["is_shell"] and report["valid"]
    assert report["shell_faces"] == report["patches"] == len(series60.patches)
    assert report["multiple_edges"] == 0
    assert report["max_gap_mm"] < GAP_MM
    # the designer's points, boundary and interior, lie on the shell
    assert report["network_max_mm"] <= FIT_MM
    assert all(p["network_max_mm"] <= FIT_MM for p in report["per_patch"])


def test_free_edges_lie_on_the_open_boundary(series60: Conversion) -> None:
    from OCP.BRepAdaptor import BRepAdaptor_Curve

    from hullcad.exchange.topology import free_edges

    g = series60.faces.graph
    sides = series60.sides
    assert sides is not None
    boundary = np.concatenate(
        [
            sample(
                sides.side(g.edges[d >> 1].curve, g.edges[d >> 1].first, g.edges[d >> 1].last), 60
            )
            for loop in series60.faces.boundaries
            for d in loop
        ]
    )
    from scipy.spatial import cKDTree

    tree = cKDTree(boundary)
    scale = float(np.ptp(boundary, axis=0).max())
    for edge in free_edges(series60.shape):
        curve = BRepAdaptor_Curve(edge)
        for t in np.linspace(curve.FirstParameter(), curve.LastParameter(), 5):
            p = curve.Value(float(t))
            assert tree.query([p.X(), p.Y(), p.Z()])[0] < 1e-3 * scale


def test_files_read_back(series60: Conversion, tmp_path: Path) -> None:
    iges, step, ap242 = tmp_path / "h.igs", tmp_path / "h.stp", tmp_path / "h242.stp"
    write(series60, iges=iges, step=step, report=tmp_path / "r.json")
    write(series60, step=ap242, ap242=True)
    for path in (iges, step, ap242):
        shape = read_shape(path, "M")
        assert len(shape_faces(shape)) == len(series60.patches)
    assert sorted(read_names(step)) == sorted(p.name for p in series60.patches)
    assert "AP242" in ap242.read_text()[:2000] or "ap242" in ap242.read_text()[:2000].lower()
    assert (tmp_path / "r.json").read_text().startswith("{")


def test_mirror_doubles_the_shell(tmp_path: Path) -> None:
    half = conversion_of("series60_cb070")
    both = conversion_of("series60_cb070", mirror=True)
    assert both.report["shell_faces"] == 2 * half.report["shell_faces"]
    assert both.report["is_shell"]
    # the starboard faces are named after their port images, and written so
    port = [p.name for p in half.patches]
    assert sorted(both.names) == sorted(port + [f"{n}_stbd" for n in port])
    write(both, step=tmp_path / "both.stp")
    assert sorted(read_names(tmp_path / "both.stp")) == sorted(both.names)


@pytest.mark.parametrize("triangles", ["split", "degenerate"])
def test_split_layout_converts(triangles: str) -> None:
    result = convert(read_network(FIXTURES / "series60_cb070.hcn"), "split", triangles=triangles)  # type: ignore[arg-type]
    # two triangles at the ends of the flat bottom: 3 quads each, or one degenerate quad
    expected = 94 + (6 if triangles == "split" else 2)
    assert result.report["patches"] == expected == result.partition.patches
    assert result.report["is_shell"] and result.report["multiple_edges"] == 0
    assert result.report["max_gap_mm"] < GAP_MM
    assert result.report["network_max_mm"] <= FIT_MM


def test_same_input_same_geometry() -> None:
    # conversion_of sews patches made once (surfaced, then assembled); convert runs it all:
    # type_a, the default hull (its exact layout, first fits and G1 refits along its seams)
    a = conversion_of("type_a")  # converted earlier in this process, or now
    b = convert(read_network(FIXTURES / "type_a.hcn"))
    for p, q in zip(a.patches, b.patches, strict=True):
        assert p.name == q.name
        assert p.surface.NbUPoles() == q.surface.NbUPoles()
        for i in range(1, p.surface.NbUPoles() + 1):
            for j in range(1, p.surface.NbVPoles() + 1):
                assert p.surface.Pole(i, j).IsEqual(q.surface.Pole(i, j), 0.0)
    # and reports the same figures (all but the stages' seconds)
    assert {**a.report, "seconds": None} == {**b.report, "seconds": None}
