"""Cost of one whole-body IK step, ``QpIk.solve``, on the calls of prototype17's DCM walk.

    python -m benchmarks.qp_ik

Records every ``solve`` call of the DCM controller's own IK (the instance that solves most
often: soles, CoM, trunk, posture, joint-position and speed bounds; ``dt`` = 4 ms) over a
4-step walk at 0.2 m/s (``run_dcm_walk``), with its linearization point and targets, then
replays the calls: each one from its recorded ``q``, timed alone (perf_counter around
``solve``). Candidates side by side, interleaved rounds: ``bipedlab.walking.qp_ik.QpIk`` and,
where it exists, the DAQP reference twin of the tests (``tests/walking/_qp_ik_reference.py``),
which also gives the largest difference of their solutions over the calls. Writes its
section (heading ``## QpIk.solve``) into benchmarks/results/walking_mpc.md, in place of the
previous one (its "Earlier runs" part is kept); the rest of that file is ``benchmarks.walking_mpc``'s,
which rewrites the whole file: run this one after it.
"""

from __future__ import annotations

import datetime
import importlib.util
import os
import platform
import time
from pathlib import Path

import numpy as np

from bipedlab.sim.dcm_walk import DcmWalkSetup, run_dcm_walk
from bipedlab.walking import qp_ik
from bipedlab.walking.footsteps import VelocityCommand

ROUNDS = 5
SETUP = DcmWalkSetup(robot="prototype17", command=VelocityCommand(vx=0.2), steps=4)
OUT = Path(__file__).resolve().parent / "results" / "walking_mpc.md"
REFERENCE = Path(__file__).resolve().parents[1] / "tests" / "walking" / "_qp_ik_reference.py"
HEADING = "## QpIk.solve"
EARLIER = "### Earlier runs"  # the end of the section: runs before a change, kept by every run


def _copy(tasks: qp_ik.IkTasks) -> qp_ik.IkTasks:
    feet = tuple(qp_ik.PoseTarget(np.array(f.pos, float), np.array(f.rot, float)) for f in tasks.feet)
    return qp_ik.IkTasks(feet=feet, com=np.array(tasks.com, float), trunk_rot=np.array(tasks.trunk_rot, float), foot_weights=tuple(tasks.foot_weights))


def _record() -> tuple[tuple, dict, list]:
    """The constructor arguments of the controller's IK and its calls (q before, tasks, iterations)."""
    made: dict[int, tuple] = {}
    calls: dict[int, list] = {}
    init, solve = qp_ik.QpIk.__init__, qp_ik.QpIk.solve

    def keep_init(self, *a, **k):
        init(self, *a, **k)
        made[id(self)] = (a, k)

    def keep_solve(self, tasks, iterations=1):
        calls.setdefault(id(self), []).append((np.array(self.q, float), _copy(tasks), iterations))
        return solve(self, tasks, iterations)

    qp_ik.QpIk.__init__, qp_ik.QpIk.solve = keep_init, keep_solve
    try:
        out = run_dcm_walk(SETUP)
    finally:
        qp_ik.QpIk.__init__, qp_ik.QpIk.solve = init, solve
    assert not out.fell, out.cause
    main = max(calls, key=lambda i: len(calls[i]))
    a, k = made[main]
    return a, k, calls[main]


def _reference_class():
    if not REFERENCE.exists():
        return None
    spec = importlib.util.spec_from_file_location("_qp_ik_reference", REFERENCE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.QpIkReference


def _time(ik, calls) -> float:
    """Mean wall time of one solve [us] over the calls, each from its own q."""
    total = 0.0
    for q, tasks, it in calls:
        ik.reset(q)
        t0 = time.perf_counter()
        ik.solve(tasks, it)
        total += time.perf_counter() - t0
    return total / len(calls) * 1e6


def main() -> None:
    args, kwargs, calls = _record()
    cands = {"bipedlab.walking.qp_ik.QpIk": qp_ik.QpIk(*args, **kwargs)}
    ref = _reference_class()
    if ref is not None:
        cands["DAQP reference twin (tests/walking/_qp_ik_reference.py)"] = ref(*args, **kwargs)
    times: dict[str, list[float]] = {k: [] for k in cands}
    for ik in cands.values():  # warm-up
        _time(ik, calls[:200])
    for _ in range(ROUNDS):
        for name, ik in cands.items():
            times[name].append(_time(ik, calls))
    diff = ""
    if ref is not None:
        a, b = cands.values()
        worst = 0.0
        for q, tasks, it in calls:
            a.reset(q), b.reset(q)
            worst = max(worst, float(np.max(np.abs(a.solve(tasks, it) - b.solve(tasks, it)))))
        diff = f" Largest difference of the two solutions over the calls: {worst:.1e} rad."
    vlim = kwargs.get("velocity_limit")
    bounded = vlim is not None and bool(np.isfinite(np.asarray(vlim, float)).any())
    rows = "\n".join(f"| {name} | {float(np.median(t)):.1f} | {', '.join(f'{x:.1f}' for x in t)} |" for name, t in times.items())
    text = f"""{HEADING} (the whole-body IK step) per call

`python -m benchmarks.qp_ik` on {datetime.date.today()}, {platform.machine()}, {os.cpu_count()} cores shared, load average {os.getloadavg()[0]:.1f}:
the {len(calls)} `solve` calls of prototype17's DCM-walk IK (4 steps at 0.2 m/s; {len(args[0].joint_q_index)} joints, joint-position
{"and speed " if bounded else ""}bounds), replayed each from its recorded q; {ROUNDS} interleaved rounds, median of the round means.{diff}

| implementation | us per solve (median) | per round |
| --- | ---: | --- |
{rows}
"""
    OUT.parent.mkdir(parents=True, exist_ok=True)
    old = OUT.read_text() if OUT.exists() else ""
    head, _, mine = old.partition(HEADING)
    kept = mine[mine.index(EARLIER):] if EARLIER in mine else ""  # the hand-kept earlier runs stay
    OUT.write_text((head.rstrip("\n") + "\n\n" if head.strip() else "") + text + ("\n" + kept if kept else ""))
    print(text)


if __name__ == "__main__":
    main()
