"""The standard joint rig of a humanoid spec: boards, drives, encoders, gains.

:func:`board_layout_for` puts a 6-DoF-leg humanoid on 4-motor boards the way
the thesis's prototype would be wired (hips and knees per leg, the four ankle
motors, then waist and arms); :func:`bipedlab.sim.hil.build_rig` starts the
emulators around a MuJoCo plant.
"""

from __future__ import annotations

from dataclasses import dataclass

from bipedlab.actuators.catalog import Catalog, load_catalog
from bipedlab.joints.board_layout import BoardLayout
from bipedlab.joints.encoder import EncoderParams
from bipedlab.joints.motor_drive import DriveParams
from bipedlab.joints.step_trajectory import require_six_joint_legs
from bipedlab.models.spec import RobotSpec


@dataclass(frozen=True, kw_only=True)
class RigParams:
    """Attributes:
    motor, gearbox: catalog names (bipedlab.actuators).
    bus_voltage_v: H-bridge supply [V]. current_limit_a: bridge and board limit [A].
    encoder_lines: encoder slots per motor turn.
    kp: PD gain [PWM ratio / rad]. kd: [PWM ratio s / rad].
    watchdog_cycles: board watchdog [cycles]. seed: sensing noise seed.
    """

    motor: str = "maxon RE 30 310008 36V"
    gearbox: str = "maxon GP 32 C 111:1 (derived)"
    bus_voltage_v: float = 36.0
    current_limit_a: float = 4.0  # the board's bridge maximum of sec. 4.6.1 (models.thesis_drives.APP_A_JOINT)
    encoder_lines: int = 500
    kp: float = 10.0
    kd: float = 0.05
    watchdog_cycles: int = 5
    seed: int = 0


def board_layout_for(spec: RobotSpec) -> BoardLayout:
    """Hip+knee motors of each leg on one board, the 4 ankle motors on one, the rest packed."""
    require_six_joint_legs(spec)
    left, right = spec.legs["left"], spec.legs["right"]
    legs = set(left) | set(right)
    rest = [j.name for j in spec.joints if j.moving and j.name not in legs]
    boards = [tuple(left[:4]), tuple(right[:4]), tuple(left[4:]) + tuple(right[4:])]
    boards += [tuple(rest[i : i + 4]) for i in range(0, len(rest), 4)]
    return BoardLayout(boards=tuple(boards))


def drive_params(params: RigParams, catalog: Catalog | None = None) -> DriveParams:
    """The joints' motor drive from the catalog's motor and gearhead (``catalog``: default the bundled one)."""
    cat = catalog or load_catalog()
    return DriveParams.from_datasheet(cat.motor(params.motor), cat.gear(params.gearbox), bus_voltage_v=params.bus_voltage_v, current_limit_a=params.current_limit_a)


def encoder_params(params: RigParams, catalog: Catalog | None = None) -> EncoderParams:
    """The joint encoders behind the gearhead of the catalog (``catalog``: default the bundled one)."""
    return EncoderParams(lines=params.encoder_lines, gear_ratio=(catalog or load_catalog()).gear(params.gearbox).ratio)
