"""prototype17's DCM walk at 0.5 m/s against its spec's drive limits: which joints, which phase, by how much.

    python -m benchmarks.walking_limits

Three parts, each a 20-step DCM walk at 0.5 m/s (``bipedlab walk --controller mpc``, in process):

1. What the walk asks on unlimited drives (``--drive free``): per leg joint, its largest |speed| and |torque| over the
   spec's limits, by the leg's role (swing, stance) and phase of the single support (lift-off: the first fifth,
   mid, touch-down: the last fifth; double support), for the default walk parameters and for the set ``SHAPED``.
2. The same walks on the spec's ideal drives (torque clipped at the effort limit; the controller's IK and inverse
   dynamics bound the joint speeds at the spec's speed limit, which the plant does not enforce).
3. How much torque is missing: the ideal walk with every effort limit scaled (x ``SCALES``), the speed limits kept;
   the ratios are over the spec's own limits.

``SHAPED`` is a hand-chosen set of walk parameters (``--set``) that lowers the swing's joint speeds (shorter double
support and lift phases, a lower hip and swing apex, the swing's travel at a constant rate between half-cosine ramps,
``swing_ramp``); it is an exploration, not a default. Records benchmarks/results/walking_limits.md.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
from dataclasses import replace
from pathlib import Path

import numpy as np

from bipedlab.models.registry import load_robot
from bipedlab.sim.dcm_walk import DcmWalkSetup, run_dcm_walk
from bipedlab.sim.dcm_walk_metrics import walk_metrics
from bipedlab.walking.footsteps import VelocityCommand

OUT = Path(__file__).resolve().parent / "results" / "walking_limits.md"
ROBOT, SPEED, STEPS = "prototype17", 0.5, 20
SHAPED = {"single_support_s": 0.30, "double_support_s": 0.025, "swing_lift": 0.06, "com_height_m": 0.385, "step_height_m": 0.015, "swing_ramp": 0.2}
SCALES = (1.0, 1.2, 1.5)
KEPT = "## Hand-kept: "  # sections from this heading on are kept when the file is rewritten
PHASES = (("lift-off", 0.0, 0.2), ("mid", 0.2, 0.8), ("touch-down", 0.8, 1.0 + 1e-9))


def _walk(spec, overrides: dict, *, unlimited: bool):
    setup = DcmWalkSetup(robot=spec, command=VelocityCommand(vx=SPEED), steps=STEPS, overrides=dict(overrides), unlimited=unlimited)
    out = run_dcm_walk(setup)
    return out, walk_metrics(setup, out, out.plan)


def _swing_phase(t: np.ndarray, plan) -> np.ndarray:
    """Per log sample, its share of the single support it lies in (NaN outside one)."""
    s0, s1 = np.asarray(plan.ss_start), np.asarray(plan.ss_end)
    k = np.searchsorted(s0, t, side="right") - 1
    ok = (k >= 0) & (t < s1[np.clip(k, 0, None)])
    kk = np.clip(k, 0, None)
    return np.where(ok, (t - s0[kk]) / np.maximum(s1[kk] - s0[kk], 1e-9), np.nan)


def _demand_rows(out, spec) -> list[str]:
    """Per leg joint and role, the largest speed and torque ratios by phase (over the spec's limits)."""
    log, names = out.log, list(out.joint_names)
    vlim = np.array([spec.joint(n).velocity_limit or np.inf for n in names])
    tlim = np.array([spec.joint(n).effort_limit or np.inf for n in names])
    rv, rt = np.abs(log["joint_vel"]) / vlim, np.abs(log["torque"]) / tlim
    ph, sup = _swing_phase(log["t"], out.plan), log["support"]
    rows = []
    for side, label in ((0, "left"), (1, "right")):
        for n in spec.legs[label]:
            j = names.index(n)
            for role, mask in (("swing", sup == 1 - side), ("stance", sup == side)):
                cells = []
                for _, lo, hi in PHASES:
                    m = mask & (ph >= lo) & (ph < hi)
                    cells.append(f"{rv[m, j].max():.2f} / {rt[m, j].max():.2f}" if m.any() else "-")
                rows.append(f"| {n} | {role} | " + " | ".join(cells) + " | |")
            m = sup == -1
            rows.append(f"| {n} | double support | | | | {rv[m, j].max():.2f} / {rt[m, j].max():.2f} |")
    return rows


def _ratio(out, spec, key: str, lim: str) -> tuple[float, str]:
    names = list(out.joint_names)
    limits = np.array([getattr(spec.joint(n), lim) or np.inf for n in names])
    r = np.abs(out.log[key]).max(axis=0) / limits if len(out.log["t"]) else np.zeros(len(names))
    j = int(np.argmax(r))
    return float(r[j]), names[j]


def _walk_row(label: str, out, m: dict, spec) -> str:
    def f(k, fmt="{:.3f}"):
        v = m.get(k)
        return fmt.format(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else "-"

    rt, jt = _ratio(out, spec, "torque", "effort_limit")
    rv, jv = _ratio(out, spec, "joint_vel", "velocity_limit")
    fell = f"yes, {m['fall_cause']}" if m.get("fell") else "no"
    return (f"| {label} | {m['steps_completed']}/{STEPS} | {fell} | {f('mean_speed_m_s')} | {f('steady_speed_m_s')} | {f('step_frequency_hz', '{:.2f}')} | "
            f"{rt:.2f} ({jt}) | {rv:.2f} ({jv}) | {f('qp_cop_at_edge_fraction', '{:.2f}')} |")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=OUT, help="the Markdown file written")
    args = ap.parse_args(argv)
    load = os.getloadavg()[0]
    spec = load_robot(ROBOT)
    sets = " ".join(f"--set {k}={v}" for k, v in SHAPED.items())
    head = "| joint | role | lift-off | mid | touch-down | double support |\n| --- | --- | --- | --- | --- | --- |"
    lines = [
        f"# {ROBOT}'s DCM walk at {SPEED} m/s against its drive limits",
        "",
        "- command: `python -m benchmarks.walking_limits`",
        f"- machine: {platform.machine()}, {os.cpu_count()} cores shared with the other jobs of the session (load average {load:.1f}); python {platform.python_version()}",
        f"- date: {datetime.date.today().isoformat()}",
        f"- {STEPS} steps at {SPEED} m/s, the DCM walk (`bipedlab walk --robot {ROBOT} --speed {SPEED} --steps {STEPS}`); `shaped`: the same with `{sets}`",
        "  (hand-chosen, not a default). Ratios: |joint speed| over the spec's speed limit, |torque| over its effort limit (12 N m, 8 rad/s for every joint),",
        "  from the 100 Hz log; phases: shares of the single support (lift-off < 0.2, touch-down >= 0.8).",
        "",
    ]
    for label, overrides in (("default parameters", {}), ("shaped", SHAPED)):
        out, m = _walk(spec, overrides, unlimited=True)
        lines += [f"## What the walk asks, unlimited drives (`--drive free`), {label}", "",
                  f"{m['steps_completed']}/{STEPS} steps, fell: {m['fell']}, mean {m['mean_speed_m_s']:.3f} m/s, {m['step_frequency_hz']:.2f} steps/s. "
                  "Each cell: speed ratio / torque ratio.", "", head, *_demand_rows(out, spec), ""]
    lines += ["## On the spec's ideal drives, and with every effort limit scaled", "",
              "Torque and speed ratios over the spec's own limits (a scaled drive may exceed 1 in torque); the QP's CoP-at-edge share is the",
              "inverse dynamics' ticks whose CoP lies on a sole's bound.", "",
              "| walk | steps | fell | mean [m/s] | steady [m/s] | steps/s | max torque ratio | max speed ratio | CoP at edge |",
              "| --- | ---: | --- | ---: | ---: | ---: | --- | --- | ---: |"]
    for label, overrides in (("default parameters", {}), ("shaped", SHAPED)):
        for scale in SCALES:
            scaled = replace(spec, joints=tuple(replace(j, effort_limit=j.effort_limit * scale) if j.actuated and j.effort_limit else j for j in spec.joints))
            out, m = _walk(scaled, overrides, unlimited=False)
            lines.append(_walk_row(f"{label}, effort x {scale:g}", out, m, spec))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    kept = args.out.read_text() if args.out.is_file() else ""
    kept = kept[kept.index(KEPT):] if KEPT in kept else ""  # the file's hand-kept sections stay
    args.out.write_text("\n".join(lines) + "\n" + ("\n" + kept if kept else ""))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
