"""Figures of a step, like thesis Fig. 3.2 (force, knee torque/speed/power) and 3.3 (knee workspace).

Over a stride each knee is first the support knee, then the swing knee, so one
physical knee's samples are the union of both roles; the figures show that.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from bipedlab.gait.requirements import RPM_PER_RAD_S
from bipedlab.gait.result import GaitResult


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def knee_stride(result: GaitResult) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(t, torque [N m], speed [rpm], power [W]) of one knee over a stride (support then swing)."""
    i_sup, i_sw = result.joint_names.index("support knee"), result.joint_names.index("swing knee")
    t = np.concatenate([result.t, result.t + result.step_time_s])
    u = np.concatenate([result.u[:, i_sup], result.u[:, i_sw]])
    rpm = np.concatenate([result.qd[:, i_sup], result.qd[:, i_sw]]) * RPM_PER_RAD_S
    return t, u, rpm, u * rpm / RPM_PER_RAD_S


def plot_step(result: GaitResult, path: str | Path) -> Path:
    """Fig. 3.2 layout: contact force, knee torque, knee speed, knee power over a stride."""
    plt = _pyplot()
    t, u, rpm, p = knee_stride(result)
    fig, ax = plt.subplots(2, 2, figsize=(10, 7), constrained_layout=True)
    f = result.contact_force
    ax[0, 0].plot(result.t, f[:, 1], label="vertical")
    ax[0, 0].plot(result.t, f[:, 0], label="horizontal")
    ax[0, 0].set(title="contact force (support foot)", xlabel="t [s]", ylabel="F [N]")
    ax[0, 0].legend()
    for a, y, title, unit in ((ax[0, 1], u, "knee torque", "N m"), (ax[1, 0], rpm, "knee speed", "rpm"), (ax[1, 1], p, "knee power", "W")):
        a.plot(t, y)
        a.axvline(result.step_time_s, color="grey", lw=0.8, ls="--")
        a.set(title=f"{title} (support | swing)", xlabel="t [s]", ylabel=f"[{unit}]")
    fig.suptitle(f"{result.robot}, {result.speed_m_s:.3f} m/s, step {result.step_length_m:.3f} m in {result.step_time_s:.3f} s")
    out = Path(path)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def plot_knee_workspace(results: Sequence[tuple[str, GaitResult]], path: str | Path) -> Path:
    """Fig. 3.3: |knee torque| over |knee speed| [rpm] for one or more labelled results."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 5), constrained_layout=True)
    for label, r in results:
        _, u, rpm, _ = knee_stride(r)
        ax.plot(np.abs(rpm), np.abs(u), ".", ms=4, label=label)
    ax.set(title="torque-rpm workspace of the knee", xlabel="|speed| [rpm]", ylabel="|torque| [N m]")
    ax.legend()
    out = Path(path)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
