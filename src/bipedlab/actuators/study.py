r"""The side-by-side study of drive technologies on a walk's log (issue 17).

Input: the folder of a ``bipedlab walk ... --drive free --out DIR`` run: ``trajectory.npz``
(the joints' speeds and torques over the steady steps, the requirement, with the walked robot's
``mass_kg`` and ``speed_m_s``, the CoM's speed over those same steps) and ``log.npz``
(the 100 Hz walk log: ``t``, ``joint_vel``, ``torque``, ``sole_force``, same joint order).

The cost of transport is the Joule loss over the steady steps over :math:`m g v` with :math:`m` and
:math:`v` the trajectory file's: the loss is a mean over those steps, so the speed is theirs, as
``bipedlab design --trajectory`` takes it (``metrics.json``'s ``mean_speed_m_s`` runs from the first
lift-off to the last touch-down, the start's ramp and the closing step in it: 5 % lower on a 20-step
walk at 0.5 m/s).

For each joint kind the selection (:func:`~bipedlab.actuators.selection.select_drives`)
ranks every catalog drive; :func:`~bipedlab.actuators.technology_table.technology_rows`
takes the selected drive and the best of each class (thesis DC + planetary, BLDC
quasi-direct drive, strain-wave), and each class's best among the motors with thermal data
(``"<class>, thermal data"``: the winding temperature of that class when its best overall has
no thermal data). Added here, the **gear torque at touch-down**: a
touch-down is a rising edge of a sole's vertical force through ``contact_threshold_n``;
within ``window_s`` after it, the gear carries the logged joint torque minus what the
reflected rotor inertia takes to follow the joint's acceleration,

.. math:: \tau_{gear} = \tau - J_{refl}\,\ddot q, \qquad J_{refl} = N^2 (J_{rotor} + J_{gear,in})

(a stiff transmission whose motor still delivers the logged torque while the impact imposes
:math:`\ddot q`), :math:`\ddot q` by finite differences of the logged joint speed. The log is
sampled at 100 Hz, so the sharpest part of an impact is not resolved: the figure is a lower
bound of the impact load, and it compares the choices' reflected inertias on the same motion
(the walk ran on unlimited drives without rotor inertia; a walk on each choice would differ).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from bipedlab.actuators.catalog import Catalog
from bipedlab.actuators.codesign import CodesignParams, requirements_of
from bipedlab.actuators.requirements import side_free_name
from bipedlab.actuators.selection import SelectionParams, select_drives
from bipedlab.actuators.technology_table import technology_rows, totals
from bipedlab.actuators.trajectory import Trajectory
from bipedlab.exceptions import ConfigError


@dataclass(frozen=True)
class WalkLog:
    """What the study reads from a walk folder.

    Attributes:
        trajectory: the steady steps (requirement source).
        t: log times [s], shape (n,).
        joint_vel: joint speeds [rad/s], shape (n, j), joint order of ``trajectory.joint_names``.
        torque: applied joint torques [N m], shape (n, j).
        sole_force_z: vertical force on each sole [N], shape (n, feet).
        mass_kg: the robot's mass as walked [kg] (its drives included), the trajectory file's.
        speed_m_s: the walk's CoM speed over the trajectory's steady steps [m/s], the trajectory file's.
    """

    trajectory: Trajectory
    t: np.ndarray
    joint_vel: np.ndarray
    torque: np.ndarray
    sole_force_z: np.ndarray
    mass_kg: float
    speed_m_s: float


def load_walk(folder: str | Path) -> WalkLog:
    """Read ``trajectory.npz`` and ``log.npz`` of a walk folder (ConfigError naming what is missing; a trajectory file
    that does not say its speed and mass, as walks before they were written there, is one)."""
    d = Path(folder)
    for name in ("trajectory.npz", "log.npz"):
        if not (d / name).is_file():
            raise ConfigError(f"walk folder {d}: no {name} (run `bipedlab walk ... --drive free --out DIR`)", field="walk")
    traj = Trajectory.load(d / "trajectory.npz")
    if traj.speed_m_s is None or traj.mass_kg is None:
        raise ConfigError(f"{d / 'trajectory.npz'}: needs speed_m_s and mass_kg (the walk's speed and mass over its steady steps; "
                          "re-make the walk with `bipedlab walk ... --drive free --out DIR`)", field="trajectory")
    with np.load(d / "log.npz", allow_pickle=False) as log:
        missing = [k for k in ("t", "joint_vel", "torque", "sole_force") if k not in log.files]
        if missing:
            raise ConfigError(f"{d / 'log.npz'}: missing array(s) {', '.join(missing)}", field=missing[0])
        t, qd, u, f = (np.asarray(log[k], float) for k in ("t", "joint_vel", "torque", "sole_force"))
    if qd.shape[1] != len(traj.joint_names):
        raise ConfigError(f"{d / 'log.npz'}: {qd.shape[1]} joints, trajectory.npz has {len(traj.joint_names)}", field="joint_vel")
    return WalkLog(traj, t, qd, u, f[..., 2] if f.ndim == 3 else f, float(traj.mass_kg), float(traj.speed_m_s))


def touchdown_times(t: np.ndarray, sole_force_z: np.ndarray, threshold_n: float) -> np.ndarray:
    """Times [s] at which a sole's vertical force rises through ``threshold_n`` [N] (all feet, sorted)."""
    loaded = np.asarray(sole_force_z) >= threshold_n
    rising = loaded[1:] & ~loaded[:-1]
    return np.sort(t[1:][np.any(rising, axis=1)] if rising.ndim == 2 else t[1:][rising])


