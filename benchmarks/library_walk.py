"""Walking the gait library in MuJoCo: level walks, the speed profile, the 0.5 m/s gait on the drives, slopes.

    python -m benchmarks.library_walk                 # builds a small library (speeds 0.2-0.5, step times 0.2/0.3/0.333, slopes -15..15)
    python -m benchmarks.library_walk --library DIR   # walks an existing library (e.g. the 1000-gait build)
    python -m benchmarks.library_walk --top-speed     # prototype17's top speed: 0.5-0.9 m/s x 0.25/0.3 s steps, 20 steps each,
                                                      # on spec, rig, free drives and on the BLDC drives `bipedlab design` sizes
                                                      # from the free walk (its section of benchmarks/results/library_walk.md),
                                                      # each with the default, the braking (FAST_STOP) and the capture stop
                                                      # (CAPTURE_STOP), and the 0.8 m/s walk's neighbours on the spec's drives
                                                      # and its BLDC design
    python -m benchmarks.library_walk --regulation    # the walked speed against the gait's on App. A's drives, steps anchored
                                                      # where the soles land and on the gait's plan (anchor_to_plan 0, 1)
    python -m benchmarks.library_walk --stops         # the stops on neighbourhoods of fast walks (gaits +-0.05 m/s x 19-21
                                                      # steps; spec, free, BLDC around 0.8 m/s, App. A's drives around 0.5 m/s)

Every walk is ``bipedlab walk --robot prototype17 --gait-library DIR ...`` through the same
:func:`bipedlab.sim.library_walk.run_library_walk`; drives: ``spec`` (ideal torque sources at the spec's
12 N m / 8 rad/s), ``rig`` (App. A's DC drive, ``bipedlab.joints.rig.drive_params(RigParams())``), ``free``
(no limit: what the walk needs).
"""

from __future__ import annotations

import datetime
import os
import platform
import sys
import tempfile
import warnings
from pathlib import Path


HERE = Path(__file__).resolve().parent
OUT = HERE / "results" / "library_walk.md"
TOP_TITLE = "## Top speed with optimized gaits"
SLOPES = (5.0, 10.0, 15.0)
TOP_SPEEDS = (0.5, 0.6, 0.7, 0.8, 0.9)
TOP_STEP_TIMES = (0.25, 0.3)
TOP_STEPS = 20
# the braking stop (docs/library_walk.md): the closing step brakes on its stance sole and lands early, the standing puts
# an unloaded latched sole back down
FAST_STOP = {"closing_brake": True, "closing_swing_lead": 0.15, "stop_unlatch": True}
# the capture stop (docs/library_walk.md): 3 closing steps and the standing under the DCM law, the ZMP held on the soles
CAPTURE_STOP = {"capture_stop": True, "closing_steps": 3}
STOPS = (("default", {}), ("braking", FAST_STOP), ("capture", CAPTURE_STOP))
NEIGHBOURS = ((0.75, 0.8, 0.85), (19, 20, 21))  # gait speeds x steps around the 0.8 m/s, 0.25 s walk on its BLDC design


def _build_small(folder: Path) -> None:
    from bipedlab.library import STORE_FILE, LibrarySpec, LibraryStore, build_library

    spec = LibrarySpec(robot="prototype17", speeds_m_s=(0.2, 0.3, 0.4, 0.5), step_times_s=(0.2, 0.3, 1 / 3), slopes_deg=(-15.0, -10.0, 0.0, 10.0, 15.0))
    with LibraryStore(folder / STORE_FILE) as store:
        build_library(spec, store, workers=1)


def _build_top(folder: Path) -> None:
    from bipedlab.library import STORE_FILE, LibrarySpec, LibraryStore, build_library

    with LibraryStore(folder / STORE_FILE) as store:
        build_library(LibrarySpec(robot="prototype17", speeds_m_s=TOP_SPEEDS, step_times_s=TOP_STEP_TIMES), store, workers=1)


