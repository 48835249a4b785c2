"""Shared pieces of the ch5-knee experiments: the rig setup, the controller's model, the run loop, plots."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

from bipedlab.bounds import bounded
from bipedlab.exceptions import ConfigError
from bipedlab.knee import EncoderParams, KneeCommand, KneeDrive, KneeParams, KneePhase
from bipedlab.sim.knee_rig import KneeRig, KneeRigOptions, RigLog, build_knee_rig, run_rig

_PHASES = list(KneePhase)
SWITCH_GOAL_S = 0.05  # thesis: "the switching time never exceeded 50 ms"
IMPACT_GOAL_RAD_S = 0.05
OVERSHOOT_GOAL_RAD = math.radians(0.1)  # 'no overshoot': below 0.1 deg (18 encoder counts)


@dataclass(frozen=True, kw_only=True)
class RigSetup:
    """What a run varies on the rig and in the controller's model."""

    control_hz: float = bounded(1000.0, ge=10.0, le=1e5, unit="Hz")
    timestep_s: float = bounded(0.0002, ge=1e-6, le=0.01, unit="s")
    brake_margin: float = bounded(0.9, gt=0.0, le=1.0)
    a_brake_scale: float = bounded(1.0, gt=0.0, le=10.0)  # controller's a_max,brake / the real one (misestimate)
    friction_scale: float = bounded(1.0, ge=0.0, le=100.0)  # plant gear friction / nominal
    supply_voltage_v: float = bounded(24.0, gt=0.0, le=1e6)  # the H-bridge supply; very high = no back-EMF limit (constant a_max, as the analytical optimum assumes)
    encoder_counts: int = bounded(0, ge=0, le=2**30)  # 0 = ideal sensors; 65536 = the thesis' resolution
    encoder_noise_counts: float = bounded(0.0, ge=0.0, le=1e6)
    spline_matches_velocity: bool = False  # True: blending spline starts with the shank's velocity error
    free_follows_shank: bool = False  # True: in free mode the drive follows the shank mid-gap (no waiting)
    contact_follows_shank: bool = True  # False: the contact PD holds its reference while the shank runs ahead (thesis)
    integrator: str = "RK4"  # the rig's MuJoCo integrator
    seed: int = 0


def _check_setup(cfg: Any) -> None:
    if not (cfg.control_hz > 0 and math.isfinite(cfg.control_hz)):
        raise ConfigError(f"control_hz must be > 0, got {cfg.control_hz!r}", field="control_hz")
    if not cfg.supply_voltage_v > 0:
        raise ConfigError(f"supply_voltage_v must be > 0, got {cfg.supply_voltage_v!r}", field="supply_voltage_v")
    if cfg.a_brake_scale <= 0:
        raise ConfigError(f"a_brake_scale must be > 0, got {cfg.a_brake_scale!r}", field="a_brake_scale")


def _plant_drive(cfg: RigSetup) -> KneeDrive:
    """The rig's motor and gear: the nominal drive with the run's friction and supply voltage."""
    nominal = KneeDrive()
    return dataclasses.replace(nominal, joint_friction_nm=nominal.joint_friction_nm * cfg.friction_scale, supply_voltage_v=cfg.supply_voltage_v)


def _rig(cfg: RigSetup) -> KneeRig:
    return build_knee_rig(KneeRigOptions(timestep_s=cfg.timestep_s, drive=_plant_drive(cfg), integrator=cfg.integrator))


def _params(cfg: RigSetup, **extra: Any) -> KneeParams:
    """The controller's model: the nominal drive (it does not know the plant's friction), a_brake misestimated."""
    lagged = cfg.encoder_counts > 0 or cfg.encoder_noise_counts > 0  # velocities by backward differences
    extra.setdefault("spline_matches_velocity", cfg.spline_matches_velocity)
    extra.setdefault("free_follows_shank", cfg.free_follows_shank)
    extra.setdefault("contact_follows_shank", cfg.contact_follows_shank)
    base = KneeParams.from_drive(KneeDrive(), control_dt_s=1.0 / cfg.control_hz, brake_margin=cfg.brake_margin, lagged_velocity=lagged, **extra)
    return dataclasses.replace(base, a_max_brake_rad_s2=base.a_max_brake_rad_s2 * cfg.a_brake_scale)


def _encoder(cfg: Any) -> EncoderParams:
    quant = cfg.encoder_counts > 0 or cfg.encoder_noise_counts > 0
    return EncoderParams(counts_per_rev=cfg.encoder_counts, noise_counts=cfg.encoder_noise_counts, finite_difference=quant)


def _run(rig: KneeRig, data, ctrl, command: Callable[[float], KneeCommand], cfg: Any, duration_s: float, rng, **kw) -> RigLog:
    def tag() -> float:
        st = getattr(ctrl, "status", None)
        return 10.0 * _PHASES.index(st.phase) + st.side + 1 if st is not None else 0.0

    return run_rig(
        rig, data, lambda t, s: ctrl.step(t, s, command(t)), duration_s=duration_s, control_dt_s=1.0 / cfg.control_hz,
        encoder=_encoder(cfg), rng=rng, tag=tag, **kw,
    )


def _phase_of(log: RigLog) -> np.ndarray:
    return (log.tag // 10).astype(int)


def _side_of(log: RigLog) -> np.ndarray:
    return (log.tag % 10).astype(int) - 1


def _savefig(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt
