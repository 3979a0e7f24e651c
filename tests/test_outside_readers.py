"""Our IGES and STEP as readers other than our checker see them: gmsh, and pyiges (no OCC).

gmsh meshes the surfaces: the only mesh edges used by one triangle must lie on the network's
open boundary, so there is no crack between patches. pyiges reads the IGES B-spline surfaces
(entity 128), evaluated here with scipy: along shared sides neighbours coincide within 1e-4 mm.
"""

from __future__ import annotations

import re
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from conftest import conversion_of
from scipy.interpolate import BSpline
from scipy.spatial import cKDTree

from hullcad.convert import write
from hullcad.errors import HullcadError
from hullcad.network import Network, faces_of, read_network
from hullcad.network.graph import snapped
from hullcad.surface.curves import SideCurves

gmsh = pytest.importorskip("gmsh")
pyiges = pytest.importorskip("pyiges")

ROOT = Path(__file__).resolve().parents[1]
FIXTURES = ROOT / "fixtures"
#: every fixture: gmsh must mesh each one's STEP and IGES without cracks
HULLS = sorted(p.stem for p in FIXTURES.glob("*.hcn"))
#: open-boundary curves are sampled this densely (mm) for the gmsh comparison
SAMPLE_MM = 1.0
#: mesh nodes on the open boundary are within this of the sampled curves (mm)
ON_BOUNDARY_MM = 0.6 * SAMPLE_MM
#: sides closer than this (mm) are taken to be shared, and must then coincide within
SHARED_MM = 1.0
COINCIDE_MM = 1e-4
#: IGES global section unit flags (field 14), in mm
IGES_UNIT_MM = {1: 25.4, 2: 1.0, 4: 304.8, 6: 1000.0, 7: 1e6, 8: 0.0254, 9: 1e-3, 10: 10.0}


@dataclass(frozen=True)
class Converted:
    """One network converted and written as IGES and STEP."""

    network: Network
    iges: Path
    step: Path
    boundary: np.ndarray


@pytest.fixture(scope="module")
def converted(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Converted | str]:
    """Every hull converted once, with its open boundary sampled (or why it could not be)."""
    out: dict[str, Converted | str] = {}
    for name in HULLS:
        folder = tmp_path_factory.mktemp(name)
        network = read_network(FIXTURES / f"{name}.hcn")
        files = Converted(
            network, folder / "hull.igs", folder / "hull.stp", open_boundary_mm(network)
        )
        try:
            write(conversion_of(name), iges=files.iges, step=files.step)
        except (HullcadError, ValueError) as exc:
            out[name] = f"{name} could not be converted and written: {exc}"
        else:
            out[name] = files
    return out


def written(converted: dict[str, Converted | str], name: str) -> Converted:
    """The hull's files; the test fails, naming the error, when they could not be made."""
    files = converted[name]
    if isinstance(files, str):
        pytest.fail(files)
    return files


def open_boundary_mm(network: Network) -> np.ndarray:
    """Points every SAMPLE_MM or closer along the network's open-boundary side curves, in mm."""
    found = faces_of(network)
    graph = found.graph
    sides = SideCurves(snapped(graph))
    mm = network.tolerances.mm_per_unit
    points = []
    for e in sorted({d >> 1 for loop in found.boundaries for d in loop}):
        edge = graph.edges[e]
        curve = sides.side(edge.curve, edge.first, edge.last)
        n = max(2, int(np.ceil(edge.length * mm / SAMPLE_MM)) + 1)
        ts = np.linspace(curve.FirstParameter(), curve.LastParameter(), n)
        points.append(np.array([curve.Value(float(t)).Coord() for t in ts]) * mm)
    return np.vstack(points)


# ------------------------------------------------------------------------------------------
# gmsh


@pytest.fixture
def session() -> Iterator[None]:
    """A gmsh session, finalized after the test."""
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    try:
        yield
    finally:
        gmsh.finalize()


