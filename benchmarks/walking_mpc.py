"""The DCM walk's loop cost (``bipedlab walk --controller mpc``) vs MuJoCo alone on the same model.

    python -m benchmarks.walking_mpc

Side by side in one process, interleaved rounds: (a) ``run_dcm_walk`` for prototype17, 6 steps
at 0.2 m/s, ideal drives, no video (sensors, the 250 Hz controller with its inverse dynamics QP and QP IK, the joint
servo, ``mj_step`` at 1 kHz, 100 Hz log); (a') the same walk with the inverse dynamics' Python twin
(tests/walking/_wbc_reference.py, numpy and DAQP) in place of the compiled QP; (b) the same model stepped by
MuJoCo alone for the same simulated time, replaying the logged torques (100 Hz, held), so the contacts are alike.
The inverse dynamics' share of the tick is timed around its calls (and, compiled, by its own clock).
Wall and CPU time (a shared machine's waits inflate the first, hardly the second). Medians over the rounds;
records benchmarks/results/walking_mpc.md (its own section; the other sections are kept).

Where a control tick's time goes: a separate walk per round (prototype17, 10 steps at 0.3 m/s), each part of the
loop timed around its calls in the CPU time of the loop's thread (sensors, the controller and in it the inverse dynamics, the
servo's command and drive, MuJoCo's steps, the energy sum, the truth log and in it the contact read, the fall check;
the loop's own overhead is the rest), the timers' own cost (a system call each, about 1.4 us, measured on a call that
does nothing) taken out.
"""

from __future__ import annotations

import collections
import datetime
import os
import platform
import time
from pathlib import Path

import sys

import mujoco
import numpy as np

from bipedlab.sim.dcm_walk import DcmWalkSetup, build_dcm_walk, run_dcm_walk
from bipedlab.walking.footsteps import VelocityCommand

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from walking.test_wbc_native import twin  # noqa: E402  (the Python twin, built from the compiled QP's setup)

ROUNDS = 3
OUT = Path(__file__).resolve().parent / "results" / "walking_mpc.md"
SETUP = DcmWalkSetup(robot="prototype17", command=VelocityCommand(vx=0.2), steps=6)
PARTS_SETUP = DcmWalkSetup(robot="prototype17", command=VelocityCommand(vx=0.3), steps=10)
# (label, owner, attribute) of each timed part; owners are resolved in _parts (classes, modules, the built walk's objects)
CHILD_OF_CTRL, CHILD_OF_LOG = "  of it: inverse dynamics call", "  of it: contact read"
PARTS = (("sensors", "reader", "read"), ("controller tick", "ctrl", "step"), (CHILD_OF_CTRL, "wbc", "solve"),
         ("joint servo: command", "JointServo", "command"), ("joint servo: drive (4 physics steps)", "JointServo", "apply"),
         ("MuJoCo mj_step (4 per tick)", "mujoco", "mj_step"), ("energy sum", "_PowerLog", "add"), ("truth log (100 Hz)", "TruthLog", "row"),
         (CHILD_OF_LOG, "dcm_walk_log", "contact_forces"), ("fall check", "FallCheck", "__call__"))


def _full(python_wbc: bool = False) -> tuple[float, float, np.ndarray, float, bool, float, float, float]:
    """(wall s, simulated s, logged torques, tick cost [us], fell, us per inverse dynamics call, us of it in C++, CPU s)."""
    sim = build_dcm_walk(SETUP)
    ctrl = sim.controller
    compiled = ctrl.wbc
    qp = ctrl.wbc = twin(compiled) if python_wbc else compiled
    solve, spent, inside = qp.solve, [], []

    def timed(q, v, targets):
        t = time.perf_counter()
        sol = solve(q, v, targets)
        spent.append(time.perf_counter() - t)
        if not python_wbc:
            inside.append((compiled._native.last_assembly_ns + compiled._native.last_qp_ns) * 1e-9)
        return sol

    qp.solve = timed
    c0, t0 = time.process_time(), time.perf_counter()
    out = run_dcm_walk(SETUP, sim=sim)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return (wall, out.duration_s, out.log["torque"], out.tick_cost_us, out.fell, float(np.median(spent)) * 1e6,
            float(np.median(inside)) * 1e6 if inside else float("nan"), cpu)


