"""Find the crossings a network does not tag: where two polycurves pass within tolerance.

:func:`find_intersections` returns a new :class:`~hullcad.network.model.Network` in which every
place where two different polycurves come within the network's tolerance of each other is a
crossing tagged on both (T-junctions and touching ends included). The steps:

1. **Candidates.** Every segment is cut into pieces no longer than ``h``; the piece centres go
   into a :class:`scipy.spatial.cKDTree`. Two segments can only come within ``tol`` of each
   other if two of their pieces have centres within ``h + tol``. ``h`` starts at the median
   segment length and shrinks while a piece has many neighbours, so that a dense grid of long
   segments still yields few candidate pairs.
2. **Closest points** of each candidate pair of segments, vectorised (the clamped
   segment-segment method of Ericson, *Real-Time Collision Detection*, section 5.1.9).
3. **One crossing per contact.** A contact is a connected part of the set where the two curves
   are within ``tol``: neighbouring near pairs of segments whose shared edge or corner is
   within ``tol`` too. Its closest pair of points represents it.
4. **Tags.** A contact already tagged on both curves (at a point of the segments it spans) is
   left alone. Otherwise the crossing point is the midpoint of the two closest points, or an
   existing vertex of either curve within tolerance of it; crossing points within tolerance of
   each other (three curves through one point) become one. Each curve tags its own vertex
   within tolerance of that point, or the point is inserted into it. A contact tagged on one
   curve only is completed at the tagged vertex.

Point order is kept, no two consecutive points come within tolerance, and the result does not
depend on the order in which the pairs are found. Run on its own result it changes nothing,
but for the limits below.

Limits, for geometry at the scale of the tolerance: curves that run together within tolerance
over a stretch get one crossing per connected stretch; inserting a midpoint moves a curve by
up to half the tolerance, which can bring a near miss elsewhere within tolerance (a second run
then finds it); where three curves meet with vertices near the meeting point, their tagged
points are within tolerance of one shared crossing point, so up to twice it from each other.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from hullcad.network.contacts import Contacts, Segments, candidate_pairs, find_contacts
from hullcad.network.crossings import closest_on_polyline
from hullcad.network.model import Network, Polycurve


def find_intersections(network: Network) -> Network:
    """The network with every untagged crossing found, inserted and tagged on both curves.

    Two polycurves cross wherever they pass within ``network.tolerance`` of each other.
    Crossings already tagged on both curves are kept as they are, so a network whose crossings
    are all tagged comes back equal to itself.

    Examples
    --------
    >>> import numpy as np
    >>> from hullcad.network.model import Network, Polycurve
    >>> a = Polycurve("A", np.array([[0, 0, 0], [2, 0, 0]]), (False,) * 2, ((),) * 2)
    >>> b = Polycurve("B", np.array([[1, -1, 0], [1, 1, 0]]), (False,) * 2, ((),) * 2)
    >>> net = find_intersections(Network((a, b), tolerance=1e-6))
    >>> net["A"].points.tolist(), net["A"].crossings
    ([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]], ((), ('B',), ()))
    """
    curves = network.polycurves
    tol = float(network.tolerance)
    if len(curves) < 2:
        return _rebuilt(network, curves)
    segments = Segments.of(curves)
    seg_i, seg_j = candidate_pairs(segments, tol)
    contacts = find_contacts(segments, seg_i, seg_j, tol)
    if contacts is None:
        return _rebuilt(network, curves)
    return _rebuilt(network, _applied(curves, _edits(curves, segments, contacts, tol), tol))


@dataclass(frozen=True)
class _Edits:
    """Tags on existing vertices and points to insert, one row each, as arrays."""

    tag_curve: np.ndarray  # (k,) curve that gets the tag
    tag_vertex: np.ndarray  # (k,) its vertex
    tag_partner: np.ndarray  # (k,) the curve named by the tag
    ins_curve: np.ndarray  # (m,) curve that gets the point
    ins_segment: np.ndarray  # (m,) local segment the point goes into
    ins_param: np.ndarray  # (m,) where along it, in [0, 1]: the order of points
    ins_point: np.ndarray  # (m, 3)
    ins_partner: np.ndarray  # (m,) the curve named by the new point's tag


def _tag_keys(curves: tuple[Polycurve, ...]) -> tuple[np.ndarray, int]:
    """Sorted ``(curve * n + partner) * width + vertex`` of every tag in the network."""
    index = {c.name: k for k, c in enumerate(curves)}
    width = max(len(c) for c in curves) + 1
    keys = [
        (ci * len(curves) + index[name]) * width + k
        for ci, c in enumerate(curves)
        for k, names in enumerate(c.crossings)
        for name in names
        if name in index
    ]
    return np.unique(np.array(keys, dtype=np.int64)), width


def _tagged_vertex(
    keys: np.ndarray,
    width: int,
    curves: tuple[Polycurve, ...],
    curve: np.ndarray,
    partner: np.ndarray,
    span: np.ndarray,
    near: np.ndarray,
    tol: float,
) -> np.ndarray:
    """A vertex of ``curve`` tagged with ``partner`` on the segments ``span`` (lo..hi), or
    else within ``2 tol`` of the contact's closest point ``near``; -1 if there is none."""
    base = (curve * len(curves) + partner) * width
    left = np.searchsorted(keys, base + span[:, 0], side="left")
    right = np.searchsorted(keys, base + span[:, 1] + 1, side="right")
    found = right > left
    vertex = np.full(len(curve), -1, dtype=np.int64)
    vertex[found] = keys[left[found]] - base[found]
    # a tag of the pair elsewhere may still be this contact, when a curve folds back on
    # itself within tolerance: measure (rare, so one by one)
    first = np.searchsorted(keys, base, side="left")
    last = np.searchsorted(keys, base + width, side="left")
    for k in np.flatnonzero(~found & (last > first)).tolist():
        vertices = keys[first[k] : last[k]] - base[k]
        gaps = np.linalg.norm(curves[curve[k]].points[vertices] - near[k], axis=1)
        if gaps.min() <= 2 * tol:
            vertex[k] = vertices[int(np.argmin(gaps))]
    return vertex


