"""Modes of the backlash-clutch knee (thesis sec. 5.3).

:class:`KneeMode` is what a walking controller commands; :class:`KneePhase` is
what the knee controller is doing about it; :class:`KneeVariant` selects the
behaviour when the shank is beyond the commanded angle (free swing, sec. 5.3.3,
or the "position controller" of sec. 5.3.4 that switches to the opposite side).
"""

from __future__ import annotations

import enum

from bipedlab.exceptions import ConfigError


class KneeMode(enum.Enum):
    """The commanded knee mode.

    ``EXTENSION``: the driven part pushes the shank towards extension (negative
    knee angle); contact at theta_drive = theta_shank - theta_gap.
    ``FLEXION``: pushes towards flexion; contact at theta_drive = theta_shank + theta_gap.
    ``FREE``: no interaction; the driven part stays in the middle of the gap.
    """

    EXTENSION = "extension"
    FLEXION = "flexion"
    FREE = "free"

    @property
    def side(self) -> int:
        """+1 for extension, -1 for flexion, 0 for free."""
        return {KneeMode.EXTENSION: 1, KneeMode.FLEXION: -1, KneeMode.FREE: 0}[self]


class KneePhase(enum.Enum):
    """What the controller does in the current sample (its status)."""

    TRANSITION = "transition"  # time-optimal invariance control towards contact (sec. 5.3.1)
    CONTACT = "contact"  # PD + spline blending + integral compensation (sec. 5.3.2)
    FREE = "free"  # driven part away from the shank (sec. 5.3.3)


class KneeVariant(enum.Enum):
    """Behaviour when the shank is beyond the commanded angle."""

    CLUTCH = "clutch"  # go free (sec. 5.3.3)
    POSITION = "position"  # switch to the opposite contact side (sec. 5.3.4)


def parse_mode(value: KneeMode | str) -> KneeMode:
    """A :class:`KneeMode` from itself or its value (``"extension"``...).

    Raises:
        ConfigError: unknown mode (the message lists the valid ones).
    """
    if isinstance(value, KneeMode):
        return value
    try:
        return KneeMode(str(value).lower())
    except ValueError:
        valid = ", ".join(m.value for m in KneeMode)
        raise ConfigError(f"unknown knee mode {value!r}; valid: {valid}", field="mode") from None


def side_mode(side: int) -> KneeMode:
    """The contact mode of a side sign (+1 extension, -1 flexion)."""
    return KneeMode.EXTENSION if side > 0 else KneeMode.FLEXION
