"""The board's fixed-point formats, and a bit-exact Python mirror of its PD.

Angles are int16 with 65536 counts per joint revolution (2 pi rad, wrapping,
thesis A.3: "a 16 bit representation is used to index a 360 deg workspace").
Duty is int16 Q15 (+-32767 = +-100 % PWM). Gains are u16: ``kp`` in Q8.8
[duty LSB per angle count], ``kd`` in Q12.4 [duty LSB per (angle count per
control cycle)]. The functions mirroring ``firmware/src/pd.c`` let tests check
the C code against Python bit by bit.
"""

from __future__ import annotations

import math

from bipedlab.exceptions import ConfigError

ANGLE_COUNTS_PER_REV = 65536
DUTY_FULL_SCALE = 32767
KP_FRAC_BITS = 8
KD_FRAC_BITS = 4
U16_MAX = 0xFFFF
RAD_PER_COUNT = 2.0 * math.pi / ANGLE_COUNTS_PER_REV


def wrap16(x: int) -> int:
    """Wrap an integer into the int16 range (modulo 65536)."""
    return ((int(x) + 0x8000) & 0xFFFF) - 0x8000


def rad_to_angle16(angle_rad: float) -> int:
    """Joint angle [rad] -> int16 board angle (nearest count, wrapping)."""
    return wrap16(round(angle_rad / RAD_PER_COUNT))


def angle16_to_rad(angle16: int) -> float:
    """int16 board angle -> joint angle [rad] in [-pi, pi)."""
    return wrap16(angle16) * RAD_PER_COUNT


def kp_to_fixed(kp_duty_per_rad: float, *, name: str = "kp") -> int:
    """Proportional gain [PWM ratio / rad] -> Q8.8 [duty LSB / angle count].

    Raises:
        ConfigError: negative, non-finite or beyond the u16 range (max about
            81.5 per rad).
    """
    scale = RAD_PER_COUNT * DUTY_FULL_SCALE * (1 << KP_FRAC_BITS)
    return _to_u16(kp_duty_per_rad, scale, name, "1/rad")


def kd_to_fixed(kd_duty_s_per_rad: float, period_s: float, *, name: str = "kd") -> int:
    """Derivative gain [PWM ratio s / rad] -> Q12.4 [duty LSB / (count per cycle)].

    Args:
        kd_duty_s_per_rad: gain on the error rate.
        period_s: control period [s] (the difference quotient's step).

    Raises:
        ConfigError: negative, non-finite or beyond the u16 range (max about
            5.2 s/rad at 4 ms).
    """
    scale = RAD_PER_COUNT / period_s * DUTY_FULL_SCALE * (1 << KD_FRAC_BITS)
    return _to_u16(kd_duty_s_per_rad, scale, name, "s/rad")


def _to_u16(value: float, scale: float, name: str, unit: str) -> int:
    if not math.isfinite(value) or value < 0:
        raise ConfigError(f"gain {name} = {value!r} must be finite and >= 0", field=name)
    fixed = round(value * scale)
    if fixed > U16_MAX:
        raise ConfigError(
            f"gain {name} = {value:g} {unit} does not fit the board's fixed-point format "
            f"(u16, max {U16_MAX / scale:.4g} {unit})",
            field=name,
        )
    return fixed


def asr(x: int, n: int) -> int:
    """Floor shift right (Python's >> already floors, as the firmware's bl_asr)."""
    return int(x) >> n


def pd_duty(kp_q8: int, kd_q4: int, error: int, de: int) -> int:
    """Mirror of ``bl_pd_duty``: the PD law (4.6) in fixed point -> duty Q15."""
    de = max(-32767, min(32767, de))
    u = asr(kp_q8 * error, KP_FRAC_BITS) + asr(kd_q4 * de, KD_FRAC_BITS)
    return max(-DUTY_FULL_SCALE, min(DUTY_FULL_SCALE, u))


def current_limit(duty: int, current_ma: int, limit_ma: int) -> tuple[int, bool]:
    """Mirror of ``bl_current_limit``: (limited duty, limit active)."""
    mag = abs(current_ma)
    if limit_ma == 0 or mag <= limit_ma:
        return duty, False
    if (duty > 0 and current_ma > 0) or (duty < 0 and current_ma < 0):
        return int(duty * limit_ma / mag), True  # truncation toward zero, as C
    return duty, False


def angle_scale_q32(counts_per_rev: int) -> int:
    """Mirror of ``bl_angle_scale_q32``: round(2^48 / counts_per_rev)."""
    return ((1 << 48) + counts_per_rev // 2) // counts_per_rev


def count_to_angle16(count: int, scale_q32: int) -> int:
    """Mirror of the angle conversion in ``bl_channel_angle`` (nearest count)."""
    return wrap16((count * scale_q32 + (1 << 31)) >> 32)
