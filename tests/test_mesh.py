"""Hexagonal meshing (issue 6): the paper's marching lattice and its honeycomb, SOM, quality,
a conforming mesh across shared edges, VTU/OBJ files and the ``hexmesh`` command."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import meshio
import numpy as np
import pytest
from conftest import conversion_of, run_hullcad
from scipy.spatial import cKDTree

from hullcad.exchange import mirror_y, sew, write_step
from hullcad.exchange.topology import shape_faces
from hullcad.mesh import HexMesh, MeshError, hexagonal, quality, som, write_obj, write_vtu
from hullcad.mesh.honeycomb import honeycomb
from hullcad.mesh.model import INNER
from hullcad.mesh.quality import Quality

ROOT = Path(__file__).resolve().parent.parent
FIXTURES = ROOT / "fixtures"


def _length(shape) -> float:
    """The hull's length L: the x extent of its shell."""
    from OCP.Bnd import Bnd_Box
    from OCP.BRepBndLib import BRepBndLib

    box = Bnd_Box()
    BRepBndLib.Add_s(shape, box)
    return box.CornerMax().X() - box.CornerMin().X()


@pytest.fixture(scope="module")
def wigley():
    return conversion_of("wigley").shape


@pytest.fixture(scope="module")
def type_a_conversion():
    return conversion_of("type_a")


@pytest.fixture(scope="module")
def type_a(type_a_conversion):
    return type_a_conversion.shape


@pytest.fixture(scope="module")
def wigley_mesh(wigley) -> tuple[HexMesh, HexMesh, Quality, Quality]:
    mesh = hexagonal(wigley, _length(wigley) / 100)
    relaxed = som(mesh)
    return mesh, relaxed, quality(mesh), quality(relaxed)


@pytest.fixture(scope="module")
def type_a_mesh(type_a) -> HexMesh:
    return hexagonal(type_a, _length(type_a) / 100)


def test_wigley_meets_the_issue_figures_at_l_over_100(wigley_mesh) -> None:
    _, _, before, after = wigley_mesh
    assert after.hexagon_share >= 0.95
    assert after.edge_cv <= 0.05
    assert after.edge_cv < before.edge_cv
    assert after.angle_p95_deg <= 10.0
    assert after.interior_cells > 0.6 * after.cells


def test_size_is_the_lattice_spacing(wigley, wigley_mesh) -> None:
    """Triangle sides near s, hexagon sides near s / sqrt(3), cells about area / (0.87 s^2)."""
    mesh, _, _, q = wigley_mesh
    s = mesh.size
    tri = mesh.triangulation
    inner = np.all(tri.kind[tri.triangles] == INNER, axis=1)
    t = tri.triangles[inner]
    sides = np.linalg.norm(tri.points[t] - tri.points[np.roll(t, 1, axis=1)], axis=2)
    assert sides.mean() == pytest.approx(s, rel=0.01)
    assert q.edge_mean == pytest.approx(s / np.sqrt(3), rel=0.05)
    from hullcad.mesh import expected_cells
    from hullcad.mesh.geometry import ShellGeometry

    assert mesh.cell_count == pytest.approx(expected_cells(ShellGeometry(wigley), s), rel=0.15)


def test_nodes_lie_on_the_shell(wigley, wigley_mesh) -> None:
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeVertex
    from OCP.BRepExtrema import BRepExtrema_DistShapeShape
    from OCP.gp import gp_Pnt

    for mesh in wigley_mesh[:2]:
        pick = np.random.default_rng(1).choice(len(mesh.nodes), 40, replace=False)
        for p in mesh.nodes[pick]:
            vertex = BRepBuilderAPI_MakeVertex(gp_Pnt(*map(float, p))).Vertex()
            assert BRepExtrema_DistShapeShape(vertex, wigley).Value() < 1e-6


