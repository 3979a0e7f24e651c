"""The pipeline end to end: network -> faces -> partition -> patches -> sewn shell.

:func:`convert` returns a :class:`Conversion` (the build123d Shell and its TopoDS_Shape,
the patches with their surfaces, the partition and a report; with ``close`` also the closed
solid and its volume); :func:`write` writes IGES, STEP, BREP and the JSON report, each
atomically.
"""

from __future__ import annotations

import os
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hullcad.atomic import write_text
from hullcad.check.self_check import closed_figures, conversion_figures, self_failures
from hullcad.errors import ConversionError
from hullcad.exchange import (
    Closed,
    CloseError,
    SewResult,
    build123d_shell,
    close_shell,
    faces_from_surfaces,
    mirror_y,
    sew,
    starboard,
    write_brep,
    write_iges,
    write_step,
)
from hullcad.exchange.topology import area_and_centre, shape_faces
from hullcad.finite import dumps, finite
from hullcad.intent import design_intent
from hullcad.network import Faces, Network, faces_of
from hullcad.options import LayoutOptions
from hullcad.partition import Method, Partition
from hullcad.partition.names import numbered
from hullcad.surface.curves import SideCurves
from hullcad.surface.feasible import FittedLayout, fitted_layout
from hullcad.surface.fit import FitBudgetError
from hullcad.surface.patch import Patch, build_patches
from hullcad.threads import one_blas_thread
from hullcad.tolerance import FIT_AIM
from hullcad.tolerance import sewing_tolerance as sew_rule

#: the stages :func:`convert` reports, in order
STAGES = ("faces", "partition", "surfaces", "sew", "close", "check")
#: the gate convert grades its own result by (``hullcad check``'s default)
GATE = "strict"


#: failures of numpy's numerics that end a conversion with one line (and OCCT's, all of
#: whose exception classes OCP defines in its own modules: :func:`numerical`)
NUMERICAL: tuple[type[Exception], ...] = (np.linalg.LinAlgError, FloatingPointError)


def numerical(exc: Exception) -> bool:
    """Whether ``exc`` is a numerical failure of numpy or of the OCCT kernel (or a fit
    beyond its budget)."""
    return isinstance(exc, (*NUMERICAL, FitBudgetError)) or type(exc).__module__.startswith("OCP.")


@dataclass(frozen=True, eq=False)
class Conversion:
    """Everything a hand-off script needs from one conversion."""

    network: Network
    faces: Faces
    partition: Partition
    patches: list[Patch]
    sewn: SewResult
    report: dict[str, Any] = field(default_factory=dict)
    mirror: bool = False
    #: the closed solid, when asked for
    closed: Closed | None = None
    #: the network's side curves, which the patches' sides were cut from
    sides: SideCurves | None = None

    @property
    def shape(self) -> Any:
        """The TopoDS_Shape written out: the closed solid if there is one, else the shell."""
        return self.closed.solid if self.closed is not None else self.sewn.shape

    @property
    def shell(self) -> Any:
        """The build123d Shell of the hull (without caps)."""
        return build123d_shell(self.sewn.shape)

    @property
    def solid(self) -> Any:
        """The build123d Solid, or None without ``close``."""
        import build123d

        return None if self.closed is None else build123d.Solid(self.closed.solid)

    @property
    def names(self) -> list[str]:
        """Face names in the order of :attr:`shape`'s faces (starboard ones end ``_stbd``),
        each unique: faces of one name (caps) are numbered in the order of their centres."""
        return distinct(self._plain_names(), shape_faces(self.shape))

    @property
    def groups(self) -> list[str]:
        """Per face of :attr:`shape`: ``port`` (the half hull's patches), ``starboard``
        (their mirror images) or ``cap``."""
        port = {p.name for p in self.patches}
        stbd = {starboard(n) for n in port}
        return [
            "port" if n in port else "starboard" if n in stbd else "cap"
            for n in self._plain_names()
        ]

    def _plain_names(self) -> list[str]:
        """Face names as the patches and caps are called, in :attr:`shape`'s face order."""
        if self.closed is not None:
            return self.closed.names
        names = [p.name for p in self.patches]
        return self.sewn.face_names(names + [starboard(n) for n in names] if self.mirror else names)


