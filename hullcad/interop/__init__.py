"""Hand-offs to other CAD kernels' Python worlds; each module imports only what its side has.

Nothing here imports OCP or hullcad's pipeline at module level, so a module can be imported
in another environment (cadquery's, on its own OCP) with hullcad installed ``--no-deps``.
"""
