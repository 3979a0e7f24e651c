"""Partitioners: every face in one region, regions are disks, no chine inside, four-sided
patches; exact is never worse than the others and its optimum is checked by brute force."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
from gridnet import grid_network, random_spec
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hullcad.network import faces_of
from hullcad.network.faces import Faces
from hullcad.partition import GAParameters, Partition, genetic, joint, partition, patch_cost
from hullcad.partition.genetic import edge_genes
from hullcad.partition.regions import region_of
from hullcad.partition.verify import problems


def check_layout(faces: Faces, result: Partition) -> None:
    """The properties every method's result must have."""
    assert problems(faces, result) == []
    # a chine never runs inside a region, checked edge by edge here too
    df = faces.dart_face
    for region in result.regions:
        for f in region.faces:
            for d in faces.faces[f].darts:
                if df[d ^ 1] in region.faces and df[d ^ 1] != f:
                    assert not faces.graph.edges[d >> 1].chine


def small_faces(seed: int, size: int = 5) -> Faces:
    return faces_of(grid_network(random_spec(np.random.default_rng(seed), size)))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), triangles=st.sampled_from(["split", "degenerate"]))
def test_every_method_gives_a_valid_layout(seed: int, triangles: str) -> None:
    faces = small_faces(seed)
    results = {
        m: partition(faces, m, seed=seed % 7, triangles=triangles)  # type: ignore[arg-type]
        for m in ("split", "recursive", "exact")
    }
    for result in results.values():
        check_layout(faces, result)
    exact = results["exact"]
    assert exact.patches <= results["recursive"].patches
    assert exact.patches <= results["split"].patches
    assert exact.lower_bound is not None and exact.lower_bound <= exact.patches
    assert exact.optimal


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_ga_and_joint_give_valid_layouts(seed: int) -> None:
    faces = small_faces(seed, 4)
    quick = GAParameters(generations=60, stall=20)
    best = partition(faces, "exact").patches
    for result in (genetic(faces, seed=seed, params=quick), joint(faces, seed=seed, params=quick)):
        check_layout(faces, result)
        # exact is optimal among layouts whose merged regions have at most five sides
        if all(len(r.faces) == 1 or r.side_count <= 5 for r in result.regions):
            assert best <= result.patches


def best_in_model(faces: Faces) -> int:
    """Fewest patches over every choice of removable edges whose regions are single faces
    or disks of three to five sides (the exact method's model), by brute force."""
    units = [frozenset([f.id]) for f in faces.faces]
    genes = edge_genes(faces, units)
    best = sum(patch_cost(f.sides) for f in faces.faces)

    def find(parent: list[int], i: int) -> int:
        while parent[i] != i:
            i = parent[i]
        return i

    for bits in itertools.product([0, 1], repeat=len(genes)):
        parent = list(range(len(faces.faces)))
        for bit, edges in zip(bits, genes, strict=True):
            if not bit:
                a, b = faces.neighbours(int(edges[0]))
                parent[find(parent, a)] = find(parent, b)
        groups: dict[int, set[int]] = {}
        for f in range(len(faces.faces)):
            groups.setdefault(find(parent, f), set()).add(f)
        cost = 0
        for members in groups.values():
            region = region_of(faces, members)
            if region is None or (len(members) > 1 and region.side_count not in (3, 4, 5)):
                break
            cost += region.cost()
        else:
            best = min(best, cost)
    return best


def _enumerable(seed: int) -> bool:
    """Whether a small grid has few enough removable edges to try every choice of them."""
    faces = small_faces(seed, 4)
    return len(edge_genes(faces, [frozenset([f.id]) for f in faces.faces])) <= 12


@pytest.mark.parametrize("seed", [s for s in range(80) if _enumerable(s)][:20])
def test_exact_is_optimal_by_brute_force(seed: int) -> None:
    faces = small_faces(seed, 4)
    result = partition(faces, "exact")
    assert result.optimal
    assert result.patches == best_in_model(faces) == result.lower_bound


@pytest.mark.parametrize("source", ["type_a", "series60_cb070", 3, 17])
def test_candidate_columns_are_the_faces_their_loops_enclose(source: str | int) -> None:
    """What a loop holds by crossing parity is the disk a flood fill finds, and the loop is
    that disk's boundary with the corners the loop was enumerated with."""
    from hullcad.network import read_network
    from hullcad.partition.candidates import Candidates
    from hullcad.partition.regions import domains

    if isinstance(source, str):
        faces = faces_of(read_network(f"fixtures/{source}.hcn"))
    else:
        faces = small_faces(source, 6)
    groups = domains(faces)
    label = np.empty(len(faces.faces), dtype=int)
    for k, group in enumerate(groups):
        label[list(group)] = k
    cands = Candidates(faces, label, "split")
    picks = np.random.default_rng(0).permutation(np.flatnonzero(cands.alive))[:300]
    cands.make(picks)
    made = [int(i) for i in picks if cands.alive[i]]
    assert made, "some candidates bound regions"
    for i in made:
        region = cands.region(i)
        disk = region_of(faces, region.faces)
        assert disk is not None and len(region.faces) == cands.area[i]
        assert set(disk.loop) == set(region.loop)
        assert len(disk.corners) == cands.loops.sides[i] == region.side_count
        assert {int(label[f]) for f in region.faces} == {int(cands.loops.domain[i])}


def test_methods_are_deterministic() -> None:
    faces = small_faces(11)
    for method in ("recursive", "ga", "joint", "exact"):
        a = partition(faces, method, seed=3)  # type: ignore[arg-type]
        b = partition(faces, method, seed=3)  # type: ignore[arg-type]
        assert [sorted(r.faces) for r in a.regions] == [sorted(r.faces) for r in b.regions]


def test_format_example_best_layout() -> None:
    from test_faces import example

    faces = faces_of(example())
    result = partition(faces, "exact")
    # two four-sided regions, below and above the chine M
    assert result.optimal and result.patches == 2 == len(result.regions)
    assert all(r.four_sided for r in result.regions)
    assert partition(faces, "recursive").patches == 2


def test_split_counts_n_quads_per_n_sided_face() -> None:
    faces = small_faces(6)
    result = partition(faces, "split")
    assert len(result.regions) == len(faces.faces)
    assert result.patches == sum(patch_cost(f.sides) for f in faces.faces)
    degenerate = partition(faces, "split", triangles="degenerate")
    triangles = sum(1 for f in faces.faces if f.sides == 3)
    assert result.patches - degenerate.patches == 2 * triangles


def test_the_registry_holds_every_method_once() -> None:
    from hullcad.network import read_network
    from hullcad.partition import METHODS, REGISTRY

    assert tuple(REGISTRY) == METHODS == ("split", "recursive", "ga", "joint", "exact")
    found = faces_of(
        read_network(Path(__file__).resolve().parents[1] / "fixtures" / "tiny_quad.hcn")
    )
    with pytest.raises(ValueError, match="triangles 'degenrate' is not one of split, degenerate"):
        partition(found, "split", triangles="degenrate")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="method 'best' is not one of split, recursive"):
        partition(found, "best")  # type: ignore[arg-type]
