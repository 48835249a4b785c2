"""DC motor + gear + H-bridge model."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab.actuators.catalog import load_catalog
from bipedlab.exceptions import ConfigError
from bipedlab.joints.motor_drive import DriveParams, MotorDrive

P = DriveParams(bus_voltage_v=24.0, resistance_ohm=2.0, torque_constant_nm_a=0.04, gear_ratio=50.0, gear_efficiency=0.8, current_limit_a=5.0)


def test_stall_current_and_torque():
    out = MotorDrive(P, 1).step(np.array([0.25]), np.array([0.0]), 1e-3)
    assert out.current_a[0] == pytest.approx(6.0 / 2.0)
    assert out.torque_nm[0] == pytest.approx(3.0 * 0.04 * 50 * 0.8)
    assert out.pwm_ratio[0] == 0.25 and out.voltage_v[0] == 6.0


def test_back_emf_gives_no_load_speed():
    w_no_load = 24.0 / 0.04 / 50.0  # joint speed where k_e w_m = V
    out = MotorDrive(P, 1).step(np.array([1.0]), np.array([w_no_load]), 1e-3)
    assert out.current_a[0] == pytest.approx(0.0, abs=1e-12)


def test_current_limit_clamps():
    out = MotorDrive(P, 2).step(np.array([1.0, -1.0]), np.zeros(2), 1e-3)
    assert np.allclose(out.current_a, [5.0, -5.0]) and out.current_limited.all()


def test_brake_shorts_the_armature_and_opposes_motion():
    out = MotorDrive(P, 1).step(np.array([0.9]), np.array([1.0]), 1e-3, brake=np.array([True]))
    assert out.voltage_v[0] == 0.0 and out.current_a[0] < 0 and out.torque_nm[0] < 0


def test_backdriven_gear_needs_more_torque_than_it_delivers():
    d = MotorDrive(P, 1)
    drive = d.step(np.array([0.25]), np.array([-0.01]), 1e-3).torque_nm[0]  # motor torque opposes motion: back-driven
    assert abs(drive) == pytest.approx(abs(d.current_a[0]) * 0.04 * 50 / 0.8, rel=1e-3)


def test_inductance_gives_first_order_current_rise():
    p = DriveParams(**{**P.__dict__, "inductance_h": 2e-3})  # tau = 1 ms
    d = MotorDrive(p, 1)
    i1 = d.step(np.array([0.25]), np.zeros(1), 1e-3).current_a[0]
    assert i1 == pytest.approx(3.0 * (1 - np.exp(-1.0)))


def test_from_datasheet_uses_the_catalog():
    cat = load_catalog()
    p = DriveParams.from_datasheet(cat.motor("maxon RE 30 310008 36V"), cat.gear("maxon GP 32 C 166939 51:1"))
    assert p.bus_voltage_v == 36.0 and p.gear_ratio == 51 and p.inductance_h == pytest.approx(0.281e-3)
    assert p.friction_torque_nm == pytest.approx(0.0398 * 0.02)


def test_the_back_emf_is_the_datasheets_speed_constant():
    """k_e is the motor record's 1 / k_n, as the selection's voltage line takes it, not k_t: at the datasheet's no-load
    speed the full duty drives no current (the catalog motor whose k_t k_n is farthest from 1, a BLDC motor as its
    DC-equivalent line: the brushed motors' k_t k_n are 1 to 1e-5); typed without it, k_t."""
    cat = load_catalog()
    motor = max(cat.motors, key=lambda m: abs(m.torque_constant_nm_a * m.speed_constant_rad_s_v - 1))
    assert abs(motor.torque_constant_nm_a * motor.speed_constant_rad_s_v - 1) > 1e-3
    gear = cat.gears[0]
    p = DriveParams.from_datasheet(motor, gear, current_limit_a=1e3)
    assert p.back_emf_v_s_rad == pytest.approx(1 / motor.speed_constant_rad_s_v)
    no_load = p.bus_voltage_v * motor.speed_constant_rad_s_v / gear.ratio
    assert MotorDrive(p, 1).step(np.ones(1), np.array([no_load]), 1e-3).current_a[0] == pytest.approx(0.0, abs=1e-9)
    assert P.back_emf_v_s_rad == P.torque_constant_nm_a


@pytest.mark.parametrize(
    "field, value, match",
    [("resistance_ohm", 0.0, "drive resistance_ohm must be finite and > 0"), ("gear_efficiency", 1.5, r"gear_efficiency must be in \(0, 1\]"), ("inductance_h", -1.0, "inductance_h must be >= 0"),
     ("back_emf_v_s_rad", float("nan"), "back_emf_v_s_rad must be finite and > 0")],
)
def test_bad_drive_parameters(field, value, match):
    with pytest.raises(ConfigError, match=match):
        DriveParams(**{**P.__dict__, field: value})


def test_a_bank_of_different_drives_steps_each_joint_as_its_own_drive():
    """One DriveParams per joint: each joint's torque is what that drive alone gives (bank vs one at a time)."""
    from dataclasses import replace

    from bipedlab.joints.motor_drive import DriveBank, no_load_speed_rad_s, peak_torque_nm

    other = replace(P, gear_ratio=2 * P.gear_ratio, current_limit_a=1.0, inductance_h=0.0)
    bank = MotorDrive([P, other], 2)
    duty, w = np.array([0.8, -0.6]), np.array([0.5, -1.0])
    for _ in range(3):
        out = bank.step(duty, w, 1e-3)
    singles = [MotorDrive(P, 1), MotorDrive(other, 1)]
    for k, d in enumerate(singles):
        for _ in range(3):
            o = d.step(duty[k : k + 1], w[k : k + 1], 1e-3)
        np.testing.assert_allclose(out.torque_nm[k], o.torque_nm[0], rtol=1e-12)
        np.testing.assert_allclose(out.current_a[k], o.current_a[0], rtol=1e-12)
    b = DriveBank.of([P, other])
    np.testing.assert_allclose(peak_torque_nm(b), [peak_torque_nm(P), peak_torque_nm(other)])
    np.testing.assert_allclose(no_load_speed_rad_s(b)[1], 0.5 * no_load_speed_rad_s(P))
    with pytest.raises(ConfigError, match="2 drives for 3 joints"):
        MotorDrive([P, other], 3)
