"""`make demo`: the flagship run, results into ``out/demo/``.

Prints the built-in robots and renders each one standing in its nominal pose
to ``out/demo/ROBOT.png``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from bipedlab.cli.main import main as cli_main
from bipedlab.models import get_robot, robot_names
from bipedlab.models.summary import summarize
from bipedlab.outputs import ensure_dir, write_metrics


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
    args = parser.parse_args(argv)
    out = ensure_dir(args.out)
    cli_main(["robots"])
    images = render_robots(out)
    write_metrics(out, {"robots": {n: summarize(get_robot(n)) for n in robot_names()}, "images": images})
    for name, img in images.items():
        print(f"rendered {name}: {out / img}")
    print(f"results: {out / 'metrics.json'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
