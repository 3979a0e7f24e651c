"""The exported shell against the true surface it was traced from, both ways, over the whole
surface (not only at the network's points): the analytic Wigley hull and the parametric
hulls the fixtures sample (issue 14's limits; type_b and type_c in ``bench_convert``).
Limits the shells do not meet yet are strict xfails: they fail the suite once met."""

from __future__ import annotations

import tempfile
from functools import cache
from pathlib import Path

import numpy as np
import pytest
from conftest import conversion_of

from hullcad.check.file_check import read_mm
from hullcad.check.truth import NetsSurface, ParametricSurface, SurfaceDistance, measure
from hullcad.convert import write
from hullcad.exchange.topology import shape_faces
from hullcad.hulls import hull

SAMPLES = 20_000


@cache
def distance(name: str) -> SurfaceDistance:
    """The fixture's STEP file, written and read back, against its true surface (mm)."""
    result = conversion_of(name)
    mm = result.network.tolerances.mm_per_unit
    with tempfile.TemporaryDirectory() as tmp:
        write(result, step=Path(tmp) / "hull.stp")
        ours = NetsSurface.of_faces(shape_faces(read_mm(Path(tmp) / "hull.stp", result.network)))
    return measure(ours, ParametricSurface(hull(name).surface, mm), SAMPLES)


def _not_yet(name: str, figure: str, limit: float, today: str) -> object:
    reason = f"issue 14: {name} {figure} {today} today, the limit is {limit}"
    return pytest.param(name, figure, limit, marks=pytest.mark.xfail(strict=True, reason=reason))


#: (fixture, figure, limit in mm): the issue's
LIMITS = [
    ("wigley", "max", 0.01),
    ("wigley", "rms", 0.01),
    _not_yet("type_a", "max", 1.0, "3.0 mm at the forefoot, where ST7's own spline is 1.95 mm off"),
    ("type_a", "rms", 0.2),
    ("type_a_plus", "max", 1.0),
    ("type_a_plus", "rms", 0.2),
]


@pytest.mark.parametrize(("name", "figure", "limit"), LIMITS)
def test_shell_is_the_true_surface(name: str, figure: str, limit: float) -> None:
    d = distance(name)
    # both ways were measured, over the whole surface
    assert d.shell_to_true.samples > SAMPLES / 2 and d.true_to_shell.samples > SAMPLES / 2
    assert getattr(d, figure) <= limit, d.summary()


def test_wigley_is_lean() -> None:
    assert conversion_of("wigley").report["poles"] <= 100


def test_measure_sees_a_surface_moved_off_the_truth() -> None:
    # the same measure on the shell moved 5 mm outboard reports the 5 mm both ways (give or
    # take what the shell was off before, and what the samples see of a shift along y: 5 mm
    # times the cosine of the hull's slope there, 1.1 um 82 mm below the sheer at midship
    # where the largest is found)
    result = conversion_of("wigley")
    mm = result.network.tolerances.mm_per_unit
    truth = ParametricSurface(hull("wigley").surface, mm)
    nets = [p.net for p in result.patches]
    moved = [n.with_poles(n.poles + np.array([0.0, 5.0 / mm, 0.0])) for n in nets]
    before = measure(NetsSurface(nets, mm), truth, 5_000)
    after = measure(NetsSurface(moved, mm), truth, 5_000)
    for way in ("true_to_shell", "shell_to_true"):
        assert abs(getattr(after, way).max - 5.0) <= before.max + 5e-3
    assert after.rms > 4.0 > 10 * before.rms


@pytest.mark.parametrize(
    ("shift", "side"),
    [
        ((0.0, 0.0, -0.005), "below"),  # 5 mm below the keel
        ((0.0, 0.01, 0.0), "beyond"),  # 10 mm beyond the largest half-breadth
        ((0.0, -0.01, 0.0), "across"),  # over the centre plane
        ((0.0, 0.0, 1.0), "above"),  # a metre over the sheer
        ((2.0, 0.0, 0.0), "fore"),  # two metres past the stem
    ],
)
def test_envelope_sees_a_shell_leaving_the_lines(shift: tuple, side: str) -> None:
    from hullcad.check.shape import net_figures
    from hullcad.tolerance import ENVELOPE_MM

    result = conversion_of("type_a")
    mm = result.network.tolerances.mm_per_unit
    nets = [p.net.with_poles(p.net.poles * mm) for p in result.patches]
    assert net_figures(nets, result.network).envelope_mm <= ENVELOPE_MM
    moved = [n.with_poles(n.poles + np.array(shift) * mm) for n in nets]
    found = net_figures(moved, result.network)
    assert found.envelope_mm > ENVELOPE_MM
    assert getattr(found, f"{side}_mm") > 0.9 * np.abs(shift).max() * mm
