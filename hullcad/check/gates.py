"""Gates and the check's report: which figures a gate grades, and their limits."""

from __future__ import annotations

import json
from dataclasses import dataclass, fields
from typing import Any, Literal

from hullcad.tolerance import ENVELOPE_MM, FIT_MM, G1_DEG, GAP_MM, PDQ_G1_DEG, PDQ_GAP_MM

Gate = Literal["strict", "pdq"]


#: (field, "<=" or "==", limit) per gate; a figure not measured (None: no network, no
#: design intent in the file; or absent from the values graded) is not graded
GATES: dict[str, tuple[tuple[str, str, float], ...]] = {
    "strict": (
        ("max_gap_mm", "<=", GAP_MM),
        ("g1_smooth_max_deg", "<=", G1_DEG),
        ("free_edges_gaps", "==", 0),
        ("overused_edges", "==", 0),
        ("brepcheck_errors", "==", 0),
        ("missing_faces", "==", 0),
        ("network_max_mm", "<=", FIT_MM),
        # with a network (None, and not graded, without one)
        ("curve_max_mm", "<=", FIT_MM),
        ("envelope_mm", "<=", ENVELOPE_MM),
    ),
    "pdq": (
        ("max_gap_mm", "<=", PDQ_GAP_MM),
        ("g1_smooth_max_deg", "<=", PDQ_G1_DEG),
        ("tiny_edges", "==", 0),
        ("overused_edges", "==", 0),
        ("free_edges_gaps", "==", 0),
        ("missing_faces", "==", 0),
    ),
}


#: the report field that names what a gated count counts
DETAILS = {"missing_faces": "missing_face_names"}


@dataclass(frozen=True)
class CheckReport:
    """The figures of one check (lengths in mm, angles in degrees) and the gate's verdict."""

    faces: int
    expected_faces: int | None
    missing_faces: int | None
    free_edges_open_boundary: int
    free_edges_gaps: int
    overused_edges: int
    max_gap_mm: float
    g1_smooth_max_deg: float
    g1_smooth_p95_deg: float
    g1_sharp_min_deg: float | None
    tiny_edges: int
    narrow_faces: int
    degenerate_patches: int
    brepcheck_errors: int
    network_max_mm: float | None
    network_rms_mm: float | None
    missing_face_names: tuple[str, ...]
    sharp_edges_from: str
    #: with a network: the designer's splines between their points, and the lines'
    #: envelope (:mod:`hullcad.check.shape`)
    curve_max_mm: float | None
    envelope_mm: float | None
    gate: str
    passed: bool

    @property
    def failures(self) -> list[str]:
        """The gate's criteria this shell fails, one readable line each."""
        return gate_failures(self.as_dict(), self.gate)

    def as_dict(self) -> dict[str, Any]:
        """The report's fields, in order."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def to_json(self) -> str:
        """The report as a JSON object."""
        return json.dumps(self.as_dict(), indent=2)


#: the report's keys, in order (the JSON object's too)
FIELDS: tuple[str, ...] = tuple(f.name for f in fields(CheckReport))


def gate_failures(values: dict[str, Any], gate: str) -> list[str]:
    """The criteria of ``gate`` that ``values`` fail, as ``"name = value (must be <= limit)"``."""
    if gate not in GATES:
        raise ValueError(f"gate must be one of {', '.join(GATES)}, not {gate!r}")
    out = []
    for name, op, limit in GATES[gate]:
        value = values.get(name)
        if value is None:  # not measured (absent: a report that does not measure it)
            continue
        ok = value <= limit if op == "<=" else value == limit
        if not ok:
            which = values.get(DETAILS.get(name, ""))
            named = f": {', '.join(which)}" if which else ""
            out.append(f"{name} = {value:.6g} (must be {op} {limit:g}){named}")
    return out
