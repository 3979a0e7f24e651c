"""The exact partitioner: fewest patches by set partitioning over candidate regions.

The problem splits into domains fenced by chines and the open boundary. In each, every face
is covered by exactly one region; a region is a single face (costing what splitting it
costs) or a loop of three to five polycurve pieces (:mod:`candidates`). Merged regions of six
or more sides are not candidates: ``optimal`` and ``lower_bound`` are proven within this
model. The LP relaxation is solved by column generation (:mod:`master`): every candidate is
priced at once from the duals through dart potentials, so Farley's bound from any duals is a
proven lower bound, and at the LP optimum it is the LP value. The duals are kept in a box
around the best-bound duals found so far (boxstep stabilisation): set partitioning is so
degenerate that unstabilised duals jump between vertices and the bound stalls (type_c's
bottom, one five-sided domain of 974 faces, did not converge in minutes; boxed, it takes
seconds). The MIP over the generated columns gives a layout; when it is above the bound,
every candidate whose reduced cost could still improve it is added and the MIP solved
again, which proves optimality.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from hullcad.network.faces import Faces
from hullcad.partition.candidates import Candidates, Pool
from hullcad.partition.master import Master
from hullcad.partition.model import Partition, Region, TriangleMode
from hullcad.partition.regions import domains, face_region
from hullcad.tolerance import TIME_LIMIT_S

EPS = 1e-7
#: columns added per domain in one pricing round, at most
BATCH = 150
#: share of the time limit for column generation; the MIPs get the rest
CG_SHARE = 0.6
#: half-width of the box the duals start in, per face (doubled where it binds)
DELTA = 0.05


@dataclass
class _Domain:
    """One domain's faces, candidates, master problem and bounds."""

    faces: np.ndarray
    pool: Pool
    master: Master
    #: the master's columns: a face alone (its region) or a candidate loop (its index)
    columns: list[Region | int] = field(default_factory=list)
    known: set[int] = field(default_factory=set)
    incumbent: list[Region | int] = field(default_factory=list)
    best: int = 0
    lower: int = 1  # every domain needs a patch
    lp_value: float = 0.0
    converged: bool = False
    #: converged because no column priced out (not merely bound = incumbent)
    exhausted: bool = False
    centre: np.ndarray | None = None
    delta: np.ndarray = field(default_factory=lambda: np.zeros(0))
    farley: float = 0.0
    rc: np.ndarray | None = None
    face_costs: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def add(self, cands: Candidates, columns: list[Region | int]) -> None:
        """New columns for the master problem."""
        local = np.full(int(self.faces.max()) + 1, -1)
        local[self.faces] = np.arange(len(self.faces))
        new = [c for c in columns if not isinstance(c, int) or c not in self.known]
        self.known |= {c for c in new if isinstance(c, int)}
        self.columns += new
        self.master.add([(self.cost(cands, c), local[self.held(cands, c)]) for c in new])

    @staticmethod
    def held(cands: Candidates, column: Region | int) -> np.ndarray:
        if isinstance(column, int):
            return cands.columns[column]
        return np.array(sorted(column.faces))

    @staticmethod
    def cost(cands: Candidates, column: Region | int) -> float:
        if isinstance(column, int):
            return float(cands.cost[column])
        return float(column.cost(cands.triangles))

    def offer(self, cands: Candidates, layout: list[Region | int]) -> None:
        """Keep a complete layout if it is cheaper than the incumbent."""
        cost = round(sum(self.cost(cands, c) for c in layout))
        if not self.incumbent or cost < self.best:
            self.incumbent, self.best = layout, cost


def _start(faces: Faces, cands: Candidates, dom: _Domain) -> None:
    """Columns to begin with: the faces alone and a greedy layout (the first incumbent);
    and the bound that a domain that is not one region needs two patches at least."""
    singles: list[Region | int] = [face_region(faces, int(f)) for f in dom.faces]
    dom.add(cands, singles)
    dom.face_costs = np.array([dom.cost(cands, c) for c in singles])
    taken = cands.greedy(dom.pool)
    dom.add(cands, taken)
    covered = np.zeros(len(faces.faces), dtype=bool)
    for i in taken:
        covered[cands.columns[i]] = True
    dom.offer(cands, [*taken, *(r for r in singles if not covered[dom.held(cands, r)].any())])
    whole = dom.pool.loops[cands.area[dom.pool.loops] == len(dom.faces)]
    cands.make(whole)
    alone: list[Region | int] = [int(i) for i in whole if cands.alive[i]]
    alone += singles if len(singles) == 1 else []
    if alone:
        one = min(alone, key=lambda c: dom.cost(cands, c))
        dom.add(cands, [one])
        dom.offer(cands, [one])
    dom.lower = min(dom.best, 2)
    if dom.best == 1:
        dom.converged = dom.exhausted = True


