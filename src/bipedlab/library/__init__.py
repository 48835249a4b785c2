"""Gait libraries: whole-body gaits over a grid of speed, step time and slope (thesis sec. 4.1).

    from bipedlab.library import GaitLibrary

    lib = GaitLibrary.open("out/lib")
    gait = lib.lookup(speed=0.4, step_time=0.2, slope=0.0)   # a WholeBodyResult
    walk = gait.walk(6)                                       # six steps, mirrored

Built by ``bipedlab library build`` (:func:`build_library`) on the sweep engine's
executor (local pool or Ray) into an SQLite store that resumes after a kill.
"""

from bipedlab.library.build import BuildSummary, build_library, solve_point
from bipedlab.library.lookup import GaitLibrary, GridClipWarning
from bipedlab.library.spec import AXES, LibrarySpec, parse_axis
from bipedlab.library.store import STORE_FILE, LibraryStore

__all__ = ["AXES", "STORE_FILE", "BuildSummary", "GaitLibrary", "GridClipWarning", "LibrarySpec", "LibraryStore", "build_library", "parse_axis", "solve_point"]