def test_som_keeps_vertices_and_edge_points_on_their_edges(wigley_mesh) -> None:
    mesh, relaxed, _, _ = wigley_mesh
    before, after = mesh.triangulation, relaxed.triangulation
    vertices = before.kind == 2
    assert np.array_equal(before.points[vertices], after.points[vertices])
    on_edge = np.flatnonzero(before.kind == 1)
    moved = np.linalg.norm(after.points[on_edge] - before.points[on_edge], axis=1)
    assert moved.max() > 0  # they slide
    for k in on_edge[:: max(1, len(on_edge) // 30)]:
        curve = mesh.geometry.curves[after.edge[k]]
        assert np.allclose(curve.points(after.param[[k]])[0], after.points[k], atol=1e-9)


def test_som_is_deterministic(type_a_mesh) -> None:
    from hullcad.mesh import Schedule

    short = Schedule(epochs=5, evaluations=10)
    assert np.array_equal(som(type_a_mesh, short).nodes, som(type_a_mesh, short).nodes)


_SOM_DIGEST = """
import hashlib, sys
from OCP.Bnd import Bnd_Box
from OCP.BRepBndLib import BRepBndLib
from hullcad.convert import convert
from hullcad.mesh import hexagonal, som
from hullcad.network import read_network
conversion = convert(read_network(sys.argv[1]))
print(hashlib.sha1(b"".join(p.net.poles.tobytes() for p in conversion.patches)).hexdigest())
shape = conversion.shape
box = Bnd_Box()
BRepBndLib.Add_s(shape, box)
mesh = som(hexagonal(shape, (box.CornerMax().X() - box.CornerMin().X()) / 100))
print(hashlib.sha1(mesh.nodes.tobytes()).hexdigest())
"""


def test_som_does_not_depend_on_the_blas_thread_count() -> None:
    """Threaded BLAS sums dot products in an order that depends on the thread count; the
    patches and the mesh must not: bit-identical with 1 and 2 threads and with the
    variables unset (a fresh process each, since BLAS reads them when loaded)."""
    digests = set()
    names = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")
    for threads in ("1", "2", None):
        env = {k: v for k, v in os.environ.items() if k not in names}
        env.update({name: threads for name in names} if threads is not None else {})
        args = [sys.executable, "-c", _SOM_DIGEST, str(FIXTURES / "wigley.hcn")]
        done = subprocess.run(args, env=env, capture_output=True, text=True, check=True)
        digests.add(done.stdout.strip())
    assert len(digests) == 1, digests


def _shared_edges(mesh: HexMesh) -> dict[int, set[int]]:
    """Shell edges with the faces that have them, for edges of two faces."""
    tri = mesh.triangulation
    faces: dict[int, set[int]] = {}
    for e, f in zip(tri.occ_edge, tri.occ_face, strict=True):
        faces.setdefault(int(e), set()).add(int(f))
    return {e: fs for e, fs in faces.items() if len(fs) == 2}


def _assert_conforming(mesh: HexMesh) -> None:
    shared = _shared_edges(mesh)
    assert shared, "no shared edge to check"
    # no two distinct nodes within 1e-6 m anywhere (so none along a shared edge)
    assert not cKDTree(mesh.nodes).query_pairs(1e-6)
    # every node on a shared edge is a corner of cells of both faces
    cell_of = np.repeat(np.arange(mesh.cell_count), mesh.sides)
    used_by: dict[int, set[int]] = {}
    for node, cell in zip(mesh.cell_nodes.tolist(), cell_of.tolist(), strict=True):
        used_by.setdefault(node, set()).add(int(mesh.cell_face[cell]))
    on_shared = np.flatnonzero(np.isin(mesh.node_edge, list(shared)))
    assert len(on_shared) > 0
    for node in on_shared:
        assert used_by[int(node)] == shared[int(mesh.node_edge[node])]
    # no cracks: every cell side is shared by two cells, except along free edges
    sides, _ = mesh.cell_edges()
    _, count = np.unique(np.sort(sides, axis=1), axis=0, return_counts=True)
    assert set(count.tolist()) <= {1, 2}
    ones = np.unique(np.sort(sides, axis=1), axis=0)[count == 1]
    free = set(range(len(mesh.geometry.curves))) - set(shared)
    for a, b in ones:  # each has an edge point or edge midpoint, which names its edge
        assert int(mesh.node_edge[a]) in free or int(mesh.node_edge[b]) in free


@pytest.fixture(scope="module")
def type_b_meshes() -> tuple[HexMesh, HexMesh, HexMesh]:
    """type_b at L/100: marched, after the Kohonen map alone, and after the full SOM (with
    the fit of the cells near the edges)."""
    from hullcad.mesh import Schedule

    shape = conversion_of("type_b").shape
    mesh = hexagonal(shape, _length(shape) / 100)
    return mesh, som(mesh, Schedule(evaluations=0)), som(mesh)


def test_type_b_keeps_its_hexagons_and_improves_after_som(type_b_meshes) -> None:
    mesh, kohonen, relaxed = type_b_meshes
    before, map_only, after = quality(mesh), quality(kohonen), quality(relaxed)
    # cells on every patch of the shell
    assert len(set(mesh.cell_face.tolist())) == len(conversion_of("type_b").patches)
    assert after.interior_cells == before.interior_cells > 1000
    assert after.hexagon_share >= 0.95
    assert after.edge_cv < map_only.edge_cv < before.edge_cv
    assert after.angle_p95_deg < map_only.angle_p95_deg < before.angle_p95_deg
    _assert_conforming(relaxed)


def test_type_b_meets_the_issue_figures_at_l_over_100(type_b_meshes) -> None:
    after = quality(type_b_meshes[2])
    assert after.edge_cv <= 0.05
    assert after.angle_p95_deg <= 10.0


def test_fit_moves_only_face_nodes_within_their_triangles_and_spoils_no_cell(
    type_b_meshes,
) -> None:
    """The fit after the Kohonen map moves the nodes inside the faces only, each within its
    lattice triangle, lowers its cost, and leaves no corner of any cell (clipped ones too)
    sharper than 30 degrees or flatter than 170 unless it was so before (the barriers are
    penalties: a degree of tolerance)."""
    from hullcad.mesh.equalise import equalise
    from hullcad.mesh.quality import interior_angles

    kohonen = type_b_meshes[1]
    fitted, fit = equalise(kohonen)
    assert fit.cost_after < 0.5 * fit.cost_before
    assert fit.reverted == 0 and fit.min_barycentric > 0.0
    assert np.array_equal(fitted.nodes[fitted.constrained], kohonen.nodes[kohonen.constrained])
    moved = np.linalg.norm(fitted.nodes - kohonen.nodes, axis=1) > 0
    first_triangle_node = len(kohonen.nodes) - len(kohonen.triangulation.triangles)
    assert np.flatnonzero(moved).min() >= first_triangle_node
    for sides in np.unique(kohonen.sides):
        cells = np.flatnonzero(kohonen.sides == sides)
        before, after = interior_angles(kohonen, cells), interior_angles(fitted, cells)
        assert np.all(after >= np.minimum(30.0, before) - 1.0)
        assert np.all(after <= np.maximum(170.0, before) + 1.0)
    _assert_conforming(fitted)


def test_flips_bring_valences_to_six(type_a) -> None:
    from hullcad.mesh.conform import triangulate
    from hullcad.mesh.flips import flip_to_valence
    from hullcad.mesh.geometry import ShellGeometry

    def irregular(tri) -> int:
        pairs = np.concatenate([tri.triangles[:, [0, 1]], tri.triangles[:, [1, 2]]])
        pairs = np.unique(np.sort(np.concatenate([pairs, tri.triangles[:, [2, 0]]]), 1), axis=0)
        valence = np.bincount(pairs.ravel(), minlength=len(tri.points))
        return int(np.count_nonzero((tri.kind == INNER) & (valence != 6)))

    geometry = ShellGeometry(type_a)
    stitched = triangulate(geometry, _length(type_a) / 100)
    flipped = flip_to_valence(stitched)
    assert irregular(flipped) < irregular(stitched)
    assert len(flipped.triangles) == len(stitched.triangles)
    assert np.array_equal(flipped.points, stitched.points)
    _assert_conforming(honeycomb(flipped, geometry))


def test_type_a_mesh_conforms_across_its_patches(type_a_mesh) -> None:
    assert len(set(type_a_mesh.cell_face.tolist())) == 3
    _assert_conforming(type_a_mesh)


def test_both_halves_of_wigley_conform_at_the_centreline(wigley) -> None:
    both = sew(shape_faces(wigley) + shape_faces(mirror_y(wigley)), 1e-5).shape
    mesh = hexagonal(both, _length(wigley) / 100)
    assert len(_shared_edges(mesh)) >= 2  # keel and ends are shared by the two halves
    _assert_conforming(mesh)


def test_vtu_and_obj_read_back(type_a_mesh, tmp_path: Path) -> None:
    write_vtu(type_a_mesh, tmp_path / "m.vtu")
    write_obj(type_a_mesh, tmp_path / "m.obj")
    back = meshio.read(tmp_path / "m.vtu")
    assert sum(len(block.data) for block in back.cells) == type_a_mesh.cell_count
    assert len(back.points) == len(type_a_mesh.nodes)
    assert np.allclose(back.points, type_a_mesh.nodes)
    faces = [ln for ln in (tmp_path / "m.obj").read_text().splitlines() if ln.startswith("f ")]
    assert len(faces) == type_a_mesh.cell_count
    assert sorted({int(b) for b in np.concatenate(back.cell_data["sides"])}) == sorted(
        set(type_a_mesh.sides.tolist())
    )


def test_a_build123d_shell_meshes_like_its_shape(type_a_conversion) -> None:
    shell, shape = type_a_conversion.shell, type_a_conversion.shape
    assert np.array_equal(hexagonal(shell, 0.6).nodes, hexagonal(shape, 0.6).nodes)


def test_bad_sizes_are_refused(type_a) -> None:
    with pytest.raises(MeshError, match="above zero"):
        hexagonal(type_a, 0.0)
    with pytest.raises(MeshError, match="more than"):
        hexagonal(type_a, 1e-5)


def _hexmesh(*args: str | Path, cwd: Path) -> subprocess.CompletedProcess[str]:
    return run_hullcad("hexmesh", *args, cwd=cwd, timeout=600)


def test_cli_json_keys_files_and_plot(type_a, tmp_path: Path) -> None:
    write_step(type_a, tmp_path / "a.stp", "M")
    (tmp_path / "out").mkdir()  # outputs go into existing folders (a missing one is an error)
    result = _hexmesh(
        "a.stp",
        "--size",
        "0.24",
        "-o",
        "out/a.vtu",
        "--som",
        "--json",
        "--plot",
        "a.png",
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    keys = ["cells", "hexagon_share", "edge_cv", "angle_p95_deg", "area_cv", "seconds"]
    assert list(data) == [*keys, "before"]
    assert list(data["before"]) == keys
    assert data["cells"] == data["before"]["cells"] > 1000
    assert data["edge_cv"] < data["before"]["edge_cv"]
    back = meshio.read(tmp_path / "out" / "a.vtu")
    assert sum(len(b.data) for b in back.cells) == data["cells"]
    assert (tmp_path / "out" / "a.obj").stat().st_size > 0
    assert (tmp_path / "a.png").read_bytes()[:4] == b"\x89PNG"


def test_cli_meshes_a_network_without_som(tmp_path: Path) -> None:
    result = _hexmesh(
        FIXTURES / "type_a.hcn", "--size", "0.6", "-o", "a.vtu", "--json", cwd=tmp_path
    )
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["before"] is None and data["cells"] > 100
    assert sum(len(b.data) for b in meshio.read(tmp_path / "a.vtu").cells) == data["cells"]


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (("missing.stp", "--size", "1"), "missing.stp: no such file"),
        (("a.stp", "--size", "-1"), "'--size': -1.0 is not a finite number above zero"),
        (("a.stp", "--size", "1e-6"), "more than"),
        (("a.txt", "--size", "1"), "a.txt: unknown extension '.txt'"),
    ],
)
def test_cli_bad_input_one_line_exit_2(type_a, tmp_path: Path, args, fragment) -> None:
    write_step(type_a, tmp_path / "a.stp", "M")
    (tmp_path / "a.txt").write_text("not a hull\n")
    result = _hexmesh(*args, "-o", "m.vtu", cwd=tmp_path)
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and fragment in lines[0], result.stderr
    assert not (tmp_path / "m.vtu").exists() and not (tmp_path / "m.obj").exists()