def touchdown_gear_torque(walk: WalkLog, touchdowns: np.ndarray, reflected_inertia_kgm2: dict[str, float], window_s: float) -> dict[str, float]:
    """Peak |tau - J_refl qdd| [N m] within ``window_s`` after each touch-down, per joint kind (left and right merged).

    Args:
        walk: the walk log.
        touchdowns: touch-down times [s].
        reflected_inertia_kgm2: joint kind -> J_refl of its drive (0: the logged torque alone).
        window_s: window after each touch-down [s], > 0.
    """
    qdd = np.gradient(walk.joint_vel, walk.t, axis=0)
    near = np.zeros(walk.t.shape, bool)
    for td in touchdowns:
        near |= (walk.t >= td - 1e-9) & (walk.t <= td + window_s)
    out: dict[str, float] = {}
    for j, name in enumerate(walk.trajectory.joint_names):
        kind = side_free_name(name)
        if kind not in reflected_inertia_kgm2 or not near.any():
            continue
        tau = np.abs(walk.torque[near, j] - reflected_inertia_kgm2[kind] * qdd[near, j])
        out[kind] = max(out.get(kind, 0.0), float(tau.max()))
    return out


@dataclass(frozen=True)
class StudyResult:
    """Rows (technology_rows' columns + ``touchdown_gear_torque_nm``), totals per choice, and the touch-downs used."""

    rows: list[dict]
    totals: dict[str, dict]
    touchdowns_s: np.ndarray
    logged_touchdown_torque_nm: dict[str, float]


def run_study(walk: WalkLog, catalog: Catalog, params: SelectionParams, *, contact_threshold_n: float = 20.0,
              window_s: float = 0.05) -> StudyResult:
    """Select every class's best drive per joint on the walk's requirement and compare them (see the module docstring)."""
    reqs = requirements_of(walk.trajectory, CodesignParams(selection=params))
    selection = select_drives(reqs, catalog, params)
    rows = technology_rows(selection, reqs, params, thermal_classes=True)
    tds = touchdown_times(walk.t, walk.sole_force_z, contact_threshold_n)
    for r in rows:
        peak = touchdown_gear_torque(walk, tds, {r["joint"]: r["reflected_inertia_kgm2"]}, window_s)
        r["touchdown_gear_torque_nm"] = peak.get(r["joint"], float("nan"))
    logged = touchdown_gear_torque(walk, tds, {r.joint: 0.0 for r in reqs}, window_s)
    tot = totals(rows, robot_mass_kg=walk.mass_kg, speed_m_s=walk.speed_m_s, drives_included=True)
    for choice, t in tot.items():
        mine = [r for r in rows if r["choice"] == choice]
        temps = [r["peak_winding_temp_c"] for r in mine if r["peak_winding_temp_c"] is not None and math.isfinite(r["peak_winding_temp_c"])]
        t["peak_winding_temp_c"] = max(temps) if temps else None
        t["joints_without_thermal_data"] = sum(r["peak_winding_temp_c"] is None for r in mine)
        t["max_reflected_inertia_kgm2"] = max(r["reflected_inertia_kgm2"] for r in mine)
        t["max_touchdown_gear_torque_nm"] = max(r["touchdown_gear_torque_nm"] for r in mine)
        t["infeasible_joints"] = [r["joint"] for r in mine if not r["feasible"]]
    return StudyResult(rows, tot, tds, logged)


def _fmt(v) -> str:
    if v is None:
        return "no thermal data"
    if isinstance(v, float):
        return "--" if math.isnan(v) else f"{v:.3g}"
    return ", ".join(v) if isinstance(v, list) else str(v)


ORDER = ("selected", "dc-planetary", "bldc-qdd", "strain-wave", "dc-planetary, thermal data", "bldc-qdd, thermal data",
         "strain-wave, thermal data")


def study_markdown(result: StudyResult, order: Sequence[str] = ORDER) -> str:
    """The totals and the per-joint table as Markdown."""
    tcols = ("mass_kg", "joule_loss_w", "joule_cost_of_transport", "peak_winding_temp_c", "joints_without_thermal_data",
             "max_reflected_inertia_kgm2", "max_touchdown_gear_torque_nm", "feasible", "infeasible_joints")
    lines = ["| choice | " + " | ".join(tcols) + " |", "|---|" + "---:|" * len(tcols)]
    lines += [f"| {c} | " + " | ".join(_fmt(result.totals[c][k]) for k in tcols) + " |" for c in order if c in result.totals]
    cols = ("joint", "choice", "motor", "gear", "voltage_v", "feasible", "mass_kg", "joule_loss_w", "peak_winding_temp_c", "rms_current_a",
            "reflected_inertia_kgm2", "peak_gear_torque_nm", "touchdown_gear_torque_nm")
    lines += ["", "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(_fmt(r[c]) for c in cols) + " |" for r in result.rows]
    return "\n".join(lines) + "\n"
