"""What a gate grades, as one typed record: the file check fills it from a file read back,
``convert`` from its own patches; they differ only in where the geometry comes from."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any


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

    def as_dict(self) -> dict[str, Any]:
        """The figures by name, in order."""
        return asdict(self)
