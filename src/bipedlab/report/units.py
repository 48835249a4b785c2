"""Units read off metric names (``switch_time_s`` -> ``s``), as DESIGN.md's key suffixes write them."""

from __future__ import annotations

#: Key suffix -> unit, longest suffixes first so ``_rad_s`` wins over ``_s``.
SUFFIX_UNITS: tuple[tuple[str, str], ...] = (
    ("_rad_s2", "rad/s\u00b2"), ("_m_s2", "m/s\u00b2"), ("_rad_s", "rad/s"), ("_m_s", "m/s"),
    ("_kg_m2", "kg\u00b7m\u00b2"), ("_nm", "N\u00b7m"), ("_n_m", "N\u00b7m"), ("_rpm", "rpm"),
    ("_deg", "deg"), ("_rad", "rad"), ("_kg", "kg"), ("_mm", "mm"), ("_m", "m"), ("_ms", "ms"),
    ("_s", "s"), ("_hz", "Hz"), ("_w", "W"), ("_j", "J"), ("_n", "N"), ("_v", "V"), ("_a", "A"),
    ("_pct", "%"), ("_percent", "%"),
)


def unit_of(key: str) -> str:
    """The unit a metric's name ends in, or ``""`` (e.g. ``peak_torque_nm`` -> ``N·m``)."""
    lower = key.lower()
    return next((unit for suffix, unit in SUFFIX_UNITS if lower.endswith(suffix)), "")
