"""Small grid-like networks on a curved sheet, for unit and property tests."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hullcad.network.model import Network, Polycurve


def sheet(x: float, y: float) -> tuple[float, float, float]:
    """A gently curved sheet, so that the network is truly 3D."""
    return (x, y, 0.04 * x * x + 0.03 * y * y + 0.01 * x * y)


@dataclass
class GridSpec:
    """Columns 0..m and rows 0..n; interior lines may span part of the grid (T-junctions)."""

    m: int
    n: int
    #: (start, end) index range of each interior vertical / horizontal line
    cols: dict[int, tuple[int, int]] = field(default_factory=dict)
    rows: dict[int, tuple[int, int]] = field(default_factory=dict)
    chine_cols: set[int] = field(default_factory=set)
    chine_rows: set[int] = field(default_factory=set)
    #: knuckle points: ("c" or "r", line index, crossing index)
    knuckles: set[tuple[str, int, int]] = field(default_factory=set)
    #: cells (i, j) cut by a diagonal from corner (i, j) to (i + 1, j + 1): two triangles
    diagonals: set[tuple[int, int]] = field(default_factory=set)


def grid_network(spec: GridSpec, samples: int = 1) -> Network:
    """The polycurves of a grid: every crossing tagged on both lines."""
    m, n = spec.m, spec.n
    cols = {i: spec.cols.get(i, (0, n)) for i in range(m + 1)}
    rows = {j: spec.rows.get(j, (0, m)) for j in range(n + 1)}
    cols[0] = cols[m] = (0, n)
    rows[0] = rows[n] = (0, m)

    def crosses_col(i: int, j: int) -> bool:  # does column i meet row j
        return cols[i][0] <= j <= cols[i][1] and rows[j][0] <= i <= rows[j][1]

    curves = []
    for kind, lines in (("c", cols), ("r", rows)):
        for k, (a, b) in lines.items():
            if b <= a:
                continue
            pts, knk, xs = [], [], []
            for t in range(a, b + 1):
                meet = crosses_col(k, t) if kind == "c" else crosses_col(t, k)
                pos = (k, t) if kind == "c" else (t, k)
                pts.append(sheet(*pos))
                knk.append((kind, k, t) in spec.knuckles and a < t < b)
                xs.append((f"{'r' if kind == 'c' else 'c'}{t}",) if meet else ())
                if t < b:
                    for s in range(1, samples + 1):
                        f = t + s / (samples + 1)
                        pos = (k, f) if kind == "c" else (f, k)
                        pts.append(sheet(*pos))
                        knk.append(False)
                        xs.append(())
            chine = k in (spec.chine_cols if kind == "c" else spec.chine_rows)
            curves.append(
                Polycurve(f"{kind}{k}", np.array(pts), tuple(knk), tuple(xs), chine=chine)
            )
    for i, j in sorted(spec.diagonals):
        corners = [(i, j), (i + 1, j), (i, j + 1), (i + 1, j + 1)]
        whole = (
            all(crosses_col(a, b) for a, b in corners)
            and all(cols[a][0] <= j and cols[a][1] >= j + 1 for a in (i, i + 1))
            and all(rows[b][0] <= i and rows[b][1] >= i + 1 for b in (j, j + 1))
        )
        if not whole:
            continue
        ends = [sheet(i, j), sheet(i + 0.5, j + 0.5), sheet(i + 1, j + 1)]
        curves.append(
            Polycurve(
                f"d{i}_{j}",
                np.array(ends),
                (False, False, False),
                ((f"c{i}", f"r{j}"), (), (f"c{i + 1}", f"r{j + 1}")),
            )
        )
    names = {c.name for c in curves}
    curves = [
        Polycurve(
            c.name,
            c.points,
            c.knuckles,
            tuple(tuple(x for x in xs if x in names) for xs in c.crossings),
            c.chine,
        )
        for c in curves
    ]
    return Network(tuple(curves), units="M", tolerance=1e-6)


def random_spec(rng: np.random.Generator, max_size: int = 5) -> GridSpec:
    """A random grid with partial lines, chines and knuckles."""
    m, n = int(rng.integers(1, max_size + 1)), int(rng.integers(1, max_size + 1))
    spec = GridSpec(m, n)
    for i in range(1, m):
        if rng.random() < 0.3:
            a = int(rng.integers(0, n))
            spec.cols[i] = (a, int(rng.integers(a + 1, n + 1)))
        if rng.random() < 0.15:
            spec.chine_cols.add(i)
    for j in range(1, n):
        if rng.random() < 0.3:
            a = int(rng.integers(0, m))
            spec.rows[j] = (a, int(rng.integers(a + 1, m + 1)))
        if rng.random() < 0.15:
            spec.chine_rows.add(j)
    for _ in range(int(rng.integers(0, 3))):
        kind = "c" if rng.random() < 0.5 else "r"
        k = int(rng.integers(0, (m if kind == "c" else n) + 1))
        t = int(rng.integers(1, max(2, (n if kind == "c" else m))))
        spec.knuckles.add((kind, k, t))
    for _ in range(int(rng.integers(0, 3))):
        spec.diagonals.add((int(rng.integers(0, m)), int(rng.integers(0, n))))
    return spec


def with_loop(network: Network, i: int, j: int) -> Network:
    """The network with a small closed curve from grid point (i, j) into cell (i, j) and back:
    the cell's face then passes that point twice (it touches itself)."""
    at = np.array(sheet(i, j))
    ring = [(i, j), (i + 0.3, j + 0.1), (i + 0.45, j + 0.3), (i + 0.25, j + 0.2), (i, j)]
    curves, met = [], []
    for c in network.polycurves:
        hits = [k for k, p in enumerate(c.points) if np.allclose(p, at)]
        if hits:
            met.append(c.name)
            xs = tuple(x + ("o",) if k in hits else x for k, x in enumerate(c.crossings))
            c = Polycurve(c.name, c.points, c.knuckles, xs, c.chine)
        curves.append(c)
    ends = tuple(met)
    loop = Polycurve(
        "o", np.array([sheet(*p) for p in ring]), (False,) * 5, (ends, (), (), (), ends)
    )
    return Network((*curves, loop), units=network.units, tolerance=network.tolerance)
