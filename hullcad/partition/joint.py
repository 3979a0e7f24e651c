"""The joint method of the thesis, section 4.3: the recursive merge, then the GA on its result.

The GA's units are the recursive method's regions and each gene removes the boundary
between two adjacent ones, so the GA searches the few merges the recursion could not make.
"""

from __future__ import annotations

import time

from hullcad.network.faces import Faces
from hullcad.partition.genetic import GAParameters, genetic
from hullcad.partition.model import Partition, TriangleMode
from hullcad.partition.recursive import recursive


def joint(
    faces: Faces,
    max_combs: int = 3,
    seed: int = 0,
    params: GAParameters | None = None,
    triangles: TriangleMode = "split",
) -> Partition:
    """Recursive merge (faces in seeded order), then the GA over its regions."""
    start = time.perf_counter()
    first = recursive(faces, max_combs=max_combs, seed=seed, triangles=triangles)
    second = genetic(
        faces,
        seed=seed,
        params=params,
        triangles=triangles,
        units=[r.faces for r in first.regions],
        method="joint",
        extra={"max_combs": max_combs, "recursive_regions": len(first.regions)},
    )
    # the GA keeps its best chromosome, which may be no merge at all; never worse than step 1
    best = second if second.patches <= first.patches else first
    return Partition(
        regions=best.regions,
        method="joint",
        faces=len(faces.faces),
        seconds=time.perf_counter() - start,
        triangles=triangles,
        parameters=second.parameters,
    )
