"""Knee controller step cost and knee-rig simulation speed.

    python -m benchmarks.knee

1. ``KneeController.step`` (and the PD baseline) per call on sensor readings recorded
   from a rig run that visits all three phases, median over interleaved rounds [us];
   the 1 kHz budget is 1000 us.
2. The walking controller's call, ``step`` with ``KneeSensors``/``KneeCommand`` built per
   call, next to the float fast path ``step_values``, interleaved, on recorded windows in
   the TRANSITION and CONTACT phases [us per call].
3. The C++ port of the law (``_tick.KneeLaw.step``) next to ``step_values``, interleaved [us per call].
4. Simulated seconds per wall second of the rig scene (timestep 0.2 ms, RK4) driven by the
   controller at 1 kHz through the DC-motor model (``run_rig``), next to MuJoCo stepping
   the same model with no controller, motor model or logging (``mj_step`` only).
"""

from __future__ import annotations

import datetime
import functools
import os
import platform
import time
from pathlib import Path

import mujoco
import numpy as np

from benchmarks._timing import interleaved_medians_us
from bipedlab.knee import KneeCommand, KneeController, KneeMode, KneeParams, KneeSensors, PDKneeController
from bipedlab.sim.knee_rig import HANG_ANGLE, build_knee_rig, run_rig

ROUNDS, BATCH = 31, 500
FAST_ROUNDS, FAST_BATCH = 31, 20  # rounds x window replays per candidate
# Windows of the recorded run (sample indices): the mode switch at 0.3 s and the transition up to contact,
# and 500 samples of contact (spline blending, then the PD) from the touch-down on.
WINDOWS = {"transition": (300, 326), "contact": (325, 825)}
SIM_S = 2.0
OUT = Path(__file__).resolve().parent / "results" / "knee.md"


@functools.cache
def _recorded_inputs() -> tuple:
    """(t, sensors, command) triples of a free -> extension run with a push (all phases); recorded once per process."""
    rig = build_knee_rig()
    ctrl = KneeController(KneeParams.from_drive(rig.options.drive))
    cmd_free = KneeCommand(mode=KneeMode.FREE, theta_cmd=HANG_ANGLE - 0.5)
    cmd_ext = KneeCommand(mode=KneeMode.EXTENSION, theta_cmd=HANG_ANGLE - 0.5)
    rec = []

    def policy(t, s):
        cmd = cmd_free if t < 0.3 else cmd_ext
        rec.append((t, s, cmd))
        return ctrl.step(t, s, cmd)

    run_rig(rig, rig.make_data(theta_shank=HANG_ANGLE + 0.1), policy, duration_s=2.0, control_dt_s=0.001,
            external_torque=lambda t: -3.5 if 1.2 < t < 1.6 else 0.0)
    return tuple(rec)


def _per_call_medians(calls: dict, rec: list, rounds: int, batch: int) -> dict[str, float]:
    """Median time per call [us] of each ``calls[name](*rec[i])``, interleaved rounds of ``batch`` calls."""
    times: dict[str, list[float]] = {k: [] for k in calls}
    k = 0
    for _ in range(rounds):
        for name, f in calls.items():
            t0 = time.perf_counter()
            for i in range(batch):
                f(*rec[(k + i) % len(rec)])
            times[name].append((time.perf_counter() - t0) / batch * 1e6)
        k += batch
    return {n: float(np.median(v)) for n, v in times.items()}


def step_cost(rounds: int = ROUNDS, batch: int = BATCH) -> dict[str, float]:
    """Median time per step() call [us]."""
    calls = {"KneeController.step": KneeController().step, "PDKneeController.step": PDKneeController().step}
    return _per_call_medians(calls, _recorded_inputs(), rounds, batch)


def _replay(ctrl: KneeController, window: list, fast: bool) -> None:
    """Replay ``window`` from a reset controller, as the walking loop calls it (floats in, torque out)."""
    ctrl.reset()
    if fast:
        for t, d, dd, sh, shd, mode, cmd in window:
            ctrl.step_values(t, d, dd, sh, shd, mode, cmd)
    else:
        for t, d, dd, sh, shd, mode, cmd in window:
            ctrl.step(t, KneeSensors(d, dd, sh, shd), KneeCommand(mode=mode, theta_cmd=cmd))


