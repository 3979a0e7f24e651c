"""Candidate regions of the exact partitioner: loops of polycurve pieces that bound a disk.

Every loop of three to five sides (:mod:`loops`) is checked at once through dart potentials
(:mod:`potential`): it must hold at least one face, no open boundary and no chine inside
(faces of two domains would hold the chine between them). Which faces a loop holds is found
by parity (Jordan): a face is inside when the dual-tree path from it to the root, an open
boundary outside every region, crosses the loop an odd number of times; over the tree's
preorder that is one cumulative sum per loop, so thousands of columns are made at once.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix

from hullcad.network.corners import corner_nodes, sides
from hullcad.network.faces import Faces
from hullcad.partition.loops import Chains, Loops, build_chains, enumerate_loops
from hullcad.partition.model import Region, TriangleMode, patch_cost
from hullcad.partition.potential import DualTree, dual_tree, potential

#: loops screened for simplicity, or made into columns, at a time
SCREEN = 4000
#: columns made at most for a greedy starting layout, and at a time
GREEDY_BUILDS = 400
GREEDY_CHUNK = 64


def _preorder(tree: DualTree) -> tuple[np.ndarray, np.ndarray]:
    """Each orbit's subtree as the interval [tin, tout) of a preorder of the dual tree."""
    size = np.ones(tree.orbits, dtype=int)
    for o in tree.order:  # leaves first
        if tree.parent[o] >= 0:
            size[tree.parent[o]] += size[o]
    tin = np.zeros(tree.orbits, dtype=int)
    free = tin.copy()  # the next free preorder slot below each orbit
    at = 0
    for o in tree.order[::-1]:  # parents before children
        p = tree.parent[o]
        if p < 0:
            tin[o], at = at, at + size[o]
        else:
            tin[o] = free[p]
            free[p] += size[o]
        free[o] = tin[o] + 1
    return tin, tin + size


@dataclass(frozen=True, eq=False)
class Pool:
    """One domain's candidate loops (a run of them, dead ones included: callers mask
    with ``alive``) and their incidence on chain positions (for sums)."""

    domain: int
    loops: np.ndarray
    incidence: csr_matrix

    def __len__(self) -> int:
        return len(self.loops)