def _walk(lib, *, profile, step_time, steps=10, slope=0.0, adaptation="compensation", drive="spec", keep=None, stop=None) -> dict:
    """One walk; ``drive``: spec, rig, free or a `bipedlab design` folder. ``keep``: a list that gets the outcome.
    ``stop``: more LibraryWalkParams fields (the stop's options)."""
    from bipedlab.cli.commands.walk_mpc import drive_setup
    from bipedlab.sim.library_walk import LibraryWalkSetup, run_library_walk
    from bipedlab.walking.library_walk import LibraryWalkParams, SlopeAdaptation
    from bipedlab.cli.commands.walk_library import library_metrics

    params = LibraryWalkParams(speed_profile=profile, step_time_s=step_time, steps=steps, slope_deg=slope, adaptation=SlopeAdaptation(adaptation), **(stop or {}))
    kw = drive_setup("ideal" if drive == "spec" else drive)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out = run_library_walk(LibraryWalkSetup(lookup=lambda v, T, s: lib.lookup(speed=v, step_time=T, slope=s), params=params, **kw))
    if keep is not None:
        keep.append(out)
    return library_metrics(out, params, robot="prototype17", drive=drive)


def _trajectory(out, path: Path) -> bool:
    """What the joints did from the third step to the last one walked (a free-drive walk), saved for
    ``bipedlab design --trajectory``; False if the walk did not get that far."""
    import numpy as np

    from bipedlab.actuators.trajectory import Trajectory

    log = out.log
    i = np.flatnonzero((log["step"] >= 2) & (log["step"] < TOP_STEPS) & ~log["stopped"])
    if out.fell and (out.stop_t is None or out.fall_time_s < out.stop_t) or len(i) < 10:
        return False
    Trajectory(log["t"][i] - log["t"][i[0]], log["joint_vel"][i], log["torque"][i], tuple(out.joint_names)).save(path)
    return True


def _design(traj: Path, out: Path) -> dict:
    import contextlib
    import io
    import json

    from bipedlab.cli.main import main as cli

    with contextlib.redirect_stdout(io.StringIO()):
        code = cli(["design", "--robot", "prototype17", "--trajectory", str(traj), "--technology", "bldc", "--margin", "0.1", "--out", str(out)])
    m = out / "metrics.json"
    return {"exit": code, **(json.loads(m.read_text()) if m.exists() else {})}


