"""Prove a shell: gaps and tangent continuity along shared sides, distance to the curves."""