class Candidates:
    """The loops of every domain, which of them bound a region, and what they hold."""

    def __init__(self, faces: Faces, dom_of_face: np.ndarray, triangles: TriangleMode) -> None:
        self.faces = faces
        self.triangles = triangles
        self.tree = dual_tree(faces)
        self.chains: Chains = build_chains(faces, dom_of_face)
        self.loops: Loops = enumerate_loops(self.chains)
        self.positions = int(self.chains.offset[-1])
        n_faces = len(faces.faces)
        df = faces.dart_face
        left, right = df[0::2], df[1::2]
        fence = ~faces.removable & (left >= 0) & (right >= 0) & (left != right)
        w = np.zeros((self.tree.orbits, 3))
        # a chine between two faces of a region counts twice, one on its boundary once
        np.add.at(w[:, 2], left[fence], 1.0)
        np.add.at(w[:, 2], right[fence], 1.0)
        w[:n_faces, 0] = 1.0
        w[n_faces:, 1] = 1.0  # boundary loops: a region must hold none
        w[self.tree.roots, 1] = 0.0
        held = self.loops.sums(self.chains.prefix(potential(self.tree, w)))
        self.sign = np.sign(held[:, 0])
        held *= self.sign[:, None]
        self.area = np.rint(held[:, 0]).astype(int)
        on_loop = self._count_on_loops(fence.astype(float))
        self.alive = (
            (self.area >= 1)
            & np.isclose(held[:, 1], 0.0)
            & np.isclose(held[:, 2], on_loop)  # no chine inside
        )
        self.cost = np.array([patch_cost(k, triangles) for k in range(6)], float)[self.loops.sides]
        self.same_curve = self._same_curve_junctions()
        self.screened = np.zeros(len(self.loops), dtype=bool)
        self.columns: dict[int, np.ndarray | None] = {}
        self.pos_node = np.array([n for nodes in self.chains.nodes for n in nodes], dtype=int)
        # the edge from each chain position to the next (-1 at a chain's last node)
        self.pos_edge = np.full(self.positions, -1)
        for k, darts in enumerate(self.chains.darts):
            at = self.chains.offset[k]
            self.pos_edge[at : at + len(darts)] = np.asarray(darts, dtype=int) >> 1
        self.tin, self.tout = _preorder(self.tree)
        self.edge_child = np.full(len(faces.graph.edges), -1)
        child = np.flatnonzero(self.tree.parent >= 0)
        self.edge_child[self.tree.parent_dart[child] >> 1] = child

    def forbid(self, regions: Sequence[frozenset[int]]) -> None:
        """No loop that holds all the faces of one of ``regions`` (faces that one patch
        cannot fit, a priori no more so with more faces around them) bounds a candidate."""
        regions = [r for r in regions if len(r) > 1]
        if not regions:
            return
        w = np.zeros((self.tree.orbits, len(regions)))
        for k, faces in enumerate(regions):
            w[sorted(faces), k] = 1.0
        held = self.loops.sums(self.chains.prefix(potential(self.tree, w))) * self.sign[:, None]
        sizes = np.array([len(r) for r in regions], float)
        self.alive &= ~(held >= sizes[None, :] - 0.5).any(axis=1)

    def cap(self, max_faces: int) -> None:
        """No loop holding more than ``max_faces`` faces bounds a candidate (a single face
        always may: every layout stays possible)."""
        self.alive &= self.area <= max(max_faces, 1)

    def pool(self, domain: int) -> Pool:
        """The loops of one domain."""
        lo, hi = np.searchsorted(self.loops.domain, [domain, domain + 1])
        m = self.loops.incidence
        start, stop = m.indptr[lo], m.indptr[hi]
        # a view of the rows, not a copy: scipy's row slicing copies them
        rows = csr_matrix(
            (m.data[start:stop], m.indices[start:stop], m.indptr[lo : hi + 1] - start),
            shape=(hi - lo, m.shape[1]),
        )
        return Pool(domain, np.arange(lo, hi), rows)

    def held_sums(self, pool: Pool, weights: np.ndarray) -> np.ndarray:
        """The face weights each loop of ``pool`` holds."""
        prefix = self.chains.prefix(potential(self.tree, weights))
        return self.sign[pool.loops] * (pool.incidence @ prefix[: pool.incidence.shape[1]])

    def reduced_costs(self, pool: Pool, duals: np.ndarray) -> np.ndarray:
        """Cost minus the duals of the faces each loop of ``pool`` holds."""
        return self.cost[pool.loops] - self.held_sums(pool, duals)

    def best(self, pool: Pool, rc: np.ndarray, count: int, skip: set[int]) -> list[int]:
        """Up to ``count`` loops of ``pool`` that price out (``rc`` < 0) and bound regions,
        most negative first, leaving out those in ``skip``."""
        order = np.flatnonzero((rc < -1e-7) & self.alive[pool.loops])
        order = pool.loops[order[np.argsort(rc[order], kind="stable")]]
        found: list[int] = []
        for at in range(0, len(order), SCREEN):
            part = np.array([i for i in order[at : at + SCREEN] if int(i) not in skip], int)
            self.make(part)
            found += [int(i) for i in part if self.alive[i]][: count - len(found)]
            if len(found) >= count:
                break
        return found

    def greedy(self, pool: Pool, budget: int = GREEDY_BUILDS) -> list[int]:
        """Disjoint loops taken by cost per face, best first, each pick leaving only the
        loops that hold none of the faces taken: a starting layout and incumbent."""
        keep = self.alive[pool.loops] & (self.cost[pool.loops] < self.area[pool.loops])
        order = np.flatnonzero(keep)  # better than the faces alone
        loops = pool.loops[order]
        order = order[np.lexsort((-self.area[loops], self.cost[loops] / self.area[loops]))]
        covered = np.zeros(len(self.faces.faces))
        taken: list[int] = []
        builds = 0
        while len(order) and builds < budget:
            part = pool.loops[order[:GREEDY_CHUNK]]
            self.make(part)
            ok = np.flatnonzero(self.alive[part])
            builds += (ok[0] + 1) if len(ok) else len(part)
            if not len(ok):
                order = order[len(part) :]
                continue
            i = int(part[ok[0]])
            taken.append(i)
            covered[self.columns[i]] = 1.0
            held = self.held_sums(pool, covered)[order]
            order = order[np.isclose(held, 0.0)]
        return taken

    def make(self, indices: np.ndarray) -> None:
        """The faces each loop holds, for loops not yet made; loops that meet themselves or
        whose corners are not their sides are dropped."""
        todo = np.array([i for i in indices if int(i) not in self.columns], dtype=int)
        self._screen(todo)
        for at in range(0, len(todo), SCREEN):
            part = todo[at : at + SCREEN]
            part = part[self.alive[part]]
            for i, inside in zip(part, self.held(part), strict=True):
                held = np.flatnonzero(inside)
                ok = len(held) == self.area[i]
                if ok and self.same_curve[i]:
                    corners = corner_nodes(self.faces.graph, self.loop(int(i)))
                    ok = len(corners) == self.loops.sides[i]
                self.columns[int(i)] = held if ok else None
                self.alive[i] = ok
        for i in todo:
            self.columns.setdefault(int(i), None)

    def _screen(self, indices: np.ndarray) -> None:
        """Drop loops that meet themselves: curves cross only at nodes, so such a loop visits
        a node twice."""
        todo = indices[~self.screened[indices]]
        self.screened[todo] = True
        if not len(todo):
            return
        owner, nodes, _ = self._walk(todo)
        size = int(self.pos_node.max()) + 1
        keys = np.sort(owner.astype(np.int64) * size + nodes)
        self.alive[todo[np.unique(keys[1:][np.diff(keys) == 0] // size)]] = False

    def _walk(self, indices: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every step of the loops' sides: the loop it belongs to, the node it leaves, the
        edge it walks."""
        ends = self.loops.ends[indices]  # (n, SIDES, 2)
        start, stop = ends[..., 0].ravel(), ends[..., 1].ravel()
        length = np.abs(stop - start)
        owner = np.repeat(np.repeat(np.arange(len(indices)), ends.shape[1]), length)
        sign = np.repeat(np.sign(stop - start), length)
        within = np.arange(length.sum()) - np.repeat(np.cumsum(length) - length, length)
        at = np.repeat(start, length) + sign * within
        # the edge walked from position p in direction s joins p and p + s
        return owner, self.pos_node[at], self.pos_edge[at + np.minimum(sign, 0)]

    def held(self, indices: np.ndarray) -> np.ndarray:
        """Which faces each loop holds, one boolean row per loop, by crossing parity."""
        owner, _, edge = self._walk(indices)
        child = self.edge_child[edge]
        owner, child = owner[child >= 0], child[child >= 0]
        flips = np.zeros((len(indices), self.tree.orbits + 1), dtype=np.uint8)
        np.add.at(flips, (owner, self.tin[child]), 1)
        np.add.at(flips, (owner, self.tout[child]), 1)
        parity = np.cumsum(flips, axis=1, dtype=np.uint8) & 1
        return parity[:, self.tin[: len(self.faces.faces)]].astype(bool)

    def loop(self, i: int) -> list[int]:
        """Loop ``i``'s darts, counter-clockwise around what it holds."""
        chains = self.chains
        loop: list[int] = []
        for start, end in self.loops.ends[i]:
            if start == end:
                continue
            k = int(np.searchsorted(chains.offset, start, side="right") - 1)
            a, b = start - chains.offset[k], end - chains.offset[k]
            darts = chains.darts[k]
            loop += list(darts[a:b]) if a < b else [d ^ 1 for d in reversed(darts[b:a])]
        return [d ^ 1 for d in reversed(loop)] if self.sign[i] < 0 else loop

    def region(self, i: int) -> Region:
        """The region of a loop made into a column."""
        held = self.columns[i]
        assert held is not None, "only loops that bound a region are made regions"
        g = self.faces.graph
        loop = self.loop(i)
        return Region(
            faces=frozenset(held.tolist()),
            loop=tuple(loop),
            corners=corner_nodes(g, loop),
            sides=tuple(tuple(s) for s in sides(g, loop)),
        )

    def _same_curve_junctions(self) -> np.ndarray:
        """Loops where two consecutive sides meet on one polycurve that has no knuckle there
        (a closed curve's seam): only there may a junction fail to be a corner, so only
        those loops are checked one by one."""
        g = self.faces.graph
        chains = self.chains
        curve = [g.edges[d[0] >> 1].curve for d in chains.darts]
        through: dict[tuple[int, int], list[int]] = defaultdict(list)
        for k, nodes in enumerate(chains.nodes):
            for v in nodes:
                through[(curve[k], v)].append(k)
        # the pairs as keys k * width + m (a dense chains x chains table took 10 GB for
        # 100,000 chains); -1 (no chain) in a loop's chains makes a key no pair has
        width = np.int64(len(curve) + 1)
        keys = [np.zeros(0, dtype=np.int64)]
        for (c, v), ks in through.items():
            if len(ks) > 1 and c not in g.knuckles[v]:
                k, m = np.meshgrid(np.asarray(ks, np.int64), np.asarray(ks, np.int64))
                keys.append((k * width + m)[k != m])
        pairs = np.unique(np.concatenate(keys))
        same = np.zeros(len(self.loops), dtype=bool)
        for s in range(3, 6):
            rows = np.flatnonzero(self.loops.sides == s)
            c = self.loops.chains[rows, :s].astype(np.int64)
            same[rows] = np.isin(c * width + np.roll(c, -1, axis=1), pairs).any(axis=1)
        return same

    def _count_on_loops(self, per_edge: np.ndarray) -> np.ndarray:
        """Sum of a non-negative edge quantity over each loop's edges (either direction
        counts), computed only for loops with a side on a chain where it is not zero."""
        prefix = self.chains.prefix(per_edge[np.arange(2 * len(per_edge)) >> 1])
        some = np.array([per_edge[np.asarray(d) >> 1].any() for d in self.chains.darts] + [False])
        rows = np.flatnonzero(some[self.loops.chains].any(axis=1))
        p = prefix[self.loops.ends[rows]]
        out = np.zeros(len(self.loops))
        out[rows] = np.abs(p[:, :, 1] - p[:, :, 0]).sum(axis=1)
        return out
