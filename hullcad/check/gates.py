"""Gates and the check's report: which figures a gate grades, and their limits."""

from __future__ import annotations

import json
from dataclasses import dataclass, field, fields
from typing import Any, get_args

from hullcad.check.figures import Figures, plain
from hullcad.options import Gate, checked
from hullcad.tolerance import Tolerances

#: (field, "<=" or "==", limit) per gate: a limit that is a name is that field of the
#: :class:`~hullcad.tolerance.Tolerances` graded by; a figure not measured (None: no
#: network, no design intent in the file; or absent from the values graded) is not graded
GATES: dict[str, tuple[tuple[str, str, str | int], ...]] = {
    "strict": (
        ("max_gap_mm", "<=", "gap_mm"),
        ("g1_smooth_max_deg", "<=", "g1_deg"),
        ("free_edges_gaps", "==", 0),
        ("overused_edges", "==", 0),
        ("brepcheck_errors", "==", 0),
        ("missing_faces", "==", 0),
        ("network_max_mm", "<=", "fit_mm"),
        # with a network (None, and not graded, without one)
        ("curve_max_mm", "<=", "fit_mm"),
        ("envelope_mm", "<=", "envelope_mm"),
    ),
    "pdq": (
        ("max_gap_mm", "<=", "pdq_gap_mm"),
        ("g1_smooth_max_deg", "<=", "pdq_g1_deg"),
        ("tiny_edges", "==", 0),
        ("overused_edges", "==", 0),
        ("free_edges_gaps", "==", 0),
        ("missing_faces", "==", 0),
    ),
}
assert set(GATES) == set(get_args(Gate)), "GATES and Gate name the same gates"


def limits(gate: str, tolerances: Tolerances | None = None) -> tuple[tuple[str, str, float], ...]:
    """``gate``'s criteria with the limits of ``tolerances`` (the defaults if None)."""
    checked("gate", gate)
    tol = tolerances or Tolerances()
    return tuple(
        (name, op, float(getattr(tol, limit)) if isinstance(limit, str) else limit)
        for name, op, limit in GATES[gate]
    )


#: the report field that names what a gated count counts
DETAILS = {"missing_faces": "missing_face_names"}


@dataclass(frozen=True)
class CheckReport(Figures):
    """The figures of one check and the gate's verdict on them."""

    gate: str
    passed: bool
    #: the limits graded by (not a figure of the report)
    tolerances: Tolerances = field(default_factory=Tolerances, repr=False, compare=False)

    @property
    def failures(self) -> list[str]:
        """The gate's criteria this shell fails, one readable line each."""
        return gate_failures(self.as_dict(), self.gate, self.tolerances)

    @property
    def limits(self) -> tuple[tuple[str, str, float], ...]:
        """The gate's criteria and the limits this report was graded by."""
        return limits(self.gate, self.tolerances)

    @classmethod
    def graded(
        cls, figures: Figures, gate: str = "strict", tolerances: Tolerances | None = None
    ) -> CheckReport:
        """``figures`` graded by ``gate`` with the limits of ``tolerances``."""
        tol = tolerances or Tolerances()
        passed = not gate_failures(figures, gate, tol)
        return cls(**figures.fields(), gate=gate, passed=passed, tolerances=tol)

    def as_dict(self) -> dict[str, Any]:
        """The report's figures and verdict, in order."""
        return {name: plain(getattr(self, name)) for name in FIELDS}

    def to_json(self) -> str:
        """The report as a JSON object."""
        return json.dumps(self.as_dict(), indent=2)


#: the report's keys, in order (the JSON object's too)
FIELDS: tuple[str, ...] = tuple(f.name for f in fields(CheckReport) if f.name != "tolerances")


def gate_failures(
    values: Figures | dict[str, Any], gate: str, tolerances: Tolerances | None = None
) -> list[str]:
    """The criteria of ``gate`` that ``values`` fail, as ``"name = value (must be <= limit)"``,
    by the limits of ``tolerances`` (the defaults if None)."""
    if isinstance(values, Figures):
        values = values.as_dict()
    out = []
    for name, op, limit in limits(gate, tolerances):
        value = values.get(name)
        if value is None:  # not measured (absent: a report that does not measure it)
            continue
        ok = value <= limit if op == "<=" else value == limit
        if not ok:
            which = values.get(DETAILS.get(name, ""))
            named = f": {', '.join(which)}" if which else ""
            out.append(f"{name} = {value:.6g} (must be {op} {limit:g}){named}")
    return out