def top_speed(lib, label: str) -> None:
    """Every speed x step time of ``TOP_SPEEDS`` x ``TOP_STEP_TIMES``, 20 steps then 1 s standing, on the spec's ideal
    drives, App. A's DC drives, unlimited drives and the BLDC drives sized from that unlimited walk."""
    head = ("| gait [m/s, s] | drives | stop | steps | end | mean speed [m/s] | steady [m/s] | steps/s | max torque ratio (joint) | "
            "max speed ratio (joint) | max current ratio | current-limited share |")
    lines = [TOP_TITLE, "",
             f"Command: `python -m benchmarks.library_walk --top-speed{' --library DIR' if 'the library in' in label else ''}` on {label}; "
             f"machine: {platform.machine()}, {os.cpu_count()} cores (shared with other jobs, load average {os.getloadavg()[0]:.1f}); {datetime.date.today()}.",
             "", f"Every walk: {TOP_STEPS} steps of the library's gait (lookup at the gait's speed and step time), one closing step, then 1 s standing "
             "(`bipedlab walk --robot prototype17 --gait-library DIR --speed-profile V --step-time T --steps 20 --drive D`). "
             "Drives: `spec` (`--drive ideal`) ideal torque sources at the spec's 12 N m / 8 rad/s; `rig` App. A's DC drive (RE 30, GP 32 C 111:1, 3 A, 36 V) "
             "in the 250 Hz loop; `free` no limit; `bldc` the modules `bipedlab design --trajectory T --technology bldc --margin 0.1` sizes "
             "from the free walk's joint speeds and torques (third to last step), FOC drivers in the loop. Ratios: over the drive's driving "
             "peak torque (a back-driven gear passes more), its no-load speed, its current limit. Stops: `default` the library walk's "
             f"defaults; `braking` {', '.join(f'`{k}={v}`' for k, v in FAST_STOP.items())} (docs/library_walk.md, \"A braking stop\"); "
             f"`capture` {', '.join(f'`{k}={v}`' for k, v in CAPTURE_STOP.items())} (docs/library_walk.md, \"The capture stop\").", "", head,
             "|---|---|---|---:|---|---:|---:|---:|---|---|---:|---:|"]
    best: dict[str, tuple[float, float, dict] | None] = {}
    tmp = Path(tempfile.mkdtemp(prefix="library_top_"))
    for v in TOP_SPEEDS:
        for T in TOP_STEP_TIMES:
            free_ok = False
            for drive in ("spec", "rig", "free", "bldc"):
                name, where = drive, drive
                if drive == "bldc":
                    if not free_ok:
                        lines.append(f"| {v:g}, {T:g} | bldc | - | - | no design (the free walk did not walk) | - | - | - | - | - | - | - |")
                        continue
                    des = _design(tmp / f"traj_{v}_{T}.npz", tmp / f"design_{v}_{T}")
                    if not des.get("feasible"):
                        lines.append(f"| {v:g}, {T:g} | bldc | - | - | design infeasible (exit {des.get('exit')}) | - | - | - | - | - | - | - |")
                        continue
                    mods = ", ".join(sorted({s["motor"] for s in des["selected"].values() if s}))
                    name, where = f"bldc ({des['drive_mass_kg']:.1f} kg at {des['voltage_v']:.0f} V: {mods})", str(tmp / f"design_{v}_{T}")
                for stop_name, stop in STOPS:
                    keep: list = []
                    m = _walk(lib, profile=(v,), step_time=T, steps=TOP_STEPS, drive=where, keep=keep, stop=stop)
                    if drive == "free" and stop_name == "default":
                        free_ok = _trajectory(keep[0], tmp / f"traj_{v}_{T}.npz")
                    key = (drive, stop_name)
                    if m["steps_completed"] == TOP_STEPS and m["stood"] and (best.get(key) is None or m["mean_speed_m_s"] > best[key][2]["mean_speed_m_s"]):
                        best[key] = (v, T, m)
                    lines.append(f"| {v:g}, {T:g} | {name} | {stop_name} | {m['steps_completed']} / {TOP_STEPS} | {_end(m, keep[0])} | {_f(m['mean_speed_m_s'], '.3f')} | "
                                 f"{_f(m['steady_speed_m_s'], '.3f')} | {_f(m['step_frequency_hz'])} | {_f(m['max_torque_ratio'])} ({m['max_torque_ratio_joint']}) | "
                                 f"{_f(m['max_speed_ratio'])} ({m['max_speed_ratio_joint']}) | {_f(m['max_current_ratio'])} | {_f(m['current_limited_share'])} |")
                    print(lines[-1], flush=True)
    lines += ["", "Highest measured mean speed that walked 20 steps and stood 1 s after them, per drive set and stop:", "",
              "| drives | stop | gait [m/s, s] | mean / steady speed [m/s] | steps/s | max torque / speed / current ratio |", "|---|---|---|---|---:|---|"]
    for drive in ("spec", "rig", "free", "bldc"):
        for stop_name, _ in STOPS:
            b = best.get((drive, stop_name))
            if b is None:
                lines.append(f"| {drive} | {stop_name} | none | - | - | - |")
                continue
            v, T, m = b
            lines.append(f"| {drive} | {stop_name} | {v:g}, {T:g} | {_f(m['mean_speed_m_s'], '.3f')} / {_f(m['steady_speed_m_s'], '.3f')} | "
                         f"{_f(m['step_frequency_hz'])} | {_f(m['max_torque_ratio'])} / {_f(m['max_speed_ratio'])} / {_f(m['max_current_ratio'])} |")
    lines += _neighbours(lib, tmp)
    _write(lines, top=True)


def _end(m: dict, out) -> str:
    if m["fell"] and out.stop_t is not None and m["fall_time_s"] >= out.stop_t:
        return "fell {:.2f} s into the standing".format(m["fall_time_s"] - out.stop_t)
    return "fell at {:.2f} s".format(m["fall_time_s"]) if m["fell"] else ("stands" if m["stood"] else "did not finish")


