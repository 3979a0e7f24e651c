"""What a network is made of, as counts: the body of ``hullcad faces``."""

from __future__ import annotations

from typing import Any

from hullcad.network.faces import Faces


def faces_summary(faces: Faces) -> dict[str, Any]:
    """Counts of polycurves, nodes, edges, faces, removable edges; faces by side count."""
    g = faces.graph
    return {
        "polycurves": len(g.network.polycurves),
        "nodes": g.node_count,
        "edges": len(g.edges),
        "faces": len(faces.faces),
        "removable_edges": int(faces.removable.sum()),
        "face_sides": {str(k): v for k, v in faces.side_histogram().items()},
    }