def fast_path_cost(rounds: int = FAST_ROUNDS, batch: int = FAST_BATCH) -> dict[str, dict[str, float]]:
    """Per-call cost [us] of ``step`` (dataclasses built per call) and ``step_values`` per phase window.

    Returns ``{phase: {"step": us, "step_values": us}}``, medians over interleaved rounds.
    """
    rec = [(t, s.theta_drive, s.theta_drive_dot, s.theta_shank, s.theta_shank_dot, c.mode, c.theta_cmd) for t, s, c in _recorded_inputs()]
    params = KneeParams.from_drive(build_knee_rig().options.drive)
    out = {}
    for phase, (i0, i1) in WINDOWS.items():
        window = rec[i0:i1]
        ctrls = {"step": KneeController(params), "step_values": KneeController(params)}
        cands = {name: (lambda c=c, f=(name == "step_values"): _replay(c, window, f)) for name, c in ctrls.items()}
        per_window = interleaved_medians_us(cands, rounds=rounds, batch=batch)
        out[phase] = {name: us / len(window) for name, us in per_window.items()}
    return out


def sim_speed(sim_s: float = SIM_S) -> dict[str, float]:
    """Simulated seconds per wall second: rig + controller, and bare mj_step."""
    rig = build_knee_rig()
    out = {}
    ctrl = KneeController(KneeParams.from_drive(rig.options.drive))
    cmd = KneeCommand(mode=KneeMode.EXTENSION, theta_cmd=HANG_ANGLE - 0.5)
    d = rig.make_data(theta_shank=HANG_ANGLE + 0.1)
    t0 = time.perf_counter()
    run_rig(rig, d, lambda t, s: ctrl.step(t, s, cmd), duration_s=sim_s, control_dt_s=0.001)
    out["rig + KneeController at 1 kHz (run_rig)"] = sim_s / (time.perf_counter() - t0)
    d = rig.make_data(theta_shank=HANG_ANGLE + 0.1)
    n = int(round(sim_s / rig.model.opt.timestep))
    t0 = time.perf_counter()
    for _ in range(n):
        mujoco.mj_step(rig.model, d)
    out["same model, mj_step only"] = sim_s / (time.perf_counter() - t0)
    return out


# Not measured by this script: the contact goals from `bipedlab experiment run ch5-knee-switch`
# (24 trials, seed 0, ideal sensors; see docs/knee.md), kept here so the results page has them.
SWITCH_FIGURES = (
    "Switch experiment (`bipedlab experiment run ch5-knee-switch [--set control_hz=250]`, 24 trials, seed 0; "
    "not re-measured by this script, see docs/knee.md). Defaults (thesis spline, `contact_follows_shank`), and the "
    "velocity-matching spline (`alt_`); the yardstick is the rig's own bang-bang minimum time from each trial's state:\n\n"
    "| metric | defaults 1 kHz | vel.-matching 1 kHz | defaults 250 Hz | vel.-matching 250 Hz |\n"
    "| --- | ---: | ---: | ---: | ---: |\n"
    "| switch time max [ms] | 33.2 | 33.2 | 35.6 | 35.6 |\n"
    "| excess over the rig's minimum time, max / mean [samples] (goal 1) | 1.00 / 0.55 | 1.00 / 0.55 | 1.75 / 0.76 | 1.75 / 0.76 |\n"
    "| relative velocity at contact, max / mean [rad/s] (goal 0.05) | 0.042 / 0.008 | 0.029 / 0.007 | 0.176 / 0.060 | 0.051 / 0.020 |\n"
    "| gap re-opening after contact, max [mrad] | 0.59 | 0.6 | 0.38 | 0.4 |\n\n"
    "The previous law (until this change): 34.4 ms, 0.315 rad/s and 22.6 mrad at 1 kHz; 46.4 ms and 0.44 rad/s at 250 Hz.\n"
)


