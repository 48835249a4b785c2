"""Walking loop cost: wall time per simulated second (MuJoCo + controller at 1 kHz) vs MuJoCo alone.

    python -m benchmarks.walking

Side by side in one process, interleaved: (a) the full loop of
``bipedlab.sim.walk_loop.run_walk`` (sensors, controller, ``mj_step``, 100 Hz logging; no
video) for a 2-step walk with the compiled tick (``backend="native"``, the default);
(b) the same with the Python tick (``backend="python"``); (c) the same model stepped by
MuJoCo alone for the same simulated time, replaying the torques of (a) so that the
contacts are the same (no controller, no sensors). Then where a tick's time goes: the
compiled tick's own counters, and for the Python tick perf_counter wrappers and a
cProfile. Records benchmarks/results/walking.md (its last section, "Before and after", compares
runs across changes and is kept as it is).
"""

from __future__ import annotations

import cProfile
import dataclasses
import datetime
import io
import os
import platform
import pstats
import sys
import time
from pathlib import Path

import mujoco
import numpy as np

from bipedlab.sim.walk_loop import WalkSetup, build_walk, run_walk
from bipedlab.walking import WalkParams

ROUNDS = 5
OUT = Path(__file__).resolve().parent / "results" / "walking.md"
HISTORY = "## Before and after"  # a section of runs compared across changes, kept by every run


def _full_loop(setup: WalkSetup) -> tuple[float, float, np.ndarray]:
    t0 = time.perf_counter()
    out = run_walk(setup)
    wall = time.perf_counter() - t0
    assert out.backend == setup.backend, out.backend
    return wall, out.duration_s, out.log["torque"]


def _native_profile(setup: WalkSetup) -> tuple[list[tuple[str, float]], int]:
    """The compiled tick's own per-part counters (ns per tick) over one walk."""
    from bipedlab.native import walk as native_walk

    made = []
    init = native_walk.NativeWalk.__init__

    def keep(self, *a, **k):
        init(self, *a, **k)
        made.append(self)

    native_walk.NativeWalk.__init__ = keep
    try:
        out = run_walk(setup)
    finally:
        native_walk.NativeWalk.__init__ = init
    return made[0].tick.profile_ns(), int(round(out.duration_s / 1e-3))


