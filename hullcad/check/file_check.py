"""Check a hull shell file as a receiving system reads it: topology, gaps, tangency and fit.

:func:`check_file` reads an IGES, STEP or BREP file with OCC in millimetres, sews its faces
without healing (``BRepBuilderAPI_Sewing`` at ``CHECK_SEW_MM``) and measures what an
ISO/PAS 26183 style data-quality check looks at: free edges (on the open boundary, or gaps),
edges of three or more faces, the gap along shared edges, the angle between the two faces'
normals across them, tiny edges, narrow and degenerate faces, ``BRepCheck_Analyzer`` findings
and, given the network, how far the designer's points are from the faces.
:class:`CheckReport` holds the figures graded by a gate (:data:`~hullcad.check.gates.GATES`).

BREP files have no unit: they are taken in the network's model unit when a network is given
(``convert`` writes them so), else in millimetres.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from OCP.BRepBuilderAPI import BRepBuilderAPI_Transform
from OCP.gp import gp_Pnt, gp_Trsf
from OCP.TopoDS import TopoDS_Edge, TopoDS_Shape

from hullcad.check.design_curves import holds_both_halves, mirrored, network_curves
from hullcad.check.edges import (
    Across,
    EdgeFinding,
    across,
    edge_length,
    edge_points,
    free_findings,
    g1_angles,
    network_halves,
    sample_count,
)
from hullcad.check.figures import Figures
from hullcad.check.flaws import brepcheck_errors, face_flaws, network_distances
from hullcad.check.gates import CheckReport, Gate, limits
from hullcad.check.intent import SharpEdges, missing_faces
from hullcad.check.shape import shape_figures
from hullcad.exchange import read_shape, sew
from hullcad.exchange.design import Design, read_design
from hullcad.exchange.read import BREP_SUFFIXES
from hullcad.exchange.topology import diagonal as shape_diagonal
from hullcad.exchange.topology import edge_uses, shape_faces
from hullcad.network import Network, read_network
from hullcad.threads import one_blas_thread
from hullcad.tolerance import CHECK_SEW_MM, TINY_EDGE_MM, Tolerances


@dataclass(frozen=True, eq=False)
class Inspection:
    """The sewn shell (mm), its measured figures and per-edge findings; graded by a gate."""

    path: str
    shell: TopoDS_Shape
    figures: Figures
    edges: tuple[EdgeFinding, ...]

    def report(self, gate: Gate = "strict", tolerances: Tolerances | None = None) -> CheckReport:
        """The figures graded by ``gate`` with the limits of ``tolerances``."""
        return CheckReport.graded(self.figures, gate, tolerances)


def _as_network(network: Network | str | os.PathLike[str] | None) -> Network | None:
    """``network`` itself, or read from its path."""
    if network is None or isinstance(network, Network):
        return network
    return read_network(Path(network))


def read_mm(path: str | os.PathLike[str], network: Network | None = None) -> TopoDS_Shape:
    """The shape of an IGES/STEP/BREP file in mm (BREP in the network's unit, else mm)."""
    if Path(path).suffix.lower() not in BREP_SUFFIXES:
        return read_shape(path, "MM")
    shape = read_shape(path)
    mm = network.tolerances.mm_per_unit if network is not None else 1.0
    if mm == 1.0:
        return shape
    trsf = gp_Trsf()
    trsf.SetScale(gp_Pnt(0.0, 0.0, 0.0), mm)
    return BRepBuilderAPI_Transform(shape, trsf, True).Shape()


@one_blas_thread
def inspect_shape(
    shape: TopoDS_Shape,
    network: Network | str | os.PathLike[str] | None = None,
    path: str = "<shape>",
    design: Design | None = None,
) -> Inspection:
    """Sew ``shape`` (in mm) without healing and measure it; ``network`` for the fit figures,
    ``design`` (the file's face names and intent) for the faces it must hold and, without
    a network, for which edges are sharp."""
    net_model = _as_network(network)
    net = network_curves(net_model) if net_model is not None else None
    sewn = sew(shape_faces(shape), CHECK_SEW_MM)
    faces = shape_faces(sewn.shape)
    uses = edge_uses(sewn.shape, faces)
    diagonal = shape_diagonal(sewn.shape)
    if net is not None and holds_both_halves(sewn.shape, net):
        net = mirrored(net)
    shared: list[tuple[TopoDS_Edge, list[int], Across]] = []
    findings: list[EdgeFinding] = []
    free = [(e, fs) for e, fs in uses if len(fs) == 1]
    for edge, fs in uses:
        if len(fs) == 2 and fs[0] != fs[1]:
            acr = across(edge, faces[fs[0]], faces[fs[1]], sample_count(edge, diagonal))
            shared.append((edge, fs, acr))
            findings.append(EdgeFinding(acr.points, "shared", tuple(fs), acr.angles))
        elif len(fs) > 2:
            findings.append(EdgeFinding(edge_points(edge, 24), "overused", tuple(fs)))
    loose = free_findings(free, diagonal, net)
    findings.extend(loose)
    gaps = [float(acr.gaps.max(initial=0.0)) for _, _, acr in shared]
    gaps += [f.gap for f in loose if f.kind == "gap"]
    gap_count = sum(f.kind == "gap" for f in loose)
    distances, half = None, None
    if net is not None:
        group = np.where(net.inner, net.half, -1)
        nearest = network_distances(faces, net.points, group)
        distances = nearest.distance
        half = network_halves(len(faces), shared, nearest.touched, net)
    intent = design.intent if design is not None else None
    designed = SharpEdges(intent) if intent is not None else None
    angles = g1_angles(shared, net, half, designed)
    smooth, sharp = angles.smooth, angles.sharp
    flaws = [face_flaws(f) for f in faces]
    missing, lacking = (
        missing_faces(intent, design.names, len(shape_faces(shape)))
        if intent is not None and design is not None
        else (None, [])
    )
    shape_fit = None
    if net_model is not None and net is not None:  # one is there when the other is
        both = bool(net.half.max(initial=0) > 0)
        shape_fit = shape_figures(faces, net_model, both_halves=both, sides=net.sides)
    figures = Figures(
        faces=len(faces),
        expected_faces=len(intent.faces) if intent is not None else None,
        missing_faces=missing,
        free_edges_open_boundary=len(free) - gap_count,
        free_edges_gaps=gap_count,
        overused_edges=sewn.multiple,
        max_gap_mm=max(gaps, default=0.0),
        g1_smooth_max_deg=float(smooth.max()) if len(smooth) else 0.0,
        g1_smooth_p95_deg=float(np.percentile(smooth, 95)) if len(smooth) else 0.0,
        g1_sharp_min_deg=float(sharp.min()) if len(sharp) else None,
        tiny_edges=sum(edge_length(e) < TINY_EDGE_MM for e, _ in uses),
        narrow_faces=sum(narrow for narrow, _ in flaws),
        degenerate_patches=sum(degenerate for _, degenerate in flaws),
        brepcheck_errors=brepcheck_errors(sewn.shape),
        network_max_mm=float(distances.max()) if distances is not None else None,
        network_rms_mm=float(np.sqrt(np.mean(distances**2))) if distances is not None else None,
        missing_face_names=tuple(lacking),
        sharp_edges_from="network" if net is not None else "file" if designed else "angle",
        curve_max_mm=shape_fit.curve_max_mm if shape_fit is not None else None,
        envelope_mm=shape_fit.envelope_mm if shape_fit is not None else None,
        g1_singular_nodes=angles.singular,
    )
    return Inspection(path, sewn.shape, figures, tuple(findings))


def inspect_file(
    path: str | os.PathLike[str], network: Network | str | os.PathLike[str] | None = None
) -> Inspection:
    """Read ``path`` in mm and inspect it (with the face names and design intent an IGES or
    STEP file carries); raises ExchangeError for an unreadable file."""
    net_model = _as_network(network)
    if Path(path).suffix.lower() in BREP_SUFFIXES:
        return inspect_shape(read_mm(path, net_model), net_model, str(path))
    design = read_design(path)
    return inspect_shape(design.shape, net_model, str(path), design)


def check_file(
    path: str | os.PathLike[str],
    network: Network | str | os.PathLike[str] | None = None,
    gate: Gate = "strict",
    tolerances: Tolerances | None = None,
) -> CheckReport:
    """Check an IGES/STEP/BREP hull file (against its network, if given) by ``gate``, with
    the limits of ``tolerances`` (default: the network's, else the defaults)."""
    limits(gate)  # an unknown gate is refused before the file is read
    net_model = _as_network(network)
    if tolerances is None and net_model is not None:
        tolerances = net_model.tolerances
    return inspect_file(path, net_model).report(gate, tolerances)
