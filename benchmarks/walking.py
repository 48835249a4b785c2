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
import os
import datetime
import io
import platform
import pstats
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


def _breakdown(setup: WalkSetup, ticks: int = 3000) -> dict[str, float]:
    """Mean wall time per 1 kHz tick [us] of the loop's parts (perf_counter around each; no profiler)."""
    sim = build_walk(setup)
    m, d, ctrl, reader = sim.plant.model, sim.data, sim.controller, sim.reader
    acc: dict[str, float] = {}

    def timed(obj, name: str, label: str) -> None:
        f = getattr(obj, name)

        def g(*a, **k):
            t0 = time.perf_counter()
            r = f(*a, **k)
            acc[label] = acc.get(label, 0.0) + time.perf_counter() - t0
            return r

        setattr(obj, name, g)

    timed(ctrl.ik, "solve", "  whole-body IK (1 Gauss-Newton iteration)")
    timed(ctrl, "_gravity", "  gravity feed-forward (RNEA + foot-force split)")
    timed(ctrl, "_clutch_torque", "  two knee clutch controllers (bipedlab.knee)")
    timed(ctrl.estimator, "update", "  posture estimate (support-leg kinematics)")
    tot = {"sensor read": 0.0, "controller step": 0.0, "mj_step": 0.0}
    for _ in range(ticks):
        t0 = time.perf_counter()
        sensors = reader.read(d)
        t1 = time.perf_counter()
        cmd = ctrl.step(float(d.time), sensors)
        t2 = time.perf_counter()
        d.ctrl[:] = cmd.torque
        mujoco.mj_step(m, d)
        t3 = time.perf_counter()
        tot["sensor read"] += t1 - t0
        tot["controller step"] += t2 - t1
        tot["mj_step"] += t3 - t2
    rest = tot["controller step"] - sum(acc.values())
    out = {"sensor read": tot["sensor read"], "controller step": tot["controller step"], **acc,
           "  rest of the step (pattern, swing foot, ZMP, command)": rest, "mj_step": tot["mj_step"]}
    return {k: v / ticks * 1e6 for k, v in out.items()}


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
    return "\n".join(lines[start : start + 19])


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
    n_ticks = int(round(sim / 1e-3))
    parts = _breakdown(setup, n_ticks)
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

Where a tick goes (mean over the {n_ticks} ticks of the same walk, perf_counter around each part, no profiler):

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
