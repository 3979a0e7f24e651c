"""What a gate grades, as one typed record: the file check fills it from a file read back,
``convert`` from its own patches; they differ only in where the geometry comes from."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import asdict, dataclass, fields, is_dataclass
from typing import Any


@dataclass(frozen=True)
class SingularNode:
    """A node where smooth shared sides meet and the network's curves span no tangent
    plane, so no surface is G1 there: where (mm), the angle between the two faces'
    corners (degrees), and how far from it (mm) the G1 figures leave the edge out."""

    point_mm: tuple[float, float, float]
    angle_deg: float
    reach_mm: float

    @classmethod
    def at(cls, point_mm: Iterable[float], angle_deg: float, reach_mm: float) -> SingularNode:
        """The node rounded as reported (micrometres, thousandths of a degree)."""
        x, y, z = (round(float(c), 3) for c in point_mm)
        return cls((x, y, z), round(float(angle_deg), 3), round(float(reach_mm), 3))


def singular_nodes(found: Iterable[SingularNode]) -> tuple[SingularNode, ...]:
    """Each node once (seen from several edges: its largest angle and reach), in order."""
    out: dict[tuple[float, float, float], SingularNode] = {}
    for node in found:
        seen = out.get(node.point_mm, node)
        out[node.point_mm] = SingularNode(
            node.point_mm,
            max(seen.angle_deg, node.angle_deg),
            max(seen.reach_mm, node.reach_mm),
        )
    return tuple(out[k] for k in sorted(out))


@dataclass(frozen=True)
class Figures:
    """A shell's figures (lengths in mm, angles in degrees); None where not measured (no
    network, no design intent in the file, or a figure the measurer does not take)."""

    faces: int
    expected_faces: int | None
    missing_faces: int | None
    free_edges_open_boundary: int | None
    free_edges_gaps: int
    overused_edges: int
    max_gap_mm: float
    g1_smooth_max_deg: float
    g1_smooth_p95_deg: float
    g1_sharp_min_deg: float | None
    tiny_edges: int | None
    narrow_faces: int | None
    degenerate_patches: int | None
    brepcheck_errors: int
    network_max_mm: float | None
    network_rms_mm: float | None
    missing_face_names: tuple[str, ...]
    sharp_edges_from: str
    #: with a network: the designer's splines between their points, and the lines'
    #: envelope (:mod:`hullcad.check.shape`)
    curve_max_mm: float | None
    envelope_mm: float | None
    #: where G1 cannot hold (the G1 figures leave out a reach around each)
    g1_singular_nodes: tuple[SingularNode, ...]

    def as_dict(self) -> dict[str, Any]:
        """The figures by name, in order (the nodes as dicts, as JSON holds them)."""
        return {f.name: plain(getattr(self, f.name)) for f in fields(Figures)}

    def fields(self) -> dict[str, Any]:
        """The figures by name, in order, as they are held."""
        return {f.name: getattr(self, f.name) for f in fields(Figures)}


def plain(value: Any) -> Any:
    """``value`` with records (a tuple of them too) as dicts, for JSON and tables."""
    if isinstance(value, tuple) and value and all(is_dataclass(v) for v in value):
        return [asdict(v) for v in value]  # type: ignore[call-overload]
    return value
