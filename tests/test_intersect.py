"""find_intersections: untagged crossings found geometrically, tagged on both curves."""

from __future__ import annotations

import time
from itertools import combinations

import numpy as np
import pytest
from test_reader import EXAMPLE  # tests/ is on sys.path under pytest

from hullcad.network.contacts import closest_points
from hullcad.network.hcn import format_hcn, parse_hcn
from hullcad.network.intersect import find_intersections
from hullcad.network.model import Network, Polycurve


def curve(name: str, points: object, chine: bool = False) -> Polycurve:
    pts = np.asarray(points, dtype=float)
    return Polycurve(name, pts, (False,) * len(pts), ((),) * len(pts), chine=chine)


def untagged(net: Network) -> Network:
    bare = tuple(
        c.with_points(c.points, c.knuckles, ((),) * len(c), c.point_lines) for c in net.polycurves
    )
    return Network(bare, units=net.units, tolerance=net.tolerance, source=net.source)


def sheet(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """A bilinear sheet: straight along x and along y, so grid polylines meet exactly."""
    return 0.02 * x + 0.1 * y + 0.01 * x * y


def grid(nx: int, ny: int, points: int = 7) -> Network:
    """Waterlines W* along x and stations S* along y, crossing between their points."""
    curves = []
    for k, y in enumerate(np.linspace(0.13, 1.87, nx)):
        x = np.linspace(0.0, 3.0, points)
        curves.append(curve(f"W{k}", np.c_[x, np.full(points, y), sheet(x, y)]))
    for k, x in enumerate(np.linspace(0.21, 2.93, ny)):
        y = np.linspace(0.0, 2.0, points)
        curves.append(curve(f"S{k}", np.c_[np.full(points, x), y, sheet(x, y)]))
    return Network(tuple(curves), tolerance=1e-4)


def assert_well_formed(net: Network) -> None:
    """Both sides tagged within tolerance, no repeated points, and the file reads back."""
    for c in net.polycurves:
        steps = np.linalg.norm(np.diff(c.points, axis=0), axis=1)
        assert steps.min() > net.tolerance, c.name
        for i, names in enumerate(c.crossings):
            for other in names:
                back = [j for j, x in enumerate(net[other].crossings) if c.name in x]
                gaps = np.linalg.norm(net[other].points[back] - c.points[i], axis=1)
                assert len(back) and gaps.min() <= net.tolerance, (c.name, i, other)
    assert parse_hcn(format_hcn(net)) == net


def test_grid_gets_all_its_crossings() -> None:
    net = grid(4, 5)
    found = find_intersections(net)
    assert found is not net
    assert found.names == net.names
    assert found.point_count == net.point_count + 2 * 4 * 5
    for w in (c for c in found.polycurves if c.name.startswith("W")):
        assert [x for x in w.crossings if x] == [(f"S{k}",) for k in range(5)]
        tagged = w.points[[i for i, x in enumerate(w.crossings) if x]]
        np.testing.assert_allclose(tagged[:, 0], np.linspace(0.21, 2.93, 5), atol=1e-12)
        np.testing.assert_allclose(tagged[:, 2], sheet(tagged[:, 0], tagged[:, 1]), atol=1e-12)
    for s in (c for c in found.polycurves if c.name.startswith("S")):
        assert [x for x in s.crossings if x] == [(f"W{k}",) for k in range(4)]
        assert np.all(np.diff(s.points[:, 1]) > 0)  # point order kept
    assert_well_formed(found)


def test_found_crossings_are_shared_points() -> None:
    found = find_intersections(grid(3, 3))
    for c in found.polycurves:
        for i, names in enumerate(c.crossings):
            for other in names:
                partner = found[other]
                (j,) = [j for j, x in enumerate(partner.crossings) if c.name in x]
                np.testing.assert_array_equal(partner.points[j], c.points[i])


def test_idempotent_and_deterministic() -> None:
    once = find_intersections(grid(4, 6))
    assert find_intersections(once) == once
    assert find_intersections(grid(4, 6)) == once
    # the order of the curves changes only that order (and the last bit of a midpoint)
    flipped = Network(tuple(reversed(grid(4, 6).polycurves)), tolerance=1e-4)
    again = find_intersections(flipped)
    for c in again.polycurves:
        assert c.crossings == once[c.name].crossings
        np.testing.assert_allclose(c.points, once[c.name].points, rtol=0, atol=1e-15)


def test_tagged_network_is_unchanged() -> None:
    example = parse_hcn(EXAMPLE, "example.hcn")
    assert find_intersections(example) == example


def test_untagged_example_gets_its_tags_back() -> None:
    example = parse_hcn(EXAMPLE, "example.hcn")
    found = find_intersections(untagged(example))
    assert found == example  # same points, same tags: all crossings were at shared points
    assert found["M"].chine


def test_crossings_at_vertices_tag_the_vertices() -> None:
    a = curve("A", [[0, 0, 0], [1, 0, 0], [2, 0, 0]])
    b = curve("B", [[1, -1, 0], [1, 0, 0], [1, 1, 0]])  # through A's vertex, at its own
    c = curve("C", [[1.5, -1, 0], [1.5, 0.00002, 0], [1.5, 1, 0]])  # a vertex near A's segment
    found = find_intersections(Network((a, b, c), tolerance=1e-4))
    assert found["B"] == b.with_points(b.points, b.knuckles, ((), ("A",), ()), b.point_lines)
    assert found["C"].crossings == ((), ("A",), ())
    np.testing.assert_array_equal(found["C"].points, c.points)
    # A takes C's vertex itself: the nearest vertex within tolerance of the midpoint
    np.testing.assert_array_equal(found["A"].points[2], [1.5, 0.00002, 0])
    assert found["A"].crossings == ((), ("B",), ("C",), ())
    assert_well_formed(found)


def test_t_junction_is_found() -> None:
    m = curve("M", [[0, 1, 0], [1, 1, 0.1], [2, 1, 0.2]])
    t = curve("T", [[1.4, 2, 0.14], [1.4, 1.5, 0.14], [1.4, 1, 0.14]])  # ends on M's segment
    found = find_intersections(Network((m, t), tolerance=1e-6))
    assert found["T"].crossings == ((), (), ("M",))
    np.testing.assert_array_equal(found["T"].points, t.points)
    mm = found["M"]
    assert mm.crossings == ((), (), ("T",), ())
    np.testing.assert_allclose(mm.points[2], [1.4, 1, 0.14], atol=1e-12)
    assert_well_formed(found)


def test_ends_touching_ends_and_chines() -> None:
    a = curve("A", [[0, 0, 0], [1, 0, 0]], chine=True)
    b = curve("B", [[1, 0, 0], [1, 1, 0]])
    found = find_intersections(Network((a, b), tolerance=1e-6))
    assert found["A"].crossings == ((), ("B",))
    assert found["B"].crossings == (("A",), ())
    assert found["A"].chine and not found["B"].chine


def test_near_miss_within_tolerance_only() -> None:
    tol = 1e-3
    a = curve("A", [[0, 0, 0], [2, 0, 0]])
    near = curve("N", [[0.5, -1, 0.0005], [0.5, 1, 0.0005]])  # passes 0.5 tol above A
    far = curve("F", [[1.5, -1, 0.002], [1.5, 1, 0.002]])  # passes 2 tol above A
    found = find_intersections(Network((a, near, far), tolerance=tol))
    assert found["F"] == far
    assert found["A"].crossings == ((), ("N",), ())
    # the crossing point is the midpoint of the two closest points
    np.testing.assert_allclose(found["A"].points[1], [0.5, 0, 0.00025])
    np.testing.assert_allclose(found["N"].points[1], [0.5, 0, 0.00025])


def test_three_curves_through_one_point() -> None:
    a = curve("A", [[-1, 0, 0], [1, 0, 0]])
    b = curve("B", [[0, -1, 0], [0, 1, 0]])
    c = curve("C", [[-1, -1, 0], [1, 1, 0]])
    found = find_intersections(Network((a, b, c), tolerance=1e-6))
    for name, others in (("A", ("B", "C")), ("B", ("A", "C")), ("C", ("A", "B"))):
        assert found[name].crossings == ((), others, ()), name
        np.testing.assert_allclose(found[name].points[1], [0, 0, 0], atol=1e-15)
    assert_well_formed(found)


def test_a_curve_crossed_twice_by_another() -> None:
    a = curve("A", [[0, 0, 0], [4, 0, 0]])
    u = curve("U", [[1, 1, 0], [1, -1, 0], [3, -1, 0], [3, 1, 0]])
    found = find_intersections(Network((a, u), tolerance=1e-6))
    np.testing.assert_allclose(found["A"].points[:, 0], [0, 1, 3, 4])
    assert found["A"].crossings == ((), ("U",), ("U",), ())
    assert [x for x in found["U"].crossings] == [(), ("A",), (), (), ("A",), ()]


def test_a_fold_crosses_twice_on_neighbouring_segments() -> None:
    a = curve("A", [[0, 0, 0], [2, 0, 0]])
    v = curve("V", [[0.9, 1, 0], [1.0, -1, 0], [1.1, 1, 0]])
    found = find_intersections(Network((a, v), tolerance=1e-3))
    np.testing.assert_allclose(found["A"].points[:, 0], [0, 0.95, 1.05, 2])
    assert found["A"].crossings == ((), ("V",), ("V",), ())
    assert found["V"].crossings == ((), ("A",), (), ("A",), ())


def test_a_shallow_crossing_is_one_crossing() -> None:
    """B crosses A at 1e-4 rad: within tolerance all along, one contact, one crossing."""
    x = np.arange(11.0)
    a = curve("A", np.c_[x, np.zeros(11), np.zeros(11)])
    xb = np.arange(10) + 0.5
    b = curve("B", np.c_[xb, 1e-4 * (xb - 5), np.zeros(10)])
    found = find_intersections(Network((a, b), tolerance=1e-3))
    assert [i for i, x in enumerate(found["A"].crossings) if x] == [5]  # A's vertex at x = 5
    assert [x for x in found["B"].crossings if x] == [("A",)]
    np.testing.assert_allclose(found["B"].points[5], [5, 0, 0])


def test_one_sided_tag_in_code_is_completed() -> None:
    a = curve("A", [[0, 0, 0], [2, 0, 0]])
    b = curve("B", [[1, -1, 0], [1, 0, 0], [1, 1, 0]])
    b = b.with_points(b.points, b.knuckles, ((), ("A",), ()), b.point_lines)
    found = find_intersections(Network((a, b), tolerance=1e-6))
    assert found["B"] == b
    assert found["A"].crossings == ((), ("B",), ())
    np.testing.assert_array_equal(found["A"].points[1], [1, 0, 0])


def test_knuckles_and_lines_are_kept() -> None:
    a = Polycurve(
        "A",
        np.array([[0, 0, 0], [1, 0, 0.5], [2, 0, 0]]),
        (False, True, False),
        ((),) * 3,
        line=3,
        point_lines=(4, 5, 6),
    )
    b = curve("B", [[0.5, -1, 0.25], [0.5, 1, 0.25]])
    found = find_intersections(Network((a, b), tolerance=1e-6))["A"]
    assert found.knuckles == (False, False, True, False)
    assert found.point_lines == (4, 4, 5, 6)
    assert found.line == 3


def test_closest_points_of_segments() -> None:
    p1 = np.array([[0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0]], dtype=float)
    d1 = np.array([[2, 0, 0], [2, 0, 0], [2, 0, 0], [1, 0, 0]], dtype=float)
    p2 = np.array([[1, -1, 1], [3, 1, 0], [0.5, 1, 0], [3, 0, 0]], dtype=float)
    d2 = np.array([[0, 2, 0], [0, 1, 0], [1, 0, 0], [1, 0, 0]], dtype=float)
    x1, x2, gap = closest_points(p1, d1, p2, d2)
    np.testing.assert_allclose(gap, [1, np.sqrt(2), 1, 2])
    np.testing.assert_allclose(x1[0], [1, 0, 0])
    np.testing.assert_allclose(x2[0], [1, 0, 1])
    np.testing.assert_allclose(x1[1], [2, 0, 0])
    np.testing.assert_allclose(x2[1], [3, 1, 0])
    np.testing.assert_allclose(x1[3], [1, 0, 0])  # collinear, apart
    np.testing.assert_allclose(x2[3], [3, 0, 0])


def _brute_pairs(net: Network) -> set[tuple[str, str]]:
    pairs = set()
    for a, b in combinations(net.polycurves, 2):
        i, j = np.meshgrid(np.arange(len(a) - 1), np.arange(len(b) - 1), indexing="ij")
        i, j = i.ravel(), j.ravel()
        pa, pb = a.points, b.points
        _, _, gap = closest_points(pa[i], pa[i + 1] - pa[i], pb[j], pb[j + 1] - pb[j])
        if gap.min() <= net.tolerance:
            pairs.add(tuple(sorted((a.name, b.name))))
    return pairs


@pytest.mark.parametrize("seed", range(12))
def test_no_contact_is_missed(seed: int) -> None:
    """Random wiggly curves (flat ones cross a lot): every pair of curves that comes within
    tolerance, by brute force over all pairs of segments, is tagged, and no other pair."""
    rng = np.random.default_rng(seed)
    curves = []
    for k in range(14):
        start = rng.uniform(0, 1, 3)
        steps = rng.normal(0, 0.15, (int(rng.integers(1, 12)), 3))
        if seed % 2:
            start[2] = steps[:, 2] = 0.0
        size = np.linalg.norm(steps, axis=1, keepdims=True)
        steps *= np.maximum(size, 0.05) / size  # never a repeated point
        for i in range(1, len(steps)):  # turns below 90 degrees: never doubling back
            if steps[i] @ steps[i - 1] < 0:
                steps[i] = -steps[i]
        curves.append(curve(f"C{k}", np.vstack([start, start + np.cumsum(steps, axis=0)])))
    net = Network(tuple(curves), tolerance=float(rng.choice([1e-3, 1e-2])))
    found = find_intersections(net)
    tagged = {
        tuple(sorted((c.name, other)))
        for c in found.polycurves
        for names in c.crossings
        for other in names
    }
    assert tagged == _brute_pairs(net)
    assert_well_formed(found)
    assert find_intersections(found) == found


def test_two_thousand_curves_are_fast() -> None:
    """2000 curves of 30 points: 40 patches of 25 x 25 crossing curves on one sheet."""
    curves = []
    for patch in range(40):
        x0, y0 = 4.0 * (patch % 8), 4.0 * (patch // 8)
        for k in range(25):
            t = np.linspace(0, 3, 30)
            y = y0 + 0.05 + 0.115 * k
            x = x0 + 0.05 + 0.115 * k
            curves.append(curve(f"W{patch}.{k}", np.c_[x0 + t, np.full(30, y), sheet(x0 + t, y)]))
            curves.append(curve(f"S{patch}.{k}", np.c_[np.full(30, x), y0 + t, sheet(x, y0 + t)]))
    net = Network(tuple(curves), tolerance=1e-5)
    begin = time.perf_counter()
    found = find_intersections(net)
    elapsed = time.perf_counter() - begin
    assert found.point_count == net.point_count + 2 * 40 * 25 * 25
    assert elapsed < 10.0, elapsed
