"""A check's report for people: a rich table with the gate's verdict, and a picture of the shell.

The picture is the sewn shell tessellated (``BRepMesh_IncrementalMesh``), its shared edges
coloured by the angle between the faces' normals along them and each triangle by the angle at
the nearest point of its face's shared edges; gaps red, open boundary black, over-used magenta.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib import colormaps
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection
from OCP.BRep import BRep_Tool
from OCP.BRepMesh import BRepMesh_IncrementalMesh
from OCP.TopLoc import TopLoc_Location
from OCP.TopoDS import TopoDS_Face
from rich.console import Console
from rich.table import Table
from scipy.spatial import cKDTree

from hullcad.check.edges import EdgeFinding
from hullcad.check.file_check import Inspection
from hullcad.check.gates import CheckReport
from hullcad.exchange.topology import shape_faces
from hullcad.figures import save_figure

#: tessellation: linear deflection as a fraction of the shell's size, angular (radians)
MESH_DEFLECTION = 2e-3
MESH_ANGLE = 0.3
#: colour scale of the angles (degrees): at least this wide, at most the cap
SCALE_MIN_DEG = 1.0
SCALE_CAP_DEG = 90.0
GAP_COLOUR = "red"
NO_EDGE_COLOUR = (0.8, 0.8, 0.8, 1.0)
CMAP = "viridis"
#: triangles this close to a shared edge (fraction of the shell's size) take its colour
BAND = 0.04
#: thin axes are drawn at least this fraction of the longest (the picture is not to scale)
MIN_ASPECT = 0.25
#: (elevation, azimuth, title) of the two views; y > 0 is the outside of a port half hull
VIEWS = ((20, 60, "from port, above"), (-25, 130, "from port, below, aft"))


def _value(value: Any) -> str:
    """A report value as table text."""
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, tuple | list):
        return ", ".join(map(str, value)) or "-"
    return str(value)


def report_table(report: CheckReport, title: str = "") -> Table:
    """The report as a table: each figure, the gate's limit on it and whether it passes."""
    limits = {name: (op, limit) for name, op, limit in report.limits}
    failing = {line.split(" ", 1)[0] for line in report.failures}
    table = Table(title=title or None)
    for column in ("check", "value", f"{report.gate} gate"):
        table.add_column(column)
    for name, value in report.as_dict().items():
        if name in ("gate", "passed"):
            continue
        if name in limits and value is None:
            verdict = "not measured"
        elif name in limits:
            op, limit = limits[name]
            verdict = f"{'[red]FAIL[/]' if name in failing else 'ok'} ({op} {limit:g})"
        else:
            verdict = ""
        table.add_row(name, _value(value), verdict)
    return table


def print_report(report: CheckReport, console: Console, title: str = "") -> None:
    """Print the table and the verdict, naming every failed criterion."""
    console.print(report_table(report, title))
    if report.passed:
        console.print(f"[green]passed[/] the {report.gate} gate")
        return
    console.print(f"[red]failed[/] the {report.gate} gate:")
    for line in report.failures:
        console.print(f"  {line}")


def _triangles(face: TopoDS_Face) -> np.ndarray:
    """The face's triangles (n, 3, 3), located, from its tessellation."""
    loc = TopLoc_Location()
    tri = BRep_Tool.Triangulation_s(face, loc)
    if tri is None:
        return np.empty((0, 3, 3))
    trsf = loc.Transformation()
    nodes = np.array(
        [tri.Node(i).Transformed(trsf).Coord() for i in range(1, tri.NbNodes() + 1)]
    ).reshape(-1, 3)
    corners = np.array([tri.Triangle(i).Get() for i in range(1, tri.NbTriangles() + 1)])
    return nodes[corners.reshape(-1, 3) - 1] if len(corners) else np.empty((0, 3, 3))


def _triangle_angles(
    inspection: Inspection, face: int, tris: np.ndarray, band: float
) -> np.ndarray:
    """Per triangle of ``face`` within ``band`` of its shared edges, the normal angle at the
    nearest sample of them (NaN further away), so the face shows where along its edges G1
    breaks."""
    samples = [(e.points, e.angles) for e in inspection.edges if len(e.angles) and face in e.faces]
    if not samples or not len(tris):
        return np.full(len(tris), np.nan)
    points = np.vstack([p for p, _ in samples])
    angles = np.concatenate([a for _, a in samples])
    dist, nearest = cKDTree(points).query(tris.mean(axis=1))
    return np.where(dist <= band, angles[nearest], np.nan)


