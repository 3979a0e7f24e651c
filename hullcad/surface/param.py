"""Parameters for a region's points that follow its curves: a mean-value (Floater) map.

A four-sided region's curve network is laid out on the unit square: the nodes on its four
sides at their parameters along the side curves (where the patch's boundary puts them), each
node inside at the mean-value combination of its neighbours (Floater 2003: weights from the
angles between the curves leaving the node and their lengths, so a network that lies in a
plane is laid out as it lies, and the map of a disk onto a convex domain never folds).
Points along an edge go between its two nodes in proportion to the curve's own parameter.
The fit then starts from where the points lie along the curves, not from their projections
onto the Coons patch of the sides (which for a full section such as a bilge is far from the
surface, so those projections crowd and cross).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix, csr_matrix
from scipy.sparse.linalg import spsolve

from hullcad.network.faces import Faces
from hullcad.partition.model import Region
from hullcad.surface.curves import SideCurves
from hullcad.surface.filler import face_points

#: samples of an interior curve's spline between two of its points, fitted like points (at
#: least), and their spacing at most (of the network's size)
CURVE_SAMPLES = 3
SAMPLE_SPACING = 1.0 / 400


@dataclass(frozen=True, eq=False)
class RegionData:
    """The points a region's patch is fitted to, with their parameters on the unit square:
    the network's own points first (``count`` of them), then samples of its curves."""

    points: np.ndarray
    u: np.ndarray
    v: np.ndarray
    count: int
    #: how many of the points (from the first) are the network's and its curves' (the rest
    #: lie inside its faces: :func:`hullcad.surface.filler.face_points`)
    checked: int = 0


def _side_uv(k: int, s: float) -> tuple[float, float]:
    """Where side ``k`` of the Coons patch puts side parameter ``s``: S(u, 0) = c0(u),
    S(1, v) = c1(v), S(u, 1) = c2(1 - u), S(0, v) = c3(1 - v)."""
    return ((s, 0.0), (1.0, s), (1.0 - s, 1.0), (0.0, 1.0 - s))[k]


def boundary_params(faces: Faces, sides: SideCurves, region: Region) -> dict[int, np.ndarray]:
    """The (u, v) of every node on the region's four sides."""
    g = faces.graph
    out: dict[int, np.ndarray] = {}
    for k, chain in enumerate(region.sides):
        first_edge, last_edge = g.edges[chain[0] >> 1], g.edges[chain[-1] >> 1]
        params = sides.designed(first_edge.curve).params
        t0 = params[first_edge.last if chain[0] & 1 else first_edge.first]
        t1 = params[last_edge.first if chain[-1] & 1 else last_edge.last]
        for dart in chain:
            e = g.edges[dart >> 1]
            for node, point in ((e.start, e.first), (e.end, e.last)):
                s = float(np.clip((params[point] - t0) / (t1 - t0), 0.0, 1.0))
                out.setdefault(node, np.array(_side_uv(k, s)))
    return out


def _weights(faces: Faces, node: int) -> list[tuple[int, float]]:
    """Mean-value weights of the node's neighbours, in its tangent plane."""
    g = faces.graph
    normal = faces.normals[node]
    darts = faces.rotation[node]
    dirs, lengths, heads = [], [], []
    for d in darts:
        pts = g.dart_points(d)
        step = pts[1] - pts[0]
        step = step - (step @ normal) * normal
        dirs.append(step / max(float(np.linalg.norm(step)), 1e-300))
        lengths.append(float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum()))
        heads.append(g.head(d))
    n = len(darts)
    angles = [float(np.arccos(np.clip(dirs[i] @ dirs[(i + 1) % n], -1.0, 1.0))) for i in range(n)]
    out = []
    for i in range(n):
        w = (np.tan(angles[i - 1] / 2) + np.tan(angles[i] / 2)) / max(lengths[i], 1e-300)
        out.append((heads[i], float(w)))
    return out