def _neighbours(lib, tmp: Path) -> list[str]:
    """The 0.8 m/s, 0.25 s walk's neighbours (gait speeds x steps of ``NEIGHBOURS``) on the spec's ideal drives and on
    that walk's BLDC design, each stop."""
    design = tmp / "design_0.8_0.25"
    drives = [("spec", "spec")] + ([("its BLDC design", str(design))] if (design / "metrics.json").exists() else [])
    lines = []
    for label, where in drives:
        lines += ["", f"### Neighbours of the 0.8 m/s, 0.25 s walk ({label}, 1 s standing after)", "",
                  "| gait [m/s] | steps | stop | end | mean speed [m/s] | max torque / speed / current ratio |", "|---:|---:|---|---|---:|---|"]
        stood = {name: 0 for name, _ in STOPS}
        for v in NEIGHBOURS[0]:
            for n in NEIGHBOURS[1]:
                for stop_name, stop in STOPS:
                    keep: list = []
                    m = _walk(lib, profile=(v,), step_time=0.25, steps=n, drive=where, keep=keep, stop=stop)
                    stood[stop_name] += int(m["steps_completed"] == n and m["stood"])
                    lines.append(f"| {v:g} | {n} | {stop_name} | {_end(m, keep[0])} | {_f(m['mean_speed_m_s'], '.3f')} | "
                                 f"{_f(m['max_torque_ratio'])} / {_f(m['max_speed_ratio'])} / {_f(m['max_current_ratio'])} |")
                    print(lines[-1], flush=True)
        total = len(NEIGHBOURS[0]) * len(NEIGHBOURS[1])
        lines += ["", "Walked all steps and stood: " + ", ".join(f"{name} {k} of {total}" for name, k in stood.items()) + "."]
    if len(drives) == 1:
        lines += ["", "(no BLDC design for the 0.8 m/s, 0.25 s walk: its neighbours there not walked)"]
    return lines


def _write(lines: list[str], *, top: bool) -> None:
    """Write the main figures (``top`` False) or the top-speed section (True) into ``OUT``, keeping the other parts
    (the sections after the top-speed one, e.g. ``STOPS_TITLE``'s)."""
    old = OUT.read_text() if OUT.exists() else ""
    main_part, _, top_part = old.partition(TOP_TITLE)
    rest = top_part[top_part.find("\n## ") + 1:] if "\n## " in top_part else ""
    text = "\n".join(lines) + "\n"
    if top:
        out = (main_part.rstrip("\n") + "\n\n" + text if main_part.strip() else text) + ("\n" + rest if rest else "")
    else:
        out = text + ("\n" + TOP_TITLE + top_part if top_part else "")
    OUT.parent.mkdir(exist_ok=True)
    OUT.write_text(out)
    print(f"wrote {OUT}")


def _write_section(title: str, lines: list[str]) -> None:
    """Put the section ``title`` (``lines`` from its heading on) into ``OUT``: in place of the old one, else at the end."""
    old = OUT.read_text() if OUT.exists() else ""
    text = "\n".join(lines) + "\n"
    if title in old:
        head, _, tail = old.partition(title)
        after = tail[tail.find("\n## ") + 1:] if "\n## " in tail else ""
        out = head + text + ("\n" + after if after else "")
    else:
        out = old.rstrip("\n") + "\n\n" + text
    OUT.write_text(out)
    print(f"wrote {OUT}")


STOPS_TITLE = "## Stops after fast walks: neighbourhoods"
# (drives, centre gait speed): the gaits at the centre and +-0.05 m/s, 0.25 s steps, x 19, 20, 21 steps; "bldc": the
# modules `bipedlab design` sizes from the free walk of the centre gait (as in the top-speed table)
STOP_NEIGHBOURHOODS = (("spec", 0.8), ("free", 0.8), ("bldc", 0.8), ("rig", 0.5))
# more walks on App. A's drives: (gait speed, step time, steps)
STOP_RIG_MORE = tuple((0.5, T, 20) for T in (0.26, 0.27, 0.28)) + tuple((0.5, 0.25, n) for n in (10, 15, 25, 30)) + \
    tuple((v, 0.3, n) for v in (0.5, 0.6) for n in NEIGHBOURS[1])


