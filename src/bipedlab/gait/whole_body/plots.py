"""Figure of a whole-body step: leg joint angles and torques over a stride, the stance wrench."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from bipedlab.gait.whole_body.result import WholeBodyResult


def plot_whole_body_step(result: WholeBodyResult, stride: dict[str, np.ndarray], path: str | Path) -> Path:
    """Three panels: leg joint angles [rad] and torques [N m] over a stride, stance force [N]."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    walk = result.walk(2)
    names = list(stride["joint_names"])
    iq = [result.names.index(j) for j in names]
    fig, ax = plt.subplots(3, 1, figsize=(8, 9), sharex=False)
    for k, j in enumerate(names[: len(names) // 2]):
        ax[0].plot(walk["t"], walk["q_full"][:, iq[k]], label=j)
        ax[1].plot(stride["t"], stride["u"][:, k], label=j)
    ax[0].set_ylabel("left leg angle [rad]")
    ax[1].set_ylabel("left leg torque [N m]")
    ax[0].legend(fontsize=7, ncol=3)
    for i, lab in enumerate(("f_x", "f_y", "f_z")):
        ax[2].plot(result.t, result.wrench[:, i], label=lab)
    ax[2].set_ylabel("stance force [N]")
    ax[2].set_xlabel("t [s]")
    ax[2].legend(fontsize=7)
    o = result.options
    fig.suptitle(f"{o.robot}: {o.speed_m_s:.2f} m/s, step {o.step_time_s:.3f} s, slope {o.slope_deg:g} deg")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return Path(path)
