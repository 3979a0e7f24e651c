"""Complete the crossing tags: a crossing tagged on one polycurve is found on its partner.

The format lets a crossing be tagged on one side only; the partner must then pass within
TOLERANCE, and the point is inserted into it (or an existing point of it is tagged).
"""

from __future__ import annotations

from collections import defaultdict

import numpy as np

from hullcad.errors import NetworkError
from hullcad.network.model import Polycurve


def closest_on_polyline(point: np.ndarray, polyline: np.ndarray) -> tuple[float, int, float]:
    """Distance from ``point`` to ``polyline``, the segment index and its parameter in [0, 1]."""
    a = polyline[:-1]
    d = polyline[1:] - a
    dd = np.einsum("ij,ij->i", d, d)
    t = np.clip(np.einsum("ij,ij->i", point - a, d) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
    dist = np.linalg.norm(a + t[:, None] * d - point, axis=1)
    k = int(np.argmin(dist))
    return float(dist[k]), k, float(t[k])


def resolve_crossings(curves: list[Polycurve], tolerance: float, source: str) -> list[Polycurve]:
    """Every crossing tagged on both curves at points within ``tolerance`` of each other."""
    by_name = {c.name: c for c in curves}
    extra_tags: dict[str, dict[int, set[str]]] = defaultdict(lambda: defaultdict(set))
    inserts: dict[str, list[tuple[int, float, np.ndarray, str]]] = defaultdict(list)
    for curve in curves:
        for i, crossing in enumerate(curve.crossings):
            p = curve.points[i]
            for other_name in crossing:
                other = by_name[other_name]
                tagged = [j for j, x in enumerate(other.crossings) if curve.name in x]
                if tagged:
                    gaps = np.linalg.norm(other.points[tagged] - p, axis=1)
                    if gaps.min() <= tolerance:
                        continue
                dist, seg, t = closest_on_polyline(p, other.points)
                if dist > tolerance:
                    raise NetworkError(
                        f"crossing with {other_name}: {other_name} passes {dist:.6g} from this "
                        f"point, more than TOLERANCE {tolerance:g}",
                        source=source,
                        line=curve.point_lines[i] or None,
                        curve=curve.name,
                    )
                a, b = other.points[seg], other.points[seg + 1]
                foot = a + t * (b - a)
                ends = np.linalg.norm(other.points[seg : seg + 2] - p, axis=1)
                if ends.min() <= tolerance:
                    extra_tags[other_name][seg + int(np.argmin(ends))].add(curve.name)
                    continue
                # Inserting a foot within tolerance of a vertex would make a repeated point,
                # one the reader rejects when the file is read back: ask for the tag instead.
                near = np.linalg.norm(other.points[seg : seg + 2] - foot, axis=1)
                if near.min() <= tolerance:
                    raise NetworkError(
                        f"crossing with {other_name}: the point inserted into {other_name} "
                        f"would repeat (within TOLERANCE {tolerance:g}) its point "
                        f"{ends.min():.6g} from here; tag the crossing on {other_name} too",
                        source=source,
                        line=curve.point_lines[i] or None,
                        curve=curve.name,
                    )
                inserts[other_name].append((seg, t, foot, curve.name))
    out = []
    for curve in curves:
        if curve.name not in extra_tags and curve.name not in inserts:
            out.append(curve)
            continue
        out.append(_with_tags(curve, extra_tags[curve.name], inserts[curve.name], tolerance))
    return out


def _with_tags(
    curve: Polycurve,
    tags: dict[int, set[str]],
    inserts: list[tuple[int, float, np.ndarray, str]],
    tolerance: float,
) -> Polycurve:
    points = [np.asarray(p) for p in curve.points]
    knuckles = list(curve.knuckles)
    crossings = [list(x) for x in curve.crossings]
    lines = list(curve.point_lines)
    for i, names in tags.items():
        crossings[i] += sorted(n for n in names if n not in crossings[i])
    # Insert from the end so that earlier segment indices stay valid; several crossings on
    # one segment go in parameter order, and ones closer than tolerance share a point.
    for seg in sorted({s for s, *_ in inserts}, reverse=True):
        here = sorted(((t, name, p) for s, t, p, name in inserts if s == seg), key=_by_t_name)
        merged: list[tuple[np.ndarray, list[str]]] = []
        for _, name, p in here:
            if merged and np.linalg.norm(merged[-1][0] - p) <= tolerance:
                merged[-1][1].append(name)
            else:
                merged.append((p, [name]))
        for p, names in reversed(merged):
            points.insert(seg + 1, p)
            knuckles.insert(seg + 1, False)
            crossings.insert(seg + 1, sorted(set(names)))
            lines.insert(seg + 1, lines[seg])
    return curve.with_points(
        np.array(points),
        tuple(knuckles),
        tuple(tuple(x) for x in crossings),
        tuple(lines),
    )


def _by_t_name(item: tuple[float, str, np.ndarray]) -> tuple[float, str]:
    return item[0], item[1]  # never compare the point arrays
