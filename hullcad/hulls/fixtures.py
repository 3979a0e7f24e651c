"""Write the fixtures: the hulls' lines plans (and the tiny networks) as ``.hcn`` files.

Deterministic: the same code and libraries write the same bytes.
"""

from __future__ import annotations

import argparse
import shutil
import textwrap
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np

from hullcad.hulls import hull as hull_form
from hullcad.hulls.curves import Curve, s_field, x_field, y_field, z_field
from hullcad.hulls.forms import Array
from hullcad.hulls.library import (
    type_a_curves,
    type_a_hull,
    type_a_plus_curves,
    type_b_curves,
    type_b_hull,
    type_c_curves,
    type_c_hull,
    wigley_curves,
    wigley_hull,
)
from hullcad.hulls.plan import SAMPLE_FIT, TOLERANCE, LinesPlan, build, gap_count, locate, network
from hullcad.hulls.tiny import tiny_networks
from hullcad.hulls.trace import trace
from hullcad.network.io import read_network, write_network
from hullcad.network.model import Network, Polycurve

SCRIPT = "scripts/make_fixtures.py"
#: the repository holding fixtures/ and hullcad/data/
ROOT = Path(__file__).resolve().parents[2]


# ---------------------------------------------------------------------------------------------
# Writing and checking the fixtures

TITLES = {
    "type_a": "Type A: a 24 m hard-chine workboat half hull with one chine (CH1) and one knuckle "
    "line (KN1), vertical transom, raked stem.",
    "type_a_plus": "Type A+: the Type A hull and all its curves (same names, same points) with "
    "half and quarter stations, waterlines and buttocks between them.",
    "wigley": "Wigley hull: y = B/2 (1 - (2x/L)^2) (1 - (z/T)^2), L = 100 m, B = 10 m, "
    "T = 6.25 m, below the waterline z = 0 (the sheer); smooth, no chines.",
    "type_b": "Type B: a 100 m multi-chine ship, bow to stern: bilge chines CH1, CH2, knuckle "
    "line KN1, a bulbous bow (stations through it split in pieces a, b) and a cruiser stern.",
    "type_c": "Type C: the aft body of an 80 m vessel, transom to midships (x = 36 m): raked "
    "transom, a skeg (root SKEG fairs into the keel at x = 21.8 m), bilge chine CH1, "
    "knuckle lines KN1, KN2.",
}


def node_stats(net: Network) -> tuple[int, int, int, float]:
    """Faces (E - V + 1 on a disk), edges, nodes and the shortest edge chord of a network.

    Nodes are curve ends, tagged crossings and knuckles, matched by their exact coordinates.
    """
    nodes: set[tuple[float, ...]] = set()
    edges, closest = 0, np.inf
    for c in net.polycurves:
        at = [i for i in range(len(c)) if c.crossings[i] or c.knuckles[i] or i in (0, len(c) - 1)]
        nodes.update(tuple(c.points[i]) for i in at)
        edges += len(at) - 1
        closest = min(closest, float(np.linalg.norm(np.diff(c.points[at], axis=0), axis=1).min()))
    return edges - len(nodes) + 1, edges, len(nodes), closest


def _pick(arc: Array, n: int) -> list[int]:
    """Indices into the inner points of a gap (arc lengths ``arc``, ends included): n of them,
    each the nearest free one to its share of the arc length."""
    inner = list(range(1, len(arc) - 1))
    chosen: list[int] = []
    for j in range(1, n + 1):
        room = inner[len(chosen) :] if not chosen else [i for i in inner if i > chosen[-1]]
        room = room[: len(room) - (n - j)]
        target = arc[-1] * j / (n + 1)
        chosen.append(min(room, key=lambda i: (abs(arc[i] - target), i)))
    return chosen


def coarsen(fine: Network, names: set[str], knuckles: set[str], spacing: float) -> Network:
    """The network of the polycurves ``names`` alone, its points a subset of ``fine``'s: the
    crossings among them and 2 to 4 of the fine points between each two."""
    out = []
    for c in fine.polycurves:
        if c.name not in names:
            continue
        tags = [tuple(n for n in x if n in names) for x in c.crossings]
        at = [i for i, t in enumerate(tags) if t or i in (0, len(c) - 1)]
        keep = [at[0]]
        for i0, i1 in zip(at[:-1], at[1:], strict=True):
            seg = c.points[i0 : i1 + 1]
            arc = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(seg, axis=0), axis=1))]
            n = min(gap_count(arc[-1], spacing), i1 - i0 - 1)
            keep += [i0 + k for k in _pick(arc, n)] + [i1]
        out.append(
            Polycurve(
                name=c.name,
                points=c.points[keep],
                knuckles=tuple(any(n in knuckles for n in tags[i]) for i in keep),
                crossings=tuple(tags[i] for i in keep),
                chine=c.chine,
            )
        )
    return Network(polycurves=tuple(out), units="M", tolerance=TOLERANCE)


