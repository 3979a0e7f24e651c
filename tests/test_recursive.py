"""The fast recursive merge gives exactly the regions the full-merge reference gives (same
regions in the same order, same loops and corners) on the fixtures, on random grids and on a
network whose face touches itself; its joins agree with merging in full."""

from __future__ import annotations

import json
import random
from functools import cache
from pathlib import Path

import numpy as np
import pytest
from gridnet import GridSpec, grid_network, random_spec, with_loop
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from recursive_reference import reference_recursive, regions_json

from hullcad.network import faces_of, read_network
from hullcad.network.faces import Faces
from hullcad.partition import recursive
from hullcad.partition.joins import is_plain, join, join_from_union, lookups, plain_loop
from hullcad.partition.model import Region
from hullcad.partition.recursive import _fast
from hullcad.partition.regions import face_region, merge, region_of

ROOT = Path(__file__).resolve().parent.parent
EXPECTED = json.loads((ROOT / "tests" / "data" / "recursive_expected.json").read_text())


@cache
def fixture_faces(name: str) -> Faces:
    return faces_of(read_network(ROOT / "fixtures" / f"{name}.hcn"))


@pytest.mark.parametrize("case", sorted(EXPECTED))
def test_fixture_regions_are_the_reference_regions(case: str) -> None:
    name, seed, combs = case.split()
    seed_value = None if seed == "seed=None" else int(seed.removeprefix("seed="))
    result = recursive(
        fixture_faces(name), max_combs=int(combs.removeprefix("max_combs=")), seed=seed_value
    )
    assert regions_json(result) == EXPECTED[case]


def same_as_reference(faces: Faces) -> None:
    for seed in (None, 1):
        for max_combs in (1, 2, 3):
            fast = recursive(faces, max_combs=max_combs, seed=seed)
            assert regions_json(fast) == regions_json(reference_recursive(faces, max_combs, seed))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 100_000), size=st.integers(2, 6))
def test_grid_regions_are_the_reference_regions(seed: int, size: int) -> None:
    same_as_reference(faces_of(grid_network(random_spec(np.random.default_rng(seed), size))))


def test_spurs_are_searched_fast_and_never_merged() -> None:
    # seed 15's grid has a line ending inside the grid: its face runs the spur both ways
    faces = faces_of(grid_network(random_spec(np.random.default_rng(15), 5)))
    lk = lookups(faces)
    spurs = [f for f in faces.faces if not is_plain(lk, f.darts)]
    assert spurs and _fast(faces, lk)
    same_as_reference(faces)
    for region in recursive(faces).regions:
        assert region.faces.isdisjoint({f.id for f in spurs}) or len(region.faces) == 1


@pytest.mark.parametrize("corner", [(0, 0), (1, 1), (2, 1)])
def test_a_face_touching_itself_is_searched_in_full(corner: tuple[int, int]) -> None:
    faces = faces_of(with_loop(grid_network(GridSpec(3, 3)), *corner))
    lk = lookups(faces)
    assert not _fast(faces, lk)  # joins would be wrong here: a merge with it may close a hole
    assert any(len({lk.tail[d] for d in f.darts}) < len(f.darts) for f in faces.faces)
    same_as_reference(faces)


def grow(faces: Faces, rng: random.Random, start: int, steps: int, away: frozenset[int]) -> list:
    """A chain of faces merged one by one from ``start``: the parts and the merged region."""
    region: Region = face_region(faces, start)
    parts = [region]
    df = faces.dart_face
    for _ in range(steps):
        near = sorted({int(df[d ^ 1]) for d in region.loop if df[d ^ 1] >= 0} - region.faces - away)
        if not near:
            break
        part = face_region(faces, rng.choice(near))
        merged = merge(faces, region, part)
        if merged is not None:
            region, parts = merged, [*parts, part]
    return [parts, region]


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 100_000))
def test_joins_agree_with_merging_in_full(seed: int) -> None:
    faces = faces_of(grid_network(random_spec(np.random.default_rng(seed), 6)))
    lk = lookups(faces)
    rng = random.Random(seed)
    plain = [f.id for f in faces.faces if is_plain(lk, f.darts)]
    spurs = frozenset(f.id for f in faces.faces) - frozenset(plain)
    df = faces.dart_face
    for _ in range(6):
        parts, union = grow(faces, rng, rng.choice(plain), rng.randrange(12), spurs)
        # the union as one, two or several owners: the first parts together, then one each
        cut = rng.randrange(1, len(parts) + 1)
        owner = [-2] * len(faces.faces) + [-1]
        for i, part in enumerate(parts):
            for f in part.faces:
                owner[f] = 0 if i < cut else i
        members = {owner[f] for f in union.faces}
        member_loops = [
            region_of(faces, [f for f in union.faces if owner[f] == m]) for m in members
        ]
        near = {int(df[d ^ 1]) for d in union.loop if df[d ^ 1] >= 0} - union.faces - spurs
        for f in sorted(near):
            _, other = grow(faces, rng, f, rng.randrange(3), union.faces | spurs)
            for g in other.faces:
                owner[g] = -3
            want = merge(faces, union, other)
            loop = plain_loop(lk, other.loop)
            got = join(lk, owner, members, len(union.loop), loop)
            assert (got is None) == (want is None)
            if want is not None:
                assert got is not None
                assert len(union.corners) + got[1] == len(want.corners)
                assert len(union.loop) + len(loop.darts) - 2 * got[0] == len(want.loop)
            if all(m is not None for m in member_loops):
                darts = [m.loop for m in member_loops]  # type: ignore[union-attr]
                assert join_from_union(lk, owner, members, darts, len(union.loop), -3, loop) == got
            for g in other.faces:
                owner[g] = -2
