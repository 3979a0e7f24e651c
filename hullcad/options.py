"""The options the commands take, and the one rule each keeps: checked here for the command
line, a batch manifest and the Python API alike, so a value one accepts the others accept.

The choices are the Literal types themselves (the partition's registry and the gate table
assert that they name the same methods and gates).
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, fields
from typing import Literal, TypeVar, get_args

from hullcad.tolerance import FIT_MM, REGION_POLES, TIME_LIMIT_S

Method = Literal["split", "recursive", "ga", "joint", "exact"]
TriangleMode = Literal["split", "degenerate"]
Gate = Literal["strict", "pdq"]

T = TypeVar("T")


class OptionError(ValueError):
    """An option's value its rule refuses: ``problem`` says why without the option's name
    (the command line names it its own way), the message with it."""

    def __init__(self, name: str, problem: str) -> None:
        super().__init__(f"{name} {problem}")
        self.name = name
        self.problem = problem


@dataclass(frozen=True)
class Rule:
    """One of ``choices``, or a finite number above zero (``positive``) or at least zero,
    and below ``below`` when given."""

    choices: tuple[str, ...] = ()
    positive: bool = False
    non_negative: bool = False
    below: float | None = None

    def problem(self, value: object) -> str | None:
        """Why ``value`` breaks the rule, or None (None itself: an option left unset)."""
        if value is None:
            return None
        if self.choices:
            if value not in self.choices:
                return f"{value!r} is not one of {', '.join(self.choices)}"
            return None
        if not isinstance(value, numbers.Real) or isinstance(value, bool):
            return f"{value!r} is not a number"
        if self.positive and not (math.isfinite(value) and value > 0):
            return f"{value!r} is not a finite number above zero"
        if self.non_negative and value < 0:
            return f"{value!r} is below zero"
        if self.below is not None and not value < self.below:
            return f"{value!r} is not below {self.below:g}"
        return None


POSITIVE = Rule(positive=True)
NON_NEGATIVE = Rule(non_negative=True)

#: every checked option, by its Python name
RULES: dict[str, Rule] = {
    "method": Rule(choices=get_args(Method)),
    "triangles": Rule(choices=get_args(TriangleMode)),
    "gate": Rule(choices=get_args(Gate)),
    "time_limit": POSITIVE,
    "seed": NON_NEGATIVE,
    "fit_tol_mm": POSITIVE,
    "max_poles": POSITIVE,
    "size": POSITIVE,
    "tolerance": POSITIVE,
    #: a share of the bounding box's diagonal
    "sew_tolerance": Rule(positive=True, below=0.1),
    "timeout": POSITIVE,
    "memory_mb": POSITIVE,
}


def checked(name: str, value: T) -> T:
    """``value``, or an :class:`OptionError` saying why option ``name`` cannot take it."""
    problem = RULES[name].problem(value)
    if problem is not None:
        raise OptionError(name, problem)
    return value


def check_all(**values: object) -> None:
    """Every option given that has a rule, checked in the order given."""
    for name, value in values.items():
        if name in RULES:
            checked(name, value)


@dataclass(frozen=True)
class LayoutOptions:
    """How a network is laid out and its patches fitted: the options of
    :func:`hullcad.convert.surfaced`, and so of ``convert`` and of a batch's hulls (checked
    against :data:`RULES` when made)."""

    method: Method = "exact"
    #: exact: seconds for the layout
    time_limit: float = TIME_LIMIT_S
    triangles: TriangleMode = "split"
    #: face order / GA seed
    seed: int | None = None
    #: every network point and curve sample within this (mm; the fit aims at FIT_AIM of it)
    fit_tol_mm: float = FIT_MM
    #: the most poles one region's patch may have
    max_poles: int = REGION_POLES
    #: exact: a region that cannot be fitted so is not one patch (the layout solved again)
    fit_limits: bool = True

    def __post_init__(self) -> None:
        check_all(**{f.name: getattr(self, f.name) for f in fields(self)})