def _mujoco_alone(duration_s: float, torques: np.ndarray) -> tuple[float, float]:
    """(wall s, CPU s) of MuJoCo stepping the same model for ``duration_s`` [s] with ``torques`` replayed."""
    sim = build_dcm_walk(SETUP)
    m, d = sim.plant.model, sim.data
    n = int(round(duration_s / m.opt.timestep))
    per_row = max(1, n // max(len(torques), 1))
    c0, t0 = time.process_time(), time.perf_counter()
    for i in range(n):
        d.ctrl[:] = torques[min(i // per_row, len(torques) - 1)]
        mujoco.mj_step(m, d)
    return time.perf_counter() - t0, time.process_time() - c0


def _timed(label: str, fn, spent: dict, calls: collections.Counter):
    """``fn`` counting its calls and the loop thread's CPU time in them under ``label``."""
    clock = time.thread_time

    def wrapper(*args, **kwargs):
        t = clock()
        out = fn(*args, **kwargs)
        spent[label] += clock() - t
        calls[label] += 1
        return out
    return wrapper


def _timer_cost(n: int = 20000) -> tuple[float, float]:
    """(CPU s a timed call adds inside its own interval, CPU s it adds in all), from timing a call that does nothing."""
    spent, calls = collections.defaultdict(float), collections.Counter()
    noop = lambda: None  # noqa: E731
    timed = _timed("noop", noop, spent, calls)
    t0 = time.thread_time()
    for _ in range(n):
        timed()
    t1 = time.thread_time()
    for _ in range(n):
        noop()
    t2 = time.thread_time()
    return spent["noop"] / n, max((t1 - t0) - (t2 - t1), 0.0) / n


def _parts() -> tuple[dict[str, float], float]:
    """Per control tick [CPU us of the loop's thread]: each part of :data:`PARTS`, the loop's rest and the whole loop, the
    timers' own cost taken out (:func:`_timer_cost`); and the walk's CPU time per simulated second."""
    from bipedlab.sim import dcm_walk, dcm_walk_log

    sim = build_dcm_walk(PARTS_SETUP)
    owners = {"reader": sim.reader, "ctrl": sim.controller, "wbc": sim.controller.wbc, "JointServo": dcm_walk.JointServo, "mujoco": mujoco,
              "_PowerLog": getattr(dcm_walk, "_PowerLog", None), "TruthLog": dcm_walk.TruthLog, "dcm_walk_log": dcm_walk_log, "FallCheck": dcm_walk.FallCheck}
    parts = [p for p in PARTS if owners[p[1]] is not None]
    spent: dict[str, float] = collections.defaultdict(float)
    calls = collections.Counter()
    inside, whole = _timer_cost()
    saved = [(owners[o], a, getattr(owners[o], a)) for _, o, a in parts]
    try:
        for (label, _, _), (owner, attr, fn) in zip(parts, saved):
            setattr(owner, attr, _timed(label, fn, spent, calls))
        c0 = time.thread_time()
        out = run_dcm_walk(PARTS_SETUP, sim=sim)
        cpu = time.thread_time() - c0
    finally:
        for owner, attr, fn in saved:
            if owner in (sim.reader, sim.controller, sim.controller.wbc):
                delattr(owner, attr)
            else:
                setattr(owner, attr, fn)
    ticks = calls["controller tick"]
    labels = [label for label, _, _ in parts]
    net = {k: spent[k] - calls[k] * inside for k in labels}  # each part without its own timer
    for child, parent in ((CHILD_OF_CTRL, "controller tick"), (CHILD_OF_LOG, "truth log (100 Hz)")):  # nor its timed callees' timers
        net[parent] -= calls[child] * whole
    loop = cpu - sum(calls.values()) * whole
    top = [k for k in labels if not k.startswith(" ")]
    per_tick = {k: 1e6 * net[k] / ticks for k in labels}
    per_tick["loop's rest (the while loop, pushes, progress, bookkeeping; log columns at the end)"] = 1e6 * (loop - sum(net[k] for k in top)) / ticks
    per_tick["whole loop"] = 1e6 * loop / ticks
    return per_tick, loop / out.duration_s


MINE = "## DCM walk (`--controller mpc`) loop cost"


def _kept() -> tuple[str, str]:
    """What a run keeps of the results file: its own section's ``###`` subsections (the earlier measurements, written
    by hand) and the sections other benchmarks write (``benchmarks.qp_ik``'s), as they are."""
    if not OUT.exists():
        return "", ""
    parts = ("\n" + OUT.read_text()).split("\n## ")[1:]
    own = next((p for p in parts if ("## " + p).startswith(MINE)), "")
    history = "".join("\n### " + h.rstrip("\n") + "\n" for h in ("\n" + own).split("\n### ")[1:])
    return history, "".join("\n## " + p.rstrip("\n") + "\n" for p in parts if not ("## " + p).startswith(MINE))


def main() -> None:
    full, py_full, alone, ticks, py_ticks, wbc, wbc_in, py_wbc = [], [], [], [], [], [], [], []
    full_cpu, py_cpu, alone_cpu = [], [], []  # CPU s per simulated s: what a loaded machine's waits do not inflate
    parts, parts_rtf = [], []
    fell = False
    for _ in range(ROUNDS):
        p, w = _parts()
        parts.append(p)
        parts_rtf.append(w)
        wall, sim_s, tau, tick, f, w, w_in, cpu = _full()
        fell |= f
        full.append(wall / sim_s)
        full_cpu.append(cpu / sim_s)
        ticks.append(tick)
        wbc.append(w)
        wbc_in.append(w_in)
        wall, sim_py, _, tick, f, w, _, cpu = _full(python_wbc=True)
        fell |= f
        py_full.append(wall / sim_py)
        py_cpu.append(cpu / sim_py)
        py_ticks.append(tick)
        py_wbc.append(w)
        a_wall, a_cpu = _mujoco_alone(sim_s, tau)
        alone.append(a_wall / sim_s)
        alone_cpu.append(a_cpu / sim_s)
    f_med, a_med, p_med = float(np.median(full)), float(np.median(alone)), float(np.median(py_full))
    ratios = [a / b for a, b in zip(full, alone)]
    med = lambda x: float(np.median(x))  # noqa: E731
    lines = [
        MINE,
        "",
        f"`python -m benchmarks.walking_mpc` on {datetime.date.today()}, {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"load average {os.getloadavg()[0]:.1f}; prototype17, 6 steps at 0.2 m/s, ideal drives, {ROUNDS} interleaved rounds (medians){'; a round fell' if fell else ''}.",
        "",
        "| what | s per simulated s | real-time factor | CPU s per simulated s |",
        "| --- | --- | --- | --- |",
        f"| full loop (controller at 250 Hz in Python, inverse dynamics compiled) | {f_med:.4f} | {1 / f_med:.1f}x | {med(full_cpu):.4f} |",
        f"| the same with the inverse dynamics' Python twin (numpy + DAQP) | {p_med:.4f} | {1 / p_med:.1f}x | {med(py_cpu):.4f} |",
        f"| MuJoCo alone, same model and time | {a_med:.4f} | {1 / a_med:.1f}x | {med(alone_cpu):.4f} |",
        "",
        f"Ratio full / MuJoCo alone, pair by pair: {', '.join(f'{r:.1f}' for r in ratios)} (median {float(np.median(ratios)):.1f}; goal 1.3); "
        f"in CPU time {', '.join(f'{a / b:.1f}' for a, b in zip(full_cpu, alone_cpu))} (median {float(np.median([a / b for a, b in zip(full_cpu, alone_cpu)])):.1f}). "
        f"Ratio Python twin / compiled, pair by pair: {', '.join(f'{a / b:.2f}' for a, b in zip(py_full, full))}.",
        "",
        "| per 4 ms controller tick (medians) | compiled inverse dynamics | Python twin |",
        "| --- | ---: | ---: |",
        f"| whole controller tick [us] | {med(ticks):.0f} | {med(py_ticks):.0f} |",
        f"| inverse dynamics call [us] | {med(wbc):.0f} | {med(py_wbc):.0f} |",
        f"| of which inside C++ (model terms, QP assembly and solve) [us] | {med(wbc_in):.0f} | - |",
        "",
        "Goal for 20x real time: about 200 us per 4 ms controller tick in all (MuJoCo's four steps included).",
        "",
        f"Where a tick's time goes (prototype17, 10 steps at 0.3 m/s, each part timed around its calls in the loop thread's CPU time, "
        f"the timers' own cost out, median of {ROUNDS} walks; {1 / med(parts_rtf):.1f}x real time in CPU time):",
        "",
        "| part | CPU us per 4 ms tick |",
        "| --- | ---: |",
        *[f"| {k.replace('  ', '&nbsp;&nbsp;')} | {med([p.get(k, 0.0) for p in parts]):.1f} |" for k in parts[0]],
        "",
    ]
    OUT.parent.mkdir(parents=True, exist_ok=True)
    history, others = _kept()
    OUT.write_text("\n".join(lines) + history + others)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
