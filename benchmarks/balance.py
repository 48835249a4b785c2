"""Balance criteria cost: ZMP from the dynamics (and FRI) per call on theta, next to Pinocchio's RNEA.

    python -m benchmarks.balance

Interleaves the candidates in rounds (each round times a batch of calls of
each), so that the ratios compare calls measured side by side on the same
(shared, noisy) machine; quotes medians over the rounds.
"""

from __future__ import annotations

import datetime
import os
import platform
from pathlib import Path

import numpy as np

from benchmarks._timing import interleaved_medians_us
import pinocchio as pin

from bipedlab import balance
from bipedlab.dynamics import build_model
from bipedlab.models import get_robot

ROUNDS, BATCH = 41, 200
OUT = Path(__file__).resolve().parent / "results" / "balance.md"


def _candidates(robot, q, v, a):
    model, data = robot.model, robot.data()
    poly = balance.feet_support_polygon(robot, q)
    pts = np.random.default_rng(1).uniform(-0.2, 0.2, size=(1, 2))
    return {
        "pinocchio rnea": lambda: pin.rnea(model, data, q, v, a),
        "pinocchio centroidal dh/dt": lambda: pin.computeCentroidalMomentumTimeVariation(model, data, q, v, a),
        "balance.zmp": lambda: balance.zmp(robot, q, v, a, data=data),
        "balance.zmp (new Data per call)": lambda: balance.zmp(robot, q, v, a),
        "balance.fri": lambda: balance.fri(robot, q, v, a, "l_foot", data=data),
        "signed_distance (1 point, 6-gon)": lambda: balance.signed_distance(poly, pts),
    }


def measure(rounds: int = ROUNDS, batch: int = BATCH) -> dict[str, float]:
    """Median time per call [us] of each candidate."""
    robot = build_model(get_robot("theta"))
    rng = np.random.default_rng(0)
    q = robot.nominal_q()
    v, a = rng.normal(size=robot.model.nv), rng.normal(size=robot.model.nv)
    cands = _candidates(robot, q, v, a)
    return interleaved_medians_us(cands, rounds=rounds, batch=batch)


def report(med: dict[str, float]) -> str:
    base = med["pinocchio rnea"]
    rows = "\n".join(f"| {k} | {v:.1f} | {v / base:.2f} |" for k, v in med.items())
    return (
        "## balance\n\n"
        "ZMP from the full dynamics (centroidal momentum rate, Pinocchio) per call on `theta` "
        "(nq = 32, nv = 31), next to Pinocchio's plain RNEA in the same run.\n\n"
        f"- command: `python -m benchmarks.balance`\n"
        f"- machine: {platform.machine()}, {os.cpu_count()} cores shared with other jobs; python {platform.python_version()}, "
        f"pinocchio {pin.__version__}\n"
        f"- date: {datetime.date.today().isoformat()}\n"
        f"- {ROUNDS} interleaved rounds x {BATCH} calls; medians over rounds\n\n"
        "| call | median [us] | / rnea |\n| --- | ---: | ---: |\n" + rows + "\n"
    )


def main() -> None:
    text = report(measure())
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
