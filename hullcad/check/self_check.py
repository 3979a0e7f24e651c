"""``convert``'s own result graded by the check's gate (:data:`hullcad.check.gates.GATES`).

The conversion knows its network, so it measures what the gate grades without reading the
file back: the gap and G1 angle along every seam (:mod:`seams`), and here the free edges of
the sewn shell that are gaps (not on the network's open boundary, nor its mirror image with
``--mirror``) and the shape's ``BRepCheck_Analyzer`` findings, faces lost in sewing, the
network's points and splines and the lines' envelope. :func:`conversion_figures` gives the
report's figures, :func:`gate_figures` the :class:`~hullcad.check.figures.Figures` of them
that a gate grades (the file check's record), :func:`self_failures` the failing ones.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np
from OCP.BRepAdaptor import BRepAdaptor_Curve
from OCP.gp import gp_Ax2, gp_Dir, gp_Pnt
from OCP.TopoDS import TopoDS_Face, TopoDS_Shape

from hullcad.check.curve_index import CurveIndex, curve_index, on_curves
from hullcad.check.figures import Figures, SingularNode, plain
from hullcad.check.flaws import brepcheck_errors
from hullcad.check.gates import gate_failures, limits
from hullcad.check.intent import missing_faces
from hullcad.check.network_fit import network_distances
from hullcad.check.seams import seams
from hullcad.check.shape import net_figures
from hullcad.exchange import Closed, SewResult, check_valid
from hullcad.exchange.intent import Intent
from hullcad.exchange.topology import as_topods, free_edges, shape_faces
from hullcad.network import Network
from hullcad.network.faces import Faces
from hullcad.surface.curves import SideCurves
from hullcad.surface.patch import Patch
from hullcad.tolerance import BOUNDARY_MM, PATCH_POLES, Tolerances

#: points along each free edge that must all lie on the open boundary
FREE_SAMPLES = 9


def open_boundary(found: Faces, sides: SideCurves, mirror: bool = False) -> CurveIndex | None:
    """The open boundary's side curves (model units, cut from the conversion's ``sides``),
    with their mirror images in y = 0."""
    edges = sorted({d >> 1 for loop in found.boundaries for d in loop})
    pieces = []
    plane = gp_Ax2(gp_Pnt(0.0, 0.0, 0.0), gp_Dir(0.0, 1.0, 0.0))
    for e in (found.graph.edges[k] for k in edges):
        curve = sides.side(e.curve, e.first, e.last)
        pieces.append((curve, curve.FirstParameter(), curve.LastParameter()))
        if mirror:
            image = curve.Copy()
            image.Mirror(plane)
            pieces.append((image, image.FirstParameter(), image.LastParameter()))
    return curve_index(pieces) if pieces else None


def free_gaps(shape: TopoDS_Shape, boundary: CurveIndex | None, within: float) -> int:
    """Free edges of ``shape`` not lying along ``boundary`` (within ``within``)."""
    count = 0
    for edge in free_edges(as_topods(shape)):
        curve = BRepAdaptor_Curve(edge)
        ts = np.linspace(curve.FirstParameter(), curve.LastParameter(), FREE_SAMPLES)
        points = np.array([curve.Value(float(t)).Coord() for t in ts])
        count += not on_curves(boundary, points, within).all()
    return count


def shell_figures(
    shape: TopoDS_Shape, found: Faces, sides: SideCurves, mirror: bool, mm_per_unit: float
) -> dict[str, int]:
    """The sewn shell's gap edges and BRepCheck findings, for the report."""
    within = BOUNDARY_MM / mm_per_unit
    return {
        "free_edges_gaps": free_gaps(shape, open_boundary(found, sides, mirror), within),
        "brepcheck_errors": brepcheck_errors(as_topods(shape)),
    }


def gate_figures(report: dict[str, Any]) -> Figures:
    """The figures of a conversion's report that a gate grades. A closed solid (``--close``)
    has no open boundary: every free edge of it is a gap. Figures the file check alone
    takes (tiny edges, narrow and degenerate faces) are not measured here."""
    closed = "solid_free_edges" in report
    solid = "solid_" if closed else ""
    return Figures(
        faces=report["solid_faces" if closed else "shell_faces"],
        expected_faces=None,
        missing_faces=report["missing_faces"],
        free_edges_open_boundary=None,
        free_edges_gaps=report["solid_free_edges" if closed else "free_edges_gaps"],
        overused_edges=report[f"{solid}multiple_edges"],
        max_gap_mm=report["max_gap_mm"],
        g1_smooth_max_deg=report["g1_smooth_max_deg"],
        g1_smooth_p95_deg=report["g1_smooth_p95_deg"],
        g1_sharp_min_deg=report["g1_sharp_min_deg"],
        tiny_edges=None,
        narrow_faces=None,
        degenerate_patches=None,
        brepcheck_errors=report[f"{solid}brepcheck_errors"],
        network_max_mm=report["network_max_mm"],
        network_rms_mm=report["network_rms_mm"],
        missing_face_names=tuple(report["missing_face_names"]),
        sharp_edges_from="network",
        curve_max_mm=report["curve_max_mm"],
        envelope_mm=report["envelope_mm"],
        g1_singular_nodes=tuple(SingularNode.at(**n) for n in report["g1_singular_nodes"]),
    )


