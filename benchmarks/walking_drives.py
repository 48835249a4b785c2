"""prototype17 at appendix A's 0.5 m/s: the walk, the drives `bipedlab design` sizes for it, and the walk on them.

    python -m benchmarks.walking_drives

The chain a user runs (all through the CLI, in one process): ``bipedlab walk --drive free`` (20 steps
at 0.5 m/s, no drive limits: what the walk needs, ``trajectory.npz``); ``bipedlab design --trajectory``
for brushed DC drives and for BLDC modules at two margins; ``bipedlab walk --drive DIR`` on every
feasible design (DC + H-bridge or BLDC + FOC driver in the 250 Hz loop, the drives' reflected inertia
on the joints; each drive at the voltage the design sized it at, its ``bus_voltage_v``: the lower of the supply
and the motor's rating); and App. A's own DC drive (``--drive rig``) at 0.5 and 0.3 m/s; last, the optimized
whole-body gait at 0.5 m/s, 0.3 s steps (``bipedlab library build`` of one gait) walked on App. A's drive
(``walk --gait-library ... --drive rig``). Records benchmarks/results/walking_drives.md.
"""

from __future__ import annotations

import argparse
import contextlib
import datetime
import io
import json
import os
import platform
import tempfile
from pathlib import Path

from bipedlab.cli.main import main as cli

OUT = Path(__file__).resolve().parent / "results" / "walking_drives.md"
SPEED, STEPS = 0.5, 20
GAIT_STEP_TIME = 0.3
DESIGNS = (("dc", "0.1"), ("bldc", "0.1"), ("bldc", "0.5"))


def _run(args: list[str], out: Path) -> dict:
    with contextlib.redirect_stdout(io.StringIO()):
        code = cli(args + ["--out", str(out)])
    path = out / "metrics.json"
    return {"exit": code, **(json.loads(path.read_text()) if path.exists() else {})}


def _walk(drive: str, speed: float, out: Path) -> dict:
    return _run(["walk", "--robot", "prototype17", "--speed", str(speed), "--steps", str(STEPS), "--drive", drive, "--no-video"], out)


