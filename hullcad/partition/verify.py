"""Whether a layout is what every partitioner promises, checked from the faces up.

Every face in exactly one region; every region a topological disk whose boundary loop and
corners are the ones it states, each side on one polycurve, no chine inside; the patch
count what splitting the regions that are not four-sided costs.
"""

from __future__ import annotations

from hullcad.network.corners import without_spurs
from hullcad.network.faces import Faces
from hullcad.partition.model import Partition, patch_cost
from hullcad.partition.regions import region_of


def problems(faces: Faces, result: Partition) -> list[str]:
    """What is wrong with a layout, one line each; empty when it is sound."""
    found: list[str] = []
    seen: list[int] = []
    g = faces.graph
    for k, region in enumerate(result.regions):
        seen += region.faces
        again = region_of(faces, region.faces)
        if again is None:
            found.append(f"region {k}: not a disk, or a chine inside")
            continue
        # a dangling curve inside a face is walked out and back; it is not boundary
        if (
            set(without_spurs(again.loop)) != set(without_spurs(region.loop))
            or len(again.corners) != region.side_count
        ):
            found.append(f"region {k}: its loop or corners are not its faces' boundary")
        if region.side_count != len(region.sides):
            found.append(f"region {k}: {region.side_count} corners but {len(region.sides)} sides")
        for side in region.sides:
            if len({g.edges[d >> 1].curve for d in side}) != 1:
                found.append(f"region {k}: a side runs on more than one polycurve")
    if sorted(seen) != list(range(len(faces.faces))):
        found.append("the regions do not tile the faces exactly once")
    cost = sum(patch_cost(r.side_count, result.triangles) for r in result.regions)
    if result.patches != cost:
        found.append(f"{result.patches} patches claimed, splitting gives {cost}")
    return found