def self_failures(
    report: dict[str, Any], gate: str = "strict", tolerances: Tolerances | None = None
) -> list[str]:
    """The criteria of ``gate`` (limits from ``tolerances``) that the conversion's figures
    fail, one line each; a criterion convert does not measure, or could not (null), fails
    by name too."""
    figures = gate_figures(report).as_dict()
    values, unmeasured = {}, []
    for name, _, limit in limits(gate, tolerances):
        value = figures.get(name)
        if value is None:
            unmeasured.append(f"{name} could not be measured")
        values[name] = limit if value is None else value  # the rest graded as they are
    return unmeasured + gate_failures(values, gate, tolerances)


def conversion_figures(
    network: Network,
    found: Faces,
    patches: list[Patch],
    port: Sequence[TopoDS_Face],
    sewn: SewResult,
    sides: SideCurves,
    mirror: bool = False,
) -> dict:
    """Shell and fit figures for the report (lengths in mm); ``port`` holds each patch's
    face, in the patches' order."""
    tol = network.tolerances
    distances, per_patch = network_distances(found, patches, port)
    joints = seams(found, patches, sides)
    return {
        "shell_faces": len(sewn.faces),
        "free_edges": sewn.free,
        "is_shell": sewn.is_shell,
        "open_boundary_loops": len(found.boundaries),
        "multiple_edges": sewn.multiple,
        "valid": check_valid(sewn.shape),
        **shell_figures(sewn.shape, found, sides, mirror, tol.mm_per_unit),
        **_missing(patches, sewn, mirror),
        **_shape_figures(network, patches, sides),
        "max_gap_mm": tol.to_mm(joints.max_gap),
        "g1_smooth_max_deg": round(joints.g1_smooth_max, 3),
        "g1_smooth_p95_deg": round(joints.g1_smooth_p95, 3),
        "g1_sharp_min_deg": joints.g1_sharp_min,
        "g1_singular_nodes": plain(joints.singular_nodes(tol.mm_per_unit)),
        "network_max_mm": tol.to_mm(float(distances.max())),
        "network_rms_mm": tol.to_mm(float(np.sqrt(np.mean(distances**2)))),
        "pole_budget": PATCH_POLES,
        "fit_stopped": {p.name: p.stopped for p in patches if p.stopped},
        "per_patch": [
            {
                "name": p.name,
                "faces": len(p.region.faces),
                "sides": p.region.side_count,
                "interior_points": len(p.interior),
                "network_max_mm": tol.to_mm(per_patch[p.name]),
                "g1_field_max_deg": round(p.field_deg, 3),
                "poles": [p.surface.NbUPoles(), p.surface.NbVPoles()],
                "fit_stopped": p.stopped or None,
            }
            for p in patches
        ],
    }


def _shape_figures(network: Network, patches: list[Patch], sides: SideCurves) -> dict[str, float]:
    """How far the patches (the network's half, mirrored or not) stray from the designer's
    curves between their points, and from the lines' envelope (mm): the check's figures
    with a network, on the conversion's own designer's curves (``sides``)."""
    mm = network.tolerances.mm_per_unit
    nets = [replace(p.net, poles=p.net.poles * mm) for p in patches]
    return net_figures(nets, network, sides=sides).measures()


def _missing(patches: list[Patch], sewn: SewResult, mirror: bool) -> dict[str, Any]:
    """The patches that sewing lost (by name), as the check counts a file's missing faces."""
    names = [p.name for p in patches] * (2 if mirror else 1)  # the mirror images follow
    intent = Intent(tuple(names), ())
    count, lacking = missing_faces(intent, sewn.face_names(names), len(shape_faces(sewn.shape)))
    return {"missing_faces": count, "missing_face_names": lacking}


def closed_figures(network: Network, closed: Closed) -> dict:
    """The closed solid's figures for the report; its volume in cubic metres."""
    metres = network.tolerances.to_mm(1.0) / 1000.0
    return {
        "solid_faces": len(closed.names),
        "caps": closed.cap_counts,
        "solid_free_edges": closed.free,
        "solid_multiple_edges": closed.sewn.multiple,
        "solid_valid": closed.valid,
        "solid_brepcheck_errors": brepcheck_errors(closed.solid),
        "volume_m3": closed.volume * metres**3,
    }