def node_params(
    faces: Faces, region: Region, fixed: dict[int, np.ndarray]
) -> dict[int, np.ndarray]:
    """(u, v) of every node of the region's inner edges: fixed ones as given, the rest the
    mean-value combination of their neighbours (one sparse solve)."""
    g = faces.graph
    df = faces.dart_face
    inside = region.faces
    inner_edges = [
        e for e in g.edges if int(df[2 * e.id]) in inside and int(df[2 * e.id + 1]) in inside
    ]
    free = sorted({n for e in inner_edges for n in (e.start, e.end)} - set(fixed))
    index = {n: i for i, n in enumerate(free)}
    out = dict(fixed)
    if not free:
        return out
    rows, cols, vals = [], [], []
    rhs = np.zeros((len(free), 2))
    for n in free:
        i = index[n]
        weights = _weights(faces, n)
        total = sum(w for _, w in weights)
        rows.append(i)
        cols.append(i)
        vals.append(1.0)
        for m, w in weights:
            if m in index:
                rows.append(i)
                cols.append(index[m])
                vals.append(-w / total)
            else:
                rhs[i] += w / total * fixed[m]
    a = csr_matrix(coo_matrix((vals, (rows, cols)), shape=(len(free), len(free))))
    solved = np.column_stack([spsolve(a, rhs[:, 0]), spsolve(a, rhs[:, 1])])
    for n in free:
        out[n] = solved[index[n]]
    return out


def between_params(t: np.ndarray, points: np.ndarray, spacing: float) -> np.ndarray:
    """Curve parameters between consecutive points (parameters ``t``): CURVE_SAMPLES
    between each two at least, and as many more as keep them ``spacing`` apart (a long
    interval between sparse points is where a surface could stray from the curve)."""
    chords = np.linalg.norm(np.diff(points, axis=0), axis=1)
    counts = np.maximum(CURVE_SAMPLES, np.ceil(chords / max(spacing, 1e-300)).astype(int))
    out = [
        a + (np.arange(1, n + 1) / (n + 1)) * (b - a)
        for a, b, n in zip(t[:-1], t[1:], counts, strict=True)
    ]
    return np.concatenate(out) if out else np.zeros(0)


def region_data(faces: Faces, sides: SideCurves, region: Region) -> RegionData:
    """The region's inner points and curve samples with mean-value parameters."""
    g = faces.graph
    df = faces.dart_face
    inside = region.faces
    uv = node_params(faces, region, boundary_params(faces, sides, region))
    inside_pts, inside_uv = face_points(faces, sides, region, uv)
    boundary = {g.tail(d) for d in region.loop}
    pts, params, samples, sample_params = [], [], [], []
    seen: set[int] = set()
    spacing = SAMPLE_SPACING * float(np.linalg.norm(np.ptp(g.nodes, axis=0)))
    for e in g.edges:
        if not (int(df[2 * e.id]) in inside and int(df[2 * e.id + 1]) in inside):
            continue
        t = sides.designed(e.curve).params[e.first : e.last + 1]
        s = (t - t[0]) / (t[-1] - t[0])
        a, b = uv[e.start], uv[e.end]
        along = (1 - s)[:, None] * a[None, :] + s[:, None] * b[None, :]
        keep = np.ones(len(t), dtype=bool)
        for end, node in ((0, e.start), (-1, e.end)):
            keep[end] = node not in boundary and node not in seen
            seen.add(node)
        own = np.array(e.points, dtype=float)
        own[0], own[-1] = g.nodes[e.start], g.nodes[e.end]
        pts.append(own[keep])
        params.append(along[keep])
        between = between_params(t, own, spacing)
        fs = (between - t[0]) / (t[-1] - t[0])
        samples.append(sides.numpy_spline(e.curve, designed=True)(between))
        sample_params.append((1 - fs)[:, None] * a[None, :] + fs[:, None] * b[None, :])
    points = np.concatenate([np.zeros((0, 3)), *pts, *samples, inside_pts])
    uvs = np.concatenate([np.zeros((0, 2)), *params, *sample_params, inside_uv])
    count = sum(len(p) for p in pts)
    checked = len(points) - len(inside_pts)
    u, v = np.clip(uvs[:, 0], 0, 1), np.clip(uvs[:, 1], 0, 1)
    return RegionData(points, u, v, count, checked)
