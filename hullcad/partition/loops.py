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

from dataclasses import dataclass
from functools import cached_property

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
    """Candidate loops: per loop its domain, sides (count 3 to 5) and chain positions;
    the loops of one domain are consecutive.

    ``ends[i]`` holds (start, end) global positions of the loop's sides in walking order;
    unused sides are empty (start == end).
    """

    domain: np.ndarray
    sides: np.ndarray
    chains: np.ndarray
    ends: np.ndarray

    def __len__(self) -> int:
        return len(self.domain)

    @cached_property
    def incidence(self) -> csr_matrix:
        """Loops as rows of -1 at their sides' starts and +1 at their ends, so that
        ``incidence @ prefix`` sums a potential over every loop at sparse-product speed.
        Empty sides (start == end) cancel: duplicate entries add up in a product."""
        n = len(self.domain)
        positions = int(self.ends.max()) + 1 if n else 0
        signs = np.empty(2 * SIDES * n)
        signs[0::2], signs[1::2] = -1.0, 1.0
        return csr_matrix(
            (
                signs,
                self.ends.reshape(-1).astype(np.int32),
                np.arange(0, 2 * SIDES * n + 1, 2 * SIDES, dtype=np.int64),
            ),
            shape=(n, positions),
        )

    def sums(self, prefix: np.ndarray) -> np.ndarray:
        """What each loop holds on its left, for prefix sums of a potential."""
        return self.incidence @ prefix[: self.incidence.shape[1]]


