"""A shell's lines plan and curvature, as a designer reads them, and its fairness count.

Cuts of the shell's faces (:mod:`hullcad.check.cuts`) at the network's own stations,
waterlines and buttocks (or at even levels without a network): the body plan (stations,
aft half on the left), the profile (buttocks) and the half-breadth plan (waterlines), the
network's points over them; and curvature combs on the body plan and the half-breadth plan
(a comb's teeth along the section's normal, as long as the curvature: a fair line's comb
changes smoothly and changes sign only where the line has an inflection). The fairness
figure counts curvature sign changes along dense cuts.
"""

from __future__ import annotations

import os
from collections.abc import Sequence

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from hullcad.check.cuts import PLANE_AXES, Cut, net_cuts, sign_changes
from hullcad.figures import save_figure
from hullcad.network import Network
from hullcad.surface.bspline import SurfaceNet

#: even levels per axis when there is no network (stations, buttocks, waterlines)
DEFAULT_LEVELS = (11, 3, 7)
#: curvature below this (times the hull's length) is straight: no sign there
FLAT = 1e-3
#: a comb tooth's length for the largest curvature, a share of the hull's size
COMB = 0.04


def network_levels(network: Network, mm: float = 1.0) -> dict[int, list[float]]:
    """The planes of the network's own curves (a curve constant in x is a station, in z a
    waterline, in y a buttock; the centre plane y = 0 is no buttock), in mm."""
    tol = network.tolerance
    out: dict[int, set[float]] = {0: set(), 1: set(), 2: set()}
    for c in network.polycurves:
        ptp = np.ptp(c.points, axis=0)
        for axis in (0, 2, 1):
            if ptp[axis] <= tol and (axis != 1 or abs(c.points[0, 1]) > tol):
                out[axis].add(round(float(c.points[0, axis]) * mm, 6))
                break
    return {k: sorted(v) for k, v in out.items()}


def even_levels(nets: Sequence[SurfaceNet], counts: Sequence[int] = DEFAULT_LEVELS) -> dict:
    """Levels splitting the shell's extent evenly (buttocks from the centre plane out)."""
    pts = np.concatenate([n.sweep(3) for n in nets])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    lo[1] = 0.0
    return {
        axis: list(lo[axis] + (hi[axis] - lo[axis]) * np.arange(1, n + 1) / (n + 1))
        for axis, n in enumerate(counts)
    }


def plan_levels(
    nets: Sequence[SurfaceNet], network: Network | None, mm: float
) -> dict[int, list[float]]:
    """The network's levels, even ones for a family it lacks, none at the shell's very
    extent (a flat of bottom lies in its lowest waterline: no line there to cut)."""
    even = even_levels(nets)
    levels = network_levels(network, mm) if network is not None else even
    pts = np.concatenate([n.sweep(3) for n in nets])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    slack = 1e-6 * float(np.ptp(pts, axis=0).max())
    out = {}
    for axis in (0, 1, 2):
        chosen = levels[axis] or even[axis]
        out[axis] = [v for v in chosen if lo[axis] + slack < v < hi[axis] - slack]
    return out


def cuts_of(nets: Sequence[SurfaceNet], levels: dict[int, list[float]]) -> dict[int, list[Cut]]:
    return {axis: net_cuts(nets, axis, levels[axis]) for axis in (0, 1, 2)}


def fairness(cuts: dict[int, list[Cut]], length: float) -> int:
    """Curvature sign changes along every cut (curvature within FLAT / length is straight)."""
    flat = FLAT / max(length, 1e-300)
    return sum(sign_changes(c.curvature, flat) for axis in cuts for c in cuts[axis])


def _size(nets: Sequence[SurfaceNet]) -> float:
    pts = np.concatenate([n.sweep(2) for n in nets])
    return float(np.ptp(pts, axis=0).max())


def _cut_figure(
    nets: Sequence[SurfaceNet], network: Network | None, mm: float, size: tuple[float, float]
) -> tuple[dict[int, list[float]], dict[int, list[Cut]], Figure]:
    """The plan's levels, the shell's cuts at them and an empty figure to draw them on."""
    levels = plan_levels(nets, network, mm)
    fig = Figure(figsize=size)
    FigureCanvasAgg(fig)
    return levels, cuts_of(nets, levels), fig