def _mujoco_only(setup: WalkSetup, duration_s: float, torques_100hz: np.ndarray) -> float:
    """MuJoCo stepping the same model for ``duration_s``, torques replayed from the walk's log."""
    sim = build_walk(setup)  # the same plant in the same start pose
    m, data = sim.plant.model, sim.data
    n = int(round(duration_s / m.opt.timestep))
    per = max(1, n // len(torques_100hz))
    t0 = time.perf_counter()
    for i in range(n):
        data.ctrl[:] = torques_100hz[min(i // per, len(torques_100hz) - 1)]
        mujoco.mj_step(m, data)
    return time.perf_counter() - t0


def _breakdown(setup: WalkSetup) -> tuple[dict[str, float], int]:
    """Mean wall time per 1 kHz tick [us] of the parts of one ``run_walk`` (perf_counter wrappers, no profiler)."""
    import bipedlab.sim.walk_loop as loop
    from bipedlab.sim.sensors import SensorReader
    from bipedlab.walking.controller import WalkingController
    from bipedlab.walking.qp_ik import QpIk
    from bipedlab.walking.posture import PostureEstimator

    acc: dict[str, float] = {}
    saved = []

    def timed(owner, name: str, label: str) -> None:
        f = getattr(owner, name)
        saved.append((owner, name, f))

        def g(*a, **k):
            t0 = time.perf_counter()
            r = f(*a, **k)
            acc[label] = acc.get(label, 0.0) + time.perf_counter() - t0
            return r

        setattr(owner, name, g)

    timed(SensorReader, "read", "sensor read")
    timed(WalkingController, "step", "controller step")
    timed(QpIk, "solve", "  whole-body IK (1 QP step, walking.qp_ik)")
    timed(WalkingController, "_gravity", "  gravity feed-forward (RNEA + foot-force split)")
    timed(WalkingController, "_clutch_torque", "  two knee clutch controllers (bipedlab.knee)")
    timed(PostureEstimator, "update", "  posture estimate (support-leg kinematics)")
    timed(mujoco, "mj_step", "mj_step")
    for name in ("_margin", "_true_cop", "_log_row"):
        timed(loop, name, "100 Hz log (ZMP margin in the true support polygon, true CoP, row)")
    try:
        t0 = time.perf_counter()
        out = run_walk(setup)
        wall = time.perf_counter() - t0
    finally:
        for owner, name, f in reversed(saved):
            setattr(owner, name, f)
    ticks = int(round(out.duration_s / 1e-3))
    sub = [k for k in acc if k.startswith("  ")]
    parts = {"sensor read": acc["sensor read"], "controller step": acc["controller step"], **{k: acc[k] for k in sub},
             "  rest of the step (pattern, swing foot, ZMP, torques, command)": acc["controller step"] - sum(acc[k] for k in sub),
             "mj_step": acc["mj_step"], "100 Hz log (ZMP margin in the true support polygon, true CoP, row)": acc["100 Hz log (ZMP margin in the true support polygon, true CoP, row)"]}
    parts["rest of the loop (energy, fall check, progress, setup)"] = wall - acc["sensor read"] - acc["controller step"] - acc["mj_step"] - parts["100 Hz log (ZMP margin in the true support polygon, true CoP, row)"]
    parts["total (one run_walk, wrappers included)"] = wall
    return {k: v / ticks * 1e6 for k, v in parts.items()}, ticks


def _profile(setup: WalkSetup) -> str:
    pr = cProfile.Profile()
    pr.enable()
    run_walk(setup)
    pr.disable()
    s = io.StringIO()
    st = pstats.Stats(pr, stream=s).sort_stats("tottime")
    st.print_stats(18)
    lines = [ln for ln in s.getvalue().splitlines() if ln.strip()]
    start = next(i for i, ln in enumerate(lines) if ln.strip().startswith("ncalls"))
    text = "\n".join(lines[start : start + 19])
    # no machine-specific paths in the recorded file
    for prefix in sorted({str(Path(__file__).resolve().parents[1]), sys.prefix, sys.base_prefix}, key=len, reverse=True):
        text = text.replace(prefix + "/", "")
    return text


def _load() -> str:
    try:
        return f"{os.getloadavg()[0]:.1f}"
    except OSError:
        return "n/a"


def main() -> None:
    native = WalkSetup(params=WalkParams(n_steps=2), backend="native")
    python = dataclasses.replace(native, backend="python")
    full, py, mj, sim = [], [], [], 0.0
    for _ in range(ROUNDS):  # interleaved: a load change hits every column
        wall, sim, torques = _full_loop(native)
        full.append(wall / sim)
        py.append(_full_loop(python)[0] / sim)
        mj.append(_mujoco_only(native, sim, torques) / sim)
    f, p, g = (float(np.median(x)) for x in (full, py, mj))
    t0 = time.perf_counter()
    twelve = run_walk(WalkSetup(params=WalkParams(n_steps=12)))
    twelve_x = twelve.duration_s / (time.perf_counter() - t0)
    nprof, n_native = _native_profile(native)
    nrows = "\n".join(f"| {k} | {v / 1e3:.2f} |" for k, v in nprof) + f"\n| total | {sum(v for _, v in nprof) / 1e3:.2f} |"
    parts, n_ticks = _breakdown(python)
    prof = _profile(python)
    rows = "\n".join(f"| {k} | {v:.1f} |" for k, v in parts.items())
    text = f"""## walking

Wall time per simulated second of the LIPM walk of `theta` (2 steps, {sim:.1f} s simulated; control and simulation at 1 kHz, 100 Hz logging, no video, one core), side by side in one run: the loop with the compiled tick (`backend="native"`, the default), the same loop with the Python tick, and MuJoCo stepping the same model alone (torques of the walk replayed, no controller, no sensors).

- command: `python -m benchmarks.walking`
- machine: {platform.machine()}, {os.cpu_count()} cores shared with the other jobs of the session (load average at the start {_load()}; timings noisy); python {platform.python_version()}, mujoco {mujoco.__version__}
- date: {datetime.date.today().isoformat()}
- medians of {ROUNDS} interleaved rounds (compiled, Python, MuJoCo alone, compiled, ...); per round compiled: {", ".join(f"{x:.4f}" for x in full)}, Python: {", ".join(f"{x:.3f}" for x in py)}, MuJoCo: {", ".join(f"{x:.4f}" for x in mj)} s/s

| loop | wall s per simulated s | x real time |
| --- | ---: | ---: |
| full walking loop, compiled tick (sensors + controller + mj_step + log) | {f:.4f} | {1 / f:.1f} |
| full walking loop, Python tick | {p:.3f} | {1 / p:.1f} |
| MuJoCo alone (mj_step) | {g:.4f} | {1 / g:.1f} |
| ratio compiled / MuJoCo | {f / g:.2f} | |
| ratio Python / compiled | {p / f:.1f} | |

Goal >= 20x real time (compiled tick, the default): {"met" if 1 / f >= 20 else "not met"}. The 12-step walk of the demo (`WalkSetup(params=WalkParams(n_steps=12))`, {twelve.duration_s:.1f} s simulated, {twelve.steps_completed} steps, fell: {twelve.fell}) ran at {twelve_x:.1f}x real time in the same process.

Where a tick of the compiled loop goes (its own steady_clock counters over one more 2-step walk, {n_native} ticks; the 100 Hz log and the planner hand-over run in Python between calls and are not in these rows):

| part | us per tick |
| --- | ---: |
{nrows}

Where a tick of the Python loop goes (one more run, {n_ticks} ticks; perf_counter wrappers around each part, no profiler; the log is amortized over the ticks):

| part | us per tick |
| --- | ---: |
{rows}

cProfile of one full run of the Python loop (sorted by own time; top entries):

```
{prof}
```
"""
    OUT.parent.mkdir(parents=True, exist_ok=True)
    old = OUT.read_text() if OUT.exists() else ""
    kept = old[old.index(HISTORY):] if HISTORY in old else ""  # the hand-kept comparisons at the end stay
    OUT.write_text(text + ("\n" + kept if kept else ""))
    print(text)


if __name__ == "__main__":
    main()