def _row(label: str, design: str, m: dict, stop_t: float | None = None) -> str:
    """One table row; ``stop_t``: when the walk's last step ended [s] (a fall after it is one in the standing)."""

    def f(k, fmt="{:.3f}"):
        v = m.get(k)
        return fmt.format(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else "-"

    joint = f" ({m['max_torque_ratio_joint']})" if m.get("max_torque_ratio_joint") else ""
    fell = "yes" if m.get("fell") else "no"
    if m.get("fell") and stop_t is not None and m.get("fall_time_s") is not None and m["fall_time_s"] >= stop_t:
        fell = f"yes, {m['fall_time_s'] - stop_t:.2f} s into the standing after the walk"
    return (f"| {label} | {design} | {m.get('steps_completed', '-')}/{STEPS} | {fell} | {f('mean_speed_m_s')} | {f('steady_speed_m_s')} | "
            f"{f('step_frequency_hz', '{:.2f}')} | {f('max_current_ratio', '{:.2f}')} | {f('max_torque_ratio', '{:.2f}')}{joint} | {f('max_speed_ratio', '{:.2f}')} |")


def _at_bus(entry: dict, supply_v: float) -> str:
    """A selected motor, with the voltage it is sized and walked at where that is below the design's supply."""
    bus = entry.get("bus_voltage_v", supply_v)
    return entry["motor"] if bus >= supply_v else f"{entry['motor']} (at {bus:g} V)"


def _dc_rows(tmp: Path) -> list[str]:
    """App. A's DC drive at 0.5 and 0.3 m/s, and the optimized 0.5 m/s gait walked on it."""
    rows = [_row("App. A's DC drive (`--drive rig`)", "RE 30 + GP 32 C 111:1, 3 A, 36 V", _walk("rig", SPEED, tmp / "rig"))]
    rows.append(_row("App. A's DC drive at 0.3 m/s", "the same", _walk("rig", 0.3, tmp / "rig03")))
    lib = _run(["library", "build", "--robot", "prototype17", "--speeds", f"{SPEED}:{SPEED}:1", "--step-times", f"{GAIT_STEP_TIME}:{GAIT_STEP_TIME}:1", "--workers", "1"], tmp / "lib")
    gait = _run(["walk", "--robot", "prototype17", "--gait-library", str(tmp / "lib"), "--speed-profile", str(SPEED), "--step-time", str(GAIT_STEP_TIME),
                 "--steps", str(STEPS), "--drive", "rig", "--no-video"], tmp / "gait_rig") if lib.get("exit") == 0 else {}
    # the library walk's steps keep their gait's time: STEPS steps and one closing step, then the standing
    rows.append(_row(f"App. A's DC drive, the optimized {SPEED} m/s gait ({GAIT_STEP_TIME} s steps, library walk)", "RE 30 + GP 32 C 111:1, 3 A, 36 V", gait,
                     stop_t=(STEPS + 1) * GAIT_STEP_TIME))
    return rows


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", choices=("all", "bldc"), default="all", help="bldc: only the rows that use BLDC modules")
    ap.add_argument("--out", type=Path, default=OUT, help="the Markdown file written")
    ap.add_argument("--keep", type=Path, default=None, help="keep the run folders here (default: a temporary folder)")
    args = ap.parse_args(argv)
    load = os.getloadavg()[0]
    rows = []
    with (contextlib.nullcontext(str(args.keep)) if args.keep else tempfile.TemporaryDirectory()) as tmp:
        tmp = Path(tmp)
        free = _walk("free", SPEED, tmp / "free")
        rows.append(_row("none (`--drive free`)", "-", free))
        for tech, margin in DESIGNS if args.rows == "all" else [d for d in DESIGNS if d[0] == "bldc"]:
            d = tmp / f"design_{tech}_{margin}"
            des = _run(["design", "--robot", "prototype17", "--trajectory", str(tmp / "free" / "trajectory.npz"), "--technology", tech, "--margin", margin], d)
            label = f"`design --technology {tech} --margin {margin}`"
            if not des.get("feasible"):
                short = sorted(j for j, s in (des.get("selected") or {}).items() if s is None)
                rows.append(f"| {label} | infeasible (no drive for {', '.join(short) or '?'}) | - | - | - | - | - | - | - | - |")
                continue
            mods = sorted({_at_bus(s, des["voltage_v"]) for s in des["selected"].values()})
            rows.append(_row(label, f"{des['drive_mass_kg']:.1f} kg at {des['voltage_v']:.0f} V: {', '.join(mods)}", _walk(str(d), SPEED, tmp / f"walk_{tech}_{margin}")))
        rows += _dc_rows(tmp) if args.rows == "all" else ["| (the DC rows: not run, `--rows bldc`) | | | | | | | | | |"]
    lines = [
        "# prototype17 at 0.5 m/s: walk, drives sized for it, walk on them",
        "",
        f"- command: `python -m benchmarks.walking_drives{' --rows bldc' if args.rows == 'bldc' else ''}`",
        f"- machine: {platform.machine()}, {os.cpu_count()} cores shared with the other jobs of the session (load average {load:.1f}); python {platform.python_version()}",
        f"- date: {datetime.date.today().isoformat()}",
        f"- {STEPS} steps commanded at {SPEED} m/s (the DCM walk, but the 0.3 m/s row; the last row the gait-library walk); `mean` from the first lift-off to the last touch-down (start and stop included), `steady` from the second touch-down to the last but one;",
        "  current ratio: |i| over each drive's current limit; torque ratio: |tau| over the drive's driving peak (a back-driven gear passes more); speed ratio: over the no-load speed.",
        "",
        "| drives | design | steps | fell | mean [m/s] | steady [m/s] | steps/s | max current ratio | max torque ratio | max speed ratio |",
        "| --- | --- | ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: |",
        *rows,
        "",
        "The simulated robot keeps prototype17's 15 kg whatever the drives weigh (their masses are not added to the links).",
    ]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    kept = args.out.read_text() if args.out.is_file() else ""
    kept = kept[kept.index("\n## "):] if "\n## " in kept else ""  # the file's hand-kept sections (before/after records) stay
    args.out.write_text("\n".join(lines) + "\n" + kept)
    print("\n".join(lines))




if __name__ == "__main__":
    main()
