import math

import numpy as np
import pytest

from bipedlab.actuators.dc_motor import DCMotor, Gearbox
from bipedlab.exceptions import ModelError

RPM = math.pi / 30


def re25(**kw):
    base = dict(name="RE25", nominal_voltage_v=12.0, resistance_ohm=2.18, torque_constant_nm_a=0.0234,
                speed_constant_rad_s_v=1 / 0.0234, no_load_speed_rad_s=4860 * RPM, no_load_current_a=0.042,
                stall_torque_nm=0.129, max_continuous_current_a=1.24, rotor_inertia_kgm2=10.3e-7, mass_kg=0.13,
                source="maxon catalogue", inductance_h=0.2e-3)
    base.update(kw)
    return DCMotor(**base)


def gp42(**kw):
    base = dict(name="GP42", ratio=43.0, efficiency=0.72, max_continuous_torque_nm=15.0, max_intermittent_torque_nm=22.0,
                max_input_speed_rad_s=8000 * RPM, mass_kg=0.46, source="maxon")
    base.update(kw)
    return Gearbox(**base)


def test_line_matches_datasheet_and_scales_with_voltage():
    m = re25()
    line = m.line(12.0)
    assert line.stall_torque_nm == pytest.approx(0.129, rel=0.02)
    assert line.no_load_speed_rad_s == pytest.approx(4860 * RPM, rel=0.01)
    l24 = m.line(24.0)
    assert l24.no_load_speed_rad_s > 1.9 * line.no_load_speed_rad_s


def test_electrical_equation_consistent():
    rng = np.random.default_rng(0)
    m = re25()
    tau = rng.uniform(0.0, 0.1, 50)
    w = rng.uniform(1.0, 400.0, 50)
    v = m.voltage_v(tau, w)
    i = m.current_a(tau, w)
    assert np.allclose(v, m.resistance_ohm * i + m.back_emf_v(w))
    assert np.allclose(m.torque_nm(i, w), tau)
    # on the line at voltage v: steady state means di/dt = 0
    assert np.allclose(m.current_rate_a_s(v, i, w), 0.0, atol=1e-9)
    # the speed at torque on the line of that voltage equals w
    for k in range(5):
        assert m.line(v[k]).speed_at(tau[k]) == pytest.approx(w[k], rel=1e-9)


@pytest.mark.parametrize("field", ["resistance_ohm", "mass_kg", "torque_constant_nm_a", "max_continuous_current_a"])
def test_non_positive_field_names_entry_and_field(field):
    with pytest.raises(ModelError, match=f"motor 'RE25': field '{field}' must be a finite positive number"):
        re25(**{field: 0.0})


def test_inconsistent_constants_are_rejected():
    with pytest.raises(ModelError, match="speed_constant_rad_s_v"):
        re25(speed_constant_rad_s_v=1 / 0.0234 * 30 / math.pi)  # rpm/V given instead of rad/(s V)
    with pytest.raises(ModelError, match="field 'stall_torque_nm'"):
        re25(stall_torque_nm=1.29)


def test_no_inductance_gives_clear_error():
    with pytest.raises(ModelError, match="inductance_h"):
        re25(inductance_h=0.0).current_rate_a_s(12.0, 0.0, 0.0)


def test_gear_mapping_motoring_and_backdriven():
    g = gp42()
    assert g.motor_torque_nm(10.0, 1.0) == pytest.approx(10.0 / (43 * 0.72))
    assert g.motor_torque_nm(10.0, -1.0) == pytest.approx(10.0 * 0.72 / 43)
    out = g.output_line(re25().line(12.0))
    assert out.stall_torque_nm == pytest.approx(re25().line(12.0).stall_torque_nm * 43 * 0.72)
    assert out.no_load_speed_rad_s == pytest.approx(re25().line(12.0).no_load_speed_rad_s / 43)


def test_gear_validation():
    with pytest.raises(ModelError, match="gearbox 'GP42': field 'efficiency' must be in"):
        gp42(efficiency=1.2)
    with pytest.raises(ModelError, match="gearbox 'GP42': field 'ratio'"):
        gp42(ratio=-3)
    with pytest.raises(ModelError, match="max_intermittent_torque_nm"):
        gp42(max_intermittent_torque_nm=1.0)
