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
import platform
import pstats
import time
from pathlib import Path

import mujoco
import numpy as np

from bipedlab.sim.walk_loop import WalkSetup, initial_state, make_plant, run_walk
from bipedlab.walking import WalkParams

ROUNDS = 3
OUT = Path(__file__).resolve().parent / "results" / "walking.md"


def _full_loop(setup: WalkSetup) -> tuple[float, float, np.ndarray]:
    t0 = time.perf_counter()
    out = run_walk(setup)
    wall = time.perf_counter() - t0
    return wall, out.duration_s, out.log["torque"]


def _mujoco_only(setup: WalkSetup, duration_s: float, torques_100hz: np.ndarray) -> float:
    """MuJoCo stepping the same model for ``duration_s``, torques replayed from the walk's log."""
    from bipedlab.dynamics.pinocchio_model import build_model
    from bipedlab.models import get_robot
    from bipedlab.walking import WalkingController

    plant = make_plant(setup)
    m = plant.model
    data = mujoco.MjData(m)
    acts = [m.actuator(i).name for i in range(m.nu)]
    ctrl = WalkingController(build_model(get_robot(setup.robot)), setup.params, joint_names=tuple(plant.spec.joint_names()), actuator_names=acts)
    initial_state(plant, ctrl, data)
    n = int(round(duration_s / m.opt.timestep))
    per = max(1, n // len(torques_100hz))
    t0 = time.perf_counter()
    for i in range(n):
        data.ctrl[:] = torques_100hz[min(i // per, len(torques_100hz) - 1)]
        mujoco.mj_step(m, data)
    return time.perf_counter() - t0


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


def main() -> None:
    setup = WalkSetup(params=WalkParams(n_steps=2))
    full, mj, sim = [], [], 0.0
    for _ in range(ROUNDS):
        wall, sim, torques = _full_loop(setup)
        full.append(wall / sim)
        mj.append(_mujoco_only(setup, sim, torques) / sim)
    f, g = float(np.median(full)), float(np.median(mj))
    prof = _profile(setup)
    text = f"""## walking

Wall time per simulated second of the LIPM walk of `theta` (2 steps, {sim:.1f} s simulated; control and simulation at 1 kHz, 100 Hz logging, no video), side by side in one run with MuJoCo stepping the same model alone (torques replayed, no controller, no sensors).

- command: `python -m benchmarks.walking`
- machine: {platform.machine()}, 2 cores shared with ~8 other jobs (timings noisy); python {platform.python_version()}, mujoco {mujoco.__version__}
- date: {datetime.date.today().isoformat()}
- medians of {ROUNDS} rounds

| loop | wall s per simulated s | x real time |
| --- | ---: | ---: |
| full walking loop (sensors + controller + mj_step + log) | {f:.3f} | {1 / f:.1f} |
| MuJoCo alone (mj_step) | {g:.3f} | {1 / g:.1f} |
| ratio full / MuJoCo | {f / g:.1f} | |

Goal >= 20x real time: {"met" if 1 / f >= 20 else "not met"}.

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
