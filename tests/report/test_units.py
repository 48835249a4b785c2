import pytest

from bipedlab.report.units import unit_of


@pytest.mark.parametrize(
    "key, unit",
    [("switch_time_s", "s"), ("peak_torque_nm", "N\u00b7m"), ("mean_speed_m_s", "m/s"), ("peak_speed_rad_s", "rad/s"),
     ("drive_mass_kg", "kg"), ("n_steps", ""), ("robot", ""), ("power_w", "W")],
)
def test_unit_of(key, unit):
    assert unit_of(key) == unit
