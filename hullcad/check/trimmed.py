"""A hull model's faces as the truth to measure against, trimmed or not.

A designer's model (IGES, STEP) may hold trimmed B-spline faces whose surfaces reach past
their trims: points are sampled inside the trims (the tessellation's triangles, weighted by
area) and a point's foot on a face's surface counts only inside the trim, else OCCT's
extrema measure it to the face itself. See :mod:`hullcad.check.truth`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from OCP.BRep import BRep_Tool
from OCP.BRepBuilderAPI import BRepBuilderAPI_Transform
from OCP.BRepClass import BRepClass_FaceClassifier
from OCP.BRepMesh import BRepMesh_IncrementalMesh
from OCP.Geom import Geom_BSplineSurface
from OCP.gp import gp_Pnt, gp_Pnt2d, gp_Trsf
from OCP.TopAbs import TopAbs_OUT
from OCP.TopoDS import TopoDS, TopoDS_Face

from hullcad.check.flaws import face_distance
from hullcad.check.report import _triangles
from hullcad.check.truth import Samples
from hullcad.exchange.topology import face_area
from hullcad.surface.bspline import to_net
from hullcad.surface.project import project


class ModelSurface:
    """The faces of a hull model as they are (trimmed or not), scaled by ``scale``: sampled
    at their tessellation's nodes (inside the trims, weighted by the triangles' areas),
    measured to by projection onto each face's surface, a foot outside its trim measured
    again by OCCT's extrema to the face itself."""

    def __init__(self, faces: Sequence[TopoDS_Face], scale: float = 1.0) -> None:
        trsf = gp_Trsf()
        trsf.SetScale(gp_Pnt(0.0, 0.0, 0.0), scale)
        self.faces = [TopoDS.Face(BRepBuilderAPI_Transform(f, trsf, True).Shape()) for f in faces]
        self.nets = [
            to_net(s) if isinstance(s, Geom_BSplineSurface) else None
            for s in (BRep_Tool.Surface_s(f) for f in self.faces)
        ]

    def sample(self, count: int) -> Samples:
        pts, areas = [], []
        total = sum(face_area(f) for f in self.faces)
        for face in self.faces:
            share = face_area(face) / max(total, 1e-300)
            size = np.sqrt(face_area(face) / max(count * share, 1.0))
            BRepMesh_IncrementalMesh(face, max(size / 4, 1e-9), False, 0.2, True)
            tris = _triangles(face)
            if not len(tris):
                continue
            area = 0.5 * np.linalg.norm(
                np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]), axis=1
            )
            pts.append(tris.mean(axis=1))
            areas.append(area)
        return Samples(np.concatenate(pts), np.concatenate(areas))

    def distance(self, points: np.ndarray) -> np.ndarray:
        points = np.asarray(points, float).reshape(-1, 3)
        best = np.full(len(points), np.inf)
        for face, net in zip(self.faces, self.nets, strict=True):
            if net is None:
                best = np.minimum(best, [face_distance(face, p) for p in points])
                continue
            proj = project(net, points)
            near = np.flatnonzero(proj.distance < best)
            for i in near:
                inside = BRepClass_FaceClassifier(
                    face, gp_Pnt2d(float(proj.u[i]), float(proj.v[i])), 1e-7
                ).State()
                d = proj.distance[i] if inside != TopAbs_OUT else face_distance(face, points[i])
                best[i] = min(best[i], d)
        return best