def stop_neighbourhoods(lib, label: str) -> None:
    """Every stop of ``STOPS`` on every neighbourhood of ``STOP_NEIGHBOURHOODS``: how many walk all steps and stand."""
    tmp = Path(tempfile.mkdtemp(prefix="library_stops_"))
    lines = [STOPS_TITLE, "",
             f"Command: `python -m benchmarks.library_walk --stops --library DIR` on {label}; machine: {platform.machine()}, "
             f"{os.cpu_count()} cores (shared with other jobs, load average {os.getloadavg()[0]:.1f}); {datetime.date.today()}.", "",
             "Gaits at the centre speed and +-0.05 m/s (the library's lookup interpolates), 0.25 s steps, x 19, 20, 21 steps, then 1 s "
             "standing. A walk counts if it made all its steps and stood. Ratios: max torque / speed / current over the drive's "
             "(spec: the spec's 12 N m / 8 rad/s, which its ideal drives do not enforce; rig: App. A's DC drive, the torque over "
             "its driving peak, a back-driven gear passes up to 2.07).", "",
             "| drives | gait [m/s] | steps | stop | end | mean speed [m/s] | max torque / speed / current ratio |", "|---|---:|---:|---|---|---:|---|"]
    summary = []
    for drive, centre in STOP_NEIGHBOURHOODS:
        where = drive
        if drive == "bldc":
            keep: list = []
            _walk(lib, profile=(centre,), step_time=0.25, steps=TOP_STEPS, drive="free", keep=keep)
            des = _design(tmp / "traj.npz", tmp / "design") if _trajectory(keep[0], tmp / "traj.npz") else {}
            if not des.get("feasible"):
                summary.append(f"| bldc | {centre:g} | - | no design | - |")
                continue
            mods = ", ".join(sorted({s["motor"] for s in des["selected"].values() if s}))
            drive, where = f"bldc ({des['drive_mass_kg']:.1f} kg at {des['voltage_v']:.0f} V: {mods})", str(tmp / "design")
        stood = {name: [] for name, _ in STOPS}
        for v in (round(centre - 0.05, 2), centre, round(centre + 0.05, 2)):
            for n in NEIGHBOURS[1]:
                for stop_name, stop in STOPS:
                    keep = []
                    m = _walk(lib, profile=(v,), step_time=0.25, steps=n, drive=where, keep=keep, stop=stop)
                    if m["steps_completed"] == n and m["stood"]:
                        stood[stop_name].append(m["mean_speed_m_s"])
                    lines.append(f"| {drive} | {v:g} | {n} | {stop_name} | {_end(m, keep[0])} | {_f(m['mean_speed_m_s'], '.3f')} | "
                                 f"{_f(m['max_torque_ratio'])} / {_f(m['max_speed_ratio'])} / {_f(m['max_current_ratio'])} |")
                    print(lines[-1], flush=True)
        for stop_name, _ in STOPS:
            sp = stood[stop_name]
            summary.append(f"| {drive.split(' (')[0]} | {centre:g} | {stop_name} | {len(sp)} of 9 | "
                           f"{f'{min(sp):.3f}-{max(sp):.3f}' if sp else '-'} |")
    more = {name: [] for name, _ in STOPS}
    for v, T, n in STOP_RIG_MORE:
        for stop_name, stop in STOPS:
            keep = []
            m = _walk(lib, profile=(v,), step_time=T, steps=n, drive="rig", keep=keep, stop=stop)
            more[stop_name].append(m["mean_speed_m_s"] if m["steps_completed"] == n and m["stood"] else None)
            lines.append(f"| rig | {v:g}, {T:g} s | {n} | {stop_name} | {_end(m, keep[0])} | {_f(m['mean_speed_m_s'], '.3f')} | "
                         f"{_f(m['max_torque_ratio'])} / {_f(m['max_speed_ratio'])} / {_f(m['max_current_ratio'])} |")
            print(lines[-1], flush=True)
    for stop_name, _ in STOPS:
        sp = [x for x in more[stop_name] if x is not None]
        summary.append(f"| rig, more (0.5 m/s at 0.26-0.28 s x 20 steps, at 0.25 s x 10-30 steps; 0.5, 0.6 m/s at 0.3 s x 19-21) | - | {stop_name} | "
                       f"{len(sp)} of {len(STOP_RIG_MORE)} | {f'{min(sp):.3f}-{max(sp):.3f}' if sp else '-'} |")
    lines += ["", "Walked all steps and stood, per neighbourhood and stop (the library's lookup clips a speed below its grid to "
              "the grid's end: with a library from 0.5 m/s the rig's 0.45 m/s walks are its 0.5 m/s ones):", "",
              "| drives | centre gait [m/s] | stop | stood | mean speeds of those [m/s] |", "|---|---:|---|---|---|"] + summary
    _write_section(STOPS_TITLE, lines)


