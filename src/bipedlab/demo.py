"""`make demo`: the flagship run, results into ``out/demo/``.

Prints the built-in robots and renders each one standing in its nominal pose
to ``out/demo/ROBOT.png``; then theta walks 12 LIPM steps in MuJoCo (thesis
sec. 5.4): ``walk.mp4``, ``log.npz``, the plots and the walk's metrics in
``out/demo/metrics.json``; then prototype17 walks with the DCM controller (``bipedlab walk
--controller mpc``) into ``out/demo/prototype17/`` (its figures also in the top-level metrics as
``prototype17_*``).
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen rendering; before the first `import mujoco`

import argparse  # noqa: E402
import sys  # noqa: E402
from pathlib import Path

from bipedlab.cli.main import main as cli_main  # noqa: E402
from bipedlab.models import get_robot, robot_names  # noqa: E402
from bipedlab.models.summary import summarize  # noqa: E402
from bipedlab.outputs import ensure_dir, write_json, write_metrics  # noqa: E402


def render_robots(out: Path) -> dict[str, str]:
    import imageio.v3 as iio

    from bipedlab.sim.plant import build_plant
    from bipedlab.sim.render import render_frame

    images = {}
    for name in robot_names():
        plant = build_plant(get_robot(name))
        data = plant.make_data()
        path = out / f"{name}.png"
        iio.imwrite(path, render_frame(plant.model, data))
        images[name] = path.name
    return images


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", default="out/demo", type=Path)
    parser.add_argument("--steps", default=12, type=int, help="steps of theta's walk")
    parser.add_argument("--no-video", action="store_true", help="skip walk.mp4")
    parser.add_argument("--p17-steps", default=20, type=int, help="steps of prototype17's DCM walk (0: none)")
    parser.add_argument("--p17-speed", default=P17_SPEED, type=float, help="its forward speed [m/s]")
    args = parser.parse_args(argv)
    out = ensure_dir(args.out)
    cli_main(["robots"])
    images = render_robots(out)
    for name, img in images.items():
        print(f"rendered {name}: {out / img}")
    walk = walk_theta(out, steps=args.steps, video=not args.no_video)
    fast = walk_prototype17(out / "prototype17", steps=args.p17_steps, speed=args.p17_speed, video=not args.no_video) if args.p17_steps > 0 and not walk.metrics["interrupted"] else {}
    write_metrics(out, {**walk.metrics, **{f"prototype17_{k}": v for k, v in fast.items() if not isinstance(v, (dict, list))}})  # flat; the robots and their renders go to robots.json
    write_json(out / "experiment.json", {"experiment": "ch5-walk", "summary": "make demo: theta's 12-step LIPM walk (thesis sec. 5.4)",
                                         "config": {"steps": args.steps, "video": not args.no_video}, "comparison": walk.comparison,
                                         "notes": walk.notes, "files": [Path(f).name for f in walk.files]})
    write_json(out / "robots.json", {n: {**summarize(get_robot(n)), "image": images.get(n)} for n in robot_names()})
    m = walk.metrics
    print(f"theta walked {m['steps_completed']} of {m['steps_planned']} steps" + (f", fell at t = {m['fall_time_s']:.2f} s ({m['fall_cause']})" if m["fell"] else " without falling") + f": {m['distance_m']:.2f} m at {m['mean_speed_m_s']:.3f} m/s")
    for f in walk.files:
        print(f"  {f}")
    if fast:
        print(f"prototype17 (DCM controller) walked {fast['steps_completed']} of {fast['steps_planned']} steps" + (f", fell at t = {fast['fall_time_s']:.2f} s" if fast["fell"] else " without falling")
              + (f" at {fast['mean_speed_m_s']:.3f} m/s, {fast['step_frequency_hz']:.2f} steps/s" if fast.get("mean_speed_m_s") else "") + f": {out / 'prototype17'}")
    print(f"results: {out / 'metrics.json'}")
    from bipedlab.report import write_report

    print(f"report: {write_report(out)}  (open it in a browser)")
    if m["interrupted"]:
        print(f"interrupted (Ctrl-C) at t = {m['duration_s']:.2f} s; the files hold what was simulated", file=sys.stderr)
        return 130
    return 0


def walk_theta(out: Path, *, steps: int = 12, video: bool = True):
    """theta's 12-step LIPM walk (``ch5-walk``) with its files written into ``out``; a progress bar on the console."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    from bipedlab.experiments.ch5_walk import WalkConfig, run_config

    print(f"theta walks {steps} steps in MuJoCo (LIPM pattern generator, sec. 5.4) ...", flush=True)
    with Progress(TextColumn("walking"), BarColumn(), TextColumn("{task.fields[t]:.1f} / {task.total:.1f} s simulated"), TimeRemainingColumn()) as bar:
        task = bar.add_task("walk", total=1.0, t=0.0)

        def progress(t: float, total: float) -> None:
            bar.update(task, completed=t, total=total, t=t)

        return run_config(WalkConfig(steps=steps, video=video), out, progress=progress)


P17_SPEED = 0.3  # m/s: inside the band (0.2-0.32 m/s) where prototype17's DCM walk made 20 of 20 steps in our runs; 0.35 fell, 0.5 falls (docs/walking.md)


def walk_prototype17(out: Path, *, steps: int, speed: float, video: bool) -> dict:
    """prototype17's DCM walk (``bipedlab walk --controller mpc``) into ``out``; its metrics (empty if it did not run)."""
    import json

    print(f"prototype17 walks {steps} steps at {speed} m/s with the DCM controller ...", flush=True)
    args = ["walk", "--controller", "mpc", "--robot", "prototype17", "--speed", str(speed), "--steps", str(steps), "--out", str(out)]
    code = cli_main(args + ([] if video else ["--no-video"]))
    path = out / "metrics.json"
    return json.loads(path.read_text()) if code == 0 and path.exists() else {}


if __name__ == "__main__":
    raise SystemExit(main())
