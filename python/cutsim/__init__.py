"""cutsim: cut 3D objects exactly in half with a simulated robot arm, and measure how well it went.

The functions take numpy arrays (or anything with ``.vertices`` and ``.faces``, such as a
``trimesh.Trimesh``) and return numpy arrays, small result classes and dicts; they run cutsim's
Rust library, the same code as the ``cutsim`` command line, with the GIL released.

    import cutsim, trimesh
    m = trimesh.load("bunny.obj")
    halves = cutsim.cut(m)                        # along the exact halving plane
    above = trimesh.Trimesh(*halves.above)
    row = cutsim.evaluate("bunny.obj", no_robot=True)    # one row of metrics.json
    rows = cutsim.evaluate_many("objects/")               # pandas.DataFrame(rows)

Errors: cutsim.MeshError (not a solid, or an unreadable file), cutsim.CutError (no closed cut),
cutsim.RobotError (path, placement or plan), ValueError (a bad argument or setting); all but
ValueError derive from cutsim.Error. Repairs arrive as cutsim.MeshWarning.
"""

from ._native import (
    Cut,
    CutError,
    Error,
    Loop,
    MeshError,
    MeshWarning,
    Plane,
    RobotError,
    Solid,
    __version__,
    cut,
    evaluate,
    evaluate_many,
    halving_plane,
    load,
)

__all__ = [
    "Cut",
    "CutError",
    "Error",
    "Loop",
    "MeshError",
    "MeshWarning",
    "Plane",
    "RobotError",
    "Solid",
    "__version__",
    "cut",
    "evaluate",
    "evaluate_many",
    "halving_plane",
    "load",
]
