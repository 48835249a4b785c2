"""Your own robot in bipedlab: load a URDF or MJCF file, check it, stand it up in MuJoCo.

Uses the generic 12-leg-DoF biped in ``examples/models/`` (``biped12.urdf``,
``biped12.xml`` and the mapping ``biped12.bipedlab.toml`` beside them).

    python examples/own_robot.py [--model PATH] [--out DIR] [--headless]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from bipedlab.dynamics import build_model
from bipedlab.models import load_robot
from bipedlab.models.mjcf import to_mjcf
from bipedlab.models.summary import summarize
from bipedlab.models.urdf import to_urdf
from bipedlab.outputs import ensure_dir, write_metrics
from bipedlab.sim.standing import stand

HERE = Path(__file__).resolve().parent


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--model", type=Path, default=HERE / "models" / "biped12.xml")
    parser.add_argument("--out", type=Path, default=Path("out/own_robot"))
    parser.add_argument("--headless", action="store_true", help="no window (the example never opens one; kept for uniformity)")
    args = parser.parse_args(argv)
    out = ensure_dir(args.out)

    # 1. Read the file. The mapping beside it names the feet, sensors, legs and pose;
    #    every check of the built-in robots runs here too (masses, inertias, axes, limits).
    spec = load_robot(args.model)
    info = summarize(spec)
    print(f"{spec.name}: {info['dof']} DoF, {info['mass_kg']:.2f} kg, {info['height_m']:.3f} m, feet {info['feet']}")

    # 2. One spec, two views: the URDF for Pinocchio and the MJCF for MuJoCo.
    (out / f"{spec.name}.urdf").write_text(to_urdf(spec))
    (out / f"{spec.name}.xml").write_text(to_mjcf(spec))
    robot = build_model(spec)
    print("CoM in the nominal pose (Pinocchio):", np.round(robot.com(robot.nominal_q()), 4))

    # 3. Stand it up in MuJoCo under joint PD for 2 s; the CoP of the real contacts
    #    should sit under the model's CoM.
    res = stand(spec, duration_s=2.0)
    print(f"after 2 s standing: pelvis dropped {res.base_drop_m * 1000:.1f} mm, CoP {np.round(res.cop[-1], 4)} m")
    metrics = {**info, "stand_drop_m": res.base_drop_m, "stood": not res.fell, "cop_m": res.cop[-1].tolist()}
    write_metrics(out, metrics)
    print(f"results: {out / 'metrics.json'}")
    return metrics


if __name__ == "__main__":
    main()