def _segments(edge: EdgeFinding) -> tuple[np.ndarray, np.ndarray]:
    """The edge's polyline as segments (n - 1, 2, 3) and each segment's worse end angle."""
    segs = np.stack([edge.points[:-1], edge.points[1:]], axis=1)
    if not len(edge.angles):
        return segs, np.zeros(len(segs))
    return segs, np.maximum(edge.angles[:-1], edge.angles[1:])


def _draw(
    ax: Any, inspection: Inspection, polys: np.ndarray, colours: list, norm: Normalize
) -> None:
    """Faces and edges of the shell on a 3D axes (not to scale: thin axes are widened), the
    edges always drawn over the faces."""
    cmap = colormaps[CMAP]
    ax.computed_zorder = False  # edges over the faces, gaps over everything
    ax.add_collection3d(
        Poly3DCollection(polys, facecolors=colours, edgecolors="none", alpha=0.9, zorder=1)
    )
    styles = {"boundary": ("black", 0.8), "overused": ("magenta", 2.0), "gap": (GAP_COLOUR, 2.5)}
    for edge in inspection.edges:
        segs, angles = _segments(edge)
        if edge.kind == "shared":
            colours_, width = [cmap(norm(a)) for a in angles], 1.6
        else:
            colour, width = styles[edge.kind]
            colours_ = [colour] * len(segs)
        if len(segs):
            top = 3 if edge.kind in ("gap", "overused") else 2
            ax.add_collection3d(
                Line3DCollection(segs, colors=colours_, linewidths=width, zorder=top)
            )
    points = np.vstack([polys.reshape(-1, 3)] + [e.points for e in inspection.edges])
    low, high = points.min(axis=0), points.max(axis=0)
    span = np.maximum(high - low, 1e-9)
    ax.set_xlim(low[0], low[0] + span[0])
    ax.set_ylim(low[1], low[1] + span[1])
    ax.set_zlim(low[2], low[2] + span[2])
    ax.set_box_aspect(np.maximum(span / span.max(), MIN_ASPECT))
    for axis, name in zip((ax.xaxis, ax.yaxis, ax.zaxis), "xyz", strict=True):
        axis.set_label_text(f"{name} (mm)")


def plot_inspection(
    inspection: Inspection, report: CheckReport, path: str | os.PathLike[str]
) -> None:
    """Write a picture (PNG, PDF or SVG) of the shell coloured by normal angle along its
    edges, gaps red, atomically."""
    shell = inspection.shell
    faces = shape_faces(shell)
    points = np.vstack([e.points for e in inspection.edges]) if inspection.edges else None
    size = float(np.ptp(points, axis=0).max()) if points is not None else 1.0
    BRepMesh_IncrementalMesh(shell, MESH_DEFLECTION * size, False, MESH_ANGLE, True)
    cmap = colormaps[CMAP]
    polys, angles = [], []
    for k, face in enumerate(faces):
        tris = _triangles(face)
        polys.append(tris)
        angles.append(_triangle_angles(inspection, k, tris, BAND * size))
    tris, per_tri = np.concatenate(polys), np.concatenate(angles)
    worst = max((e.angle or 0.0 for e in inspection.edges), default=0.0)
    norm = Normalize(0.0, max(SCALE_MIN_DEG, min(worst, SCALE_CAP_DEG)))
    colours = [NO_EDGE_COLOUR if np.isnan(a) else cmap(norm(a)) for a in per_tri]
    fig = Figure(figsize=(14, 6.5))
    FigureCanvasAgg(fig)
    for i, (elev, azim, name) in enumerate(VIEWS):
        ax = fig.add_subplot(1, 2, i + 1, projection="3d")
        _draw(ax, inspection, tris, colours, norm)
        ax.view_init(elev=elev, azim=azim)
        ax.set_title(name)
    fig.colorbar(
        ScalarMappable(norm=norm, cmap=cmap),
        ax=fig.axes,
        shrink=0.6,
        extend="max",
        label="normal angle at the nearest shared edge (deg)",
    )
    verdict = (
        "passed"
        if report.passed
        else "FAILED: " + ", ".join(line.split(" ", 1)[0] for line in report.failures)
    )
    fig.suptitle(
        f"{Path(inspection.path).name}: {report.faces} faces, {report.free_edges_gaps} gaps "
        f"(red), max gap {report.max_gap_mm:.3g} mm; {report.gate} gate {verdict}"
    )
    save_figure(fig, path)
