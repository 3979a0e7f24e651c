"""Dart potentials: a discrete Stokes theorem that sums face weights along a loop.

Given a weight per face, a potential on darts (``phi(reverse d) = -phi(d)``) is built so that
the darts around every face add up to its weight. The darts of any simple loop then add up
to the weights of the faces on its left, so the faces a candidate region would hold are
summed from its four sides in O(1) with prefix sums along each polycurve.

Construction: a spanning tree of the dual graph (faces and boundary orbits), rooted at an
open boundary that takes minus the total weight; the dart that joins a face to its parent
carries the weight of the face's subtree, every other dart carries zero.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hullcad.network.faces import Faces


@dataclass(frozen=True, eq=False)
class DualTree:
    """Orbits (faces, then boundary loops), a rooted dual spanning tree, leaves first."""

    orbit_of_dart: np.ndarray
    parent: np.ndarray
    parent_dart: np.ndarray
    order: np.ndarray
    roots: np.ndarray

    @property
    def orbits(self) -> int:
        return len(self.parent)


def dual_tree(faces: Faces) -> DualTree:
    """A breadth-first dual spanning tree per connected part, rooted at a boundary loop."""
    n_faces = len(faces.faces)
    orbit = faces.dart_face.copy()
    for k, loop in enumerate(faces.boundaries):
        orbit[list(loop)] = n_faces + k
    count = n_faces + len(faces.boundaries)
    darts_of: list[list[int]] = [[] for _ in range(count)]
    for d, o in enumerate(orbit):
        darts_of[o].append(d)
    parent = np.full(count, -1)
    parent_dart = np.full(count, -1)
    seen = np.zeros(count, dtype=bool)
    order: list[int] = []
    roots: list[int] = []
    # boundary loops first, so that every part is rooted outside when it can be
    for start in [*range(n_faces, count), *range(n_faces)]:
        if seen[start]:
            continue
        roots.append(start)
        seen[start] = True
        queue = [start]
        for o in queue:
            order.append(o)
            for d in darts_of[o]:
                other = orbit[d ^ 1]
                if not seen[other]:
                    seen[other] = True
                    parent[other] = o
                    parent_dart[other] = d ^ 1  # the dart on ``other``'s side
                    queue.append(other)
    return DualTree(orbit, parent, parent_dart, np.array(order[::-1]), np.array(roots))


def potential(tree: DualTree, weights: np.ndarray) -> np.ndarray:
    """Dart potential for face weights (boundary loops weigh zero, roots balance the rest).

    ``weights`` may have one column per functional: shape (orbits,) or (orbits, k).
    """
    w = np.zeros((tree.orbits, *weights.shape[1:]))
    w[: len(weights)] = weights
    subtree = w.copy()
    for o in tree.order:  # leaves first
        p = tree.parent[o]
        if p >= 0:
            subtree[p] += subtree[o]
    phi = np.zeros((len(tree.orbit_of_dart), *weights.shape[1:]))
    child = np.flatnonzero(tree.parent >= 0)
    d = tree.parent_dart[child]
    phi[d] = subtree[child]
    phi[d ^ 1] = -subtree[child]
    return phi
