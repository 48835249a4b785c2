"""Figures like thesis Fig. 3.3-3.5 (matplotlib, Agg backend, written to files)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from bipedlab.actuators.dc_motor import DCMotor, Gearbox
from bipedlab.actuators.drive import RPM_PER_RAD_S, Drive
from bipedlab.actuators.requirements import JointRequirement
from bipedlab.actuators.selection import Selection, SelectionParams


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_required_workspaces(reqs: Sequence[JointRequirement], path: str | Path) -> Path:
    """Fig. 3.3: |torque| over |speed| [rpm] of every joint's kept samples."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for r in reqs:
        ax.scatter(np.abs(r.speed_rad_s) * RPM_PER_RAD_S, np.abs(r.torque_nm), s=8, label=f"{r.joint} (RMS {r.rms_torque_nm:.2f} N·m)")
    ax.set_xlabel("joint speed [rpm]")
    ax.set_ylabel("joint torque [N·m]")
    ax.set_title("required torque-speed workspaces")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def plot_motor_lines(req: JointRequirement, motor: DCMotor | Mapping[float, DCMotor], gears: Sequence[Gearbox], params: SelectionParams, path: str | Path) -> Path:
    """Fig. 3.4/3.5: the requirement seen by the motor for several gear ratios, with the
    motor's torque-speed lines at each supply voltage and the peak-current torque.

    ``motor`` is one motor for every supply voltage, or {voltage [V]: winding} to draw
    each voltage with its own winding (the thesis compares motors of 30/42/48 V rating).
    """
    plt = _plt()
    by_v = {v: motor[v] if isinstance(motor, Mapping) else motor for v in params.voltages_v}
    fig, axes = plt.subplots(1, len(gears), figsize=(4.2 * len(gears), 4), squeeze=False)
    for ax, g in zip(axes[0], gears):
        w_m = np.abs(g.motor_speed_rad_s(req.speed_rad_s)) * RPM_PER_RAD_S
        tau_m = np.abs(g.motor_torque_nm(req.torque_nm, req.speed_rad_s))
        ax.scatter(w_m, tau_m, s=6, color="k", label=f"{req.joint} x {g.ratio:g}:1")
        i_torque = 0.0
        for k, (v, m) in enumerate(by_v.items()):
            drive = Drive(m, g, params.electronics(v))
            line = m.line(drive.applied_voltage_v)
            applied = "" if drive.applied_voltage_v == v else f" ({drive.applied_voltage_v:g} V applied)"
            winding = f", {m.nominal_voltage_v:g} V winding" if isinstance(motor, Mapping) else ""
            ax.plot([0, line.no_load_speed_rad_s * RPM_PER_RAD_S], [line.stall_torque_nm, 0], color=f"C{k}", label=f"{v:g} V supply{applied}{winding}")
            i_peak = float(m.torque_nm(params.peak_current_a, 1.0))
            ax.axhline(i_peak, ls="--", color=f"C{k}", lw=0.8, label=f"{params.peak_current_a:g} A" + (f" ({m.nominal_voltage_v:g} V winding)" if winding else ""))
            i_torque = max(i_torque, i_peak)
        ax.set_xlim(left=0)
        ax.set_ylim(0, max(1.2 * tau_m.max(), 1.1 * i_torque))
        ax.set_xlabel("motor speed [rpm]")
        ax.set_ylabel("motor torque [N·m]")
        names = sorted({m.name for m in by_v.values()})
        frame = names[0] if len(names) == 1 else os.path.commonprefix(names).strip() + " (windings)"
        ax.set_title(f"{frame}\n{g.name}", fontsize=8)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def plot_selection(reqs: Sequence[JointRequirement], sel: Selection, path: str | Path) -> Path:
    """Each joint's requirement inside the chosen (or closest) drive's output envelope."""
    plt = _plt()
    fig, axes = plt.subplots(1, len(reqs), figsize=(4.5 * len(reqs), 4), squeeze=False)
    for ax, r in zip(axes[0], reqs):
        ranked = sel.best(r.joint)
        w, tau = ranked.drive.envelope()
        ax.plot(w * RPM_PER_RAD_S, tau, color="C1", label="achievable (peak)")
        ax.axhline(ranked.drive.continuous_output_torque_nm(), ls=":", color="C1", label="continuous")
        ax.scatter(np.abs(r.speed_rad_s) * RPM_PER_RAD_S, np.abs(r.torque_nm), s=6, color="k", label="required")
        ax.set_title(f"{r.joint}: {ranked.drive.label}\nmargin {ranked.margin:+.2f}", fontsize=8)
        ax.set_xlabel("output speed [rpm]")
        ax.set_ylabel("output torque [N·m]")
        ax.set_xlim(left=0)
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)