def _edits(
    curves: tuple[Polycurve, ...], segments: Segments, contacts: Contacts, tol: float
) -> _Edits:
    """What to tag and insert for the contacts not already tagged on both curves."""
    ci, cj = segments.curve[contacts.seg_i], segments.curve[contacts.seg_j]
    keys, width = _tag_keys(curves)
    tagged_i = _tagged_vertex(keys, width, curves, ci, cj, contacts.span_i, contacts.point_i, tol)
    tagged_j = _tagged_vertex(keys, width, curves, cj, ci, contacts.span_j, contacts.point_j, tol)

    # Tagged on one curve only (networks built in code): complete it at the tagged vertex,
    # if the other curve passes within tolerance of it; else the tag is some other crossing.
    extra_seg: list[int] = []
    extra_partner: list[int] = []
    extra_point: list[np.ndarray] = []
    for k in np.flatnonzero((tagged_i >= 0) != (tagged_j >= 0)).tolist():
        if tagged_i[k] >= 0:
            own, vertex, other, span = ci[k], tagged_i[k], cj[k], contacts.span_j[k]
        else:
            own, vertex, other, span = cj[k], tagged_j[k], ci[k], contacts.span_i[k]
        at = curves[own].points[vertex]
        lo, hi = int(span[0]), int(span[1])
        dist, local, _ = closest_on_polyline(at, curves[other].points[lo : hi + 2])
        if dist > tol:
            tagged_i[k] = tagged_j[k] = -1
            continue
        extra_seg.append(int(segments.offset[other]) + lo + local)
        extra_partner.append(int(own))
        extra_point.append(at)

    # Tagged on neither curve: the midpoint, or the nearest vertex of the two segments near it.
    new = np.flatnonzero((tagged_i < 0) & (tagged_j < 0))
    si, sj = contacts.seg_i[new], contacts.seg_j[new]
    mid = 0.5 * (contacts.point_i[new] + contacts.point_j[new])
    a_i, a_j = segments.start[si], segments.start[sj]
    ends = np.stack([a_i, segments.end[si], a_j, segments.end[sj]], axis=1)
    gap = np.linalg.norm(ends - mid[:, None, :], axis=2)
    rows = np.arange(len(new))
    nearest = np.argmin(gap, axis=1)
    snap = gap[rows, nearest] <= tol
    point = np.where(snap[:, None], ends[rows, nearest], mid)
    gap = np.linalg.norm(contacts.point_i[new] - contacts.point_j[new], axis=1)
    point, keep = _shared(point, snap, gap, ci[new] * len(curves) + cj[new], tol)
    si, sj, point = si[keep], sj[keep], point[keep]
    seg = np.concatenate([si, sj])
    partner = segments.curve[np.concatenate([sj, si])]
    point = np.concatenate([point, point])
    if extra_seg:
        seg = np.concatenate([seg, np.array(extra_seg, dtype=np.int64)])
        partner = np.concatenate([partner, np.array(extra_partner, dtype=np.int64)])
        point = np.concatenate([point, np.array(extra_point)])

    # Each curve tags its own vertex within tolerance of the point, or takes the point.
    a = segments.start[seg]
    d = segments.delta[seg]
    gap_a = np.linalg.norm(point - a, axis=1)
    gap_b = np.linalg.norm(point - segments.end[seg], axis=1)
    local = segments.local[seg]
    own = segments.curve[seg]
    on_vertex = np.minimum(gap_a, gap_b) <= tol
    vertex = np.where(gap_b < gap_a, local + 1, local)
    dd = np.maximum(np.einsum("ij,ij->i", d, d), np.finfo(float).tiny)
    param = np.clip(np.einsum("ij,ij->i", point - a, d) / dd, 0.0, 1.0)
    put = ~on_vertex
    return _Edits(
        own[on_vertex],
        vertex[on_vertex],
        partner[on_vertex],
        own[put],
        local[put],
        param[put],
        point[put],
        partner[put],
    )


