"""Candidate regions as loops of polycurve pieces: every loop of three to five sides.

A four-sided region's boundary is four *sides*, each a knuckle-free run of one polycurve
inside the domain, consecutive sides meeting at a corner. So within a domain the polycurves
are cut into *chains* (maximal knuckle-free runs of domain edges) and every loop of chains
``A -> B -> C -> D`` that meet pairwise is a candidate: corners ``A∩B, B∩C, C∩D, D∩A``.
Triangles are loops ``A -> B -> C``, pentagons ``A -> B -> C -> D -> E``. What a loop
holds is summed from dart potentials (:mod:`potential`) in O(1): with ``P`` the prefix sums
along each chain, a side from position i to j holds ``P[j] - P[i]``.

Not enumerated: loops whose opposite sides lie on one chain or that use one chain twice.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix

from hullcad.network.faces import Faces


@dataclass(frozen=True, eq=False)
class Chains:
    """Chains of all domains: their darts in order, laid end to end in one array.

    Chain ``k`` has darts ``darts[start[k]:start[k + 1] - k - 1]`` ... see :meth:`darts_of`;
    positions are global: node ``i`` of chain ``k`` is position ``offset[k] + i``.
    """

    darts: tuple[tuple[int, ...], ...]
    nodes: tuple[tuple[int, ...], ...]
    domain: np.ndarray
    offset: np.ndarray
    flat_darts: np.ndarray

    def prefix(self, phi: np.ndarray) -> np.ndarray:
        """Prefix sums of a dart potential along every chain, at global positions."""
        out = np.zeros((self.offset[-1], *phi.shape[1:]))
        for k, darts in enumerate(self.darts):
            at = self.offset[k]
            out[at + 1 : at + 1 + len(darts)] = np.cumsum(phi[list(darts)], axis=0)
        return out


def build_chains(faces: Faces, domain_of_face: np.ndarray) -> Chains:
    """Cut each polycurve into knuckle-free runs of edges that border one domain."""
    g = faces.graph
    df = faces.dart_face
    darts_out: list[tuple[int, ...]] = []
    nodes_out: list[tuple[int, ...]] = []
    domain_out: list[int] = []
    for domain in range(int(domain_of_face.max()) + 1):
        for ci, ids in enumerate(g.curve_edges):
            run: list[int] = []
            runs: list[list[int]] = []
            for e in ids:
                sides = (int(df[2 * e]), int(df[2 * e + 1]))
                here = any(s >= 0 and domain_of_face[s] == domain for s in sides)
                start = g.edges[e].start
                breaks = run and (g.edges[run[-1]].end != start or ci in g.knuckles[start])
                if run and (not here or breaks):
                    runs.append(run)
                    run = []
                if here:
                    run.append(e)
            runs += [run] if run else []
            for r in runs:
                darts_out.append(tuple(2 * e for e in r))
                nodes_out.append((g.edges[r[0]].start, *(g.edges[e].end for e in r)))
                domain_out.append(domain)
    lengths = np.array([len(d) + 1 for d in darts_out], dtype=int)
    offset = np.concatenate([[0], np.cumsum(lengths)])
    return Chains(
        darts=tuple(darts_out),
        nodes=tuple(nodes_out),
        domain=np.array(domain_out, dtype=int),
        offset=offset,
        flat_darts=np.array([d for ds in darts_out for d in ds], dtype=int),
    )


#: the most sides a candidate loop has
SIDES = 5


@dataclass(frozen=True, eq=False)
class Loops:
    """Candidate loops: per loop its domain, sides (count 3 to 5) and chain positions.

    ``ends[i]`` holds (start, end) global positions of the loop's sides in walking order;
    unused sides are empty (start == end).
    """

    domain: np.ndarray
    sides: np.ndarray
    chains: np.ndarray
    ends: np.ndarray

    def __len__(self) -> int:
        return len(self.domain)

    def sums(self, prefix: np.ndarray) -> np.ndarray:
        """What each loop holds on its left, for prefix sums of a potential."""
        p = prefix[self.ends]  # (n, SIDES, 2, ...)
        return (p[:, :, 1] - p[:, :, 0]).sum(axis=1)

    def incidence(self, which: np.ndarray, positions: int) -> csr_matrix:
        """Some loops as rows of +1 at their sides' ends and -1 at their starts, so that
        ``incidence @ prefix`` sums a potential over each loop at sparse-product speed."""
        ends = self.ends[which]
        n = len(which)
        rows = np.repeat(np.arange(n), 2 * SIDES)
        cols = ends.reshape(n, -1).ravel()
        vals = np.tile(np.tile([-1.0, 1.0], SIDES), n)
        # empty sides (start == end) cancel when duplicates are summed
        return csr_matrix((vals, (rows, cols)), shape=(n, positions))


def enumerate_loops(chains: Chains) -> Loops:
    """Every three-, four- and five-sided loop of chains within each domain."""
    meets: dict[int, dict[int, list[tuple[int, int]]]] = defaultdict(lambda: defaultdict(list))
    by_node: dict[tuple[int, int], list[tuple[int, int]]] = defaultdict(list)
    for k, nodes in enumerate(chains.nodes):
        for i, n in enumerate(nodes):
            by_node[(int(chains.domain[k]), n)].append((k, i))
    for members in by_node.values():
        for ka, ia in members:
            for kb, ib in members:
                if ka != kb:
                    meets[ka][kb].append((ia, ib))
    out_domain: list[np.ndarray] = []
    out_sides: list[np.ndarray] = []
    out_chains: list[np.ndarray] = []
    out_ends: list[np.ndarray] = []
    off = chains.offset
    for a in sorted(meets):
        for c in sorted(meets):
            if c <= a or chains.domain[c] != chains.domain[a]:
                continue
            common = sorted(set(meets[a]) & set(meets[c]) - {a, c})
            # entries: chain b meeting a at (pa, pb_a) and c at (pc, pb_c)
            rows = [
                (b, pa, pba, pc, pbc)
                for b in common
                for pa, pba in meets[a][b]
                for pc, pbc in meets[c][b]
                if pba != pbc
            ]
            if rows:
                _quads(
                    np.array(rows),
                    a,
                    c,
                    off,
                    chains.domain[a],
                    out_domain,
                    out_sides,
                    out_chains,
                    out_ends,
                )
            if rows:
                _pentagons(
                    meets,
                    np.array(rows),
                    a,
                    c,
                    off,
                    chains.domain[a],
                    out_domain,
                    out_sides,
                    out_chains,
                    out_ends,
                )
            if c in meets[a]:
                _triangles(
                    meets, a, c, off, chains.domain[a], out_domain, out_sides, out_chains, out_ends
                )
    if not out_domain:
        empty = np.zeros(0, dtype=int)
        return Loops(empty, empty, np.zeros((0, SIDES), int), np.zeros((0, SIDES, 2), int))
    return Loops(
        domain=np.concatenate(out_domain),
        sides=np.concatenate(out_sides),
        chains=np.concatenate(out_chains),
        ends=np.concatenate(out_ends),
    )


def _quads(
    rows: np.ndarray,
    a: int,
    c: int,
    off: np.ndarray,
    domain: int,
    out_domain: list,
    out_sides: list,
    out_chains: list,
    out_ends: list,
) -> None:  # type: ignore[type-arg]
    """Loops A(d -> b) B(a -> c) C(b -> d) D(c -> a) for pairs of rows b < d, a < b."""
    b, pa, pba, pc, pbc = rows.T
    i, j = np.triu_indices(len(rows), k=1)
    keep = (b[i] != b[j]) & (pa[i] != pa[j]) & (pc[i] != pc[j]) & (a < np.minimum(b[i], b[j]))
    i, j = i[keep], j[keep]
    # order each pair so that chain B < chain D (one loop, one walking direction)
    swap = b[i] > b[j]
    i, j = np.where(swap, j, i), np.where(swap, i, j)
    n = len(i)
    if not n:
        return
    ends = np.empty((n, SIDES, 2), dtype=int)
    ends[:, 0] = np.stack([off[a] + pa[j], off[a] + pa[i]], axis=1)  # A: D-corner to B-corner
    ends[:, 1] = np.stack([off[b[i]] + pba[i], off[b[i]] + pbc[i]], axis=1)  # B: A to C
    ends[:, 2] = np.stack([off[c] + pc[i], off[c] + pc[j]], axis=1)  # C: B-corner to D-corner
    ends[:, 3] = np.stack([off[b[j]] + pbc[j], off[b[j]] + pba[j]], axis=1)  # D: C to A
    ends[:, 4] = ends[:, 3, 1:2].repeat(2, axis=1)  # no fifth side
    out_domain.append(np.full(n, domain))
    out_sides.append(np.full(n, 4))
    out_chains.append(np.stack([np.full(n, a), b[i], np.full(n, c), b[j], np.full(n, -1)], axis=1))
    out_ends.append(ends)


def _triangles(
    meets: dict,
    a: int,
    c: int,
    off: np.ndarray,
    domain: int,  # type: ignore[type-arg]
    out_domain: list,
    out_sides: list,
    out_chains: list,
    out_ends: list,
) -> None:  # type: ignore[type-arg]
    """Loops A(p -> b) B(a -> c) C(b -> p) with corner p = A∩C and chain B > C > A."""
    rows = []
    for pa_p, pc_p in meets[a][c]:
        for b in meets[a]:
            if b <= c or b not in meets[c]:
                continue
            for pa, pba in meets[a][b]:
                for pc, pbc in meets[c][b]:
                    if pa != pa_p and pc != pc_p and pba != pbc:
                        rows.append((b, pa_p, pc_p, pa, pba, pc, pbc))
    if not rows:
        return
    b, pap, pcp, pa, pba, pc, pbc = np.array(rows).T
    n = len(b)
    ends = np.empty((n, SIDES, 2), dtype=int)
    ends[:, 0] = np.stack([off[a] + pap, off[a] + pa], axis=1)
    ends[:, 1] = np.stack([off[b] + pba, off[b] + pbc], axis=1)
    ends[:, 2] = np.stack([off[c] + pc, off[c] + pcp], axis=1)
    ends[:, 3] = ends[:, 2, 1:2].repeat(2, axis=1)  # empty fourth and fifth sides
    ends[:, 4] = ends[:, 3]
    none = np.full(n, -1)
    out_domain.append(np.full(n, domain))
    out_sides.append(np.full(n, 3))
    out_chains.append(np.stack([np.full(n, a), b, np.full(n, c), none, none], axis=1))
    out_ends.append(ends)


def _pentagons(
    meets: dict,  # type: ignore[type-arg]
    rows: np.ndarray,
    a: int,
    c: int,
    off: np.ndarray,
    domain: int,
    out_domain: list,  # type: ignore[type-arg]
    out_sides: list,  # type: ignore[type-arg]
    out_chains: list,  # type: ignore[type-arg]
    out_ends: list,  # type: ignore[type-arg]
) -> None:
    """Loops A(e -> b) B(a -> c) C(b -> d) D(c -> e) E(d -> a): a row B between A and C (as
    for quads) and a two-sided path D, E from C back to A. A is the smallest chain and B < E,
    so each loop is made once."""
    paths = []
    for d in meets[c]:
        if d in (a, c) or d < a:
            continue
        for e in set(meets[d]) & set(meets[a]):
            if e in (a, c, d) or e < a:
                continue
            for pcd, pdc in meets[c][d]:
                for pde, ped in meets[d][e]:
                    if pde == pdc:
                        continue
                    for pea, pae in meets[e][a]:
                        if pea != ped:
                            paths.append((d, e, pcd, pdc, pde, ped, pea, pae))
    if not paths:
        return
    rows = rows[rows[:, 0] > a]
    b, pab, pba, pcb, pbc = rows.T
    d, e, pcd, pdc, pde, ped, pea, pae = np.array(paths).T
    i, j = np.meshgrid(np.arange(len(rows)), np.arange(len(paths)), indexing="ij")
    i, j = i.ravel(), j.ravel()
    keep = (b[i] != d[j]) & (b[i] < e[j]) & (pab[i] != pae[j]) & (pcb[i] != pcd[j])
    i, j = i[keep], j[keep]
    n = len(i)
    if not n:
        return
    ends = np.empty((n, SIDES, 2), dtype=int)
    ends[:, 0] = np.stack([off[a] + pae[j], off[a] + pab[i]], axis=1)
    ends[:, 1] = np.stack([off[b[i]] + pba[i], off[b[i]] + pbc[i]], axis=1)
    ends[:, 2] = np.stack([off[c] + pcb[i], off[c] + pcd[j]], axis=1)
    ends[:, 3] = np.stack([off[d[j]] + pdc[j], off[d[j]] + pde[j]], axis=1)
    ends[:, 4] = np.stack([off[e[j]] + ped[j], off[e[j]] + pea[j]], axis=1)
    out_domain.append(np.full(n, domain))
    out_sides.append(np.full(n, 5))
    out_chains.append(np.stack([np.full(n, a), b[i], np.full(n, c), d[j], e[j]], axis=1))
    out_ends.append(ends)
