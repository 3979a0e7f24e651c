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
from dataclasses import dataclass, field

import highspy
import numpy as np

from hullcad.network.faces import Faces
from hullcad.partition.loops import Chains, Loops, build_chains, enumerate_loops
from hullcad.partition.model import Partition, Region, TriangleMode, patch_cost
from hullcad.partition.potential import dual_tree, potential
from hullcad.partition.regions import domains, face_region, region_of

EPS = 1e-7
#: columns added per domain in one pricing round
BATCH = 60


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
        h.setOptionValue("time_limit", max(0.5, seconds))
        h.setOptionValue("mip_rel_gap", 0.0)
        h.run()
        chosen = [j for j, v in enumerate(h.getSolution().col_value) if v > 0.5]
        optimal = h.getModelStatus() == highspy.HighsModelStatus.kOptimal
        return h.getInfo().objective_function_value, chosen, optimal


@dataclass
class _Domain:
    """One domain's faces, master problem and candidate bookkeeping."""

    faces: list[int]
    local: dict[int, int]
    master: _Master
    regions: list[Region] = field(default_factory=list)
    converged: bool = False
    lp_value: float = 0.0
    lower: int = 0


class _Candidates:
    """Loops with what they hold (area, domain checks) and their regions once built."""

    def __init__(self, faces: Faces, dom_of_face: np.ndarray, triangles: TriangleMode) -> None:
        self.faces = faces
        self.tree = dual_tree(faces)
        self.chains: Chains = build_chains(faces, dom_of_face)
        self.loops: Loops = enumerate_loops(self.chains)
        n_faces = len(faces.faces)
        w = np.zeros((self.tree.orbits, 4))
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
        self.alive = (
            (area >= 1)
            & np.isclose(held[:, 1], area * d)
            & np.isclose(held[:, 2], area * d * d)
            & np.isclose(held[:, 3], 0.0)
        )
        self.sign = sign
        self.area = area
        self.cost = np.array([patch_cost(int(s), triangles) for s in self.loops.sides], float)
        self.built: dict[int, Region] = {}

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
        df = self.faces.dart_face
        on_loop = {d >> 1 for d in loop}
        start_faces = {int(df[d]) for d in loop}
        if -1 in start_faces:
            return None
        held, queue = set(start_faces), deque(start_faces)
        while queue and len(held) <= self.area[i]:
            f = queue.popleft()
            for d in self.faces.faces[f].darts:
                other = int(df[d ^ 1])
                if (d >> 1) not in on_loop and other not in held:
                    if other < 0:
                        return None
                    held.add(other)
                    queue.append(other)
        if len(held) != self.area[i]:
            return None
        region = region_of(self.faces, held)
        if (
            region is None
            or region.side_count != self.loops.sides[i]
            or set(region.loop) != set(loop)
        ):
            return None
        return region


def exact(faces: Faces, time_limit: float = 30.0, triangles: TriangleMode = "split") -> Partition:
    """Fewest patches, with a proven lower bound (optimal when the two meet)."""
    start = time.perf_counter()
    deadline = start + time_limit
    groups = domains(faces)
    dom_of_face = np.empty(len(faces.faces), dtype=int)
    for k, group in enumerate(groups):
        dom_of_face[list(group)] = k
    cands = _Candidates(faces, dom_of_face, triangles)
    doms: dict[int, _Domain] = {}
    regions: list[Region] = []
    lower = 0
    proven = True
    for k, group in enumerate(groups):
        members = sorted(group)
        if len(members) == 1:
            region = face_region(faces, members[0])
            regions.append(region)
            lower += region.cost(triangles)
            continue
        dom = _Domain(members, {f: i for i, f in enumerate(members)}, _Master(len(members)))
        dom.regions = [face_region(faces, f) for f in members]
        dom.master.add(
            [
                (float(r.cost(triangles)), np.array([dom.local[f] for f in r.faces]))
                for r in dom.regions
            ]
        )
        doms[k] = dom
    by_domain = {k: np.flatnonzero(cands.loops.domain == k) for k in doms}
    duals = np.zeros(len(faces.faces))
    while any(not d.converged for d in doms.values()) and time.perf_counter() < deadline:
        for d in doms.values():
            if not d.converged:
                d.lp_value, y = d.master.solve_lp()
                duals[d.faces] = y
        rc = cands.reduced_costs(duals)
        for k, d in doms.items():
            if d.converged:
                continue
            pool = by_domain[k]
            pool = pool[cands.alive[pool] & (rc[pool] < -EPS)]
            added: list[tuple[float, np.ndarray]] = []
            for i in pool[np.argsort(rc[pool], kind="stable")]:
                region = cands.region(int(i))
                if region is None:
                    continue
                d.regions.append(region)
                added.append((cands.cost[i], np.array([d.local[f] for f in region.faces])))
                if len(added) >= BATCH:
                    break
            d.master.add(added)
            d.converged = not added
    for k, d in doms.items():
        if d.converged:
            d.lower = math.ceil(d.lp_value - 1e-6)
        else:  # Farley's bound from the duals so far
            pool = by_domain[k][cands.alive[by_domain[k]]]
            worst = max(1.0, float(np.max(1 - rc[pool] / cands.cost[pool], initial=1.0)))
            d.lower = math.ceil(d.lp_value / worst - 1e-6)
        value, chosen, optimal = d.master.solve_mip(deadline - time.perf_counter())
        best = round(value)
        if optimal and best > d.lower and d.converged:
            # any better layout uses only columns whose reduced cost is below the gap
            pool = by_domain[k]
            pool = pool[cands.alive[pool] & (rc[pool] < best - d.lp_value - EPS)]
            extra = []
            for i in pool:
                region = cands.region(int(i))
                if region is not None and not any(region is r for r in d.regions):
                    d.regions.append(region)
                    extra.append((cands.cost[i], np.array([d.local[f] for f in region.faces])))
            d.master.add(extra)
            value, chosen, optimal = d.master.solve_mip(deadline - time.perf_counter())
            best = round(value)
            if optimal:
                d.lower = best
        proven &= optimal and best == d.lower
        lower += d.lower
        regions += [d.regions[j] for j in chosen]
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
        lower_bound=lower,
        optimal=proven,
    )