def _join(left: np.ndarray, right: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every index pair (i, j) with ``left[i] == right[j]`` (an equi-join on int keys)."""
    order = np.argsort(right, kind="stable")
    keys = right[order]
    lo = np.searchsorted(keys, left, "left")
    count = np.searchsorted(keys, left, "right") - lo
    i = np.repeat(np.arange(len(left)), count)
    within = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
    return i, order[np.repeat(lo, count) + within]


@dataclass(frozen=True)
class _Table:
    """Rows of named integer columns (a crossing, a connector, a path), read as arrays."""

    cols: dict[str, np.ndarray]

    def __getattr__(self, name: str) -> np.ndarray:
        try:
            return self.cols[name]
        except KeyError:
            raise AttributeError(name) from None


def _crossings(chains: Chains) -> _Table:
    """Every ordered pair of chains of one domain through one node: chain ``k`` at its
    position ``i`` meets chain ``m`` at its position ``j``."""
    chain = np.repeat(np.arange(len(chains.nodes)), [len(n) for n in chains.nodes])
    pos = np.concatenate([np.arange(len(n)) for n in chains.nodes])
    node = np.concatenate([np.asarray(n, dtype=np.int64) for n in chains.nodes])
    key = chains.domain[chain].astype(np.int64) * (int(node.max()) + 1) + node
    x, y = _join(key, key)
    x, y = x[chain[x] != chain[y]], y[chain[x] != chain[y]]
    cols = {"k": chain[x], "i": pos[x], "m": chain[y], "j": pos[y]}
    return _Table({k: v.astype(np.int32) for k, v in cols.items()})


def _connectors(cross: _Table) -> _Table:
    """Chains ``a`` < ``c`` joined by a third chain ``b`` > ``a`` at two different nodes of
    ``b``: a meets b at (pa, pba), c meets b at (pc, pbc)."""
    x, y = _join(cross.m, cross.m)
    keep = (cross.k[x] < cross.k[y]) & (cross.k[x] < cross.m[x]) & (cross.j[x] != cross.j[y])
    x, y = x[keep], y[keep]
    return _Table(
        {
            "a": cross.k[x],
            "c": cross.k[y],
            "b": cross.m[x],
            "pa": cross.i[x],
            "pba": cross.j[x],
            "pc": cross.i[y],
            "pbc": cross.j[y],
        }
    )


def enumerate_loops(chains: Chains) -> Loops:
    """Every three-, four- and five-sided loop of chains within each domain, each once: its
    smallest chain is A, and B < D (quads), B > C (triangles) or B < E (pentagons)."""
    if not chains.nodes:
        empty = np.zeros(0, dtype=int)
        return Loops(empty, empty, np.zeros((0, SIDES), int), np.zeros((0, SIDES, 2), int))
    n = np.int64(len(chains.nodes))
    off = chains.offset.astype(np.int32)
    cross = _crossings(chains)
    conn = _connectors(cross)
    pair = conn.a.astype(np.int64) * n + conn.c
    parts = [
        _quads(conn, pair, off),
        _triangles(conn, pair, cross, off, n),
        _pentagons(conn, pair, cross, off, n),
    ]
    domain = np.concatenate([chains.domain[p[1][:, 0]] for p in parts])
    sides = np.concatenate([np.full(len(p[1]), s) for s, p in zip((4, 3, 5), parts, strict=True)])
    by_domain = np.argsort(domain, kind="stable")  # each domain's loops in one run
    return Loops(
        domain=domain[by_domain],
        sides=sides[by_domain],
        chains=np.concatenate([p[1] for p in parts])[by_domain],
        ends=np.concatenate([p[0] for p in parts])[by_domain],
    )


def _sides(off: np.ndarray, *runs: tuple[np.ndarray, np.ndarray, np.ndarray]) -> np.ndarray:
    """Loop ends from (chain, from, to) runs, padded with empty sides to SIDES."""
    ends = np.empty((len(runs[0][0]), SIDES, 2), dtype=np.int32)
    for s, (chain, start, stop) in enumerate(runs):
        ends[:, s, 0] = off[chain] + start
        ends[:, s, 1] = off[chain] + stop
    for s in range(len(runs), SIDES):
        ends[:, s] = ends[:, len(runs) - 1, 1:2]
    return ends


def _chains(*columns: np.ndarray) -> np.ndarray:
    out = np.full((len(columns[0]), SIDES), -1, dtype=np.int32)
    for s, col in enumerate(columns):
        out[:, s] = col
    return out


def _quads(conn: _Table, pair: np.ndarray, off: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A(d -> b) B(a -> c) C(b -> d) D(c -> a): two connectors of one pair (a, c)."""
    i, j = _join(pair, pair)
    keep = (conn.b[i] < conn.b[j]) & (conn.pa[i] != conn.pa[j]) & (conn.pc[i] != conn.pc[j])
    i, j = i[keep], j[keep]
    a, c, b, d = conn.a[i], conn.c[i], conn.b[i], conn.b[j]
    ends = _sides(
        off,
        (a, conn.pa[j], conn.pa[i]),
        (b, conn.pba[i], conn.pbc[i]),
        (c, conn.pc[i], conn.pc[j]),
        (d, conn.pbc[j], conn.pba[j]),
    )
    return ends, _chains(a, b, c, d)


def _triangles(
    conn: _Table, pair: np.ndarray, cross: _Table, off: np.ndarray, n: np.int64
) -> tuple[np.ndarray, np.ndarray]:
    """A(p -> b) B(a -> c) C(b -> p): a connector (a, c | b > c) and a corner p = A∩C."""
    i, j = _join(pair, cross.k.astype(np.int64) * n + cross.m)
    keep = (conn.b[i] > conn.c[i]) & (conn.pa[i] != cross.i[j]) & (conn.pc[i] != cross.j[j])
    i, j = i[keep], j[keep]
    a, b, c = conn.a[i], conn.b[i], conn.c[i]
    ends = _sides(
        off,
        (a, cross.i[j], conn.pa[i]),
        (b, conn.pba[i], conn.pbc[i]),
        (c, conn.pc[i], cross.j[j]),
    )
    return ends, _chains(a, b, c)


def _pentagons(
    conn: _Table, pair: np.ndarray, cross: _Table, off: np.ndarray, n: np.int64
) -> tuple[np.ndarray, np.ndarray]:
    """A(e -> b) B(a -> c) C(b -> d) D(c -> e) E(d -> a): a connector (a, c | b) and a path
    back from C to A over D and E, itself a connector (a, d | e) and a crossing of D and C."""
    # paths: connector (a, d | e) then chain d meets c away from where it meets e
    p, x = _join(conn.c.astype(np.int64), cross.k.astype(np.int64))
    keep = (cross.m[x] > conn.a[p]) & (cross.m[x] != conn.b[p]) & (cross.i[x] != conn.pc[p])
    p, x = p[keep], x[keep]
    path = _Table(
        {
            "a": conn.a[p],
            "e": conn.b[p],
            "d": conn.c[p],
            "pae": conn.pa[p],
            "pea": conn.pba[p],
            "ped": conn.pbc[p],
            "pde": conn.pc[p],
            "pdc": cross.i[x],
            "c": cross.m[x],
            "pcd": cross.j[x],
        }
    )
    i, j = _join(pair, path.a.astype(np.int64) * n + path.c)
    keep = (
        (conn.b[i] != path.d[j])
        & (conn.b[i] < path.e[j])
        & (conn.pa[i] != path.pae[j])
        & (conn.pc[i] != path.pcd[j])
    )
    i, j = i[keep], j[keep]
    a, b, c, d, e = conn.a[i], conn.b[i], conn.c[i], path.d[j], path.e[j]
    ends = _sides(
        off,
        (a, path.pae[j], conn.pa[i]),
        (b, conn.pba[i], conn.pbc[i]),
        (c, conn.pc[i], path.pcd[j]),
        (d, path.pdc[j], path.pde[j]),
        (e, path.ped[j], path.pea[j]),
    )
    return ends, _chains(a, b, c, d, e)
