"""The exact partitioner: fewest patches by set partitioning over candidate regions.

The problem splits into domains fenced by chines and the open boundary. In each, every face
is covered by exactly one region; a region is a single face (costing what splitting it
costs) or a loop of three to five polycurve pieces (:mod:`loops`). Merged regions of six or
more sides are not candidates: ``optimal`` and ``lower_bound`` are proven within this model.
The LP relaxation is solved by column generation with HiGHS: every candidate is priced at
once from the duals through dart potentials (:mod:`potential`), so the LP optimum is over
all candidates and its value is a proven lower bound. The MIP over the generated columns
gives a layout; when it is above the bound, every candidate whose reduced cost could still
improve it is added and the MIP solved again, which proves optimality (reduced costs).
"""

from __future__ import annotations

import math
import os
import sys
import time
from collections import deque
from collections.abc import Iterator
from dataclasses import dataclass, field

import highspy
import numpy as np

from hullcad.network.corners import corner_nodes, sides
from hullcad.network.faces import Faces
from hullcad.partition.loops import Chains, Loops, build_chains, enumerate_loops
from hullcad.partition.model import Partition, Region, TriangleMode, patch_cost
from hullcad.partition.potential import dual_tree, potential
from hullcad.partition.regions import domains, face_region

EPS = 1e-7
#: columns added per domain in one pricing round
BATCH = 200
#: loops screened for simplicity at a time
SCREEN = 4000
#: weight of the best-bound duals in the smoothed duals that are priced first
SMOOTHING = 0.7
#: share of the time limit for column generation; the MIPs get the rest
CG_SHARE = 0.6
#: loops built at most for the greedy starting layout of a domain
GREEDY_BUILDS = 400
#: candidates looked at in one pricing round, at most (once one column is found)
EXAMINE = 1500
#: columns of a pricing round taken even if they overlap the ones before them
OVERLAPPING = 10


def _quiet_highs() -> highspy.Highs:
    """A HiGHS instance that prints nothing: its constructor writes a banner to fd 1, which
    would corrupt ``--json`` output, so stdout is pointed at /dev/null while it runs."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            h = highspy.Highs()
    finally:
        os.dup2(saved, 1)
        os.close(saved)
    h.setOptionValue("output_flag", False)
    return h


class _Master:
    """Set partitioning over one domain's faces with HiGHS: LP for duals, MIP for layouts."""

    def __init__(self, rows: int) -> None:
        self.rows = rows
        self.columns: list[tuple[float, np.ndarray]] = []
        self.lp = self._model()

    def _model(self) -> highspy.Highs:
        """Every face in exactly one region."""
        h = _quiet_highs()
        ones = np.ones(self.rows)
        h.addRows(
            self.rows,
            ones,
            ones,
            0,
            np.zeros(self.rows, dtype=np.int32),
            np.zeros(0, dtype=np.int32),
            np.zeros(0),
        )
        return h

    @staticmethod
    def _add(h: highspy.Highs, columns: list[tuple[float, np.ndarray]]) -> None:
        costs = np.array([c for c, _ in columns])
        starts = np.cumsum([0] + [len(r) for _, r in columns])[:-1].astype(np.int32)
        index = np.concatenate([r for _, r in columns]).astype(np.int32)
        n = len(columns)
        h.addCols(
            n,
            costs,
            np.zeros(n),
            np.full(n, highspy.kHighsInf),
            len(index),
            starts,
            index,
            np.ones(len(index)),
        )

    def add(self, columns: list[tuple[float, np.ndarray]]) -> None:
        if columns:
            self.columns += columns
            self._add(self.lp, columns)

    def solve_lp(self) -> tuple[float, np.ndarray]:
        self.lp.run()
        return self.lp.getInfo().objective_function_value, np.array(self.lp.getSolution().row_dual)

    def solve_mip(self, seconds: float) -> tuple[float, list[int], bool]:
        h = self._model()
        self._add(h, self.columns)
        n = len(self.columns)
        h.changeColsIntegrality(
            n, np.arange(n, dtype=np.int32), np.array([highspy.HighsVarType.kInteger] * n)
        )
        h.setOptionValue("time_limit", max(1.0, seconds))
        h.setOptionValue("mip_rel_gap", 0.0)
        h.run()
        chosen = [j for j, v in enumerate(h.getSolution().col_value) if v > 0.5]
        covered = np.zeros(self.rows, dtype=int)
        for j in chosen:
            covered[self.columns[j][1]] += 1
        if not chosen or not np.all(covered == 1):  # no layout found in time
            return math.inf, [], False
        # the cost of what was chosen, not the solver's own figure for it
        value = float(sum(self.columns[j][0] for j in chosen))
        optimal = h.getModelStatus() == highspy.HighsModelStatus.kOptimal
        return value, chosen, optimal