def _f(x, fmt=".2f") -> str:
    return "n/a" if x is None else format(x, fmt)


def _row(label: str, m: dict) -> str:
    end = "fell at {:.2f} s".format(m["fall_time_s"]) if m["fell"] else ("stands" if m["stood"] else "did not finish")
    return (f"| {label} | {m['steps_completed']} / {m['steps_planned']} | {end} | {_f(m['mean_speed_m_s'], '.3f')} | {_f(m['step_frequency_hz'])} | "
            f"{_f(m['max_torque_nm'], '.1f')} ({m['max_torque_ratio_joint']}, {_f(m['max_torque_ratio'])}) | "
            f"{_f(m['max_joint_speed_rad_s'], '.1f')} ({m['max_speed_ratio_joint']}, {_f(m['max_speed_ratio'])}) | {_f(m['max_current_ratio'])} | "
            f"{_f(m['p99_torque_ff_nm'], '.1f')} / {_f(m['p99_torque_pd_nm'], '.1f')} |")


def steepest(lib, *, adaptation: str, sign: float, step_time: float = 0.2, speed: float = 0.3) -> tuple[float, float, list[tuple[float, dict]]]:
    """Every one of ``SLOPES`` (up: sign +1, down: -1) walked: the steepest that made 10 steps and stood, and the
    steepest up to which every one did (the walks are not monotonic in the slope)."""
    best, every, tried = 0.0, 0.0, []
    for s in SLOPES:
        m = _walk(lib, profile=(speed,), step_time=step_time, slope=sign * s, adaptation=adaptation)
        tried.append((sign * s, m))
        ok = not m["fell"] and m["stood"] and m["steps_completed"] >= 10
        if ok:
            best = sign * s
            if every == sign * (s - 5.0) or (s == SLOPES[0] and every == 0.0):
                every = sign * s
    return best, every, tried


REGULATION_TITLE = "## Regulated speed on App. A's drives: steps anchored on the gait's plan (2026-12-22)"
REGULATION_SPEEDS = (0.5, 0.6, 0.7, 0.8, 0.9)
REGULATION_STEPS = (19, 20, 21)


def _build_regulation(folder: Path) -> None:
    from bipedlab.library import STORE_FILE, LibrarySpec, LibraryStore, build_library

    with LibraryStore(folder / STORE_FILE) as store:
        build_library(LibrarySpec(robot="prototype17", speeds_m_s=REGULATION_SPEEDS, step_times_s=(0.3,)), store, workers=1)


