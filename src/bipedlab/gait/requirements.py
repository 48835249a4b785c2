"""Joint requirements of a step in the layout of thesis Tables 3.3/3.4."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bipedlab.gait.result import GaitResult
from bipedlab.units import RPM_PER_RAD_S



@dataclass(frozen=True)
class RequirementsTable:
    """Per joint role: speeds, acceleration, torques, powers (Table 3.3 layout).

    Attributes:
        columns: the joint roles (support hip, support knee, swing hip, swing knee).
        rows: (group, statistic, unit, values per column).
        max_vertical_force_n: maximum vertical contact force [N].
    """

    columns: tuple[str, ...]
    rows: tuple[tuple[str, str, str, tuple[float, ...]], ...]
    max_vertical_force_n: float

    def value(self, group: str, stat: str, column: str) -> float:
        for g, s, _, vals in self.rows:
            if g == group and s == stat:
                return vals[self.columns.index(column)]
        raise KeyError((group, stat))

    def to_markdown(self) -> str:
        head = "| | | " + " | ".join(self.columns) + " |\n|---|---|" + "---:|" * len(self.columns) + "\n"
        body = "".join(f"| {g} | {s} ({u}) | " + " | ".join(f"{v:.2f}" for v in vals) + " |\n" for g, s, u, vals in self.rows)
        return head + body + f"\nMaximum vertical contact force: {self.max_vertical_force_n:.1f} N\n"

    def to_csv(self) -> str:
        lines = ["quantity,statistic,unit," + ",".join(self.columns)]
        lines += [f"{g},{s},{u}," + ",".join(f"{v:.6g}" for v in vals) for g, s, u, vals in self.rows]
        lines.append("max vertical contact force,max,N," + ",".join([f"{self.max_vertical_force_n:.6g}"] + [""] * (len(self.columns) - 1)))
        return "\n".join(lines) + "\n"

    def as_dict(self) -> dict[str, float]:
        """Flat dict, keys like ``support_knee_max_torque_nm``, ``swing_hip_avg_speed_rpm``."""
        units = {"rpm": "rpm", "rad/s^2": "rad_s2", "N m": "nm", "W": "w"}
        groups = {"Velocities": "speed", "Accelerations": "acceleration", "Torques": "torque", "Power": "power"}
        stats = {"Aver.": "avg", "Max.": "max"}
        out = {}
        for g, s, u, vals in self.rows:
            for col, v in zip(self.columns, vals):
                key = f"{col.replace(' ', '_')}_{stats[s]}_{groups[g]}_{units[u]}"
                out[key] = float(v)
        out["max_vertical_force_n"] = self.max_vertical_force_n
        return out


def _time_average(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.trapezoid(y, t, axis=0) / (t[-1] - t[0])


def requirements_table(result: GaitResult) -> RequirementsTable:
    """Average and maximum speed [rpm], max acceleration [rad/s^2], average and
    maximum |torque| [N m] and |power| [W] per joint role, plus the maximum
    vertical contact force [N]. Averages are time averages of absolute values.
    """
    return requirements_from_arrays(result.t, result.qd, result.qdd, result.u, tuple(result.joint_names), float(result.contact_force[:, 1].max()))


def requirements_from_arrays(t: np.ndarray, qd: np.ndarray, qdd: np.ndarray, u: np.ndarray, columns: tuple[str, ...], max_vertical_force_n: float) -> RequirementsTable:
    """The Table 3.3 rows of sampled joint motion.

    Args:
        t: times [s] (n,); qd [rad/s], qdd [rad/s^2], u [N m]: (n, len(columns)).
        columns: the column (joint or role) names.
        max_vertical_force_n: the largest vertical contact force [N].
    """
    speed = np.abs(qd) * RPM_PER_RAD_S
    torque = np.abs(u)
    power = np.abs(u * qd)
    rows = (
        ("Velocities", "Aver.", "rpm", tuple(_time_average(t, speed))),
        ("Velocities", "Max.", "rpm", tuple(speed.max(axis=0))),
        ("Accelerations", "Max.", "rad/s^2", tuple(np.abs(qdd).max(axis=0))),
        ("Torques", "Aver.", "N m", tuple(_time_average(t, torque))),
        ("Torques", "Max.", "N m", tuple(torque.max(axis=0))),
        ("Power", "Aver.", "W", tuple(_time_average(t, power))),
        ("Power", "Max.", "W", tuple(power.max(axis=0))),
    )
    rows = tuple((g, s, un, tuple(float(v) for v in vals)) for g, s, un, vals in rows)
    return RequirementsTable(columns=tuple(columns), rows=rows, max_vertical_force_n=float(max_vertical_force_n))
