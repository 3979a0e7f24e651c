"""The hull in cadquery's own venv (OCP 7.9), made by hullcad in hullcad's venv (OCP 8).

Run by ``scripts/test_cadquery_extra.sh``, which makes that venv (cadquery, pytest and
hullcad ``--no-deps``) and points ``$HULLCAD`` at hullcad's executable. Not collected by the
main suite: cadquery cannot be installed beside hullcad.
"""

from __future__ import annotations

import importlib
import subprocess
from pathlib import Path

import cadquery as cq
import pytest
from OCP.BRepGProp import BRepGProp
from OCP.GProp import GProp_GProps

from hullcad.interop.cadquery import (
    HULLCAD_ENV,
    CadqueryError,
    Handoff,
    load_brep,
    load_names,
    run_hullcad,
)

ROOT = Path(__file__).resolve().parents[1]
FIXTURES = ROOT / "fixtures"
CAPS = {"deck", "bottom", "transom", "bow", "centre_plane"}
#: Series 60 parent: B/T, and its published block coefficient
BREADTH_OVER_DRAUGHT, CB = 2.5, 0.70


def volume(shape: cq.Shape) -> float:
    """The solid's volume, integrated adaptively (cadquery's ``Volume()`` is fixed-order)."""
    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape.wrapped, props, 1e-7)
    return props.Mass()


@pytest.fixture(scope="module")
def type_a() -> Handoff:
    return run_hullcad(FIXTURES / "type_a.hcn", close=True)


def test_hullcads_pipeline_cannot_run_here() -> None:
    # the reason for the two venvs: hullcad's pipeline needs OCP 8 (OCP.collections)
    with pytest.raises(ImportError):
        importlib.import_module("hullcad.convert")


def test_closed_hull_arrives_as_a_valid_solid(type_a: Handoff) -> None:
    assert isinstance(type_a.shape, cq.Solid) and type_a.shape.isValid()
    assert volume(type_a.shape) == pytest.approx(type_a.report["volume_m3"], rel=1e-6)
    assert len(type_a.names) == len(type_a.shape.Faces()) == type_a.report["solid_faces"]
    patches = {p["name"] for p in type_a.report["per_patch"]}
    assert {n for n in type_a.names if n not in CAPS} == patches


def test_face_names_follow_cadquerys_face_order(type_a: Handoff) -> None:
    (centre,) = type_a.named("centre_plane")
    assert max(abs(v.Y) for v in centre.Vertices()) < 1e-6
    for deck in type_a.named("deck"):
        normal = deck.normalAt()
        assert abs(normal.z) > max(abs(normal.x), abs(normal.y))
    for transom in type_a.named("transom"):
        normal = transom.normalAt()
        assert abs(normal.x) > max(abs(normal.y), abs(normal.z))


def test_mirrored_hull_is_twice_the_half(type_a: Handoff) -> None:
    both = run_hullcad(FIXTURES / "type_a.hcn", close=True, mirror=True)
    assert both.shape.isValid() and "centre_plane" not in both.names
    assert volume(both.shape) == pytest.approx(2 * volume(type_a.shape), rel=1e-6)


@pytest.mark.parametrize("draught", [0.5, 1.0, 2.0, 3.5])
def test_cadquery_splits_the_hull_at_a_waterline(type_a: Handoff, draught: float) -> None:
    # displacement at a draught: what lies below and above the waterline makes up the hull
    box = type_a.shape.BoundingBox()
    below = cq.Solid.makeBox(
        box.xlen + 2,
        box.ylen + 2,
        draught - box.zmin + 1,
        cq.Vector(box.xmin - 1, -1, box.zmin - 1),
    )
    under, over = type_a.shape.intersect(below), type_a.shape.cut(below)
    assert under.isValid() and over.isValid()
    assert 0 < volume(under) < volume(type_a.shape)
    assert volume(under) + volume(over) == pytest.approx(volume(type_a.shape), rel=1e-6)


def test_cadquery_cuts_the_series60_at_its_draught() -> None:
    hull = run_hullcad(FIXTURES / "series60_cb070.hcn", close=True, mirror=True)
    # length and breadth from the deck's outline (the sheer: Series 60 is wall-sided
    # amidships), not from the solid's box, which the surfaces' slight overshoot enlarges
    deck = cq.Compound.makeCompound(hull.named("deck") + hull.named("deck_stbd"))
    outline = deck.BoundingBox()
    length, breadth = outline.xlen, outline.ylen
    draught = breadth / BREADTH_OVER_DRAUGHT
    box = hull.shape.BoundingBox()
    # from below the keel (a box face on the flat bottom would make the boolean fail)
    below = cq.Solid.makeBox(
        box.xlen + 2,
        box.ylen + 2,
        draught - box.zmin + 1,
        cq.Vector(box.xmin - 1, box.ymin - 1, box.zmin - 1),
    )
    displaced = hull.shape.intersect(below)
    assert displaced.isValid()
    cb = volume(displaced) / (length * breadth * draught)
    assert cb == pytest.approx(CB, rel=0.01)


def test_a_brep_made_beforehand_loads_with_its_names(tmp_path: Path, type_a: Handoff) -> None:
    import os

    brep, report = tmp_path / "hull.brep", tmp_path / "report.json"
    subprocess.run(
        [os.environ.get(HULLCAD_ENV, "hullcad"), "convert", str(FIXTURES / "series60_cb070.hcn")]
        + ["-o", str(tmp_path / "hull.igs"), "--brep", str(brep), "--report", str(report)],
        check=True,
        capture_output=True,
    )
    shape = load_brep(brep)  # the open hull: a shell
    names = load_names(report)
    assert isinstance(shape, cq.Shell) and len(shape.Faces()) == len(names)


def test_bad_hand_offs_are_one_line(tmp_path: Path) -> None:
    with pytest.raises(CadqueryError, match="hullcad convert failed: .*missing.hcn"):
        run_hullcad(tmp_path / "missing.hcn")
    (tmp_path / "junk.brep").write_text("not a shape\n")
    with pytest.raises(CadqueryError, match="junk.brep"):
        load_brep(tmp_path / "junk.brep")