def regulation(lib, label: str) -> None:
    """The walked speed against the gait's on App. A's DC drives, with each step anchored where the sole landed
    (``anchor_to_plan`` 0, before 2026-12-22) and on the gait's plan (1, the default): every gait of
    ``REGULATION_SPEEDS`` at 0.3 s steps x ``REGULATION_STEPS`` steps, default and capture stop, then 1 s standing."""
    lines = [REGULATION_TITLE, "",
             f"Command: `python -m benchmarks.library_walk --regulation{' --library DIR' if 'the library in' in label else ''}` on {label}; "
             f"machine: {platform.machine()}, {os.cpu_count()} cores (shared with other jobs, load average {os.getloadavg()[0]:.1f} at the start); {datetime.date.today()}.",
             "", "Every walk: `bipedlab walk --robot prototype17 --gait-library DIR --speed-profile V --step-time 0.3 --steps N --drive rig "
             "[--set capture_stop=true --set closing_steps=3] --set anchor_to_plan=A`, N = 19, 20, 21, then 1 s standing. Speed error: the "
             "20-step walk's mean speed over the gait's. Ratios (20 steps): torque over the drive's driving peak (a back-driven gear passes more), "
             "speed over its no-load speed, current over the bridge's limit; limited: share of leg samples at the current limit.", "",
             "| gait [m/s] | anchor | stop | stands (19, 20, 21 steps) | mean / steady speed, 20 steps [m/s] | speed error | steps/s | torque / speed / current ratio | limited |",
             "|---:|---:|---|---|---|---:|---:|---|---:|"]
    best: dict[float, tuple[float, dict] | None] = {0.0: None, 1.0: None}
    for v in REGULATION_SPEEDS:
        for anchor in (0.0, 1.0):
            for stop_name, stop in (("default", {}), ("capture", CAPTURE_STOP)):
                ends, m20 = [], None
                for n in REGULATION_STEPS:
                    keep: list = []
                    m = _walk(lib, profile=(v,), step_time=0.3, steps=n, drive="rig", keep=keep, stop={**stop, "anchor_to_plan": anchor})
                    ends.append("stands" if m["steps_completed"] == n and m["stood"] else (f"{m['steps_completed']} steps" if m["steps_completed"] < n else "falls"))
                    if n == 20:
                        m20 = m
                        if m["stood"] and m["steps_completed"] == n and abs(m["mean_speed_m_s"] / v - 1) <= 0.1 and (best[anchor] is None or m["mean_speed_m_s"] > best[anchor][1]["mean_speed_m_s"]):
                            best[anchor] = (v, m)
                m = m20
                err = f"{100 * (m['mean_speed_m_s'] / v - 1):+.1f} %" if m["mean_speed_m_s"] else "-"
                lines.append(f"| {v:g} | {anchor:g} | {stop_name} | {sum(e == 'stands' for e in ends)} of 3 ({', '.join(ends)}) | {_f(m['mean_speed_m_s'], '.3f')} / "
                             f"{_f(m['steady_speed_m_s'], '.3f')} | {err} | {_f(m['step_frequency_hz'])} | {_f(m['max_torque_ratio'])} / {_f(m['max_speed_ratio'], '.3f')} / "
                             f"{_f(m['max_current_ratio'])} | {_f(m['current_limited_share'])} |")
                print(lines[-1], flush=True)
    lines += ["", "Fastest 20-step walk that stands with its mean speed within 10 % of its gait's:", ""]
    for anchor, b in best.items():
        lines.append(f"- anchor {anchor:g}: " + ("none" if b is None else f"the {b[0]:g} m/s gait, {b[1]['mean_speed_m_s']:.3f} m/s mean ({100 * (b[1]['mean_speed_m_s'] / b[0] - 1):+.1f} %), "
                                                 f"{b[1]['step_frequency_hz']:.2f} steps/s"))
    _write_section(REGULATION_TITLE, lines)


