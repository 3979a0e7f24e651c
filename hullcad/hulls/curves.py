"""Lines-plan curves as level sets on a hull's parameter square, and the hull they lie on."""

from __future__ import annotations

from dataclasses import dataclass

from hullcad.hulls.forms import Array, Field, Surface


@dataclass(frozen=True)
class Curve:
    """A lines-plan curve: the level set ``field(u, s, P) == level``.

    ``along`` is the parameter the curve is a graph over ("u": longitudinal, "s": transverse);
    ``field`` increases with the other one. ``fixed`` curves are parameter lines (other ==
    level). Points crossing a ``knuckle`` line are knuckles; ``movable`` levels may be nudged.
    """

    name: str
    along: str
    field: Field
    level: float
    chine: bool = False
    knuckle: bool = False
    fixed: bool = False
    movable: bool = False


def x_field(u: Array, s: Array, p: Array) -> Array:
    return p[..., 0]


def y_field(u: Array, s: Array, p: Array) -> Array:
    return p[..., 1]


def z_field(u: Array, s: Array, p: Array) -> Array:
    return p[..., 2]


def s_field(u: Array, s: Array, p: Array) -> Array:
    return s


def u_field(u: Array, s: Array, p: Array) -> Array:
    return u


def station(name: str, x: float, movable: bool = False) -> Curve:
    """The station x = ``x``."""
    return Curve(name, "s", x_field, x, movable=movable)


def waterline(name: str, z: float) -> Curve:
    """The waterline z = ``z``."""
    return Curve(name, "u", z_field, z, movable=True)


def buttock(name: str, y: float) -> Curve:
    """The buttock y = ``y``."""
    return Curve(name, "u", y_field, y, movable=True)


def girth_line(name: str, s: float) -> Curve:
    """A chine or knuckle line at girth ``s``: the sections break there (flagged CHINE)."""
    return Curve(name, "u", s_field, s, chine=True, knuckle=True, fixed=True)


@dataclass(frozen=True, eq=False)
class Hull:
    """A hull form: its surface, the names of the edges of its square and its point spacing.

    ``edges`` names the aft (u0), forward (u1), keel (s0) and sheer (s1) edges; the edges in
    ``knuckle_edges`` (a transom) are knuckle lines. ``min_gap`` keeps crossings apart.
    ``sample_fit`` (m), if given, adds points where a curve's spline through them strays
    further than that from the true curve (else 2 to 4 between nodes, by arc length).
    """

    name: str
    surface: Surface
    edges: dict[str, str]
    spacing: float
    min_gap: float
    knuckle_edges: tuple[str, ...] = ()
    sample_fit: float | None = None

    @property
    def edge_curves(self) -> tuple[Curve, ...]:
        """The open boundary of the half hull: keel, sheer, aft and forward edges."""
        kn, e = self.knuckle_edges, self.edges
        return (
            Curve(e["s0"], "u", s_field, 0.0, knuckle="s0" in kn, fixed=True),
            Curve(e["s1"], "u", s_field, 1.0, knuckle="s1" in kn, fixed=True),
            Curve(e["u0"], "s", u_field, 0.0, knuckle="u0" in kn, fixed=True),
            Curve(e["u1"], "s", u_field, 1.0, knuckle="u1" in kn, fixed=True),
        )