def native_step_cost(rounds: int = ROUNDS, batch: int = BATCH) -> dict[str, float]:
    """Median time per call [us] of the C++ law (``_tick.KneeLaw.step``, one pybind11 call each) next to
    ``KneeController.step_values`` on the same recorded readings; empty when the extension is not built."""
    from bipedlab import native

    if not native.available():
        return {}
    rec = [(t, s.theta_drive, s.theta_drive_dot, s.theta_shank, s.theta_shank_dot, c.mode, c.theta_cmd, c.theta_cmd_dot)
           for t, s, c in _recorded_inputs()]
    params = KneeParams()
    calls = {"KneeController.step_values (Python)": KneeController(params).step_values,
             "_tick.KneeLaw.step (C++ via pybind11)": native._tick.KneeLaw(params).step}
    return _per_call_medians(calls, rec, rounds, batch)


def report(cost: dict[str, float], speed: dict[str, float], fast: dict[str, dict[str, float]], cpp: dict[str, float]) -> str:
    frows = "\n".join(
        f"| {ph} | {len(range(*WINDOWS[ph]))} | {v['step']:.2f} | {v['step_values']:.2f} | {v['step'] / v['step_values']:.2f} |"
        for ph, v in fast.items()
    )
    rows = "\n".join(f"| {k} | {v:.1f} | {v / 1000.0 * 100:.1f} % |" for k, v in cost.items())
    base = speed["same model, mj_step only"]
    srows = "\n".join(f"| {k} | {v:.1f} | {v / base:.3f} |" for k, v in speed.items())
    if cpp:
        py = cpp["KneeController.step_values (Python)"]
        crows = "\n".join(f"| {k} | {v:.2f} | {py / v:.2f} |" for k, v in cpp.items())
        cpp_text = ("The same law in C++ (`knee.hpp`, used by the compiled walking tick), called from Python through "
                    f"pybind11, next to the Python fast path; {ROUNDS} interleaved rounds x {BATCH} calls:\n\n"
                    "| call | median [us] | Python / this |\n| --- | ---: | ---: |\n" + crows + "\n\n")
    else:
        cpp_text = "(The compiled extension is not built: no C++ figure.)\n\n"
    return (
        "## knee\n\n"
        "Backlash-clutch knee controller (`bipedlab.knee`) and the single-leg rig scene (`bipedlab.sim.knee_rig`).\n\n"
        "- command: `python -m benchmarks.knee`\n"
        f"- machine: {platform.machine()}, {os.cpu_count()} cores shared with other jobs; python {platform.python_version()}, mujoco {mujoco.__version__}\n"
        f"- date: {datetime.date.today().isoformat()}\n"
        f"- step cost: {ROUNDS} interleaved rounds x {BATCH} calls on recorded rig readings (free, transition, contact); medians\n"
        f"- simulation: {SIM_S:g} s simulated, rig timestep {build_knee_rig().model.opt.timestep * 1e3:g} ms\n\n"
        "| call | median [us] | of the 1 kHz budget |\n| --- | ---: | ---: |\n" + rows + "\n\n"
        "Walking-loop call: `step(t, KneeSensors(...), KneeCommand(mode, theta_cmd))` with both dataclasses built per call, "
        f"vs `step_values(t, floats..., mode, theta_cmd)` (same torque bit for bit); {FAST_ROUNDS} interleaved rounds x "
        f"{FAST_BATCH} replays of a recorded window from a reset controller; medians per call:\n\n"
        "| window | samples | step + dataclasses [us] | step_values [us] | ratio |\n| --- | ---: | ---: | ---: | ---: |\n" + frows + "\n\n"
        + cpp_text
        + "| loop | simulated s / wall s | / mj_step only |\n| --- | ---: | ---: |\n" + srows + "\n\n"
        + SWITCH_FIGURES
    )


def main() -> None:
    text = report(step_cost(), sim_speed(), fast_path_cost(), native_step_cost())
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