def main(argv: list[str] | None = None) -> None:
    from bipedlab.library import GaitLibrary

    argv = sys.argv[1:] if argv is None else argv
    if "--library" in argv:
        folder = Path(argv[argv.index("--library") + 1])
        label = f"the library in `--library` ({folder.name})"
    elif "--regulation" in argv:
        folder = Path(tempfile.mkdtemp(prefix="library_walk_regulation_"))
        _build_regulation(folder)
        label = f"a {len(REGULATION_SPEEDS)}-gait library built by this script (speeds {', '.join(f'{v:g}' for v in REGULATION_SPEEDS)} m/s, 0.3 s steps, level)"
    elif "--top-speed" in argv or "--stops" in argv:
        folder = Path(tempfile.mkdtemp(prefix="library_walk_top_"))
        _build_top(folder)
        label = (f"a {len(TOP_SPEEDS)} x {len(TOP_STEP_TIMES)} library built by this script (speeds {', '.join(f'{v:g}' for v in TOP_SPEEDS)} m/s, "
                 f"step times {', '.join(f'{T:g}' for T in TOP_STEP_TIMES)} s, level)")
    else:
        folder = Path(tempfile.mkdtemp(prefix="library_walk_"))
        _build_small(folder)
        label = "a 4 x 3 x 5 library built by this script (speeds 0.2-0.5 m/s, step times 0.2, 0.3, 1/3 s, slopes -15, -10, 0, 10, 15 deg)"
    lib = GaitLibrary.open(folder)
    if "--library" in argv:
        sp = lib.spec
        label += (f": speeds {', '.join(f'{v:g}' for v in sp.speeds_m_s)} m/s, step times {', '.join(f'{T:g}' for T in sp.step_times_s)} s, "
                  f"slopes {', '.join(f'{a:g}' for a in sp.slopes_deg)} deg")
    if "--regulation" in argv:
        regulation(lib, label)
        return
    if "--stops" in argv:
        stop_neighbourhoods(lib, label)
        return
    if "--top-speed" in argv:
        top_speed(lib, label)
        return
    head = ("| walk | steps | end | mean speed [m/s] | steps/s | max torque [N m] (joint, / limit) | max speed [rad/s] (joint, / limit) | "
            "max current / limit | p99 torque: inverse dynamics / PD [N m] |")
    lines = ["# library_walk", "",
             f"Command: `python -m benchmarks.library_walk{' --library DIR' if '--library' in argv else ''}` on {label}; "
             f"machine: {platform.machine()}, {os.cpu_count()} cores (shared with other jobs); {datetime.date.today()}.", "",
             "## Level walks", "", head, "|---|---:|---|---:|---:|---|---|---:|---|"]
    for prof, T, steps in (((0.3,), 0.2, 10), ((0.2, 0.5, 0.3), 0.3, 20), ((0.5,), 0.3, 20)):
        for drive in ("spec", "rig", "free"):
            m = _walk(lib, profile=prof, step_time=T, steps=steps, drive=drive)
            lines.append(_row(f"{','.join(f'{v:g}' for v in prof)} m/s, {T:.3f} s steps, {drive} drives", m))
            print(lines[-1], flush=True)
    lines += ["", "## 0.5 m/s on App. A's DC drives, other step times and speeds (20 steps)", "", head, "|---|---:|---|---:|---:|---|---|---:|---|"]
    for v, T in ((0.5, 0.25), (0.5, 1 / 3), (0.45, 0.3), (0.5, 0.3)):
        m = _walk(lib, profile=(v,), step_time=T, steps=20, drive="rig")
        lines.append(_row(f"{v:g} m/s, {T:.3f} s steps, rig drives", m))
        print(lines[-1], flush=True)
    lines += ["", "## Slopes (0.3 m/s, 0.2 s steps, spec drives, 10 steps, then 1 s standing)", "", head.replace("| walk |", "| slope, adaptation |"),
              "|---|---:|---|---:|---:|---|---|---:|---|"]
    summary = []
    for adaptation in ("none", "compensation", "library"):
        for sign in (1.0, -1.0):
            best, every, tried = steepest(lib, adaptation=adaptation, sign=sign)
            for s, m in tried:
                lines.append(_row(f"{s:+g} deg, {adaptation}", m))
                print(lines[-1], flush=True)
            summary.append(f"| {adaptation} | {'up' if sign > 0 else 'down'} | {best:+g} | {every:+g} |".replace("+0 |", "0 |"))
    lines += ["", "Slopes walked 10 steps and standing 1 s after (each of 5, 10, 15 deg tried):", "",
              "| adaptation | direction | steepest [deg] | every slope up to [deg] |", "|---|---|---:|---:|"] + summary
    _write(lines, top=False)


if __name__ == "__main__":
    main()