def distinct(names: list[str], faces: list[Any]) -> list[str]:
    """``names`` (one per face) with repeated ones numbered in the order of their faces'
    centres (x, then z, then y), which does not depend on the order of the faces."""
    counts = Counter(names)
    if max(counts.values(), default=0) < 2:
        return list(names)
    out = list(names)
    for name in (n for n, c in counts.items() if c > 1):
        members = [k for k, n in enumerate(names) if n == name]
        order = sorted(members, key=lambda k: _centre_key(faces[k]))
        for j, k in enumerate(order):
            out[k] = numbered(name, j + 1)
    return out


def _centre_key(face: Any) -> tuple[float, float, float]:
    """A face's centre of area, rounded (x, z, y), for a fixed order of equal names."""
    x, y, z = area_and_centre(face)[1]
    return round(x, 6), round(z, 6), round(y, 6)


def sewing_tolerance(network: Network) -> float:
    """Sewing tolerance tied to model size (:func:`hullcad.tolerance.sewing_tolerance`)."""
    low, high = network.bbox()
    return sew_rule(float(np.linalg.norm(high - low)))


@dataclass(frozen=True, eq=False)
class Surfaced:
    """A network's layout and its patches: what a conversion computes before it sews; the
    half hull, whatever is then mirrored or closed."""

    network: Network
    options: LayoutOptions
    faces: Faces
    fitted: FittedLayout
    patches: list[Patch]
    #: seconds per stage so far
    seconds: dict[str, float]


class _Stages:
    """Runs a conversion's stages: each named to ``stage`` as it starts and timed; a
    numerical failure is one line naming the stage."""

    def __init__(self, network: Network, stage: Callable[[str], None]) -> None:
        self.network, self.stage = network, stage
        self.seconds: dict[str, float] = {}

    def __call__(self, name: str, fn: Callable[[], Any]) -> Any:
        self.stage(name)
        t0 = time.perf_counter()
        try:
            out = fn()
        except Exception as exc:  # what numerical failures are left: one line, no traceback
            if not numerical(exc):
                raise
            raise ConversionError(
                f"{self.network.source}: the {name} stage failed: {type(exc).__name__}: {exc}"
            ) from None
        self.seconds[name] = round(time.perf_counter() - t0, 3)
        return out


@one_blas_thread
def surfaced(
    network: Network,
    method: Method = "exact",
    *,
    stage: Callable[[str], None] = lambda name: None,
    **options: Any,
) -> Surfaced:
    """The faces, the layout and one patch per region; ``options`` are
    :class:`LayoutOptions`' fields (an unknown one is a TypeError, a value its rule refuses
    an OptionError, both before anything is computed)."""
    chosen = LayoutOptions(method, **options)
    timed = _Stages(network, stage)
    tol = network.tolerances
    found: Faces = timed("faces", lambda: faces_of(network))
    fit = tol.from_mm(chosen.fit_tol_mm) * FIT_AIM
    fitted = timed(
        "partition",
        lambda: fitted_layout(
            found,
            chosen.method,
            fit,
            chosen.max_poles,
            time_limit=chosen.time_limit,
            triangles=chosen.triangles,
            seed=chosen.seed,
            limits=chosen.fit_limits,
        ),
    )
    timed.seconds["partition"] = round(fitted.partition_seconds, 3)
    patches: list[Patch] = timed(
        "surfaces",
        lambda: build_patches(fitted.partition, found, fit, fitted.sides, fitted.fits),
    )
    timed.seconds["surfaces"] = round(timed.seconds["surfaces"] + fitted.fit_seconds, 3)
    return Surfaced(network, chosen, found, fitted, patches, timed.seconds)


@one_blas_thread
def convert(
    network: Network,
    method: Method = "exact",
    *,
    mirror: bool = False,
    close: bool = False,
    stage: Callable[[str], None] = lambda name: None,
    **options: Any,
) -> Conversion:
    """Network to sewn shell (closed into a solid with ``close``, the starboard half added
    with ``mirror``); ``stage`` is told each stage's name as it starts; ``options`` are
    :class:`LayoutOptions`' fields. Every network point and curve sample is fitted within
    ``fit_tol_mm``, each patch with at most ``max_poles`` poles; with ``fit_limits`` (the
    exact method) a region that cannot be fitted so is not one patch: the layout is solved
    again without it."""
    done = surfaced(network, method, stage=stage, **options)
    return assembled(done, mirror=mirror, close=close, stage=stage)


