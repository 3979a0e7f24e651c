"""Partition the faces of a network into the fewest four-sided regions.

Methods, each a function ``(faces, options) -> Partition``: :func:`split` (today's
exporters), :func:`recursive` (thesis 3.3.1), :func:`genetic` (thesis 3.3.2, 4.2),
:func:`joint` (thesis 4.3) and :func:`exact` (set partitioning with a proven bound).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, get_args

from hullcad.errors import NetworkError
from hullcad.network.faces import Faces
from hullcad.options import Method, checked
from hullcad.partition.exact import exact
from hullcad.partition.genetic import GAParameters, genetic
from hullcad.partition.joint import joint
from hullcad.partition.model import Partition, Region, TriangleMode, patch_cost
from hullcad.partition.recursive import recursive
from hullcad.partition.split import split
from hullcad.tolerance import TIME_LIMIT_S

TRIANGLE_MODES: tuple[str, ...] = get_args(TriangleMode)


@dataclass(frozen=True)
class Options:
    """Every method's options; each method reads the ones it takes."""

    max_combs: int = 3
    seed: int | None = None
    time_limit: float = TIME_LIMIT_S
    triangles: TriangleMode = "split"
    forbid: Sequence[frozenset[int]] = ()
    #: the most faces a region may hold (exact only; None: no limit)
    max_faces: int | None = None


#: the methods, by name: each a function of the faces and the options (GA and joint seeded
#: with 0 by default)
REGISTRY: dict[str, Callable[[Faces, Options], Partition]] = {
    "split": lambda f, o: split(f, o.triangles),
    "recursive": lambda f, o: recursive(
        f, max_combs=o.max_combs, seed=o.seed, triangles=o.triangles
    ),
    "ga": lambda f, o: genetic(f, seed=o.seed or 0, triangles=o.triangles),
    "joint": lambda f, o: joint(f, max_combs=o.max_combs, seed=o.seed or 0, triangles=o.triangles),
    "exact": lambda f, o: exact(
        f, time_limit=o.time_limit, triangles=o.triangles, forbid=o.forbid, max_faces=o.max_faces
    ),
}
#: the methods' names, from the one table (the type checker's ``Method`` must name the same)
METHODS: tuple[str, ...] = tuple(REGISTRY)
assert set(METHODS) == set(get_args(Method)), "Method and REGISTRY name different methods"


def partition(faces: Faces, method: Method = "exact", **options: Any) -> Partition:
    """Run one method (:data:`REGISTRY`) with its :class:`Options`. ``forbid`` (exact only):
    face sets no region may hold all of; ``max_faces`` (exact only): the most a region holds.
    A network that encloses no face is refused
    (:class:`NetworkError`): there is nothing to partition; a value the options' rules
    refuse (an unknown method or triangle mode, a time limit of zero) is an
    :class:`~hullcad.options.OptionError` (a ValueError) naming the option."""
    chosen = Options(**options)
    checked("method", method)
    for name in ("triangles", "time_limit", "seed"):
        checked(name, getattr(chosen, name))
    if not faces.faces:
        raise NetworkError(
            "the polycurves enclose no face (do they cross, with the crossings tagged?)",
            source=faces.graph.network.source,
        )
    return REGISTRY[method](faces, chosen)


__all__ = [
    "GAParameters",
    "METHODS",
    "REGISTRY",
    "TRIANGLE_MODES",
    "Method",
    "Options",
    "Partition",
    "Region",
    "TriangleMode",
    "exact",
    "genetic",
    "joint",
    "partition",
    "patch_cost",
    "recursive",
    "split",
]