def plot_lines(
    nets: Sequence[SurfaceNet],
    path: str | os.PathLike[str],
    network: Network | None = None,
    mm: float = 1.0,
    title: str = "",
) -> None:
    """Body plan, profile and half-breadth plan of the shell's cuts, the network's points
    (scaled by ``mm`` into the shell's units) over them, written atomically as PNG."""
    levels, cuts, fig = _cut_figure(nets, network, mm, (16, 11))
    points = np.concatenate([c.points for c in network.polycurves]) * mm if network else None
    grid = fig.add_gridspec(2, 2, width_ratios=(1, 2.2))
    body = fig.add_subplot(grid[:, 0])
    profile, plan = fig.add_subplot(grid[0, 1]), fig.add_subplot(grid[1, 1])
    middle = 0.5 * (min(levels[0], default=0.0) + max(levels[0], default=0.0))
    for c in cuts[0]:
        side = -1.0 if c.level < middle else 1.0
        body.plot(side * c.points[:, 1], c.points[:, 2], "b-", lw=0.8)
    for ax, axis, (i, j) in ((profile, 1, (0, 2)), (plan, 2, (0, 1))):
        for c in cuts[axis]:
            ax.plot(c.points[:, i], c.points[:, j], "b-", lw=0.8)
    if points is not None:
        for axis, ax, (i, j) in ((0, body, (1, 2)), (1, profile, (0, 2)), (2, plan, (0, 1))):
            on = np.isin(np.round(points[:, axis], 6), levels[axis])
            xs = points[on, i]
            if axis == 0:
                xs = np.where(points[on, 0] < middle, -xs, xs)
            ax.plot(xs, points[on, j], "k.", ms=2)
    for ax, name in ((body, "body plan (stations)"), (profile, "profile (buttocks)")):
        ax.set_title(name)
    plan.set_title("half-breadth plan (waterlines)")
    for ax in (body, profile, plan):
        ax.set_aspect("equal")
        ax.grid(True, lw=0.3)
    fig.suptitle(title or "lines plan: shell cuts (blue), network points (black)")
    save_figure(fig, path, dpi=100)


def plot_curvature(
    nets: Sequence[SurfaceNet],
    path: str | os.PathLike[str],
    network: Network | None = None,
    mm: float = 1.0,
    title: str = "",
) -> None:
    """Curvature combs on the body plan (stations) and half-breadth plan (waterlines)."""
    levels, cuts, fig = _cut_figure(nets, network, mm, (16, 9))
    size = _size(nets)
    body, plan = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    every = np.concatenate([np.abs(c.curvature) for a in (0, 2) for c in cuts[a]] or [[1.0]])
    top = float(np.percentile(every, 95))  # a corner's spike would flatten every other comb
    scale = COMB * size / max(top, 1e-300)
    count = fairness(cuts, size)
    middle = 0.5 * (min(levels[0], default=0.0) + max(levels[0], default=0.0))
    for ax, axis in ((body, 0), (plan, 2)):
        i, j = PLANE_AXES[axis]
        for c in cuts[axis]:
            side = -1.0 if (axis == 0 and c.level < middle) else 1.0
            xy = np.column_stack([side * c.points[:, i], c.points[:, j]])
            t = np.gradient(xy, axis=0)
            n = np.column_stack([-t[:, 1], t[:, 0]])
            n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
            tooth = np.clip(scale * c.curvature, -3 * COMB * size, 3 * COMB * size)
            tips = xy + (side * tooth)[:, None] * n
            ax.plot(xy[:, 0], xy[:, 1], "b-", lw=0.7)
            ax.plot(tips[:, 0], tips[:, 1], "r-", lw=0.4)
            for k in range(0, len(xy), 3):
                ax.plot([xy[k, 0], tips[k, 0]], [xy[k, 1], tips[k, 1]], "r-", lw=0.2)
        ax.set_aspect("equal")
        ax.grid(True, lw=0.3)
    body.set_title("curvature combs: stations")
    plan.set_title("curvature combs: waterlines")
    fig.suptitle(title or f"curvature sign changes along the cuts: {count}")
    save_figure(fig, path, dpi=100)
