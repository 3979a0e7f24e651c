"""Units and tolerances in one place, passed along the pipeline, never module globals."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

Unit = Literal["M", "MM", "FT", "IN"]

#: millimetres in one model unit (the foot and the inch are the international ones, exact)
MM_PER_UNIT: dict[str, float] = {"M": 1000.0, "MM": 1.0, "FT": 304.8, "IN": 25.4}
#: the units in words, for messages: "M, MM, FT or IN"
UNIT_NAMES = ", ".join(list(MM_PER_UNIT)[:-1]) + " or " + list(MM_PER_UNIT)[-1]


def mm_per_unit(units: str) -> float:
    """Millimetres in one model unit: ``"M"``, ``"MM"``, ``"FT"`` or ``"IN"`` (any case)."""
    try:
        return MM_PER_UNIT[units.upper()]
    except KeyError:
        raise ValueError(f"units must be {UNIT_NAMES}, not {units!r}") from None


def unit_scale(source: str, target: str) -> float:
    """The factor that turns a length in ``source`` units into ``target`` units."""
    return MM_PER_UNIT[source] / MM_PER_UNIT[target]


#: Default point-matching distance, as a fraction of the bounding-box diagonal.
DEFAULT_RELATIVE_TOLERANCE = 1e-6
#: imported curves: the default point-matching distance, as a fraction of the bbox diagonal
IMPORT_RELATIVE_TOLERANCE = 1e-5
#: imported curves are sampled so that each chord strays at most this fraction of the
#: tolerance from the curve (two crossing curves' polylines then pass within the tolerance)
SAMPLE_SAG = 0.25
#: ... and turns the tangent by at most this (degrees)
SAMPLE_TURN_DEG = 5.0
#: a tangent that turns by more than this at a break of an imported curve is a knuckle
KNUCKLE_DEG = 2.0
#: a hull surface's faces meeting at more than this make a knuckle line when it is sliced
SLICE_KNUCKLE_DEG = 10.0
#: a sliced curve's chord strays from it by at most this share of the hull's length
SLICE_CHORD_SHARE = 5e-5
#: samples closer than this share of the length to a crossing along a sliced curve are dropped
SLICE_GAP_SHARE = 5e-4
#: a hull surface's faces are sewn across gaps up to this share of its box's diagonal
HULL_SEW_SHARE = 1e-4
#: patches must meet every network point this closely (mm)
FIT_MM = 0.5
#: the G1 angle allowed across smooth shared sides (degrees)
G1_DEG = 0.5
#: shared sides must coincide within this (mm; the strict gate)
GAP_MM = 1e-4
#: fits aim at this share of FIT_MM, so that the check's margin is kept
FIT_AIM = 0.4
#: a patch is refitted along a smooth seam until it is within this of the seam's normal
#: field (degrees): below half of G1_DEG, so that the two patches meet within G1_DEG
FIELD_DEG = 0.4 * G1_DEG
#: at a singular node (smooth seams meeting where the network's curves span no tangent
#: plane, so no surface is G1 there) the patches turn to each other within this share of
#: the seam's first network edge, and the G1 checks leave that reach out (a file checked
#: without its network: this share of the shared edge, which holds the first network edge)
SINGULAR_REACH = 0.02
#: sewing tolerance of a conversion: this share of the bounding-box diagonal, at least
#: SEW_FLOOR (model units)
SEW_SHARE = 1e-7
SEW_FLOOR = 1e-9
#: the pdq gate's limits (a looser data-quality profile than the strict gate's)
PDQ_GAP_MM = 0.01
PDQ_G1_DEG = 3.0
#: the file check sews faces closer than this along an edge (mm), healing nothing
CHECK_SEW_MM = 1e-3
#: the file check's flaws (mm): edges shorter than TINY_EDGE_MM are tiny, faces with
#: 2 x area / perimeter below NARROW_MM narrow, and below ZERO_AREA_MM2 of area degenerate
TINY_EDGE_MM = 0.01
NARROW_MM = 0.01
ZERO_AREA_MM2 = 1e-4
#: coordinates of a network must lie within this many metres of the origin (1000 km, in any
#: UNITS): no ship is 1 km long, and up to 1e6 m a double still resolves 2e-7 mm, far below
#: the checker's 1e-4 mm gap gate; beyond it squares and products head for overflow (1e300)
MAX_COORDINATE_M = 1.0e6
#: network files (.hcn, .json) are read up to this many bytes (64 MiB, about 1.5 million
#: points): anything larger, or an endless stream such as /dev/zero, is refused before parsing
MAX_NETWORK_BYTES = 64 * 2**20
#: and hold at most this many points: short lines ("0 0 0") would otherwise make 11 million
#: of them from 64 MiB, and 4 GB of Python objects (a network of 200k points is already big)
MAX_NETWORK_POINTS = 2_000_000

#: poles one patch may have (u times v): its fit adds no knots beyond them, and a patch
#: that still misses its points or its seams' normals is named in the report (the most a
#: fixture's patch takes is 13,801, type_b's; a public lines plan of 31 stations, 42,460);
#: SOLVE_MB bounds the memory of its solve whatever the shape
PATCH_POLES = 100_000
#: a region's patch meets FIT_MM with at most this many poles, else the layout is solved
#: again without that region (``convert --max-poles``)
REGION_POLES = 4000
#: memory (MB) one patch's least-squares solve may take: its banded Cholesky factor
SOLVE_MB = 512
#: poles a patch may have at all, unfitted (its sides' own, when they alone exceed
#: PATCH_POLES): beyond, the conversion stops with one line (48 MB of poles)
NET_POLES = 2_000_000
#: seconds the exact layout search runs by default before it returns its best layout and
#: its bound (``--time-limit``)
TIME_LIMIT_S = 30.0
#: patches one conversion makes at most: beyond, it stops with one line before surfacing
#: (a layout this large means the curves did not merge: every polycurve its own piece)
MAX_PATCHES = 10_000
#: a shell may leave the lines' envelope (below their lowest point, beyond their largest
#: half-breadth, across the centre plane) by this much at most (mm)
ENVELOPE_MM = 0.01
#: and above its highest point, aft or forward of its ends by this share of the box's
#: diagonal at most (a patch may round a stem or a sheer a little; one that leaves the box
#: by metres is not the hull)
ENVELOPE_ENDS_SHARE = 1e-3
#: patch sides keep within this of the designer's interpolating splines (mm): knots the
#: interpolant has at every point are removed while it holds (the sides' poles are rows of
#: both patches they bound)
LEAN_MM = 0.05
#: with a network, a free edge this close to the open-boundary curves (the designer's) is on
#: the open boundary: patch sides are lean curves within LEAN_MM of them
BOUNDARY_MM = max(1e-3, 2.0 * LEAN_MM)
#: with a network, a shell edge this close to (and along) a network edge lies on it (mm)
ON_NETWORK_MM = max(0.01, 2.0 * LEAN_MM)
#: without a network, a free edge with another free edge this close alongside is a gap (mm)
ALONGSIDE_MM = 1.0
#: without a network, a shared edge whose normals turn by more than this (the median along
#: it, so that a local defect does not make a smooth edge a chine) is a chine or knuckle
SHARP_DEG = 20.0
#: a designed sharp stretch lies along an edge when its three points are this close (mm)
ON_EDGE_MM = 0.01


def max_coordinate(units: str) -> float:
    """The coordinate bound :data:`MAX_COORDINATE_M` in model ``units``."""
    return MAX_COORDINATE_M * 1000.0 / MM_PER_UNIT[units]


@dataclass(frozen=True)
class Tolerances:
    """The distances every stage compares against, in model units unless named ``_mm``."""

    units: Unit = "M"
    #: two points closer than this are one (the network's TOLERANCE)
    point: float = 1e-6
    #: shared sides must coincide within this (strict gate of the checker)
    gap_mm: float = GAP_MM
    #: tangent-plane angle allowed across smooth shared sides
    g1_deg: float = G1_DEG
    #: the network's points and curves lie on the shell within this
    fit_mm: float = FIT_MM
    #: the shell leaves the lines' envelope by at most this
    envelope_mm: float = ENVELOPE_MM
    #: the pdq gate's gap and angle
    pdq_gap_mm: float = PDQ_GAP_MM
    pdq_g1_deg: float = PDQ_G1_DEG

    @property
    def mm_per_unit(self) -> float:
        return MM_PER_UNIT[self.units]

    def to_mm(self, value: float) -> float:
        """A length in model units, in millimetres."""
        return value * self.mm_per_unit

    def from_mm(self, value_mm: float) -> float:
        """A length in millimetres, in model units."""
        return value_mm / self.mm_per_unit


def sewing_tolerance(diagonal: float) -> float:
    """The sewing tolerance for a model whose bounding box has this diagonal."""
    return max(SEW_SHARE * diagonal, SEW_FLOOR)
