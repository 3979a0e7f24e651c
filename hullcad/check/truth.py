"""How far a shell is from the true surface it stands for: both ways, over the whole surface.

A network samples a surface only along its curves; interpolating every point proves nothing
about the surface between them. Here the shell is sampled densely (every face on a grid,
weighted by area) and each sample measured to the true surface, and the true surface is
sampled and each sample measured to the shell: the two maxima and RMS values and where the
worst is. True surfaces: a parametric hull P(u, s) on the unit square (the fixtures' own,
:mod:`hullcad.hulls`; the analytic Wigley hull) or the faces of a B-spline hull model.
Lengths are in the units of the points given (use millimetres).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from OCP.BRep import BRep_Tool
from OCP.Geom import Geom_BSplineSurface
from OCP.TopoDS import TopoDS_Face
from scipy.spatial import cKDTree

from hullcad.check.locate import Locator
from hullcad.surface.bspline import SurfaceNet, from_net, to_net
from hullcad.surface.project import grid_params, project

#: samples per unit of the surface's size are chosen from this many along its longest side
SAMPLES_ALONG = 400
#: grid of the unit square that seeds projections onto a parametric surface (each way)
SEED_GRID = 401
#: nearest seeds tried per point (a point near a crease of the surface may be nearer to the
#: other side of it)
SEEDS = 4
#: Gauss-Newton rounds of the projection onto a parametric surface, and its step halvings
ROUNDS = 40
HALVINGS = 8
#: finite-difference step of the parametric surface's derivatives (of the unit square)
STEP = 1e-6

ParametricFn = Callable[[np.ndarray, np.ndarray], np.ndarray]


@dataclass(frozen=True)
class Samples:
    """Points on a surface and the area each stands for."""

    points: np.ndarray
    weights: np.ndarray

    def where(self, keep: np.ndarray) -> Samples:
        return Samples(self.points[keep], self.weights[keep])


class TrueSurface(Protocol):
    """A surface to measure against: it samples itself and measures points to itself."""

    def sample(self, count: int) -> Samples: ...

    def distance(self, points: np.ndarray) -> np.ndarray: ...


@dataclass(frozen=True)
class OneWay:
    """Distances from the samples of one surface to the other: max, RMS (area-weighted) and
    the sample where the max is."""

    max: float
    rms: float
    worst_at: tuple[float, float, float]
    samples: int

    @staticmethod
    def of(samples: Samples, distances: np.ndarray) -> OneWay:
        if not len(distances):
            return OneWay(0.0, 0.0, (0.0, 0.0, 0.0), 0)
        k = int(np.argmax(distances))
        w = samples.weights / max(float(samples.weights.sum()), 1e-300)
        rms = float(np.sqrt(np.sum(w * distances**2)))
        at = tuple(float(c) for c in samples.points[k])
        return OneWay(float(distances[k]), rms, at, len(distances))  # type: ignore[arg-type]


@dataclass(frozen=True)
class SurfaceDistance:
    """The shell against the true surface, both ways."""

    shell_to_true: OneWay
    true_to_shell: OneWay

    @property
    def max(self) -> float:
        return max(self.shell_to_true.max, self.true_to_shell.max)

    @property
    def rms(self) -> float:
        return max(self.shell_to_true.rms, self.true_to_shell.rms)

    @property
    def worst_at(self) -> tuple[float, float, float]:
        a, b = self.shell_to_true, self.true_to_shell
        return a.worst_at if a.max >= b.max else b.worst_at

    def summary(self, digits: int = 4) -> dict[str, object]:
        """The figures for a report (in the points' units)."""
        return {
            "max": round(self.max, digits),
            "rms": round(self.rms, digits),
            "worst_at": [round(c, 3) for c in self.worst_at],
            "shell_to_true_max": round(self.shell_to_true.max, digits),
            "shell_to_true_rms": round(self.shell_to_true.rms, digits),
            "true_to_shell_max": round(self.true_to_shell.max, digits),
            "true_to_shell_rms": round(self.true_to_shell.rms, digits),
        }


def grid_samples(net: SurfaceNet, count: int) -> Samples:
    """About ``count`` points of a B-spline surface, on a parameter grid spaced evenly along
    its sides' lengths, each weighted by the area it stands for (midpoint rule)."""
    u0, u1, v0, v1 = net.bounds
    edge_u = net.evaluate(np.linspace(u0, u1, 33), np.full(33, 0.5 * (v0 + v1)))
    edge_v = net.evaluate(np.full(33, 0.5 * (u0 + u1)), np.linspace(v0, v1, 33))
    lu = float(np.linalg.norm(np.diff(edge_u, axis=0), axis=1).sum())
    lv = float(np.linalg.norm(np.diff(edge_v, axis=0), axis=1).sum())
    ratio = lu / max(lu + lv, 1e-300)
    nu = max(int(np.sqrt(count) * 2 * ratio), 4)
    nv = max(int(count / nu), 4)
    uc = u0 + (np.arange(nu) + 0.5) / nu * (u1 - u0)
    vc = v0 + (np.arange(nv) + 0.5) / nv * (v1 - v0)
    gu, gv = (a.ravel() for a in np.meshgrid(uc, vc, indexing="ij"))
    d = net.derivatives(gu, gv, 1)
    area = np.linalg.norm(np.cross(d[1, 0], d[0, 1]), axis=1) * (u1 - u0) * (v1 - v0) / (nu * nv)
    return Samples(d[0, 0], area)


def face_nets(faces: Sequence[TopoDS_Face]) -> list[SurfaceNet]:
    """The B-spline surfaces of the faces (whole, untrimmed; rational ones too)."""
    nets = []
    for face in faces:
        surface = BRep_Tool.Surface_s(face)
        if not isinstance(surface, Geom_BSplineSurface):
            raise ValueError("only B-spline faces can be sampled")
        nets.append(to_net(surface))
    return nets


class NetsSurface:
    """Untrimmed B-spline surfaces (a shell's faces, or a hull model's), scaled
    by ``scale``: sampled by area, measured to by projection onto the nearest faces."""

    def __init__(self, nets: Sequence[SurfaceNet], scale: float = 1.0) -> None:
        self.nets = [n.scaled(scale) for n in nets]

    @staticmethod
    def of_faces(faces: Sequence[TopoDS_Face], scale: float = 1.0) -> NetsSurface:
        return NetsSurface(face_nets(faces), scale)

    def sample(self, count: int) -> Samples:
        """About ``count`` points over the surfaces, shared out by area."""
        areas = np.array([grid_samples(n, 400).weights.sum() for n in self.nets])
        share = areas / max(float(areas.sum()), 1e-300)
        parts = [
            grid_samples(n, max(int(count * s), 16)) for n, s in zip(self.nets, share, strict=True)
        ]
        return Samples(
            np.concatenate([p.points for p in parts]), np.concatenate([p.weights for p in parts])
        )

    def distance(self, points: np.ndarray, recheck: float | None = None) -> np.ndarray:
        """Distance of each point to the nearest surface: projected (from each surface's own
        seed grid) onto every surface whose samples come within reach of the best so far.
        Points left farther than ``recheck`` are looked for again globally (OCCT, surface
        and sides): a local projection can settle across a narrow fold from a point that
        lies on a side (a keel between a skeg and the bottom)."""
        points = np.asarray(points, float).reshape(-1, 3)
        best = np.full(len(points), np.inf)
        near = []
        for net in self.nets:
            gu, gv = grid_params(net)
            grid = net.evaluate(gu, gv)
            shaped = grid.reshape(len(np.unique(gu)), -1, 3)
            reach = max(
                float(np.linalg.norm(np.diff(shaped, axis=a), axis=2).max()) for a in (0, 1)
            )
            near.append((cKDTree(grid).query(points)[0], reach))
        order = np.argsort([d.min(initial=np.inf) for d, _ in near])
        for k in order:
            d, reach = near[k]
            todo = np.flatnonzero(d - reach <= best)
            if len(todo):
                best[todo] = np.minimum(best[todo], project(self.nets[k], points[todo]).distance)
        if recheck is not None:
            locators: dict[int, Locator] = {}
            for i in np.flatnonzero(best > recheck):
                for k in order:
                    d, reach = near[k]
                    if d[i] - reach <= best[i]:
                        found = locators.setdefault(int(k), Locator(from_net(self.nets[k])))
                        best[i] = min(best[i], found.distance(points[i]))
        return best


def measure(
    shell: NetsSurface,
    truth: TrueSurface,
    count: int = 40_000,
    within: Callable[[np.ndarray], np.ndarray] | None = None,
) -> SurfaceDistance:
    """The shell against the true surface, both ways, with about ``count`` samples each
    way; ``within`` keeps only the samples (of either surface) in the span of interest."""
    ours, theirs = shell.sample(count), truth.sample(count)
    if within is not None:
        ours, theirs = ours.where(within(ours.points)), theirs.where(within(theirs.points))
    return SurfaceDistance(
        OneWay.of(ours, truth.distance(ours.points)),
        OneWay.of(theirs, shell.distance(theirs.points)),
    )


class ParametricSurface:
    """A vectorised P(u, s) on the unit square, scaled by ``scale`` (e.g. to mm): samples on
    a grid, distances by Gauss-Newton from the nearest seeds of a grid, each step kept only
    where it brings the point nearer (so a distance is never below the true one)."""

    def __init__(self, fn: ParametricFn, scale: float = 1.0) -> None:
        self.fn = fn
        self.scale = scale
        g = np.linspace(0.0, 1.0, SEED_GRID)
        gu, gs = (a.ravel() for a in np.meshgrid(g, g, indexing="ij"))
        self._seed_uv = np.stack([gu, gs], axis=1)
        self._tree = cKDTree(self.evaluate(gu, gs))

    def evaluate(self, u: np.ndarray, s: np.ndarray) -> np.ndarray:
        return np.asarray(self.fn(np.asarray(u, float), np.asarray(s, float))) * self.scale

    def sample(self, count: int) -> Samples:
        n = max(int(np.sqrt(count)), 8)
        c = (np.arange(n) + 0.5) / n
        gu, gs = (a.ravel() for a in np.meshgrid(c, c, indexing="ij"))
        su, ss = self._derivatives(gu, gs)
        area = np.linalg.norm(np.cross(su, ss), axis=1) / (n * n)
        return Samples(self.evaluate(gu, gs), area)

    def _derivatives(self, u: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """One-sided differences pointing into the square (the surface may crease)."""
        hu = np.where(u + STEP <= 1.0, STEP, -STEP)
        hs = np.where(s + STEP <= 1.0, STEP, -STEP)
        p = self.evaluate(u, s)
        du = (self.evaluate(u + hu, s) - p) / hu[:, None]
        ds = (self.evaluate(u, s + hs) - p) / hs[:, None]
        return du, ds

    def distance(self, points: np.ndarray) -> np.ndarray:
        points = np.asarray(points, float).reshape(-1, 3)
        if not len(points):
            return np.zeros(0)
        _, seeds = self._tree.query(points, k=SEEDS)
        best = np.full(len(points), np.inf)
        for k in range(SEEDS):
            uv = self._seed_uv[seeds[:, k]]
            best = np.minimum(best, self._descend(points, uv[:, 0].copy(), uv[:, 1].copy()))
        return best

    def _descend(self, points: np.ndarray, u: np.ndarray, s: np.ndarray) -> np.ndarray:
        """Distances after damped Gauss-Newton steps from (u, s), clamped to the square."""
        dist = np.linalg.norm(self.evaluate(u, s) - points, axis=1)
        active = np.ones(len(points), dtype=bool)
        for _ in range(ROUNDS):
            idx = np.flatnonzero(active)
            if not len(idx):
                break
            su, ss = self._derivatives(u[idx], s[idx])
            r = self.evaluate(u[idx], s[idx]) - points[idx]
            a, b, c = (su * su).sum(1), (su * ss).sum(1), (ss * ss).sum(1)
            gu, gs = (su * r).sum(1), (ss * r).sum(1)
            det = a * c - b * b
            safe = np.where(np.abs(det) > 1e-300, det, 1.0)
            du = np.where(np.abs(det) > 1e-300, -(c * gu - b * gs) / safe, 0.0)
            ds = np.where(np.abs(det) > 1e-300, -(a * gs - b * gu) / safe, 0.0)
            moved = np.zeros(len(idx), dtype=bool)
            for _ in range(HALVINGS):
                nu, ns = np.clip(u[idx] + du, 0.0, 1.0), np.clip(s[idx] + ds, 0.0, 1.0)
                nd = np.linalg.norm(self.evaluate(nu, ns) - points[idx], axis=1)
                ok = ~moved & (nd < dist[idx])
                u[idx[ok]], s[idx[ok]], dist[idx[ok]] = nu[ok], ns[ok], nd[ok]
                moved |= ok
                if moved.all():
                    break
                du, ds = du / 2, ds / 2
            step = np.maximum(np.abs(du), np.abs(ds))
            active[idx] = moved & (step > 1e-13)
        return dist