def _shared(
    point: np.ndarray, snap: np.ndarray, gap: np.ndarray, pair: np.ndarray, tol: float
) -> tuple[np.ndarray, np.ndarray]:
    """Crossing points within ``tol`` of each other (three curves meeting, or one curve passing
    a zigzag of another) become one point: an existing vertex if there is one among them, else
    that of the closest contact. Returns the points and which contacts to keep: one per pair of
    curves at each shared point."""
    m = len(point)
    keep = np.ones(m, dtype=bool)
    if m < 2:
        return point, keep
    pairs = cKDTree(point).query_pairs(tol, output_type="ndarray")
    if not len(pairs):
        return point, keep
    graph = coo_matrix((np.ones(len(pairs), dtype=np.int8), (pairs[:, 0], pairs[:, 1])), (m, m))
    _, labels = connected_components(graph, directed=False)
    order = np.lexsort((np.arange(m), gap, ~snap, labels))
    first = order[np.r_[True, labels[order][1:] != labels[order][:-1]]]
    # the best contact of each pair of curves at each shared point
    order = np.lexsort((np.arange(m), gap, ~snap, pair, labels))
    key_l, key_p = labels[order], pair[order]
    keep[:] = False
    keep[order[np.r_[True, (key_l[1:] != key_l[:-1]) | (key_p[1:] != key_p[:-1])]]] = True
    return point[first[labels]], keep


def _applied(curves: tuple[Polycurve, ...], edits: _Edits, tol: float) -> tuple[Polycurve, ...]:
    """The curves with the tags added and the points inserted, in order along each curve."""
    names = [c.name for c in curves]
    rank = np.argsort(np.argsort(np.array(names, dtype=object)))  # tags list names sorted
    # points on one segment within tol of the first of their run share that point
    order = np.lexsort(
        (rank[edits.ins_partner], edits.ins_param, edits.ins_segment, edits.ins_curve)
    )
    curve = edits.ins_curve[order]
    seg = edits.ins_segment[order]
    point = edits.ins_point[order]
    partner = edits.ins_partner[order]
    head = _heads(curve, seg, point, tol)

    # the tags of each kept point, and the tags added to existing vertices
    heads, head_tags = _grouped_names(head, partner, rank, names)
    width = max(len(c) for c in curves) + 1
    tag_keys, vertex_tags = _grouped_names(
        edits.tag_curve * width + edits.tag_vertex, edits.tag_partner, rank, names
    )
    tag_curve = tag_keys // width
    tag_vertex = (tag_keys % width).tolist()

    out = list(curves)
    kept = curve[heads]
    for c in sorted(set(tag_curve.tolist()) | set(kept.tolist())):
        lo, hi = np.searchsorted(kept, c, "left"), np.searchsorted(kept, c, "right")
        tlo, thi = np.searchsorted(tag_curve, c, "left"), np.searchsorted(tag_curve, c, "right")
        mine = heads[lo:hi]
        out[c] = _with_edits(
            curves[c],
            seg[mine],
            point[mine],
            head_tags[lo:hi],
            dict(zip(tag_vertex[tlo:thi], vertex_tags[tlo:thi], strict=True)),
        )
    return tuple(out)


def _heads(curve: np.ndarray, seg: np.ndarray, point: np.ndarray, tol: float) -> np.ndarray:
    """For sorted insertions, the index of the one each joins (itself if it starts a point)."""
    m = len(curve)
    head = np.arange(m)
    if m < 2:
        return head
    close = (
        (curve[1:] == curve[:-1])
        & (seg[1:] == seg[:-1])
        & (np.linalg.norm(point[1:] - point[:-1], axis=1) <= tol)
    )
    run = np.cumsum(np.r_[True, ~close]) - 1  # runs of points each close to the one before
    first = np.flatnonzero(np.r_[True, ~close])
    head = first[run]
    # a run of 3 or more may be longer than tol: measure each from its head, in order
    size = np.bincount(run)
    for r in np.flatnonzero(size >= 3):
        start = first[r]
        current = start
        for k in range(start + 1, start + size[r]):
            if np.linalg.norm(point[k] - point[current]) > tol:
                current = k
            head[k] = current
    return head


