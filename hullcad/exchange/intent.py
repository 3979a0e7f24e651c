"""The design intent a hull file carries, so that a checker reading it alone reads it as meant.

An :class:`Intent` lists the faces the file must hold (by name) and the stretches of shared
edges that are sharp by design: chines and knuckle lines of the network, and the corners
where the hull meets its mirror image or a cap. A stretch is three points on its edge (start,
middle, end, in mm); every other shared edge is meant to be smooth (G1).

It travels as compact JSON: a STEP user-defined attribute of the product (``KEY``), and the
IGES start section (lines of at most :data:`START_WIDTH` characters after :data:`HEADER`).
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from scipy.spatial import cKDTree

from hullcad.exchange.pieces import Piece, nearest_on_piece
from hullcad.tolerance import ON_EDGE_MM

#: version of the JSON layout
VERSION = 1
#: name of the STEP user-defined attribute holding the intent
KEY = "hullcad design intent"
#: first line of the intent in an IGES start section; the JSON follows on the next lines
HEADER = "hullcad design intent (JSON, lines joined):"
#: an IGES start-section line holds 72 characters
START_WIDTH = 72
#: coordinates are written to this many decimals (mm)
DECIMALS = 6

Kind = Literal["chine", "knuckle", "corner"]
Point = tuple[float, float, float]


class IntentError(ValueError):
    """Text that is not a design intent of a version this reader knows."""


@dataclass(frozen=True)
class Stretch:
    """A sharp piece of a shared edge: what it is, the polycurve it follows ("" for a
    corner) and its start, middle and end points (mm)."""

    kind: Kind
    curve: str
    points: tuple[Point, Point, Point]

    def scaled(self, factor: float) -> Stretch:
        """The stretch with its points multiplied by ``factor`` (mm to model units)."""
        a, b, c = (tuple(v * factor for v in p) for p in self.points)
        return Stretch(self.kind, self.curve, (a, b, c))  # type: ignore[arg-type]

    @property
    def label(self) -> str:
        """What an edge on it is called: ``chine CH1``, ``knuckle KN1``, ``corner``."""
        return f"{self.kind} {self.curve}".strip()

    def mirrored(self) -> Stretch:
        """The stretch in the mirror image y -> -y."""
        a, b, c = ((x, -y, z) for x, y, z in self.points)
        return Stretch(self.kind, self.curve, (a, b, c))


@dataclass(frozen=True)
class Intent:
    """The faces a file holds (their names) and its sharp stretches."""

    faces: tuple[str, ...]
    sharp: tuple[Stretch, ...]

    def to_json(self) -> str:
        """Compact JSON without spaces (so that it can be wrapped and joined losslessly)."""
        body = {
            "version": VERSION,
            "units": "mm",
            "faces": list(self.faces),
            "sharp": [[s.kind, s.curve, [list(p) for p in s.points]] for s in self.sharp],
        }
        text = json.dumps(body, separators=(",", ":"), ensure_ascii=True)
        return text.replace(" ", "\\u0020")  # spaces only occur inside strings

    def start_lines(self) -> list[str]:
        """The intent as IGES start-section lines."""
        text = self.to_json()
        return [HEADER] + [text[i : i + START_WIDTH] for i in range(0, len(text), START_WIDTH)]


def rounded(point: Iterable[float]) -> Point:
    """A point as a plain tuple, rounded to DECIMALS."""
    x, y, z = (round(float(v), DECIMALS) for v in point)
    return x, y, z


def _stretch(item: Any) -> Stretch:
    kind, curve, points = item
    if kind not in ("chine", "knuckle", "corner") or not isinstance(curve, str):
        raise IntentError(f"bad sharp stretch {item!r}")
    if len(points) != 3:
        raise IntentError(f"a stretch has 3 points, not {len(points)}")
    a, b, c = (rounded(p) for p in points)
    if not all(np.isfinite(v) for p in (a, b, c) for v in p):
        raise IntentError("a stretch point is not finite")
    return Stretch(kind, curve, (a, b, c))


def from_json(text: str) -> Intent:
    """The intent in ``text``; IntentError if it is not one."""
    try:
        body = json.loads(text)
        if not isinstance(body, dict) or body.get("version") != VERSION:
            raise IntentError(f"not a version {VERSION} design intent")
        faces = body["faces"]
        if not isinstance(faces, list) or not all(isinstance(n, str) for n in faces):
            raise IntentError("faces must be a list of names")
        return Intent(tuple(faces), tuple(_stretch(s) for s in body["sharp"]))
    except IntentError:
        raise
    except (ValueError, KeyError, TypeError) as exc:
        raise IntentError(f"unreadable design intent ({exc})") from None


def from_start_lines(lines: Sequence[str]) -> Intent | None:
    """The intent in an IGES start section, None when it holds none."""
    stripped = [line.rstrip() for line in lines]
    if HEADER not in stripped:
        return None
    return from_json("".join(stripped[stripped.index(HEADER) + 1 :]))


class Stretches:
    """The sharp stretches, found along an edge by their middle points."""

    def __init__(self, stretches: Sequence[Stretch], within: float = ON_EDGE_MM) -> None:
        self._stretches = tuple(stretches)
        self._within = within
        middles = np.array([s.points[1] for s in stretches], float).reshape(-1, 3)
        self._tree = cKDTree(middles) if len(middles) else None

    def on(self, piece: Piece, reach: float) -> list[tuple[Stretch, float, float]]:
        """The stretches along an edge (its curve ``piece``), each with its parameter range
        there; ``reach`` (mm) is how far a stretch's middle may be from the edge's middle
        (half its length will do)."""
        if self._tree is None:
            return []
        curve, a, b = piece
        middle = curve.Value(0.5 * (a + b)).Coord()
        out = []
        for k in sorted(self._tree.query_ball_point(middle, reach + self._within)):
            stretch = self._stretches[k]
            found = [nearest_on_piece(piece, p) for p in stretch.points]
            if max(d for d, _ in found) <= self._within:
                t0, t1 = sorted((found[0][1], found[2][1]))
                out.append((stretch, t0, t1))
        return out

    def sharp_at(self, piece: Piece, reach: float, params: np.ndarray) -> np.ndarray:
        """Which of the edge's parameters ``params`` lie on a sharp stretch."""
        params = np.asarray(params, float)
        flags = np.zeros(len(params), bool)
        for _, t0, t1 in self.on(piece, reach):
            eps = 1e-9 * max(1.0, abs(t1 - t0))
            flags |= (params >= t0 - eps) & (params <= t1 + eps)
        return flags