@dataclass
class _Domain:
    """One domain's faces, master problem and candidate bookkeeping."""

    faces: list[int]
    local: dict[int, int]
    master: _Master
    regions: list[Region] = field(default_factory=list)
    incumbent: list[Region] = field(default_factory=list)
    best: int = 0
    converged: bool = False
    #: converged because no column priced out (not merely bound = incumbent)
    exhausted: bool = False
    lp_value: float = 0.0
    lower: int = 0
    face_costs: np.ndarray = field(default_factory=lambda: np.zeros(0))


class _Candidates:
    """Loops with what they hold (area, domain checks) and their regions once built."""

    def __init__(self, faces: Faces, dom_of_face: np.ndarray, triangles: TriangleMode) -> None:
        self.faces = faces
        self.triangles = triangles
        self.tree = dual_tree(faces)
        self.chains: Chains = build_chains(faces, dom_of_face)
        self.loops: Loops = enumerate_loops(self.chains)
        n_faces = len(faces.faces)
        df = faces.dart_face
        left, right = df[0::2], df[1::2]
        fence = ~faces.removable & (left >= 0) & (right >= 0) & (left != right)
        w = np.zeros((self.tree.orbits, 5))
        # a chine between two faces of a region counts twice, one on its boundary once
        np.add.at(w[:, 4], left[fence], 1.0)
        np.add.at(w[:, 4], right[fence], 1.0)
        w[:n_faces, 0] = 1.0
        w[:n_faces, 1] = dom_of_face
        w[:n_faces, 2] = dom_of_face.astype(float) ** 2
        w[n_faces:, 3] = 1.0  # boundary loops: a region must hold none
        w[self.tree.roots, 3] = 0.0
        held = self.loops.sums(self.chains.prefix(potential(self.tree, w)))
        sign = np.sign(held[:, 0])
        held = held * sign[:, None]
        area = np.rint(held[:, 0]).astype(int)
        d = self.loops.domain.astype(float)
        on_loop = self._count_on_loops(fence.astype(float))
        self.alive = (
            (area >= 1)
            & np.isclose(held[:, 1], area * d)
            & np.isclose(held[:, 2], area * d * d)
            & np.isclose(held[:, 3], 0.0)
            & np.isclose(held[:, 4], on_loop)  # no chine inside
        )
        self.sign = sign
        self.area = area
        self.cost = np.array([patch_cost(int(s), triangles) for s in self.loops.sides], float)
        self.built: dict[int, Region] = {}
        self.screened = np.zeros(len(self.loops), dtype=bool)
        self.pos_node = np.array([n for nodes in self.chains.nodes for n in nodes], dtype=int)

    def best(self, pool: np.ndarray, rc: np.ndarray) -> Iterator[int]:
        """Live loops of ``pool`` with negative reduced cost, most negative first, screened
        for simplicity a slice at a time."""
        pool = pool[self.alive[pool] & (rc[pool] < -EPS)]
        pool = pool[np.argsort(rc[pool], kind="stable")]
        for at in range(0, len(pool), SCREEN):
            part = pool[at : at + SCREEN]
            self.screen(part)
            yield from (int(i) for i in part if self.alive[i])

    def greedy(self, pool: np.ndarray, faces: int, budget: int = GREEDY_BUILDS) -> list[int]:
        """Disjoint loops taken by cost per face, best first: a starting layout whose columns
        give the LP sensible duals from its first solve."""
        pool = pool[self.alive[pool]]
        pool = pool[np.lexsort((-self.area[pool], self.cost[pool] / self.area[pool]))]
        covered: set[int] = set()
        taken: list[int] = []
        built = 0
        for at in range(0, len(pool), SCREEN):
            part = pool[at : at + SCREEN]
            self.screen(part)
            for i in part:
                if not self.alive[i] or self.cost[i] / self.area[i] >= 1.0:
                    continue
                region = self.region(int(i))
                built += 1
                if region is not None and not covered & region.faces:
                    covered |= region.faces
                    taken.append(int(i))
                if len(covered) == faces or built >= budget:
                    return taken
        return taken

    def screen(self, indices: np.ndarray) -> None:
        """Drop loops that meet themselves: curves cross only at nodes, so such a loop visits
        a node twice. Vectorised: each side contributes its nodes but its last."""
        todo = indices[~self.screened[indices]]
        self.screened[todo] = True
        if not len(todo):
            return
        ends = self.loops.ends[todo]  # (n, SIDES, 2)
        start, stop = ends[..., 0].ravel(), ends[..., 1].ravel()
        length = np.abs(stop - start)
        owner = np.repeat(np.repeat(np.arange(len(todo)), ends.shape[1]), length)
        step = np.repeat(np.sign(stop - start), length)
        first = np.repeat(start, length)
        within = np.arange(length.sum()) - np.repeat(np.cumsum(length) - length, length)
        nodes = self.pos_node[first + step * within]
        size = int(self.pos_node.max()) + 1
        keys = np.sort(owner.astype(np.int64) * size + nodes)
        self.alive[todo[np.unique(keys[1:][np.diff(keys) == 0] // size)]] = False

    def _count_on_loops(self, per_edge: np.ndarray) -> np.ndarray:
        """Sum of an edge quantity over each loop's edges (either direction counts)."""
        prefix = self.chains.prefix(per_edge[np.arange(2 * len(per_edge)) >> 1])
        p = prefix[self.loops.ends]
        return np.abs(p[:, :, 1] - p[:, :, 0]).sum(axis=1)

    def reduced_costs(self, duals: np.ndarray) -> np.ndarray:
        """Cost minus the duals of the faces each loop holds, for every loop."""
        held = self.loops.sums(self.chains.prefix(potential(self.tree, duals)))
        return self.cost - self.sign * held

    def region(self, i: int) -> Region | None:
        """The region loop ``i`` bounds, or None (and the loop dropped) if it is not one."""
        if i in self.built:
            return self.built[i]
        region = self._build(i)
        if region is None:
            self.alive[i] = False
        else:
            self.built[i] = region
        return region

    def _build(self, i: int) -> Region | None:
        chains = self.chains
        loop: list[int] = []
        for start, end in self.loops.ends[i]:
            if start == end:
                continue
            k = int(np.searchsorted(chains.offset, start, side="right") - 1)
            a, b = start - chains.offset[k], end - chains.offset[k]
            darts = chains.darts[k]
            loop += list(darts[a:b]) if a < b else [d ^ 1 for d in reversed(darts[b:a])]
        if self.sign[i] < 0:
            loop = [d ^ 1 for d in reversed(loop)]
        g = self.faces.graph
        # curves cross only at nodes, so a loop that meets itself repeats a node
        if len({g.tail(d) for d in loop}) != len(loop):
            return None
        corners = corner_nodes(g, loop)
        if len(corners) != self.loops.sides[i]:
            return None
        held = self._inside(loop, int(self.area[i]))
        if held is None:
            return None
        return Region(
            faces=frozenset(held),
            loop=tuple(loop),
            corners=corners,
            sides=tuple(tuple(s) for s in sides(g, loop)),
        )

    def _inside(self, loop: list[int], area: int) -> set[int] | None:
        """The faces left of a simple loop, by flood fill; None if the fill meets the open
        boundary or a chine (which no region may hold inside) or the count is not ``area``."""
        df = self.faces.dart_face
        removable = self.faces.removable
        on_loop = {d >> 1 for d in loop}
        start_faces = {int(df[d]) for d in loop}
        if -1 in start_faces:
            return None
        held, queue = set(start_faces), deque(start_faces)
        while queue:
            f = queue.popleft()
            for d in self.faces.faces[f].darts:
                other = int(df[d ^ 1])
                if (d >> 1) in on_loop or other == f:
                    continue
                if other < 0 or not removable[d >> 1]:
                    return None
                if other not in held:
                    held.add(other)
                    if len(held) > area:
                        return None
                    queue.append(other)
        return held if len(held) == area else None


def _columns(dom: _Domain, layout: list[Region], triangles: TriangleMode) -> None:
    """Add regions to a domain's master problem."""
    dom.regions += layout
    dom.master.add(
        [(float(r.cost(triangles)), np.array([dom.local[f] for f in r.faces])) for r in layout]
    )


def _start(
    faces: Faces, cands: _Candidates, pool: np.ndarray, dom: _Domain, triangles: TriangleMode
) -> None:
    """The domain's columns to begin with: its faces alone, and a greedy layout that is also
    the first incumbent."""
    singles = [face_region(faces, f) for f in dom.faces]
    dom.face_costs = np.array([r.cost(triangles) for r in singles], dtype=float)
    _columns(dom, singles, triangles)
    taken = [r for r in (cands.region(i) for i in cands.greedy(pool, len(dom.faces))) if r]
    _columns(dom, taken, triangles)
    covered = set().union(*(r.faces for r in taken)) if taken else set()
    dom.incumbent = taken + [r for r in singles if not covered & r.faces]
    dom.best = sum(r.cost(triangles) for r in dom.incumbent)
    dom.lower = 1  # every domain needs a patch


def _farley(
    cands: _Candidates, pool: np.ndarray, rc: np.ndarray, duals: np.ndarray, dom: _Domain
) -> float:
    """Farley's bound for any duals: the patches are at least sum(duals) over the largest
    ratio of dual weight to cost of any column, loops and faces alone alike."""
    live = pool[cands.alive[pool]]
    ratio = float(np.max(1 - rc[live] / cands.cost[live], initial=0.0))
    alone = duals[dom.faces] / dom.face_costs
    ratio = max(ratio, float(alone.max()))
    total = float(duals[dom.faces].sum())
    return total / ratio if ratio > 0 else 0.0


def _price(
    cands: _Candidates,
    pool: np.ndarray,
    trials: list[tuple[np.ndarray, np.ndarray]],
    dom: _Domain,
) -> np.ndarray | None:
    """Tighten the domain's bound and add its best columns, pricing with smoothed duals
    first and the LP's own duals if those find nothing; converged when neither does.
    Returns the duals that gave the best bound (the next stability centre)."""
    centre = None
    for duals, rc in trials:
        bound = math.ceil(_farley(cands, pool, rc, duals, dom) - 1e-6)
        if bound > dom.lower:
            dom.lower, centre = bound, duals
    if dom.lower >= dom.best:
        dom.converged = True
        return centre
    for _, rc in trials:
        added = _columns_priced(cands, pool, rc)
        if added:
            _columns(dom, added, cands.triangles)
            return centre
    dom.converged = True
    dom.lower = max(dom.lower, math.ceil(dom.lp_value - 1e-6))
    return centre


def _columns_priced(cands: _Candidates, pool: np.ndarray, rc: np.ndarray) -> list[Region]:
    """The most negative columns, but few that overlap: each round then brings a whole
    tiling's worth of new regions instead of many variants of one."""
    added: list[Region] = []
    used: set[int] = set()
    for looked, i in enumerate(cands.best(pool, rc)):
        if len(added) >= BATCH or (added and looked >= EXAMINE):
            break
        region = cands.region(i)
        if region is None or (len(added) >= OVERLAPPING and used & region.faces):
            continue
        added.append(region)
        used |= region.faces
    return added


def _finish(
    cands: _Candidates, pool: np.ndarray, rc: np.ndarray, dom: _Domain, seconds: float
) -> None:
    """Solve the MIP over the generated columns; when it is above a converged LP bound, add
    every column whose reduced cost could still improve it and solve again (a proof)."""
    if dom.lower >= dom.best:
        return
    value, chosen, optimal = dom.master.solve_mip(seconds)
    if value < dom.best:
        dom.best, dom.incumbent = round(value), [dom.regions[j] for j in chosen]
    if optimal and dom.exhausted and dom.best > dom.lower:
        live = pool[cands.alive[pool] & (rc[pool] < dom.best - dom.lp_value - EPS)]
        known = {id(r) for r in dom.regions}
        extra = [r for r in (cands.region(int(i)) for i in live) if r and id(r) not in known]
        _columns(dom, extra, cands.triangles)
        value, chosen, optimal = dom.master.solve_mip(seconds)
        if value <= dom.best:
            dom.best, dom.incumbent = round(value), [dom.regions[j] for j in chosen]
    if optimal and dom.exhausted:
        dom.lower = dom.best


def exact(faces: Faces, time_limit: float = 30.0, triangles: TriangleMode = "split") -> Partition:
    """Fewest patches, with a proven lower bound (optimal when the two meet)."""
    start = time.perf_counter()
    groups = domains(faces)
    dom_of_face = np.empty(len(faces.faces), dtype=int)
    for k, group in enumerate(groups):
        dom_of_face[list(group)] = k
    cands = _Candidates(faces, dom_of_face, triangles)
    doms: dict[int, _Domain] = {}
    for k, group in enumerate(groups):
        members = sorted(group)
        doms[k] = _Domain(members, {f: i for i, f in enumerate(members)}, _Master(len(members)))
        _start(faces, cands, np.flatnonzero(cands.loops.domain == k), doms[k], triangles)
    pools = {k: np.flatnonzero(cands.loops.domain == k) for k in doms}
    rc = np.zeros(len(cands.loops))
    centre = np.zeros(len(faces.faces))
    # column generation for most of the time, the MIPs in what is left
    while time.perf_counter() < start + CG_SHARE * time_limit:
        active = [k for k, d in doms.items() if not d.converged]
        if not active:
            break
        duals = np.zeros(len(faces.faces))
        for k in active:
            doms[k].lp_value, y = doms[k].master.solve_lp()
            duals[doms[k].faces] = y
        # Wentges smoothing: price at a point between the best-bound duals and the LP's
        smooth = SMOOTHING * centre + (1 - SMOOTHING) * duals
        rc = cands.reduced_costs(duals)
        trials = [(smooth, cands.reduced_costs(smooth)), (duals, rc)]
        for k in active:
            better = _price(cands, pools[k], trials, doms[k])
            if better is not None:
                centre[doms[k].faces] = better[doms[k].faces]
    for k, dom in doms.items():
        dom.exhausted = dom.converged
        left = start + time_limit - time.perf_counter()
        _finish(cands, pools[k], rc, dom, left / max(1, len(doms) - k))
    regions = [r for d in doms.values() for r in d.incumbent]
    return Partition(
        regions=tuple(regions),
        method="exact",
        faces=len(faces.faces),
        seconds=time.perf_counter() - start,
        triangles=triangles,
        parameters={
            "time_limit": time_limit,
            "candidates": len(cands.loops),
            "domains": len(groups),
        },
        lower_bound=sum(d.lower for d in doms.values()),
        optimal=all(d.lower >= d.best for d in doms.values()),
    )