def _grouped_names(
    key: np.ndarray, partner: np.ndarray, rank: np.ndarray, names: list[str]
) -> tuple[np.ndarray, list[tuple[str, ...]]]:
    """The distinct keys, sorted, and for each the sorted distinct names of its partners."""
    if not len(key):
        return key, []
    order = np.lexsort((rank[partner], key))
    key, partner = key[order], partner[order]
    fresh = np.r_[True, (key[1:] != key[:-1]) | (partner[1:] != partner[:-1])]
    key, partner = key[fresh], partner[fresh]
    starts = np.flatnonzero(np.r_[True, key[1:] != key[:-1]])
    sizes = np.diff(np.r_[starts, len(key)])
    single = [(name,) for name in names]
    out = [single[p] for p in partner[starts].tolist()]
    for g in np.flatnonzero(sizes > 1).tolist():
        s = starts[g]
        out[g] = tuple(names[p] for p in partner[s : s + sizes[g]].tolist())
    return key[starts], out


def _with_edits(
    curve: Polycurve,
    seg: np.ndarray,
    point: np.ndarray,
    tags: list[tuple[str, ...]],
    vertex_tags: dict[int, tuple[str, ...]],
) -> Polycurve:
    """``curve`` with points inserted after vertices ``seg`` (sorted) and tags added."""
    n, m = len(curve), len(seg)
    old_at = np.arange(n) + np.searchsorted(seg, np.arange(n), side="left")
    new_at = seg + 1 + np.arange(m)
    points = np.empty((n + m, 3))
    points[old_at] = curve.points
    points[new_at] = point
    knuckles = np.zeros(n + m, dtype=bool)
    knuckles[old_at] = curve.knuckles
    crossings: list[tuple[str, ...]] = [()] * (n + m)
    lines = [0] * (n + m)
    for k, (at, x, line) in enumerate(
        zip(old_at.tolist(), curve.crossings, curve.point_lines, strict=True)
    ):
        extra = vertex_tags.get(k)
        crossings[at] = x + tuple(t for t in extra if t not in x) if extra else x
        lines[at] = line
    for at, s, x in zip(new_at.tolist(), seg.tolist(), tags, strict=True):
        crossings[at] = x
        lines[at] = curve.point_lines[s]
    return curve.with_points(points, tuple(knuckles.tolist()), tuple(crossings), tuple(lines))


def _rebuilt(network: Network, curves: tuple[Polycurve, ...]) -> Network:
    return Network(
        tuple(curves), units=network.units, tolerance=network.tolerance, source=network.source
    )


def untagged_crossings(network: Network) -> list[tuple[int, int, np.ndarray]]:
    """Places where two polycurves pass within tolerance of each other with the crossing
    tagged on neither and no node of both there: (curve, other curve, point) each. The graph
    does not see such a crossing, so the faces around it would come out wrong."""
    curves = network.polycurves
    tol = float(network.tolerance)
    if len(curves) < 2:
        return []
    segments = Segments.of(curves)
    seg_i, seg_j = candidate_pairs(segments, tol)
    contacts = find_contacts(segments, seg_i, seg_j, tol)
    if contacts is None:
        return []
    ci, cj = segments.curve[contacts.seg_i], segments.curve[contacts.seg_j]
    keys, width = _tag_keys(curves)
    tagged_i = _tagged_vertex(keys, width, curves, ci, cj, contacts.span_i, contacts.point_i, tol)
    tagged_j = _tagged_vertex(keys, width, curves, cj, ci, contacts.span_j, contacts.point_j, tol)
    nodes = [_node_points(c) for c in curves]
    out = []
    for k in np.flatnonzero((tagged_i < 0) & (tagged_j < 0)).tolist():
        a, b = int(ci[k]), int(cj[k])
        p = 0.5 * (contacts.point_i[k] + contacts.point_j[k])
        near_a = np.linalg.norm(nodes[a] - p, axis=1).min() <= tol
        near_b = np.linalg.norm(nodes[b] - p, axis=1).min() <= tol
        if near_a and near_b:
            continue  # both curves have a node there: the graph merges them
        out.append((a, b, p))
    return out


def _node_points(curve: Polycurve) -> np.ndarray:
    """The points of a polycurve that become graph nodes: ends, knuckles, tagged points."""
    last = len(curve) - 1
    keep = [
        i for i in range(len(curve)) if i in (0, last) or curve.knuckles[i] or curve.crossings[i]
    ]
    return curve.points[keep]
