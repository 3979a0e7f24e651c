"""Partition the faces of a network into the fewest four-sided regions.

Methods, each a function ``(faces, options) -> Partition``: :func:`split` (today's
exporters), :func:`recursive` (thesis 3.3.1), :func:`genetic` (thesis 3.3.2, 4.2),
:func:`joint` (thesis 4.3) and :func:`exact` (set partitioning with a proven bound).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

from hullcad.errors import NetworkError
from hullcad.network.faces import Faces
from hullcad.partition.exact import exact
from hullcad.partition.genetic import GAParameters, genetic
from hullcad.partition.joint import joint
from hullcad.partition.model import Partition, Region, TriangleMode, patch_cost
from hullcad.partition.recursive import recursive
from hullcad.partition.split import split

Method = Literal["split", "recursive", "ga", "joint", "exact"]
METHODS: tuple[str, ...] = ("split", "recursive", "ga", "joint", "exact")


def partition(
    faces: Faces,
    method: Method = "exact",
    *,
    max_combs: int = 3,
    seed: int | None = None,
    time_limit: float = 30.0,
    triangles: TriangleMode = "split",
    forbid: Sequence[frozenset[int]] = (),
) -> Partition:
    """Run one method with its options; GA and joint default to seed 0. ``forbid`` (exact
    only): face sets no region may hold all of. A network that encloses no face is refused
    (:class:`NetworkError`): there is nothing to partition."""
    if not faces.faces:
        raise NetworkError(
            "the polycurves enclose no face (do they cross, with the crossings tagged?)",
            source=faces.graph.network.source,
        )
    if method == "split":
        return split(faces, triangles)
    if method == "recursive":
        return recursive(faces, max_combs=max_combs, seed=seed, triangles=triangles)
    if method == "ga":
        return genetic(faces, seed=seed or 0, triangles=triangles)
    if method == "joint":
        return joint(faces, max_combs=max_combs, seed=seed or 0, triangles=triangles)
    if method == "exact":
        return exact(faces, time_limit=time_limit, triangles=triangles, forbid=forbid)
    raise ValueError(f"unknown method {method!r}; one of {', '.join(METHODS)}")


__all__ = [
    "GAParameters",
    "METHODS",
    "Method",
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