def hull_fixtures() -> dict[str, tuple[Network, list[str]]]:
    """The parametric hulls' networks and header lines; type_a is taken from type_a_plus.
    type_a_plus and Wigley are sampled to SAMPLE_FIT; type_b's and type_c's fits cannot
    follow curves that dense yet (type_c's shell strays 4.5 mm from one, type_b takes 133 s
    to convert instead of 48), so they keep 2 to 4 points between nodes."""
    plus = build(replace(hull_form("type_a_plus"), sample_fit=SAMPLE_FIT), type_a_plus_curves())
    coarse = type_a_curves()
    names = {t.name for c in (*type_a_hull().edge_curves, *coarse) for t in trace(plus.hull, c)}
    knuckles = {n for n in names if plus.pieces[n].curve.knuckle}
    type_a = coarsen(network(plus), names, knuckles, type_a_hull().spacing)
    out = {
        "type_a": (_same_faces(type_a, locate(type_a_hull(), coarse)), legend(coarse)),
        "type_a_plus": (_same_faces(network(plus), plus), legend(plus.curves)),
    }
    for name, hull, curves in (
        ("wigley", replace(wigley_hull(), sample_fit=SAMPLE_FIT), wigley_curves()),
        ("type_b", type_b_hull(), type_b_curves()),
        ("type_c", type_c_hull(), type_c_curves()),
    ):
        plan = build(hull, curves)
        out[name] = (_same_faces(network(plan), plan), legend(plan.curves))
    return out


def _same_faces(net: Network, plan: LinesPlan) -> Network:
    """``net``, checked to have the faces of the plan it was traced from."""
    if node_stats(net)[0] != plan.face_count:
        raise ValueError(f"{plan.hull.name}: {node_stats(net)[0]} faces, {plan.face_count} traced")
    return net


def legend(curves: Sequence[Curve]) -> list[str]:
    """Header lines: the level of every curve, family by family."""
    fields = (
        (x_field, "stations, x"),
        (z_field, "waterlines, z"),
        (y_field, "buttocks, y"),
        (s_field, "girth, s"),
    )
    out = []
    for f, what in fields:
        family = [c for c in curves if c.field is f]
        if family:
            text = ", ".join(f"{c.name} {c.level:.6g}" for c in family)
            out += textwrap.wrap(f"{what}: {text}", 96, subsequent_indent="  ")
    return out


def count_faces(path: Path) -> int | None:
    """Faces found by hullcad's face finder, or None where it is not available."""
    try:
        from hullcad.network.faces import find_faces
        from hullcad.network.graph import build_graph
    except ImportError:
        return None
    return len(find_faces(build_graph(read_network(path))).faces)


def write_fixture(path: Path, net: Network, lines: list[str]) -> int:
    """Write ``net`` with a header, read it back (validating) and check its faces; their count."""
    faces, edges, nodes, closest = node_stats(net)
    count = f"E - V + 1 = {edges} - {nodes} + 1; nodes at least {closest:.3f} m apart"
    header = "\n".join([*lines, f"faces: {faces} ({count})", f"(generated by {SCRIPT})"])
    write_network(net, path, header=header)
    found = count_faces(path)
    if found is not None and found != faces:
        raise ValueError(f"{path.name}: {found} faces found, {faces} expected")
    return faces


def main(argv: Sequence[str] | None = None, root: Path = ROOT) -> int:
    """Write every fixture to ``--out`` (default fixtures/ of the repository ``root``; there
    type_a also goes to hullcad/data/)."""
    default = root / "fixtures"
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=default, help="output directory")
    out = parser.parse_args(argv).out
    out.mkdir(parents=True, exist_ok=True)
    for name, (net, lines) in hull_fixtures().items():
        faces = write_fixture(out / f"{name}.hcn", net, [*textwrap.wrap(TITLES[name], 96), *lines])
        print(f"{name}: {faces} faces, {len(net.polycurves)} polycurves")
    for name, (net, text, expected) in tiny_networks().items():
        faces = write_fixture(out / f"{name}.hcn", net, [f"{name}: {text}."])
        if faces != expected:
            raise ValueError(f"{name}: {faces} faces, {expected} meant")
        print(f"{name}: {faces} faces")
    if out.resolve() == default.resolve():
        shutil.copyfile(out / "type_a.hcn", root / "hullcad" / "data" / "type_a.hcn")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