@one_blas_thread
def assembled(
    done: Surfaced,
    *,
    mirror: bool = False,
    close: bool = False,
    stage: Callable[[str], None] = lambda name: None,
) -> Conversion:
    """The patches sewn into a shell (with their mirror images, closed into a solid, as
    asked), checked, and reported: the rest of :func:`convert`."""
    network, found, fitted, patches = done.network, done.faces, done.fitted, done.patches
    layout, sides = fitted.partition, fitted.sides
    timed = _Stages(network, stage)
    timed.seconds.update(done.seconds)
    tol = network.tolerances
    sew_tol = sewing_tolerance(network)

    def sew_all() -> tuple[list[Any], SewResult, SewResult]:
        port = faces_from_surfaces([p.surface for p in patches], sew_tol)
        half = sew(port, sew_tol)
        if not mirror:
            return port, half, half
        both = port + faces_from_surfaces_mirrored(port)
        return port, half, sew(both, sew_tol)

    port, half, sewn = timed("sew", sew_all)
    closed: Closed | None = None
    if close:
        names = half.face_names([p.name for p in patches])
        try:
            closed = timed("close", lambda: close_shell(half.shape, names, sew_tol, mirror=mirror))
        except CloseError as exc:
            raise CloseError(f"{network.source}: cannot close the hull: {exc}") from None
    checks = timed(
        "check", lambda: conversion_figures(network, found, patches, port, sewn, sides, mirror)
    )
    if closed is not None:
        checks.update(closed_figures(network, closed))
    report = {
        "network": network.source,
        "units": network.units,
        "method": done.options.method,
        "faces": len(found),
        "regions": len(layout.regions),
        "patches": len(patches),
        "lower_bound": layout.lower_bound,
        "optimal": layout.optimal,
        "poles": sum(p.surface.NbUPoles() * p.surface.NbVPoles() for p in patches),
        "fit_limits": {
            "on": done.options.fit_limits,
            "fit_tol_mm": done.options.fit_tol_mm,
            "max_poles": done.options.max_poles,
            "layouts": fitted.rounds,
            "forbidden_regions": fitted.forbidden,
            "max_region_faces": fitted.max_faces,
            "unfitted_regions": [
                {
                    "faces": len(v.region),
                    "worst_mm": tol.to_mm(v.worst),
                    "poles": v.poles,
                    "fold_deg": round(v.fold, 2),
                }
                for v in fitted.failed
            ],
        },
        "sewing_tolerance_mm": tol.to_mm(sew_tol),
        "mirror": mirror,
        "close": close,
        **checks,
        "seconds": timed.seconds,
    }
    report = finite(report)  # a figure that could not be measured is null, not Infinity
    report["gate"] = GATE
    report["gate_failures"] = self_failures(report, GATE, network.tolerances)
    return Conversion(network, found, layout, patches, sewn, report, mirror, closed, sides)


def faces_from_surfaces_mirrored(faces: list[Any]) -> list[Any]:
    """The starboard half: each port face mirrored in y = 0."""
    return [f for face in faces for f in shape_faces(mirror_y(face))]


def write(
    conversion: Conversion,
    *,
    iges: str | os.PathLike[str] | None = None,
    step: str | os.PathLike[str] | None = None,
    brep: str | os.PathLike[str] | None = None,
    report: str | os.PathLike[str] | None = None,
    ap242: bool = False,
    parts: bool = False,
) -> dict[str, float]:
    """Write the requested files (the STEP as one part per face with ``parts``); seconds
    per writer."""
    units = conversion.network.units
    names = conversion.names
    shape = conversion.shape
    intent = design_intent(conversion) if iges is not None or step is not None else None
    schema = "AP242" if ap242 else "AP214"
    seconds: dict[str, float] = {}
    for key, target, fn in (
        ("iges", iges, lambda p: write_iges(shape, p, units, names, intent=intent)),
        (
            "step",
            step,
            lambda p: write_step(shape, p, units, names, schema, intent=intent, parts=parts),
        ),
        ("brep", brep, lambda p: write_brep(shape, p)),
    ):
        if target is not None:
            t0 = time.perf_counter()
            fn(target)
            seconds[key] = round(time.perf_counter() - t0, 3)
    if report is not None:
        # face names in the shape's face order, for readers of the BREP (which has none)
        body = {**conversion.report, "face_names": names, "write_seconds": seconds}
        write_text(report, dumps(body) + "\n")
    return seconds
