"""Tangent continuity where patches share a smooth side, and folds found where they fold.

Layouts whose patches meet along smooth sides (the Series 60 lines plan, the Wigley hull cut
into blocks, a small grid network with every face its own patch) are converted, written as
IGES and STEP and read back by ``hullcad check``: across every smooth shared side the two
faces' normals must agree within 0.5 degrees, and the designer's points stay within 0.5 mm.
A patch folded back over its neighbour must read as a large angle, not as a small one.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pytest
from conftest import conversion_of
from gridnet import GridSpec, grid_network

from hullcad.check.file_check import check_file
from hullcad.check.gates import CheckReport
from hullcad.check.seams import SeamReport, seams
from hullcad.exchange import faces_from_surfaces, sew, write_iges, write_step
from hullcad.network import Faces, Network, faces_of, read_network
from hullcad.network.graph import snapped
from hullcad.partition import Partition, partition
from hullcad.partition.regions import region_of
from hullcad.surface.bspline import from_net
from hullcad.surface.curves import SideCurves
from hullcad.surface.patch import Patch, build_patches
from hullcad.tolerance import FIT_AIM, FIT_MM, G1_DEG, GAP_MM

FIXTURES = Path(__file__).resolve().parents[1] / "fixtures"
NETWORK_MM = FIT_MM


@dataclass(frozen=True, eq=False)
class Built:
    """A network's patches, their own seam figures and the files' check reports."""

    network: Network
    faces: Faces
    patches: list[Patch]
    seams: SeamReport
    reports: dict[str, CheckReport]
    folder: Path


def write_patches(patches: list[Patch], network: Network, folder: Path) -> dict[str, Path]:
    """The patches sewn and written as IGES and STEP."""
    tol = 1e-7 * float(np.linalg.norm(np.subtract(*network.bbox())))
    shape = sew(faces_from_surfaces([p.surface for p in patches], tol), tol).shape
    files = {"iges": folder / "hull.igs", "step": folder / "hull.stp"}
    write_iges(shape, files["iges"], network.units)
    write_step(shape, files["step"], network.units)
    return files


def build(network: Network, layout: Partition, faces: Faces, folder: Path) -> Built:
    """Patches of a layout, their seams, and the strict check of both files."""
    patches = build_patches(layout, faces, network.tolerances.from_mm(FIT_AIM * FIT_MM))
    return measured(network, faces, patches, folder)


def measured(network: Network, faces: Faces, patches: list[Patch], folder: Path) -> Built:
    """The patches' seams, and the strict check of both files."""
    joints = seams(faces, patches, SideCurves(snapped(faces.graph)))
    files = write_patches(patches, network, folder)
    reports = {kind: check_file(path, network) for kind, path in files.items()}
    return Built(network, faces, patches, joints, reports, folder)


def blocks(faces: Faces, xs: list[float], zs: list[float]) -> Partition:
    """The faces grouped by which band of x and of z their centre falls in, each group one
    region (the bands' limits must be curves of the network)."""
    groups: dict[tuple[int, int], set[int]] = {}
    for f in faces.faces:
        centre = faces.graph.nodes[list(f.nodes)].mean(axis=0)
        key = (int(np.searchsorted(xs, centre[0])), int(np.searchsorted(zs, centre[2])))
        groups.setdefault(key, set()).add(f.id)
    regions = tuple(region_of(faces, members) for members in groups.values())
    assert all(r is not None for r in regions)
    return Partition(regions, "blocks", len(faces.faces), 0.0)  # type: ignore[arg-type]


@pytest.fixture(scope="module")
def series60(tmp_path_factory: pytest.TempPathFactory) -> Built:
    done = conversion_of("series60_cb070")  # its exact layout's patches, made once per run
    return measured(done.network, done.faces, done.patches, tmp_path_factory.mktemp("series60"))


@pytest.fixture(scope="module")
def wigley(tmp_path_factory: pytest.TempPathFactory) -> Built:
    network = read_network(FIXTURES / "wigley.hcn")
    found = faces_of(network)
    layout = blocks(found, [-20.0, 20.0], [-3.125])
    return build(network, layout, found, tmp_path_factory.mktemp("wigley"))


@pytest.fixture(scope="module")
def grid(tmp_path_factory: pytest.TempPathFactory) -> Built:
    network = grid_network(GridSpec(4, 3), samples=2)
    found = faces_of(network)
    layout = partition(found, "split")
    return build(network, layout, found, tmp_path_factory.mktemp("grid"))


CASES = ["series60", "wigley", "grid"]


@pytest.mark.parametrize("case", CASES)
def test_patches_share_smooth_sides(case: str, request: pytest.FixtureRequest) -> None:
    built: Built = request.getfixturevalue(case)
    assert len(built.patches) > 1
    assert len(built.seams.smooth_angles) > 0  # there are smooth shared sides to measure


