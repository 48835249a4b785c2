"""Design sweeps: every (mass, speed, voltage) point through gait + drive selection.

Points run on a local process pool by default or on a Ray cluster; each result is
written to an SQLite file as soon as it arrives, so an interrupted sweep resumes
where it stopped.
"""

from bipedlab.sweep.grid import Evaluator, SweepPoint, SweepSpec, parse_list, parse_range
from bipedlab.sweep.runner import Backend, run_sweep
from bipedlab.sweep.store import SweepStore

__all__ = ["Backend", "Evaluator", "SweepPoint", "SweepSpec", "SweepStore", "parse_list", "parse_range", "run_sweep"]
