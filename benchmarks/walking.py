"""Walking loop cost: wall time per simulated second (MuJoCo + controller at 1 kHz) vs MuJoCo alone.

    python -m benchmarks.walking

Side by side in one process: (a) the full loop of ``bipedlab.sim.walk_loop.run_walk``
(sensors, :class:`WalkingController`, ``mj_step``, 100 Hz logging; no video) for a
2-step walk; (b) the same model stepped by MuJoCo alone for the same simulated time,
replaying the torques the controller produced in (a) so that the contacts are the
same (no controller, no sensors). Ratio = (a) / (b). Then a cProfile of (a):
where the controller's time goes. Records benchmarks/results/walking.md.
"""

from __future__ import annotations

import cProfile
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


def _full_loop(setup: WalkSetup) -> tuple[float, float, np.ndarray]:
    t0 = time.perf_counter()
    out = run_walk(setup)
    wall = time.perf_counter() - t0
    return wall, out.duration_s, out.log["torque"]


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
    from bipedlab.walking.ik import WholeBodyIK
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
    timed(WholeBodyIK, "solve", "  whole-body IK (1 Gauss-Newton iteration)")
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
    setup = WalkSetup(params=WalkParams(n_steps=2))
    full, mj, sim = [], [], 0.0
    for _ in range(ROUNDS):  # interleaved: a load change hits both columns
        wall, sim, torques = _full_loop(setup)
        full.append(wall / sim)
        mj.append(_mujoco_only(setup, sim, torques) / sim)
    f, g = float(np.median(full)), float(np.median(mj))
    parts, n_ticks = _breakdown(setup)
    prof = _profile(setup)
    rows = "\n".join(f"| {k} | {v:.1f} |" for k, v in parts.items())
    text = f"""## walking

Wall time per simulated second of the LIPM walk of `theta` (2 steps, {sim:.1f} s simulated; control and simulation at 1 kHz, 100 Hz logging, no video), side by side in one run with MuJoCo stepping the same model alone (torques replayed, no controller, no sensors).

- command: `python -m benchmarks.walking`
- machine: {platform.machine()}, {os.cpu_count()} cores shared with the other jobs of the session (load average at the start {_load()}; timings noisy); python {platform.python_version()}, mujoco {mujoco.__version__}
- date: {datetime.date.today().isoformat()}
- medians of {ROUNDS} interleaved rounds (full loop, MuJoCo alone, full loop, ...); per round full: {", ".join(f"{x:.3f}" for x in full)}, MuJoCo: {", ".join(f"{x:.4f}" for x in mj)} s/s

| loop | wall s per simulated s | x real time |
| --- | ---: | ---: |
| full walking loop (sensors + controller + mj_step + log) | {f:.3f} | {1 / f:.1f} |
| MuJoCo alone (mj_step) | {g:.3f} | {1 / g:.1f} |
| ratio full / MuJoCo | {f / g:.1f} | |

Goal >= 20x real time: {"met" if 1 / f >= 20 else "not met"}.

Where a tick goes (one more run of the same walk, {n_ticks} ticks; perf_counter wrappers around each part, no profiler; the log is amortized over the ticks):

| part | us per tick |
| --- | ---: |
{rows}

cProfile of one full run (sorted by own time; top entries):

```
{prof}
```
"""
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
