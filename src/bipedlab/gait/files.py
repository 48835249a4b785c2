"""Writing a solved step to a folder: trajectory, requirements, figures, metrics."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np

from bipedlab.gait.plots import plot_knee_workspace, plot_step
from bipedlab.gait.replay import ReplayResult
from bipedlab.gait.requirements import requirements_table
from bipedlab.gait.result import GaitResult
from bipedlab.outputs import ensure_dir, write_json


def options_dict(result: GaitResult) -> dict[str, Any]:
    """The options as JSON-able data (enums by value)."""
    d = dataclasses.asdict(result.options)
    d["cost"] = {c.value: w for c, w in result.options.cost_weights.items()}
    return d


def write_step(
    result: GaitResult, out_dir: str | Path, *, prefix: str = "", replay: ReplayResult | None = None, figures: bool = True
) -> tuple[dict[str, Any], list[Path]]:
    """Write ``trajectory.npz/json``, ``requirements.csv/md``, ``step.png``, ``knee_workspace.png``.

    Args:
        result: the step.
        out_dir: folder (created).
        prefix: file name prefix (several steps in one folder).
        replay: the MuJoCo check, if run (adds its deviations to the metrics).
        figures: also draw the two figures (most of the time of a small step).

    Returns:
        (metrics dict, written files).
    """
    out = ensure_dir(out_dir)
    files = []
    npz = out / f"{prefix}trajectory.npz"
    np.savez(npz, **result.arrays())
    files.append(npz)
    metrics = {"robot": result.robot, **result.metrics()}
    if replay is not None:
        metrics["replay_max_deviation_rad"] = replay.max_deviation_rad
        metrics["replay_max_root_deviation_m"] = replay.max_root_deviation_m
        metrics["replay_max_feedback_torque_nm"] = replay.max_feedback_torque_nm
        metrics["replay_torques_plausible"] = replay.torques_plausible
    table = requirements_table(result)
    metrics.update({f"req_{k}": v for k, v in table.as_dict().items()})
    files.append(write_json(out / f"{prefix}trajectory.json", {**{k: metrics[k] for k in ("robot", "converged", "solver_status", "iterations", "solve_time_s", "cost")}, "options": options_dict(result)}))
    csv, md = out / f"{prefix}requirements.csv", out / f"{prefix}requirements.md"
    csv.write_text(table.to_csv())
    md.write_text(f"# Joint requirements: {result.robot}, {result.speed_m_s:.3f} m/s\n\n" + table.to_markdown())
    files += [csv, md]
    if figures:
        files.append(plot_step(result, out / f"{prefix}step.png"))
        files.append(plot_knee_workspace([(result.robot, result)], out / f"{prefix}knee_workspace.png"))
    return metrics, files
