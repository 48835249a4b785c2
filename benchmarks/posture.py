"""Jacobi Compensation tick vs one differential-IK step of pink, side by side.

    python -m benchmarks.posture

The task: on ``prototype17``, the CoM (3) and the swing foot ``r_foot`` (3)
relative to the support foot ``l_foot`` -- the 6-row J_CoM,foot of thesis
Fig. 4.7 on the 12 leg joints. One bipedlab tick = kinematics + stacked
Jacobian at q_a, SR-inverse (k = 1e-4) and the integration of q_c
(:meth:`JacobiCompensator.step`). One pink step (pin-pink, on Pinocchio) =
``Configuration.update(q)``, the same goals as pink tasks (support foot held by
a 6-D FrameTask, a ComTask, a position-only FrameTask on the swing foot),
``solve_ik`` (QP, quadprog) and the integration. Candidates are interleaved in
rounds so the ratio compares ticks measured side by side on the shared machine.
"""

from __future__ import annotations

import datetime
import os
import platform
from pathlib import Path

import numpy as np

from benchmarks._timing import interleaved_medians_us
import pinocchio as pin

from bipedlab.dynamics.pinocchio_model import build_model
from bipedlab.models import get_robot
from bipedlab.posture import CompensationParams, ComTask, Configuration, FrameTask, JacobiCompensator, stack

ROUNDS, BATCH = 50, 200  # 10^4 ticks per candidate
REPEATS = 3  # whole measurements in a row; the table gives the median of their medians
DT = 0.004
OUT = Path(__file__).resolve().parent / "results" / "posture.md"


def _bipedlab(robot, q0):
    legs = tuple(j for side in ("left", "right") for j in robot.spec.legs[side])
    conf = Configuration(robot, legs, q0)
    tasks = [ComTask(relative_to="l_foot"), FrameTask("r_foot", relative_to="l_foot")]
    x, _ = stack(conf, tasks)
    targets = x + 1e-3  # stacked (6,), set once like pink's task targets
    comp = JacobiCompensator(conf, tasks, CompensationParams(gain_p=5.0, k=1e-4, ctrl_dt=DT))
    q_a = conf.joint_positions()
    q_t = q_a.copy()
    return lambda: comp.step(0.0, q_a, q_t, targets)


def _pink(robot, q0, *, limits: bool):
    import pink
    from pink.tasks import ComTask as PinkCom
    from pink.tasks import FrameTask as PinkFrame

    conf = pink.Configuration(robot.model, robot.data(), q0)
    support = PinkFrame("l_foot", position_cost=1.0, orientation_cost=1.0)
    swing = PinkFrame("r_foot", position_cost=1.0, orientation_cost=0.0)
    com = PinkCom(cost=1.0)
    support.set_target_from_configuration(conf)
    target = conf.get_transform_frame_to_world("r_foot").copy()
    target.translation = target.translation + 1e-3
    swing.set_target(target)
    com.set_target(pin.centerOfMass(robot.model, conf.data, q0) + 1e-3)
    tasks = [support, com, swing]
    kw = {} if limits else {"limits": []}

    def step():
        conf.update(q0)
        v = pink.solve_ik(conf, tasks, DT, solver="quadprog", damping=1e-12, **kw)
        return conf.integrate(v, DT)

    return step


def candidates() -> dict:
    robot = build_model(get_robot("prototype17"))
    q0 = robot.nominal_q()
    return {
        "bipedlab JacobiCompensator.step (6 x 12, SR k=1e-4)": _bipedlab(robot, q0),
        "pink solve_ik step (QP, quadprog, default limits)": _pink(robot, q0, limits=True),
        "pink solve_ik step (QP, quadprog, no limits)": _pink(robot, q0, limits=False),
    }


def measure(rounds: int = ROUNDS, batch: int = BATCH) -> dict[str, float]:
    """Median time per tick [us] of each candidate (median over rounds of batch means)."""
    cands = candidates()
    return interleaved_medians_us(cands, rounds=rounds, batch=batch)


def _cpu_name() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "cpu n/a"


def report(repeats: list[dict[str, float]], load: tuple[float, float]) -> str:
    import importlib.metadata as md

    med = {k: float(np.median([r[k] for r in repeats])) for k in repeats[0]}
    names = list(med)
    base = med[names[0]]
    rows = "\n".join(f"| {k} | {v:.1f} | {v / base:.2f} |" for k, v in med.items())
    goal_time = base <= 20.0
    ratio_default, ratio_bare = med[names[1]] / base, med[names[2]] / base
    return (
        "## posture\n\n"
        "One Jacobi Compensation tick (6-row J_CoM,foot relative to the support foot on the 12 leg joints of "
        "`prototype17`, SR-inverse, integration) next to one differential-IK step of pink on the same goals.\n\n"
        "- command: `python -m benchmarks.posture`\n"
        f"- machine: {platform.machine()} ({_cpu_name()}), {os.cpu_count()} cores shared with other jobs "
        f"(load average {load[0]:.1f} before, {load[1]:.1f} after the run); python {platform.python_version()}, "
        f"pinocchio {pin.__version__}, pin-pink {md.version('pin-pink')}, quadprog {md.version('quadprog')}\n"
        f"- date: {datetime.date.today().isoformat()}\n"
        f"- {ROUNDS} interleaved rounds x {BATCH} ticks = 10^4 ticks per candidate; medians over rounds; "
        f"{len(repeats)} such measurements in a row, the table gives the median of their medians\n"
        "- each measurement [us]: " + "; ".join(", ".join(f"{r[k]:.1f}" for k in names) for r in repeats) + f" (columns: {', '.join(('bipedlab', 'pink', 'pink no limits'))})\n\n"
        "| tick | median [us] | / bipedlab |\n| --- | ---: | ---: |\n" + rows + "\n\n"
        f"Goal <= 20 us per tick: {'met' if goal_time else 'NOT met'} ({base:.1f} us). "
        f"Goal >= 5x faster than the library step: {'met' if ratio_default >= 5 else 'NOT met'} against pink's default step "
        f"({ratio_default:.2f}x), {'met' if ratio_bare >= 5 else 'NOT met'} against pink without limits ({ratio_bare:.2f}x). "
        "Both sides pay Python overhead per NumPy/Pinocchio call (0.3-1 us each on this machine); pink additionally builds "
        "and solves a QP over all 23 velocities. On a loaded machine all figures grow and scatter; compare the columns of "
        "one run, not runs.\n"
    )


def main() -> None:
    load0 = os.getloadavg()[0]
    repeats = [measure() for _ in range(REPEATS)]
    text = report(repeats, (load0, os.getloadavg()[0]))
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
