"""The genetic algorithm of the thesis, sections 3.3.2 and 4.2, with a vectorised fitness.

One bit per removable edge (1: the edge stays, 0: it is removed), uniform random creation,
MATLAB ``ga`` as the thesis ran it: rank fitness scaling, stochastic uniform selection, 3
elite, crossover fraction 0.8 with scattered crossover, per-gene mutation rate 0.1,
population 50, at most 3000 generations, stop after 100 without improvement. The fitness is
the patch count once regions that are not four-sided are split, so it punishes them; a
region that is not a disk costs four patches per face. Units may be faces or, for the joint
method, regions found before; a gene then removes every edge between two units.

The whole population is scored at once: regions are connected components of one block
diagonal graph, and corners come from the rotation at each node (see :class:`_Scorer`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from hullcad.network.faces import Faces
from hullcad.partition.model import Partition, Region, TriangleMode
from hullcad.partition.regions import face_region, region_of


@dataclass(frozen=True)
class GAParameters:
    """The thesis's settings (section 4.2) and MATLAB's defaults it relied on."""

    population: int = 50
    generations: int = 3000
    stall: int = 100
    mutation_rate: float = 0.1
    crossover_fraction: float = 0.8
    elite: int = 3


class _Scorer:
    """Patch counts of many chromosomes at once.

    For a chromosome, regions are components of units joined across removed genes. A dart
    is on a region boundary when its two sides lie in different regions. Walking a
    boundary, the dart before boundary dart ``b`` is the reverse of the next boundary dart
    counter-clockwise from ``b`` at its tail; ``b`` leaves a corner unless that dart is
    ``b``'s predecessor along its polycurve. Disks are told by V - E + F = 1 and by having
    one boundary sector per node.
    """

    def __init__(
        self,
        faces: Faces,
        unit_of_face: np.ndarray,
        genes: list[np.ndarray],
        triangles: TriangleMode,
    ) -> None:
        g = faces.graph
        self.faces = faces
        self.triangles = triangles
        self.unit_of_face = unit_of_face
        self.units = int(unit_of_face.max()) + 1
        nd = 2 * len(g.edges)
        df = faces.dart_face
        self.left = df  # face left of each dart, -1 outside
        self.tails = np.array([g.tail(d) for d in range(nd)])
        # the dart each dart follows along its polycurve at its tail (-1: none)
        self.pred = np.full(nd, -1)
        for d in range(nd):
            prev = _curve_predecessor(g, d)
            if prev is not None:
                self.pred[d] = prev
        ring = [np.array(r, dtype=int) for r in faces.rotation]
        doubled = np.concatenate([np.concatenate([r, r]) for r in ring if len(r)])
        self.ring2 = doubled
        offsets = np.cumsum([0] + [2 * len(r) for r in ring if len(r)])[:-1]
        self.first_pos = np.empty(nd, dtype=int)  # position of each dart in the first copy
        at = 0
        for r in ring:
            if len(r):
                self.first_pos[r] = offsets[at] + np.arange(len(r))
                at += 1
        self.node_count = g.node_count
        # one dart per node, to find the region of a node inside a region
        self.node_dart = np.full(g.node_count, -1)
        for d in range(nd - 1, -1, -1):
            self.node_dart[self.tails[d]] = d
        # unit adjacency of each gene (pairs of units)
        pairs = []
        for k, edges in enumerate(genes):
            u = unit_of_face[df[2 * edges[0]]]
            v = unit_of_face[df[2 * edges[0] + 1]]
            pairs.append((k, u, v))
        self.gene_u = np.array([u for _, u, _ in pairs], dtype=int)
        self.gene_v = np.array([v for _, _, v in pairs], dtype=int)
        self.face_count = len(faces.faces)
        # edges that no region may hold inside: not removable, between two different faces
        lf, rf = df[0::2], df[1::2]
        self.fence = ~faces.removable & (lf >= 0) & (rf >= 0) & (lf != rf)

    def regions(self, population: np.ndarray) -> np.ndarray:
        """Region label of every face for every chromosome, labels unique across rows."""
        p = len(population)
        rows, cols = np.nonzero(population == 0)
        u = self.gene_u[cols] + rows * self.units
        v = self.gene_v[cols] + rows * self.units
        n = p * self.units
        graph = coo_matrix((np.ones(len(u)), (u, v)), shape=(n, n))
        _, labels = connected_components(graph, directed=False)
        unit_label = labels.reshape(p, self.units)
        return np.take_along_axis(
            unit_label, np.broadcast_to(self.unit_of_face, (p, self.face_count)), axis=1
        )

    def score(self, population: np.ndarray) -> np.ndarray:
        """Patches of each chromosome once non-four-sided regions are split."""
        p = len(population)
        reg = self.regions(population)  # (p, faces)
        outside = -1 - np.arange(p)[:, None]  # a distinct label per row for the outside
        left = np.where(self.left >= 0, reg[:, np.maximum(self.left, 0)], outside)
        right = left[:, np.arange(left.shape[1]) ^ 1]
        boundary = left != right
        # next boundary dart counter-clockwise around the tail, per row
        m2 = boundary[:, self.ring2]
        size = m2.shape[1]
        idx = np.where(m2, np.arange(size), size)
        nxt = np.minimum.accumulate(idx[:, ::-1], axis=1)[:, ::-1]
        nxt = np.concatenate([nxt[:, 1:], np.full((p, 1), size)], axis=1)
        b_rows, b_darts = np.nonzero(boundary & (self.left >= 0))
        after = self.ring2[nxt[b_rows, self.first_pos[b_darts]]]
        corner = self.pred[b_darts] != (after ^ 1)
        label = left[b_rows, b_darts]
        total = reg.max() + 1
        corners = np.bincount(label, weights=corner, minlength=total)
        faces_in = np.bincount(reg.ravel(), minlength=total)
        # V - E + F = interior nodes - interior edges + faces for a region
        inner_edge = ~boundary[:, 0::2] & (self.left[0::2] >= 0)
        f_rows, f_ids = np.nonzero(inner_edge & self.fence)
        fenced = np.unique(left[f_rows, 2 * f_ids])
        e_rows, e_ids = np.nonzero(inner_edge)
        inner_edges = np.bincount(left[e_rows, 2 * e_ids], minlength=total)
        has_boundary = np.zeros((p, self.node_count), dtype=bool)
        all_rows, all_darts = np.nonzero(boundary)
        has_boundary[all_rows, self.tails[all_darts]] = True
        n_rows, n_ids = np.nonzero(~has_boundary & (self.node_dart >= 0))
        n_label = left[n_rows, self.node_dart[n_ids]]
        inner_nodes = np.bincount(n_label[n_label >= 0], minlength=total)
        chi = inner_nodes - inner_edges + faces_in
        # one boundary sector per node and region, else the boundary touches itself
        keys = label.astype(np.int64) * self.node_count + self.tails[b_darts]
        _, counts = np.unique(keys, return_counts=True)
        pinched_keys = np.unique(keys)[counts > 1] // self.node_count
        disk = chi == 1
        disk[pinched_keys] = False
        disk[fenced] = False
        cost = np.where(corners == 4, 1, corners).astype(float)
        if self.triangles == "degenerate":
            cost[corners == 3] = 1
        cost[corners < 2] = 1
        cost = np.where(disk, cost, 4.0 * faces_in)
        row_of = np.zeros(total, dtype=int)
        row_of[reg.ravel()] = np.repeat(np.arange(p), self.face_count)
        present = faces_in > 0
        return np.bincount(row_of[present], weights=cost[present], minlength=p)


def _curve_predecessor(graph, dart: int) -> int | None:  # type: ignore[no-untyped-def]
    """The dart that ``dart`` follows along its polycurve through its tail, if any."""
    e = graph.edges[dart >> 1]
    ids = graph.curve_edges[e.curve]
    forward = (dart & 1) == 0
    step = -1 if forward else 1
    k = e.order + step
    if not 0 <= k < len(ids):
        if not graph.is_closed(e.curve):
            return None
        k %= len(ids)
    prev = 2 * ids[k] + (0 if forward else 1)
    return prev if graph.continues(prev, dart) else None


def _next_generation(
    rng: np.random.Generator, population: np.ndarray, fitness: np.ndarray, params: GAParameters
) -> np.ndarray:
    """Elite, scattered-crossover and mutation children, parents by rank and stochastic
    uniform selection (MATLAB's ``fitscalingrank`` and ``selectionstochunif``)."""
    n, genes = population.shape
    order = np.argsort(fitness, kind="stable")
    expectation = np.empty(n)
    expectation[order] = 1.0 / np.sqrt(np.arange(1, n + 1))
    expectation *= n / expectation.sum()
    elite = population[order[: params.elite]]
    kids = n - params.elite
    n_cross = int(round(params.crossover_fraction * kids))
    n_mut = kids - n_cross
    n_parents = 2 * n_cross + n_mut
    wheel = np.cumsum(expectation)
    step = wheel[-1] / n_parents
    marks = rng.uniform(0, step) + step * np.arange(n_parents)
    parents = np.searchsorted(wheel, marks, side="right").clip(0, n - 1)
    parents = parents[rng.permutation(n_parents)]
    a, b = population[parents[0 : 2 * n_cross : 2]], population[parents[1 : 2 * n_cross : 2]]
    mask = rng.integers(0, 2, size=(n_cross, genes), dtype=np.int8).astype(bool)
    crossed = np.where(mask, a, b)
    mutants = population[parents[2 * n_cross :]].copy()
    flips = rng.random((n_mut, genes)) < params.mutation_rate
    mutants[flips] ^= 1
    return np.vstack([elite, crossed, mutants])


def evolve(
    faces: Faces,
    units: list[frozenset[int]],
    genes: list[np.ndarray],
    seed: int,
    params: GAParameters,
    triangles: TriangleMode,
) -> tuple[np.ndarray, int, float]:
    """Run the GA; the best chromosome, the generations run and its fitness."""
    unit_of_face = np.empty(len(faces.faces), dtype=int)
    for k, unit in enumerate(units):
        unit_of_face[list(unit)] = k
    scorer = _Scorer(faces, unit_of_face, genes, triangles)
    rng = np.random.default_rng(seed)
    population = rng.integers(0, 2, size=(params.population, len(genes)), dtype=np.int8)
    if not genes:
        return np.zeros(0, dtype=np.int8), 0, float(scorer.score(population[:1])[0])
    fitness = scorer.score(population)
    best, best_fit, stalled, generation = population[np.argmin(fitness)], fitness.min(), 0, 0
    while generation < params.generations and stalled < params.stall:
        generation += 1
        population = _next_generation(rng, population, fitness, params)
        fitness = scorer.score(population)
        if fitness.min() < best_fit:
            best, best_fit, stalled = population[np.argmin(fitness)].copy(), fitness.min(), 0
        else:
            stalled += 1
    return best, generation, float(best_fit)


def regions_from_genes(
    faces: Faces, units: list[frozenset[int]], genes: list[np.ndarray], chromosome: np.ndarray
) -> list[Region]:
    """The regions a chromosome makes; one that is not a valid region (not a disk, or a chine
    inside) falls back to its units."""
    parent = list(range(len(units)))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    unit_of_face = {f: k for k, unit in enumerate(units) for f in unit}
    df = faces.dart_face
    for bit, edges in zip(chromosome, genes, strict=True):
        if bit == 0:
            a, b = unit_of_face[int(df[2 * edges[0]])], unit_of_face[int(df[2 * edges[0] + 1])]
            ra, rb = find(a), find(b)
            if ra != rb:
                parent[max(ra, rb)] = min(ra, rb)
    groups: dict[int, list[int]] = {}
    for k in range(len(units)):
        groups.setdefault(find(k), []).append(k)
    out: list[Region] = []
    for members in groups.values():
        region = region_of(faces, frozenset().union(*(units[k] for k in members)))
        if region is not None:
            out.append(region)
        else:
            for k in members:
                unit = region_of(faces, units[k])
                assert unit is not None
                out.append(unit)
    return out


def edge_genes(faces: Faces, units: list[frozenset[int]]) -> list[np.ndarray]:
    """One gene per pair of adjacent units: the removable edges between them (for faces as
    units, one gene per removable edge, as in the thesis)."""
    unit_of_face = np.empty(len(faces.faces), dtype=int)
    for k, unit in enumerate(units):
        unit_of_face[list(unit)] = k
    groups: dict[tuple[int, int], list[int]] = {}
    for e in np.flatnonzero(faces.removable):
        u = unit_of_face[faces.dart_face[2 * e]]
        v = unit_of_face[faces.dart_face[2 * e + 1]]
        if u != v:
            groups.setdefault((min(u, v), max(u, v)), []).append(int(e))
    return [np.array(groups[k]) for k in sorted(groups)]


def genetic(
    faces: Faces,
    seed: int = 0,
    params: GAParameters | None = None,
    triangles: TriangleMode = "split",
    units: list[frozenset[int]] | None = None,
    method: str = "ga",
    extra: dict[str, object] | None = None,
) -> Partition:
    """The thesis's GA over the removable edges between ``units`` (default: the faces)."""
    start = time.perf_counter()
    params = params or GAParameters()
    units = units or [frozenset([f.id]) for f in faces.faces]
    genes = edge_genes(faces, units)
    best, generations, _ = evolve(faces, units, genes, seed, params, triangles)
    regions = (
        regions_from_genes(faces, units, genes, best)
        if len(genes)
        else [face_region(faces, f) for f in range(len(faces.faces))]
    )
    return Partition(
        regions=tuple(regions),
        method=method,
        faces=len(faces.faces),
        seconds=time.perf_counter() - start,
        triangles=triangles,
        parameters={
            "seed": seed,
            "population": params.population,
            "generations_run": generations,
            "max_generations": params.generations,
            "stall": params.stall,
            "mutation_rate": params.mutation_rate,
            "genes": len(genes),
            **(extra or {}),
        },
    )
