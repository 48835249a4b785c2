"""theta walks with the linear-inverted-pendulum pattern generator (thesis sec. 5.4).

The same run as ``bipedlab walk --robot theta``: the LIPM pattern generator plans the
CoM and the footholds, whole-body IK on the controller's Pinocchio model tracks them,
the backlash-clutch knees are driven by their hybrid controller, and MuJoCo is the plant.

    python examples/walking_theta.py [--steps N] [--out DIR] [--video] [--headless]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from bipedlab.experiments.ch5_walk import WalkConfig, run_config
from bipedlab.outputs import ensure_dir, write_metrics


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=2)
    parser.add_argument("--out", type=Path, default=Path("out/walking_theta"))
    parser.add_argument("--video", action="store_true", help="also render walk.mp4 (offscreen)")
    parser.add_argument("--headless", action="store_true", help="no window (the example never opens one)")
    args = parser.parse_args(argv)
    out = ensure_dir(args.out)

    config = WalkConfig(steps=args.steps, d_step=0.12, d_feet=0.10, d_double=0.06, video=args.video)
    result = run_config(config, out)
    m = result.metrics
    print(f"theta: {m['steps_completed']} of {args.steps} steps, fell: {m['fell']}, "
          f"max ZMP error {m['max_zmp_error_m'] * 1000:.1f} mm, posture estimate error {m['posture_estimate_error_max_rad']:.4f} rad")
    write_metrics(out, m)
    print(f"results: {out / 'metrics.json'} (plots: {', '.join(p.name for p in result.files if p.suffix == '.png')})")
    return m


if __name__ == "__main__":
    main()
