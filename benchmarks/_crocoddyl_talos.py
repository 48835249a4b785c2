"""Crocoddyl's own biped walking example on Talos (its examples/bipedal_walk.py walking phase), timed.

Run by benchmarks/gait_whole_body.py with an interpreter that has crocoddyl, a Pinocchio
it works with and example-robot-data (CROCODDYL_PYTHON); prints one JSON line per repeat.
"""

from __future__ import annotations

import json
import sys
import time

from importlib import metadata
from pathlib import Path

import crocoddyl
import numpy as np
import pinocchio
from crocoddyl.utils.biped import SimpleBipedGaitProblem


def talos_legs() -> pinocchio.Model:
    """``talos_legs``: Talos with every joint but the 12 leg joints locked at ``half_sitting``.

    Built here from example-robot-data's files (its Python loaders need Pinocchio 4, which
    this Crocoddyl cannot use); the locked upper body's mass stays on the pelvis.
    """
    dist = metadata.distribution("example-robot-data")
    files = {str(f).replace("\\", "/"): Path(dist.locate_file(f)) for f in dist.files}
    urdf = next(p for k, p in files.items() if k.endswith("talos_data/robots/talos_reduced.urdf"))
    srdf = next(p for k, p in files.items() if k.endswith("talos_data/srdf/talos.srdf"))
    full = pinocchio.buildModelFromUrdf(str(urdf), pinocchio.JointModelFreeFlyer())
    pinocchio.loadReferenceConfigurations(full, str(srdf), False)
    q_hs = full.referenceConfigurations["half_sitting"]
    lock = [full.getJointId(n) for n in full.names[2:] if "leg" not in n]
    model = pinocchio.buildReducedModel(full, lock, q_hs)
    keep = [full.idx_qs[full.getJointId(n)] for n in full.names[2:] if "leg" in n]
    model.referenceConfigurations["half_sitting"] = np.concatenate([q_hs[:7], q_hs[keep]])
    return model


def main(repeats: int) -> None:
    rmodel = talos_legs()
    q0 = rmodel.referenceConfigurations["half_sitting"].copy()
    x0 = np.concatenate([q0, np.zeros(rmodel.nv)])
    for _ in range(repeats):
        gait = SimpleBipedGaitProblem(rmodel, "right_sole_link", "left_sole_link")
        t0, c0 = time.perf_counter(), time.process_time()
        problem = gait.createWalkingProblem(x0, 0.6, 0.1, 0.03, 25, 2)  # step length, height, dt, step knots, support knots (the example's)
        solver = crocoddyl.SolverBoxFDDP(problem)
        solver.th_stop = 1e-7
        xs = [x0] * (problem.T + 1)
        us = problem.quasiStatic([x0] * problem.T)
        t1, c1 = time.perf_counter(), time.process_time()
        solver.solve(xs, us, 100, False)
        t2, c2 = time.perf_counter(), time.process_time()
        print(json.dumps({"nodes": problem.T, "iterations": solver.iter, "build_s": t1 - t0, "solve_s": t2 - t1, "solve_cpu_s": c2 - c1,
                          "cost": solver.cost, "crocoddyl": crocoddyl.__version__}), flush=True)


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 3)