def _farley(
    cands: Candidates, dom: _Domain, duals: np.ndarray, rc: np.ndarray
) -> tuple[float, float]:
    """Farley's bound for any duals: the patches are at least sum(duals) over the largest
    ratio of dual weight to cost of any column, loops and faces alone alike (the duals
    divided by that ratio are feasible: the bound and the ratio are returned)."""
    loops = dom.pool.loops
    live = cands.alive[loops]
    ratio = float(np.max(1 - rc[live] / cands.cost[loops][live], initial=0.0))
    y = duals[dom.faces]
    ratio = max(ratio, float(np.max(y / dom.face_costs)))
    return (float(y.sum()) / ratio if ratio > 0 else 0.0), ratio


def _round(cands: Candidates, dom: _Domain, n_faces: int) -> None:
    """One round of column generation with the duals kept in a box around the best-bound
    duals (boxstep): solve the LP, tighten Farley's bound, add the columns that price out;
    when none does and the box is slack, the LP is solved over every candidate."""
    if dom.centre is None:  # no duals is a feasible start
        dom.centre = np.zeros(n_faces)
        dom.delta = np.full(len(dom.faces), DELTA)
    dom.master.box(dom.centre[dom.faces], dom.delta)
    dom.lp_value, y, held = dom.master.solve_lp()
    dom.delta[held] *= 2  # where the box binds, let the duals move further next time
    duals = np.zeros(n_faces)
    duals[dom.faces] = y
    rc = cands.reduced_costs(dom.pool, duals)
    dom.rc = rc
    bound, ratio = _farley(cands, dom, duals, rc)
    if bound > dom.farley:  # a serious step: the box moves to the feasible duals
        dom.farley, dom.centre = bound, duals / ratio
    dom.lower = max(dom.lower, math.ceil(bound - 1e-6))
    if dom.lower >= dom.best:
        dom.converged = True
        return
    added = cands.best(dom.pool, rc, BATCH, dom.known)
    if added:
        dom.add(cands, added)
        return
    if not held.any():
        dom.converged = dom.exhausted = True
        dom.lower = max(dom.lower, math.ceil(dom.lp_value - 1e-6))
    else:  # feasible duals at the box's edge: recentre there
        dom.centre = duals


def _finish(cands: Candidates, dom: _Domain, seconds: float) -> None:
    """Solve the MIP over the generated columns; when it is above a converged LP bound, add
    every column whose reduced cost could still improve it and solve again (a proof)."""
    if dom.lower >= dom.best:
        return
    value, chosen, optimal = dom.master.solve_mip(seconds)
    if value < dom.best:
        dom.offer(cands, [dom.columns[j] for j in chosen])
    if optimal and dom.exhausted and dom.best > dom.lower and dom.rc is not None:
        gap = dom.best - dom.lp_value - EPS
        live = dom.pool.loops[cands.alive[dom.pool.loops] & (dom.rc < gap)]
        live = np.array([i for i in live if int(i) not in dom.known], dtype=int)
        cands.make(live)
        dom.add(cands, [int(i) for i in live if cands.alive[i]])
        value, chosen, optimal = dom.master.solve_mip(seconds)
        if value <= dom.best:
            dom.offer(cands, [dom.columns[j] for j in chosen])
    if optimal and dom.exhausted:
        dom.lower = dom.best


def exact(
    faces: Faces,
    time_limit: float = TIME_LIMIT_S,
    triangles: TriangleMode = "split",
    forbid: Sequence[frozenset[int]] = (),
    max_faces: int | None = None,
) -> Partition:
    """Fewest patches, with a proven lower bound (optimal when the two meet); no region holds
    all the faces of one of the ``forbid`` sets (regions one patch cannot fit), nor more
    than ``max_faces`` faces."""
    start = time.perf_counter()
    groups = domains(faces)
    n_faces = len(faces.faces)
    dom_of_face = np.empty(n_faces, dtype=int)
    for k, group in enumerate(groups):
        dom_of_face[list(group)] = k
    cands = Candidates(faces, dom_of_face, triangles)
    cands.forbid(forbid)
    if max_faces is not None:
        cands.cap(max_faces)
    doms = []
    for k, group in enumerate(groups):
        members = np.array(sorted(group))
        dom = _Domain(members, cands.pool(k), Master(len(members)))
        _start(faces, cands, dom)
        doms.append(dom)
    # column generation for most of the time, the MIPs in what is left
    while time.perf_counter() < start + CG_SHARE * time_limit:
        active = [d for d in doms if not d.converged]
        if not active:
            break
        for dom in active:
            _round(cands, dom, n_faces)
    for k, dom in enumerate(doms):
        left = start + time_limit - time.perf_counter()
        _finish(cands, dom, left / (len(doms) - k))
    regions = [c if isinstance(c, Region) else cands.region(c) for d in doms for c in d.incumbent]
    return Partition(
        regions=tuple(regions),
        method="exact",
        faces=n_faces,
        seconds=time.perf_counter() - start,
        triangles=triangles,
        parameters={
            "time_limit": time_limit,
            "candidates": len(cands.loops),
            "domains": len(groups),
        },
        lower_bound=sum(d.lower for d in doms),
        optimal=all(d.lower >= d.best for d in doms),
    )
