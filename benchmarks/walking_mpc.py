"""The DCM walk's loop cost (``bipedlab walk --controller mpc``) vs MuJoCo alone on the same model.

    python -m benchmarks.walking_mpc

Side by side in one process, interleaved rounds: (a) ``run_dcm_walk`` for prototype17, 6 steps
at 0.2 m/s, ideal drives, no video (sensors, the 250 Hz controller with its inverse dynamics QP and QP IK, the joint
servo, ``mj_step`` at 1 kHz, 100 Hz log); (b) the same model stepped by MuJoCo alone for the
same simulated time, replaying the logged torques (100 Hz, held), so the contacts are alike.
Medians over the rounds; records benchmarks/results/walking_mpc.md.
"""

from __future__ import annotations

import datetime
import os
import platform
import time
from pathlib import Path

import mujoco
import numpy as np

from bipedlab.sim.dcm_walk import DcmWalkSetup, build_dcm_walk, run_dcm_walk
from bipedlab.walking.footsteps import VelocityCommand

ROUNDS = 3
OUT = Path(__file__).resolve().parent / "results" / "walking_mpc.md"
SETUP = DcmWalkSetup(robot="prototype17", command=VelocityCommand(vx=0.2), steps=6)


def _full() -> tuple[float, float, np.ndarray, float, bool]:
    t0 = time.perf_counter()
    out = run_dcm_walk(SETUP)
    return time.perf_counter() - t0, out.duration_s, out.log["torque"], out.tick_cost_us, out.fell


def _mujoco_alone(duration_s: float, torques: np.ndarray) -> float:
    sim = build_dcm_walk(SETUP)
    m, d = sim.plant.model, sim.data
    n = int(round(duration_s / m.opt.timestep))
    per_row = max(1, n // max(len(torques), 1))
    t0 = time.perf_counter()
    for i in range(n):
        d.ctrl[:] = torques[min(i // per_row, len(torques) - 1)]
        mujoco.mj_step(m, d)
    return time.perf_counter() - t0


def main() -> None:
    full, alone, ticks = [], [], []
    fell = False
    for _ in range(ROUNDS):
        wall, sim_s, tau, tick, f = _full()
        fell |= f
        full.append(wall / sim_s)
        alone.append(_mujoco_alone(sim_s, tau) / sim_s)
        ticks.append(tick)
    f_med, a_med = float(np.median(full)), float(np.median(alone))
    ratios = [a / b for a, b in zip(full, alone)]
    lines = [
        "## DCM walk (`--controller mpc`) loop cost",
        "",
        f"`python -m benchmarks.walking_mpc` on {datetime.date.today()}, {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"load average {os.getloadavg()[0]:.1f}; prototype17, 6 steps at 0.2 m/s, ideal drives, {ROUNDS} interleaved rounds (medians){'; a round fell' if fell else ''}.",
        "",
        "| what | s per simulated s | real-time factor |",
        "| --- | --- | --- |",
        f"| full loop (controller at 250 Hz, Python) | {f_med:.4f} | {1 / f_med:.1f}x |",
        f"| MuJoCo alone, same model and time | {a_med:.4f} | {1 / a_med:.1f}x |",
        "",
        f"Ratio full / MuJoCo alone, pair by pair: {', '.join(f'{r:.1f}' for r in ratios)} (median {float(np.median(ratios)):.1f}; goal 1.3). "
        f"Controller tick: median {float(np.median(ticks)):.0f} us per 4 ms tick (goal for 20x real time: about 150 us).",
        "",
    ]
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