def gmsh_mesh(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Import and mesh the surfaces: node coordinates (mm) by tag and triangles (node tags).

    gmsh sews the faces on import (OCC sewing) within COINCIDE_MM, so shared sides are shared;
    its default tolerance (1e-8) is below the rounding of IGES coordinates (about 1e-6 mm).
    ``removeAllDuplicates`` is not used: it fragments the faces (a boolean operation), which
    measures surface intersections rather than cracks.
    """
    gmsh.option.setNumber("Geometry.OCCSewFaces", 1)
    gmsh.option.setNumber("Geometry.Tolerance", COINCIDE_MM)
    gmsh.model.occ.importShapes(str(path))
    gmsh.model.occ.synchronize()
    low = np.array(gmsh.model.getBoundingBox(-1, -1)[:3])
    high = np.array(gmsh.model.getBoundingBox(-1, -1)[3:])
    gmsh.option.setNumber("Mesh.MeshSizeMax", float(np.linalg.norm(high - low)) / 50)
    gmsh.model.mesh.generate(2)
    tags, coords, _ = gmsh.model.mesh.getNodes()
    nodes = np.zeros((int(tags.max()) + 1, 3))
    nodes[tags.astype(int)] = np.asarray(coords).reshape(-1, 3)
    triangles = []
    for _, surface in gmsh.model.getEntities(2):
        types, _, elements = gmsh.model.mesh.getElements(2, surface)
        for kind, conn in zip(types, elements, strict=True):
            if kind == 2:  # 3-node triangles
                triangles.append(np.asarray(conn, dtype=int).reshape(-1, 3))
    return nodes, np.vstack(triangles)


def boundary_edges(triangles: np.ndarray) -> list[tuple[int, int]]:
    """Mesh edges used by one triangle only."""
    uses = Counter(
        tuple(sorted((int(a), int(b))))
        for t in triangles
        for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0]))
    )
    return [edge for edge, n in uses.items() if n == 1]


@pytest.mark.parametrize("kind", ["step", "iges"])
@pytest.mark.parametrize("name", HULLS)
def test_gmsh_mesh_has_no_cracks(
    converted: dict[str, Converted | str], session: None, name: str, kind: str
) -> None:
    files = written(converted, name)
    nodes, triangles = gmsh_mesh(getattr(files, kind))
    assert len(triangles) > 0
    edges = boundary_edges(triangles)
    assert edges, "a hull half has an open boundary"
    on_edges = np.unique(np.array(edges).ravel())
    boundary = files.boundary
    dist, _ = cKDTree(boundary).query(nodes[on_edges])
    worst = int(np.argmax(dist))
    assert dist.max() <= ON_BOUNDARY_MM, (
        f"mesh boundary node {nodes[on_edges][worst]} is {dist.max():.3g} mm off the open "
        f"boundary: a crack between patches"
    )
    # and the mesh boundary runs all along the open boundary
    length = sum(np.linalg.norm(nodes[a] - nodes[b]) for a, b in edges)
    expected = np.linalg.norm(np.diff(boundary, axis=0), axis=1)
    expected = expected[expected < 10 * SAMPLE_MM].sum()
    assert length == pytest.approx(expected, rel=0.02)


# ------------------------------------------------------------------------------------------
# pyiges with scipy B-splines


def iges_global(path: Path) -> list[str]:
    """The global section's parameters (Hollerith strings decoded), default delimiters."""
    text = "".join(
        line[:72] for line in path.read_text(encoding="latin-1").splitlines() if line[72:73] == "G"
    )
    params, i = [], 0
    while i < len(text) and text[i] != ";":
        m = re.match(r"\s*(\d+)H", text[i:])
        if m:
            start = i + m.end()
            value = text[start : start + int(m.group(1))]
            i = start + int(m.group(1))
        else:
            j = i
            while j < len(text) and text[j] not in ",;":
                j += 1
            value, i = text[i:j].strip(), j
        params.append(value)
        if i < len(text) and text[i] == ",":
            i += 1
    return params


def iges_mm(path: Path) -> float:
    """Millimetres per model unit of an IGES file (global section field 14)."""
    params = iges_global(path)
    scale = float(params[12] or 1.0)
    return IGES_UNIT_MM[int(params[13])] / scale


@dataclass(frozen=True)
class Surface:
    """A B-spline surface from an IGES 128 entity: poles (nu, nv, 3), weights, knots."""

    poles: np.ndarray
    weights: np.ndarray
    uknots: np.ndarray
    vknots: np.ndarray
    udegree: int
    vdegree: int

    def side(self, which: int) -> tuple[BSpline, float, float]:
        """Boundary iso-curve ``which`` (u0, u1, v0, v1) as a homogeneous spline and range."""
        fixed_u = which < 2
        knots, degree = (self.uknots, self.udegree) if fixed_u else (self.vknots, self.vdegree)
        lo, hi = knots[degree], knots[-degree - 1]
        value = (lo, hi)[which % 2]
        row = BSpline.design_matrix([value], knots, degree).toarray()[0]
        homog = np.concatenate([self.poles * self.weights[..., None], self.weights[..., None]], 2)
        poles = np.tensordot(row, homog, axes=(0, 0 if fixed_u else 1))
        other, k = (self.vknots, self.vdegree) if fixed_u else (self.uknots, self.udegree)
        return BSpline(other, poles, k), other[k], other[-k - 1]


def evaluate(curve: BSpline, t: np.ndarray | float) -> np.ndarray:
    """Points of a homogeneous spline."""
    h = curve(t)
    return h[..., :3] / h[..., 3:]


def iges_surfaces(path: Path) -> list[Surface]:
    """The file's B-spline surfaces in mm, read with pyiges."""
    mm = iges_mm(path)
    out = []
    for s in pyiges.read(str(path)).bspline_surfaces():
        # IGES lists control points with the first (u) index varying fastest
        cp = np.asarray(s.control_points(), float).reshape(s.k2 + 1, s.k1 + 1, 3)
        weights = np.asarray(s.weights, float).reshape(s.k2 + 1, s.k1 + 1)
        out.append(
            Surface(
                cp.transpose(1, 0, 2) * mm,
                weights.T,
                np.asarray(s.knot1, float),
                np.asarray(s.knot2, float),
                s.m1,
                s.m2,
            )
        )
    return out


def tangent(curve: BSpline, t: float) -> np.ndarray:
    """The derivative of a homogeneous spline's point (quotient rule)."""
    h, dh = curve(t), curve.derivative()(t)
    return (dh[:3] * h[3] - h[:3] * dh[3]) / h[3] ** 2


def distance_to_curve(point: np.ndarray, curve: tuple[BSpline, float, float]) -> float:
    """Distance from a point to a curve: the nearest of dense samples, then Gauss-Newton
    steps on the foot point (the offset orthogonal to the tangent)."""
    spline, a, b = curve
    ts = np.linspace(a, b, 401)
    d = np.linalg.norm(evaluate(spline, ts) - point, axis=1)
    t = float(ts[int(np.argmin(d))])
    for _ in range(8):
        offset, du = evaluate(spline, t) - point, tangent(spline, t)
        t = float(np.clip(t - (offset @ du) / (du @ du), a, b))
    return float(min(np.linalg.norm(evaluate(spline, t) - point), d.min()))


@pytest.mark.parametrize("name", HULLS)
def test_pyiges_surfaces_meet_along_shared_sides(
    converted: dict[str, Converted | str], name: str
) -> None:
    surfaces = iges_surfaces(written(converted, name).iges)
    assert surfaces, "no B-spline surface entities (128)"
    sides = [[s.side(k) for k in range(4)] for s in surfaces]
    boxes = [
        (s.poles.reshape(-1, 3).min(axis=0), s.poles.reshape(-1, 3).max(axis=0)) for s in surfaces
    ]
    shared_points, worst = 0, 0.0
    neighbours: dict[int, set[int]] = {i: set() for i in range(len(surfaces))}
    for i, own in enumerate(sides):
        for spline, a, b in own:
            for point in evaluate(spline, np.linspace(a, b, 18)[1:-1]):
                for j, theirs in enumerate(sides):
                    low, high = boxes[j]
                    if (
                        j == i
                        or np.any(point < low - SHARED_MM)
                        or np.any(point > high + SHARED_MM)
                    ):
                        continue
                    d = min(distance_to_curve(point, side) for side in theirs)
                    if d < SHARED_MM:
                        shared_points += 1
                        worst = max(worst, d)
                        neighbours[i].add(j)
    if len(surfaces) == 1:
        assert shared_points == 0  # one patch: no side to share
        return
    assert shared_points > 0
    assert worst <= COINCIDE_MM, f"shared sides {worst:.3g} mm apart"
    # a T-junction (a short side along part of a long one) is found from the short side's
    # samples only: the relation is symmetric once both directions are counted
    for i in list(neighbours):
        for j in neighbours[i]:
            neighbours[j].add(i)
    assert all(neighbours.values()), "every patch shares a side with another"
