r"""A complete actuator module (BLDC motor + gear + driver in one housing) as a catalog entry.

A module row (``modules.csv``) has the module's own datasheet figures; it becomes a
(:class:`DCMotor`, :class:`Gearbox`) pair that the selection uses only together:

- motor: ``technology = bldc``, the rotor-side torque and speed constants, phase-to-phase
  resistance, no-load current, rated (continuous) and peak current, rotor inertia,
  the whole module's ``mass_kg`` and its thermal data if given; the stall torque and
  no-load speed are DERIVED from the constants (``k_t V/R - k_t i_0``, ``k_n (V - R i_0)``);
- gear: ``ratio``, ``efficiency``, ``gear_technology``; continuous/intermittent torque =
  the module's rated/peak output torque; no mass of its own; maximum input speed DERIVED
  as 1.2 x the no-load motor speed (the module has no separate gear rating).

Columns: ``name, gear_technology, ratio, efficiency, rated_torque_nm, peak_torque_nm,
nominal_voltage_v, resistance_ohm, torque_constant_nm_a, speed_constant_rad_s_v,
no_load_current_a, max_continuous_current_a, peak_current_a, rotor_inertia_kgm2,
mass_kg, source`` and the optional ``inductance_h``, ``pole_pairs`` (with both given the drive
check adds the FOC driver's reactive voltage, :mod:`bipedlab.actuators.drive`), the thermal fields
and ``price_eur`` of :class:`DCMotor`.

The row is the module's DC-equivalent (the catalog's BLDC form): phase-to-phase resistance and
inductance, ``k_t = k_e`` in SI (line-to-line back-EMF amplitude per rad/s, ``k_t k_n = 1``).
For a sinusoidal winding under FOC (SVPWM, no field weakening) that form is exact with the
current :math:`i = \sqrt{3/2}\, I_{rms}` (phase RMS current): torque :math:`k_e i`, copper loss
:math:`R_{ll} i^2 = 3 R_Y I_{rms}^2`, voltage :math:`\sqrt{(R_{ll} i + k_e\omega)^2 + (p\omega L_{ll} i)^2}`
line to line. A datasheet whose torque constant is per A RMS (:math:`K_t \approx \sqrt{3/2}\,k_e`) is
entered with :math:`k_t = K_t/\sqrt{3/2}` and its currents times :math:`\sqrt{3/2}` (the row says so).
"""

from __future__ import annotations

from bipedlab.actuators.dc_motor import _THERMAL, DCMotor, Gearbox
from bipedlab.exceptions import ModelError

MODULE_COLUMNS = ("name", "gear_technology", "ratio", "efficiency", "rated_torque_nm", "peak_torque_nm", "nominal_voltage_v",
                  "resistance_ohm", "torque_constant_nm_a", "speed_constant_rad_s_v", "no_load_current_a",
                  "max_continuous_current_a", "peak_current_a", "rotor_inertia_kgm2", "mass_kg", "source")
_OPTIONAL = ("inductance_h", "pole_pairs")  # 0 or empty: not given


def _number(row: dict[str, str], field: str, name: str) -> float:
    raw = row.get(field, "")
    try:
        x = float(raw)
    except ValueError:
        raise ModelError(f"module '{name}': field '{field}' must be a number, got {raw!r}", element=f"{name}.{field}") from None
    if not x > 0 or x == float("inf"):
        raise ModelError(f"module '{name}': field '{field}' must be a finite positive number, got {raw!r}", element=f"{name}.{field}")
    return x


def _optional(row: dict[str, str], field: str, name: str) -> float:
    """An optional field's number (its range is :class:`DCMotor`'s check)."""
    try:
        return float(row[field])
    except ValueError:
        raise ModelError(f"module '{name}': field '{field}' must be a number, got {row[field]!r}", element=f"{name}.{field}") from None


def module_from_row(row: dict[str, str]) -> tuple[DCMotor, Gearbox]:
    """(motor, gear) of one module row (ModelError naming the field on bad data)."""
    name = row.get("name", "").strip()
    if not name:
        raise ModelError("module entry without a name (field 'name')", element="name")
    for field in MODULE_COLUMNS:
        if not row.get(field, "").strip():
            raise ModelError(f"module '{name}': missing field '{field}'", element=f"{name}.{field}")
    n = {f: _number(row, f, name) for f in MODULE_COLUMNS if f not in ("name", "gear_technology", "source")}
    v, r, kt, kn, i0 = n["nominal_voltage_v"], n["resistance_ohm"], n["torque_constant_nm_a"], n["speed_constant_rad_s_v"], n["no_load_current_a"]
    extra = {f: _optional(row, f, name) for f in (*_OPTIONAL, *_THERMAL, "price_eur") if row.get(f, "").strip()}
    source = row["source"]
    motor = DCMotor(
        name=name, nominal_voltage_v=v, resistance_ohm=r, torque_constant_nm_a=kt, speed_constant_rad_s_v=kn,
        no_load_speed_rad_s=kn * (v - r * i0), no_load_current_a=i0, stall_torque_nm=kt * v / r - kt * i0,
        max_continuous_current_a=n["max_continuous_current_a"], rotor_inertia_kgm2=n["rotor_inertia_kgm2"], mass_kg=n["mass_kg"],
        source=source, technology="bldc", peak_current_a=n["peak_current_a"], **extra,
    )
    gear = Gearbox(
        name=f"{name} (built-in gear)", ratio=n["ratio"], efficiency=n["efficiency"], max_continuous_torque_nm=n["rated_torque_nm"],
        max_intermittent_torque_nm=n["peak_torque_nm"], max_input_speed_rad_s=1.2 * motor.no_load_speed_rad_s, mass_kg=1e-9,  # the module motor carries the whole mass (a gear mass must be > 0)
        source=f"part of the module {name}: {source}", technology=row["gear_technology"].strip(),
    )
    return motor, gear
