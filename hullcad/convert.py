"""The pipeline end to end: network -> faces -> partition -> patches -> sewn shell.

:func:`convert` returns a :class:`Conversion` (the build123d Shell and its TopoDS_Shape,
the patches with their surfaces, the partition and a report; with ``close`` also the closed
solid and its volume); :func:`write` writes IGES, STEP, BREP and the JSON report, each
atomically.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hullcad.atomic import write_text
from hullcad.check.network_fit import network_distances
from hullcad.check.seams import seams
from hullcad.exchange import (
    Closed,
    CloseError,
    SewResult,
    build123d_shell,
    check_valid,
    close_shell,
    faces_from_surfaces,
    mirror_y,
    sew,
    starboard,
    write_brep,
    write_iges,
    write_step,
)
from hullcad.network import Faces, Network, faces_of
from hullcad.partition import Method, Partition, TriangleMode
from hullcad.surface.adapt import MAX_POLES
from hullcad.surface.curves import SideCurves
from hullcad.surface.feasible import fitted_layout
from hullcad.surface.patch import Patch, build_patches, singular_nodes
from hullcad.threads import one_blas_thread
from hullcad.tolerance import FIT_MM

#: the stages :func:`convert` reports, in order
STAGES = ("faces", "partition", "surfaces", "sew", "close", "check")
#: fits aim at this fraction of FIT_MM, so that the check's margin is kept
FIT_AIM = 0.4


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
    #: the side curves the patches' sides are pieces of (lean, through the layout's corners)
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
        """Face names in the order of :attr:`shape`'s faces (starboard ones end ``_stbd``)."""
        if self.closed is not None:
            return self.closed.names
        names = [p.name for p in self.patches]
        return self.sewn.face_names(names + [starboard(n) for n in names] if self.mirror else names)


def sewing_tolerance(network: Network) -> float:
    """Sewing tolerance tied to model size: 1e-7 of the bounding-box diagonal."""
    low, high = network.bbox()
    return max(1e-7 * float(np.linalg.norm(high - low)), 1e-9)


