r"""Continuous drive sizing from published DC-motor scaling laws (the co-design's second mode).

Laws fitted on commercial motors by Fadini et al. (ICRA 2021), motor mass m in kg
(``reference/drive_data.md``):

.. math::

    T_0 = 0.570\, m^{1.2}\ \mathrm{N\,m}, \quad \omega_0 = 1350\, m^{-0.182}\ \mathrm{rad/s},
    \quad I_m = 2.85\cdot10^{-5} m^{1.72}\ \mathrm{kg\,m^2}, \quad \eta(n) = n^{-0.0952}.

Assumptions added here (not part of the laws, stated so they can be changed):

- the winding is matched to the supply: k_t = V / omega_0, R = k_t V / T_0, and the no-load
  current is 1 % of the continuous current;
- the thermal (continuous) torque is ``continuous_fraction`` x T_0, by default the median
  continuous/stall ratio of the bundled catalog;
- the gearhead weighs ``gear_mass_fraction`` x the motor mass (default 0.69, the mean of
  the usual pairings RE 40 + GP 42 C, DCX 26 L + GPX 26, DCX 32 L + GPX 32), and its torque
  and speed ratings do not limit.

The sized drive is an ordinary :class:`~bipedlab.actuators.drive.Drive`, so it is checked
with the same limits as the catalog drives (voltage line, H-bridge current, thermal).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bipedlab.actuators.catalog import Catalog
from bipedlab.actuators.dc_motor import DCMotor, Gearbox
from bipedlab.actuators.drive import Drive, Electronics, check_drive
from bipedlab.actuators.requirements import JointRequirement
from bipedlab.exceptions import ConfigError

SOURCE = "scaling laws of Fadini et al. (ICRA 2021) with the assumptions of bipedlab.actuators.scaling"
GEAR_MASS_FRACTION = (0.460 / 0.480 + 0.095 / 0.170 + 0.180 / 0.320) / 3


def catalog_continuous_fraction(catalog: Catalog) -> float:
    """Median continuous torque / stall torque of the catalog's motors."""
    return float(np.median([m.max_continuous_torque_nm / m.stall_torque_nm for m in catalog.motors]))


def scaled_motor(mass_kg: float, voltage_v: float, continuous_fraction: float) -> DCMotor:
    """A motor of mass ``mass_kg`` [kg] wound for ``voltage_v`` [V] from the scaling laws."""
    if not (np.isfinite(mass_kg) and mass_kg > 0):
        raise ConfigError(f"scaled motor mass must be > 0 kg, got {mass_kg!r}", field="mass_kg")
    t0, w0 = 0.570 * mass_kg**1.2, 1350.0 * mass_kg**-0.182
    kt = voltage_v / w0
    r = kt * voltage_v / t0
    i_cont = continuous_fraction * t0 / kt
    return DCMotor(f"scaled {1e3 * mass_kg:.0f} g", voltage_v, r, kt, 1.0 / kt, w0, 0.01 * i_cont, t0, i_cont,
                   2.85e-5 * mass_kg**1.72, mass_kg, SOURCE)


def scaled_gear(ratio: float, motor_mass_kg: float, gear_mass_fraction: float = GEAR_MASS_FRACTION) -> Gearbox:
    """A gearhead of ratio ``ratio`` with efficiency n^-0.0952 and non-limiting ratings."""
    return Gearbox(f"scaled {ratio:.1f}:1", ratio, min(1.0, ratio**-0.0952), 1e6, 1e6, 1e9, gear_mass_fraction * motor_mass_kg, SOURCE)


@dataclass(frozen=True)
class SizedDrive:
    """The lightest continuous drive for one joint.

    Attributes:
        joint: the joint (requirement key).
        motor_mass_kg: motor mass [kg].
        ratio: gear ratio.
        drive: the sized drive (motor + gear at the supply).
        margin: its margin against the requirement.
    """

    joint: str
    motor_mass_kg: float
    ratio: float
    drive: Drive
    margin: float


def size_drive(
    req: JointRequirement,
    electronics: Electronics,
    *,
    margin: float,
    continuous_fraction: float,
    masses_kg: np.ndarray = np.geomspace(0.02, 2.0, 70),
    ratios: np.ndarray = np.geomspace(3.0, 400.0, 60),
) -> SizedDrive | None:
    """Lightest motor mass (on the grid) with some ratio feasible; the ratio of the largest margin.

    Returns None if even the heaviest motor on the grid fails.
    """
    for m in masses_kg:
        motor = scaled_motor(float(m), electronics.supply_voltage_v, continuous_fraction)
        best = None
        for n in ratios:
            drive = Drive(motor, scaled_gear(float(n), float(m)), electronics)
            chk = check_drive(drive, req, margin=margin)
            if chk.margin >= margin and (best is None or chk.margin > best.margin):
                best = SizedDrive(req.joint, float(m), float(n), drive, chk.margin)
        if best is not None:
            return best
    return None