@pytest.mark.parametrize("case", CASES)
def test_g1_across_smooth_sides(case: str, request: pytest.FixtureRequest) -> None:
    built: Built = request.getfixturevalue(case)
    assert built.seams.g1_smooth_max <= G1_DEG
    for kind, report in built.reports.items():
        assert report.g1_smooth_max_deg <= G1_DEG, kind
        assert report.passed, (kind, report.failures)


@pytest.mark.parametrize("case", CASES)
def test_designers_points_on_the_surface(case: str, request: pytest.FixtureRequest) -> None:
    built: Built = request.getfixturevalue(case)
    for report in built.reports.values():
        assert report.network_max_mm is not None and report.network_max_mm <= NETWORK_MM
    for patch in built.patches:
        assert built.network.tolerances.to_mm(patch.deviation) <= NETWORK_MM, patch.name


def test_singular_nodes_are_where_the_network_has_no_tangent_plane(series60: Built) -> None:
    """Series 60's stern profile meets station 0 and its stem meets station 10 at an angle:
    the curves there span no one plane, so the patches meet at those nodes at an angle."""
    nodes = {tuple(np.round(s.point, 6)): s.angle for p in series60.patches for s in p.singular}
    assert nodes
    graph = series60.faces.graph
    for point, angle in nodes.items():
        assert angle > G1_DEG
        assert np.linalg.norm(graph.nodes - np.array(point), axis=1).min() < 1e-9


def test_convert_reports_the_singular_nodes() -> None:
    # the report names them, in mm: Series 60's two are on the centre plane at the AP and
    # the FP, where the profile meets the end stations; the patches turn to each other
    # only near them (within a short reach of the node)
    result = conversion_of("series60_cb070")
    network = result.network
    nodes = result.report["g1_singular_nodes"]
    low, high = network.bbox()
    ends = {round(network.tolerances.to_mm(x)) for x in (low[0], high[0])}
    assert len(nodes) == 2
    assert {round(n["point_mm"][0]) for n in nodes} == ends
    for node in nodes:
        assert abs(node["point_mm"][1]) < 1e-6
        assert node["angle_deg"] > G1_DEG
        assert 0 < node["reach_mm"] < 0.01 * network.tolerances.to_mm(high[0] - low[0])


def test_both_checks_leave_out_a_singular_nodes_reach_alike(tmp_path: Path) -> None:
    """half_knuckle's smooth side CH1 meets the stem's knuckle where the curves span no
    tangent plane: the conversion's own check and the check of the files it writes find
    the same node and reach, leave it out alike and pass; beyond the reach G1 holds."""
    from hullcad.convert import convert, write

    network = read_network(Path(__file__).parent / "data" / "half_knuckle.hcn")
    result = convert(network)
    own = result.report["g1_singular_nodes"]
    assert len(own) == 1 and own[0]["angle_deg"] > 10 * G1_DEG
    assert not result.report["gate_failures"]
    files = {"iges": tmp_path / "hull.igs", "step": tmp_path / "hull.stp"}
    write(result, **files)
    for kind, path in files.items():
        for given in (None, network):
            report = check_file(path, given)
            assert report.passed, (kind, given is not None, report.failures)
            assert report.g1_smooth_max_deg <= G1_DEG
            [node] = report.g1_singular_nodes
            assert np.allclose(node.point_mm, own[0]["point_mm"], atol=1e-3), kind
            assert node.angle_deg == pytest.approx(own[0]["angle_deg"], abs=0.01), kind
            # the network's edge by its length, the conversion's by its parameter
            assert node.reach_mm == pytest.approx(own[0]["reach_mm"], rel=1e-2), kind


def folded(patch: Patch, side: int) -> Patch:
    """The patch with the interior poles next to one side mirrored through that side's
    poles: it turns back over its neighbour there (its sides, and so the seam, unchanged)."""
    poles = patch.net.poles.copy()
    rows = slice(1, -1)
    edge, inner = {0: ((rows, 0), (rows, 1)), 1: ((-1, rows), (-2, rows))}[side]
    poles[inner] = 2 * poles[edge] - poles[inner]
    net = patch.net.with_poles(poles)
    return replace(patch, net=net, surface=from_net(net))


def test_a_fold_is_a_large_angle(series60: Built, tmp_path: Path) -> None:
    """The strip between two waterlines (WL3-WL4-ST0-STEM), folded at its side on WL3
    (u = 1)."""
    k = next(i for i, p in enumerate(series60.patches) if p.name == "WL3-WL4-ST0-STEM")
    patches = list(series60.patches)
    patches[k] = folded(patches[k], 1)
    own = seams(series60.faces, patches, SideCurves(snapped(series60.faces.graph)))
    assert own.g1_smooth_max > 90.0
    for kind, path in write_patches(patches, series60.network, tmp_path).items():
        report = check_file(path, series60.network)
        assert report.max_gap_mm <= GAP_MM, kind  # still closed: the fold is at the side
        assert report.g1_smooth_max_deg > 90.0, kind
        assert not report.passed
