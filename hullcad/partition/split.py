"""The exporters' layout: every face its own region, cut into quads when not four-sided.

This is what hull programs write today (thesis Fig. 2.4) and the naive patch count.
"""

from __future__ import annotations

import time

from hullcad.network.faces import Faces
from hullcad.partition.model import Partition, TriangleMode
from hullcad.partition.regions import face_region


def split(faces: Faces, triangles: TriangleMode = "split") -> Partition:
    """Each face a region; the patch count then splits every n-sided face into n quads."""
    start = time.perf_counter()
    regions = tuple(face_region(faces, f.id) for f in faces.faces)
    return Partition(
        regions=regions,
        method="split",
        faces=len(faces.faces),
        seconds=time.perf_counter() - start,
        triangles=triangles,
    )
