"""The drives a `bipedlab design` run chose, as the joint drive models of the simulation.

``bipedlab design --out DIR`` writes ``DIR/metrics.json`` whose ``selected`` maps each joint (or
joint kind: ``knee`` for ``l_knee`` and ``r_knee``, as the design merges the sides) to its motor,
gearhead, supply voltage, bus voltage and driver peak current. :func:`drives_from_design` turns that into one
drive record per joint (motor and gear data from the catalog), each at the voltage the selection sized it at
(``bus_voltage_v``: :func:`bipedlab.actuators.drive.applied_voltage_v`, the lower of the supply and the motor's
rating, so a 12 V motor of a 30 V design runs at 12 V; a run written before the key existed gets it from the same
rule, its supply and the motor's catalog rating): a brushed DC motor becomes a
:class:`~bipedlab.joints.motor_drive.DriveParams` (H-bridge), a BLDC motor or complete module a
:class:`~bipedlab.joints.foc_drive.FocParams` (FOC driver; the lower of the design's driver current
and the module's own peak current), so that a walk runs on the drives its own requirements
selected. :func:`expand_joint_kinds` gives each of a robot's joints its kind's drive.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from bipedlab.actuators.catalog import Catalog, load_catalog
from bipedlab.actuators.drive import applied_voltage_v
from bipedlab.actuators.requirements import side_free_name  # the design's own merge of the sides
from bipedlab.exceptions import ConfigError, ModelError
from bipedlab.joints.drive_set import Drive
from bipedlab.joints.foc_drive import FocParams
from bipedlab.joints.motor_drive import DriveParams

DEFAULT_PEAK_CURRENT_A = 4.0  # `bipedlab design --peak-current` default, for runs written before the key existed


def drives_from_design(path: str | Path, catalog: Catalog | None = None) -> dict[str, Drive]:
    """Per joint, the drive a design run selected.

    Args:
        path: the run's output folder or its ``metrics.json``.
        catalog: where the motor and gear names are looked up (default: the bundled catalog).

    Raises:
        ConfigError: no such run, not a design run, a joint without a feasible drive, or a motor or gear the catalog
            does not hold, or a bus voltage that is not positive or above the supply (each names the file and the joint).
    """
    path = Path(path)
    file = path / "metrics.json" if path.is_dir() else path
    try:
        metrics = json.loads(file.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ConfigError(f"--drive {path}: not a readable design run ({exc.__class__.__name__}: {str(exc).splitlines()[0] if str(exc) else ''})", field="drive") from None
    selected = metrics.get("selected") if isinstance(metrics, dict) else None
    if not isinstance(selected, dict) or not selected:
        raise ConfigError(f"--drive {file}: no `selected` drives (write it with `bipedlab design --out DIR`)", field="drive")
    infeasible = sorted(j for j, d in selected.items() if d is None)
    if infeasible:
        raise ConfigError(f"--drive {file}: the design found no feasible drive for {', '.join(infeasible)}", field="drive")
    cat = catalog or load_catalog()
    out = {}
    for joint, d in selected.items():
        try:
            motor, gear = _motor_and_gear(cat, str(d["motor"]), str(d["gear"]))
            supply = float(d["voltage_v"])
            # runs written before the key: the rule at its factor 1, the only one `bipedlab design` uses
            voltage = float(d["bus_voltage_v"]) if "bus_voltage_v" in d else applied_voltage_v(supply, motor.nominal_voltage_v)
            current = float(d.get("peak_current_a", DEFAULT_PEAK_CURRENT_A))
        except ModelError as exc:
            raise ConfigError(f"--drive {file}: joint {joint!r}: {str(exc).split(';')[0]}", field="drive") from None
        except (KeyError, TypeError, ValueError) as exc:
            raise ConfigError(f"--drive {file}: joint {joint!r}: incomplete entry ({exc})", field="drive") from None
        if not all(math.isfinite(x) and x > 0 for x in (supply, voltage, current)):
            raise ConfigError(f"--drive {file}: joint {joint!r}: voltage and peak current must be > 0", field="drive")
        if voltage > supply:
            raise ConfigError(f"--drive {file}: joint {joint!r}: bus_voltage_v {voltage:g} V is above the supply voltage_v {supply:g} V", field="drive")
        tech = str(motor.technology)
        if tech == "dc":
            out[joint] = DriveParams.from_datasheet(motor, gear, bus_voltage_v=voltage, current_limit_a=current)
        elif tech == "bldc":
            out[joint] = FocParams.from_datasheet(motor, gear, bus_voltage_v=voltage, peak_current_a=current)
        else:
            raise ConfigError(f"--drive {file}: joint {joint!r}: motor {motor.name!r} is of technology {tech!r}; the walk's drive models are dc and bldc", field="drive")
    return out


def _motor_and_gear(cat: Catalog, motor: str, gear: str):
    """A complete module's (motor, built-in gear) by its name, else the free motor and gear."""
    for m, g in cat.modules:
        if m.name == motor and g.name == gear:
            return m, g
    return cat.motor(motor), cat.gear(gear)


def expand_joint_kinds(drives: dict[str, Drive], joints: list[str]) -> dict[str, Drive]:
    """``drives`` keyed by the robot's ``joints``: a joint's own entry, else its kind's (the name without its
    ``l_``/``r_``/``left_``/``right_`` prefix, as ``bipedlab design`` merges the sides). Entries that name no joint and
    no joint kind stay as they are (the walk refuses them by name)."""
    out = {}
    used = set()
    for j in joints:
        key = j if j in drives else side_free_name(j)
        if key in drives:
            out[j] = drives[key]
            used.add(key)
    out.update({k: v for k, v in drives.items() if k not in used and k not in out})
    return out


def drive_coverage(traj, drives: dict[str, Drive], *, percentile: float = 99.0) -> dict[str, dict[str, float]]:
    """How far each joint's drive covers what a walk asked of it.

    For every sample of ``traj`` (:class:`~bipedlab.actuators.trajectory.Trajectory`: joint speeds and torques) the
    torque the drive can give at that speed is ``min(peak, stall (1 - |w| / w0))`` (the bridge's current limit and the
    motor line at the bus voltage, (B.9)); the ratio of the asked torque to it is >1 where the drive falls short
    (inf beyond the no-load speed). Per joint: the ratio's ``percentile`` (impacts left out) and maximum, the share of
    samples beyond the no-load speed, the asked torque and speed at that percentile, and the drive's peak torque and
    no-load speed.
    """
    import numpy as np

    from bipedlab.joints.motor_drive import no_load_speed_rad_s, peak_torque_nm

    out = {}
    for k, name in enumerate(traj.joint_names):
        d = drives.get(name)
        if d is None:
            continue
        w, u = np.abs(traj.qd[:, k]), np.abs(traj.u[:, k])
        peak, w0 = float(peak_torque_nm(d)), float(no_load_speed_rad_s(d))
        avail = np.minimum(peak, d.stall_torque_per_duty_nm * (1.0 - w / w0))
        ratio = np.where(avail > 0, u / np.maximum(avail, 1e-12), np.where(u > 0, np.inf, 0.0))
        out[name] = {"ratio_p": float(np.percentile(ratio, percentile, method="higher")), "ratio_max": float(ratio.max()),
                     "beyond_no_load_share": float(np.mean(w >= w0)),
                     "torque_nm_p": float(np.percentile(u, percentile)), "speed_rad_s_p": float(np.percentile(w, percentile)),
                     "peak_torque_nm": peak, "no_load_speed_rad_s": w0}
    return out