@one_blas_thread
def convert(
    network: Network,
    method: Method = "exact",
    *,
    time_limit: float = 30.0,
    triangles: TriangleMode = "split",
    seed: int | None = None,
    mirror: bool = False,
    close: bool = False,
    stage: Callable[[str], None] = lambda name: None,
    fit_tol_mm: float = FIT_MM,
    max_poles: int = MAX_POLES,
    fit_limits: bool = True,
) -> Conversion:
    """Network to sewn shell (closed into a solid with ``close``); ``stage`` is told each
    stage's name as it starts. Every network point and curve sample is fitted within
    ``fit_tol_mm`` (aiming at FIT_AIM of it), each patch with at most ``max_poles`` poles;
    with ``fit_limits`` (the exact method) a region that cannot be fitted so is not one
    patch: the layout is solved again without it."""
    seconds: dict[str, float] = {}

    def timed(name: str, fn: Callable[[], Any]) -> Any:
        stage(name)
        t0 = time.perf_counter()
        out = fn()
        seconds[name] = round(time.perf_counter() - t0, 3)
        return out

    tol = network.tolerances
    found: Faces = timed("faces", lambda: faces_of(network))
    fit = tol.from_mm(fit_tol_mm) * FIT_AIM
    stage("partition")
    fitted = fitted_layout(
        found,
        method,
        fit,
        max_poles,
        time_limit=time_limit,
        triangles=triangles,
        seed=seed,
        limits=fit_limits,
    )
    layout, sides = fitted.partition, fitted.sides
    seconds["partition"] = round(fitted.partition_seconds, 3)
    patches: list[Patch] = timed(
        "surfaces", lambda: build_patches(layout, found, fit, sides, fitted.fits)
    )
    seconds["surfaces"] = round(seconds["surfaces"] + fitted.fit_seconds, 3)
    sew_tol = sewing_tolerance(network)

    def sew_all() -> tuple[SewResult, SewResult]:
        shape_faces = faces_from_surfaces([p.surface for p in patches], sew_tol)
        half = sew(shape_faces, sew_tol)
        if not mirror:
            return half, half
        both = shape_faces + faces_from_surfaces_mirrored(shape_faces)
        return half, sew(both, sew_tol)

    half, sewn = timed("sew", sew_all)
    closed: Closed | None = None
    if close:
        names = half.face_names([p.name for p in patches])
        try:
            closed = timed("close", lambda: close_shell(half.shape, names, sew_tol, mirror=mirror))
        except CloseError as exc:
            raise CloseError(f"{network.source}: cannot close the hull: {exc}") from None
    checks = timed("check", lambda: _figures(network, found, patches, sewn, sides))
    if closed is not None:
        checks.update(_closed_figures(network, closed))
    report = {
        "network": network.source,
        "units": network.units,
        "method": method,
        "faces": len(found),
        "regions": len(layout.regions),
        "patches": len(patches),
        "lower_bound": layout.lower_bound,
        "optimal": layout.optimal,
        "poles": sum(p.surface.NbUPoles() * p.surface.NbVPoles() for p in patches),
        "fit_limits": {
            "on": fit_limits,
            "fit_tol_mm": fit_tol_mm,
            "max_poles": max_poles,
            "layouts": fitted.rounds,
            "forbidden_regions": fitted.forbidden,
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
        "sewing_tolerance": sew_tol,
        "mirror": mirror,
        "close": close,
        **checks,
        "seconds": seconds,
    }
    return Conversion(network, found, layout, patches, sewn, report, mirror, closed, sides)


def faces_from_surfaces_mirrored(faces: list[Any]) -> list[Any]:
    """The starboard half: each port face mirrored in y = 0."""
    from hullcad.exchange.shell import faces_of as shape_faces

    return [f for face in faces for f in shape_faces(mirror_y(face))]


def _figures(
    network: Network, found: Faces, patches: list[Patch], sewn: SewResult, sides: SideCurves
) -> dict:
    """Shell and fit figures for the report (lengths in mm)."""
    tol = network.tolerances
    distances, per_patch = network_distances(found, patches)
    joints = seams(found, patches, sides)
    return {
        "shell_faces": len(sewn.faces),
        "free_edges": sewn.free,
        "is_shell": sewn.is_shell,
        "open_boundary_loops": len(found.boundaries),
        "multiple_edges": sewn.multiple,
        "valid": check_valid(sewn.shape),
        "max_gap_mm": tol.to_mm(joints.max_gap),
        "g1_smooth_max_deg": round(joints.g1_smooth_max, 3),
        "g1_smooth_p95_deg": round(joints.g1_smooth_p95, 3),
        "g1_sharp_min_deg": joints.g1_sharp_min,
        "g1_singular_nodes": singular_nodes(patches, tol.mm_per_unit),
        "network_max_mm": tol.to_mm(float(distances.max())),
        "network_rms_mm": tol.to_mm(float(np.sqrt(np.mean(distances**2)))),
        "per_patch": [
            {
                "name": p.name,
                "faces": len(p.region.faces),
                "sides": p.region.side_count,
                "interior_points": len(p.interior),
                "network_max_mm": tol.to_mm(per_patch[p.name]),
                "g1_field_max_deg": round(p.field_deg, 3),
                "poles": [p.surface.NbUPoles(), p.surface.NbVPoles()],
            }
            for p in patches
        ],
    }


def _closed_figures(network: Network, closed: Closed) -> dict:
    """The closed solid's figures for the report; its volume in cubic metres."""
    metres = network.tolerances.to_mm(1.0) / 1000.0
    return {
        "solid_faces": len(closed.names),
        "caps": closed.cap_counts,
        "solid_free_edges": closed.free,
        "solid_multiple_edges": closed.sewn.multiple,
        "solid_valid": closed.valid,
        "volume_m3": closed.volume * metres**3,
    }


def write(
    conversion: Conversion,
    *,
    iges: str | os.PathLike[str] | None = None,
    step: str | os.PathLike[str] | None = None,
    brep: str | os.PathLike[str] | None = None,
    report: str | os.PathLike[str] | None = None,
    ap242: bool = False,
) -> dict[str, float]:
    """Write the requested files; seconds per writer."""
    units = conversion.network.units
    names = conversion.names
    shape = conversion.shape
    seconds: dict[str, float] = {}
    for key, target, fn in (
        ("iges", iges, lambda p: write_iges(shape, p, units, names)),
        ("step", step, lambda p: write_step(shape, p, units, names, "AP242" if ap242 else "AP214")),
        ("brep", brep, lambda p: write_brep(shape, p)),
    ):
        if target is not None:
            t0 = time.perf_counter()
            fn(target)
            seconds[key] = round(time.perf_counter() - t0, 3)
    if report is not None:
        # face names in the shape's face order, for readers of the BREP (which has none)
        body = {**conversion.report, "face_names": names, "write_seconds": seconds}
        write_text(report, json.dumps(body, indent=2) + "\n")
    return seconds
