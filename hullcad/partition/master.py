"""The master problem of the exact partitioner: set partitioning of a domain's faces.

The LP (every face in exactly one region, regions fractional) gives the duals that price
candidates; the MIP over the columns generated gives layouts. HiGHS solves both.
"""

from __future__ import annotations

import math

import highspy
import numpy as np

from hullcad.highs import quiet_highs as _quiet_highs


class Master:
    """Set partitioning over one domain's faces with HiGHS: LP for duals, MIP for layouts."""

    def __init__(self, rows: int) -> None:
        self.rows = rows
        self.columns: list[tuple[float, np.ndarray]] = []
        self.lp = self._model()
        #: first of the LP's dual-box columns, once there are any
        self.boxed: int | None = None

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

    def box(self, centre: np.ndarray, delta: np.ndarray | float) -> None:
        """Keep the LP's duals within ``delta`` of ``centre`` (boxstep stabilisation): a
        column +e_f priced centre + delta caps y_f, a column -e_f priced delta - centre
        floors it. The LP value is then no bound, but Farley's bound from its duals is."""
        if self.boxed is None:
            self.boxed = self.lp.getNumCol()
            rows = np.arange(self.rows, dtype=np.int32)
            for sign in (1.0, -1.0):
                self.lp.addCols(
                    self.rows,
                    np.zeros(self.rows),
                    np.zeros(self.rows),
                    np.full(self.rows, highspy.kHighsInf),
                    self.rows,
                    rows,
                    rows,
                    np.full(self.rows, sign),
                )
        costs = np.concatenate([centre + delta, delta - centre])
        self.lp.changeColsCost(
            2 * self.rows, np.arange(self.boxed, self.boxed + 2 * self.rows, dtype=np.int32), costs
        )

    def unbox(self) -> None:
        """Take the dual box away (its columns priced out of use)."""
        if self.boxed is not None:
            self.box(np.zeros(self.rows), 1e6)

    def solve_lp(self) -> tuple[float, np.ndarray, np.ndarray]:
        """LP value, duals, and the rows whose dual the box holds back (none if slack)."""
        self.lp.run()
        solution = self.lp.getSolution()
        held = np.zeros(self.rows, dtype=bool)
        if self.boxed is not None:
            x = np.array(solution.col_value)[self.boxed : self.boxed + 2 * self.rows]
            held = (x[: self.rows] > 1e-9) | (x[self.rows :] > 1e-9)
        value = self.lp.getInfo().objective_function_value
        return value, np.array(solution.row_dual), held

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
