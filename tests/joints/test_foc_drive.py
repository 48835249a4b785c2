"""FOC drive model: current loop, voltage envelope, brake, and a boards-in-the-loop stand on BLDC drives."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab.actuators.catalog import load_catalog
from bipedlab.exceptions import ConfigError
from bipedlab.joints.foc_drive import FocDrive, FocParams

CAT = load_catalog()
MOTOR = CAT.motor("maxon EC 45 flat 50 W 651608 48V")
GEAR = CAT.gear("maxon GP 32 C 111:1 (derived)")


def _params(**kw):
    return FocParams.from_datasheet(MOTOR, GEAR, peak_current_a=kw.pop("peak", 5.0), **kw)


def test_current_follows_its_command_with_the_loop_bandwidth():
    p = _params()
    drv = FocDrive(p, 1)
    dt, tau_c = 1e-5, 1.0 / p.current_bandwidth_rad_s
    for _ in range(round(tau_c / dt)):
        out = drv.step(np.array([0.5]), np.zeros(1), dt)
    assert out.current_a[0] == pytest.approx(2.5 * (1 - np.exp(-1)), rel=0.05)
    for _ in range(2000):
        out = drv.step(np.array([0.5]), np.zeros(1), dt)
    assert out.current_a[0] == pytest.approx(2.5, rel=1e-3)
    assert out.torque_nm[0] == pytest.approx((MOTOR.torque_constant_nm_a * 2.5) * GEAR.ratio * GEAR.efficiency, rel=1e-6)  # zero speed: no friction


def test_a_plant_time_step_longer_than_the_loop_stays_stable():
    """MuJoCo steps (~1 ms) are longer than the current loop's 0.16 ms: the update must not ring."""
    drv = FocDrive(_params(), 1)
    got = [drv.step(np.array([0.4]), np.zeros(1), 1e-3).current_a[0] for _ in range(20)]
    assert np.all(np.diff(got) >= -1e-12) and max(got) <= 2.0 + 1e-9 and got[-1] == pytest.approx(2.0, rel=1e-6)


def test_voltage_bounds_the_current_at_speed():
    p = _params()
    drv = FocDrive(p, 2)
    w0 = p.bus_voltage_v / p.torque_constant_nm_a / p.gear_ratio  # joint no-load speed
    for _ in range(5000):
        out = drv.step(np.array([1.0, 1.0]), np.array([0.0, 0.9 * w0]), 1e-5)
    assert out.current_a[0] == pytest.approx(5.0, rel=1e-3)
    assert out.current_a[1] < 0.11 * p.bus_voltage_v / p.resistance_ohm + 1e-9 and out.current_a[1] < 5.0
    assert out.pwm_ratio[1] == pytest.approx(1.0)


def test_brake_commands_zero_current_and_bad_params_are_errors():
    drv = FocDrive(_params(), 1)
    for _ in range(1000):
        drv.step(np.array([1.0]), np.zeros(1), 1e-5)
    for _ in range(3000):
        out = drv.step(np.array([1.0]), np.zeros(1), 1e-5, brake=np.array([True]))
    assert abs(out.current_a[0]) < 1e-3
    with pytest.raises(ConfigError, match="FOC drive inductance_h must be finite and >= 0, got -0.001"):
        FocParams(bus_voltage_v=48, resistance_ohm=1, inductance_h=-1e-3, torque_constant_nm_a=0.1, gear_ratio=10)
    with pytest.raises(ConfigError, match="FOC drive reflected_inertia_kgm2 must be finite and >= 0, got nan"):
        FocParams(bus_voltage_v=48, resistance_ohm=1, inductance_h=1e-3, torque_constant_nm_a=0.1, gear_ratio=10, reflected_inertia_kgm2=float("nan"))
    dc = next(m for m in CAT.motors if m.technology == "dc")
    with pytest.raises(ConfigError, match="is not a BLDC motor"):
        FocParams.from_datasheet(dc, GEAR)


def test_without_inductance_the_saturated_current_is_quasi_static():
    """A module whose datasheet gives no inductance: the loop's current where the voltage allows it, else (V - k_e w) / R."""
    p = FocParams(bus_voltage_v=24.0, resistance_ohm=1.0, inductance_h=0.0, torque_constant_nm_a=0.1, gear_ratio=10.0, peak_current_a=20.0)
    drv = FocDrive(p, 2)
    w = np.array([0.0, 20.0])  # joint speeds: the second is at 200 rad/s of motor, back-EMF 20 V
    for _ in range(10):
        out = drv.step(np.array([0.5, 0.5]), w, 1e-3)
    assert out.current_a[0] == pytest.approx(10.0, rel=1e-6)  # in range: the command
    assert out.current_a[1] == pytest.approx((24.0 - 0.1 * 200.0) / 1.0, rel=1e-9)  # saturated: 4 A


def test_without_inductance_an_unreachable_command_never_passes_the_voltage_line():
    """Every step, not only every other one: the quasi-static current of an L = 0 drive under a command beyond the
    voltage is (V - k_e w) / R from the first step on (from the last current, a reachable one, the loop passed the
    command unsaturated every second step: 28 A on a module whose 48 V allow 22 A)."""
    p = FocParams(bus_voltage_v=24.0, resistance_ohm=1.0, inductance_h=0.0, torque_constant_nm_a=0.1, gear_ratio=10.0, peak_current_a=20.0)
    drv = FocDrive(p, 1)
    w = np.array([20.0])  # back-EMF 20 V: 4 A reachable, 20 A commanded
    currents = [drv.step(np.array([1.0]), w, 4e-3).current_a[0] for _ in range(5)]
    assert currents == pytest.approx([4.0] * 5, rel=1e-9)
    # the joint speeds up under a lower command still beyond the line: the line's current, not the command's
    drv.reset()
    drv.step(np.array([1.0]), np.array([0.0]), 4e-3)  # 20 A at standstill
    assert drv.step(np.array([0.9]), np.array([10.0]), 4e-3).current_a[0] == pytest.approx(14.0, rel=1e-9)  # (24 - 10) / 1 < 18


def test_module_drives_take_the_lower_peak_current_and_their_reflected_inertia():
    from bipedlab.actuators.joint_side import reflected_inertia_kgm2

    motor, gear = CAT.modules[0]
    high = FocParams.from_datasheet(motor, gear, peak_current_a=1e3)
    assert high.peak_current_a == motor.peak_current_a  # the module's own driver limit binds
    assert FocParams.from_datasheet(motor, gear, peak_current_a=1.0).peak_current_a == 1.0
    assert high.reflected_inertia_kgm2 == pytest.approx(reflected_inertia_kgm2(motor, gear)) and high.reflected_inertia_kgm2 > 0


def test_command_for_a_torque_gives_that_torque_below_the_limits():
    p = _params(peak=5.0)
    drv = FocDrive([p, p], 2)
    tau = np.array([0.3, -0.5]) * (MOTOR.torque_constant_nm_a * 5.0 * GEAR.ratio * GEAR.efficiency)
    cmd = drv.command_for(tau, np.zeros(2))
    for _ in range(50):
        out = drv.step(cmd, np.zeros(2), 1e-3)
    assert out.torque_nm == pytest.approx(tau, rel=1e-6)  # at standstill the motor counts as driving the load
    assert drv.command_for(np.array([1e6, -1e6]), np.zeros(2)).tolist() == [1.0, -1.0]


KP, KD = 3.0, 0.2


def test_prototype17_stands_on_foc_drives_through_the_boards(prototype17):
    from bipedlab.joints.board import BoardDriver, DriverParams, JointGains
    from bipedlab.joints.emulator import EmulatorMode
    from bipedlab.joints.encoder import EncoderParams
    from bipedlab.sim.hil import HardwareInTheLoop, HilParams
    from bipedlab.joints.rig import board_layout_for
    from bipedlab.sim.plant import build_plant

    plant = build_plant(prototype17)
    layout = board_layout_for(prototype17)
    limits = {j.name: (j.lower, j.upper) for j in prototype17.joints if j.moving}
    nominal = {j: float(prototype17.nominal_pose.get(j, 0.0)) for j in layout.joints}
    enc = EncoderParams(lines=500, gear_ratio=GEAR.ratio)
    foc = _params(peak=5.0)
    with BoardDriver.with_emulators(layout, limits, DriverParams(current_limit_a=foc.peak_current_a), mode=EmulatorMode.LOCKSTEP,
                                    counts_per_rev=enc.counts_per_rev) as driver:
        # a current-commanded drive has no back-EMF damping: the PD needs more kd than the DC rig's 0.05
        driver.set_gains({j: JointGains(kp=KP, kd=KD) for j in layout.joints})
        hil = HardwareInTheLoop(plant, driver, foc, enc, HilParams(seed=0))
        assert isinstance(hil.drive, FocDrive)
        data = plant.make_data()
        log = hil.run(data, lambda t: nominal, 0.6)
    a = log.arrays()
    assert np.isfinite(a["q"]).all() and np.isfinite(a["current_a"]).all()
    assert abs(data.qpos[3]) > np.cos(np.radians(10) / 2)  # trunk upright
    assert np.abs(a["q_ref"] - a["q"])[-25:].max() < 0.02
    assert np.abs(a["current_a"]).max() <= foc.peak_current_a + 1e-9


# --- one law for the drive's envelope: the joint loop's FOC model against the selection's drive check ---

from bipedlab.actuators.drive import Drive, Limit, check_drive  # noqa: E402
from bipedlab.actuators.requirements import JointRequirement  # noqa: E402
from bipedlab.actuators.selection import SelectionParams  # noqa: E402
from bipedlab.units import RPM_PER_RAD_S  # noqa: E402

AK = ("CubeMars AK80-9 V3.0 KV100", "CubeMars AK10-9 V2.0 KV60")
MODULES = {m.name: (m, g) for m, g in CAT.modules}


def _module(name: str, bus_v: float = 48.0):
    """The module as the selection sees it (Drive, the FOC driver of `bipedlab design`) and as the walk loop runs it."""
    motor, gear = MODULES[name]
    drive = Drive(motor, gear, SelectionParams().electronics(bus_v, "bldc"))
    return drive, FocParams.from_datasheet(motor, gear, bus_voltage_v=bus_v, peak_current_a=drive.peak_current_a)


def _settled(p: FocParams, joint_speed_rad_s: float, duty: float = 1.0, dt: float = 1e-4, steps: int = 400):
    drv = FocDrive(p, 1)
    for _ in range(steps):
        out = drv.step(np.array([duty]), np.array([joint_speed_rad_s]), dt)
    return out


@pytest.mark.parametrize("name", AK)
def test_the_loop_and_the_selection_have_one_envelope_at_every_speed(name):
    """Full torque command at a held joint speed: the loop's settled current is where the selection's check puts the limit
    (its voltage utilization 1 where the voltage binds, its peak-current utilization 1 below that speed), and the selection's
    reachable speed at the loop's torque is that speed. Real catalog rows, 48 V, 50 to 320 rpm."""
    drive, p = _module(name)
    assert p.pole_pairs == 21 and p.inductance_h > 0
    for rpm in (50.0, 150.0, 200.0, 230.0, 260.0, 290.0, 320.0):
        w = rpm / RPM_PER_RAD_S
        out = _settled(p, w)
        i, tau = float(out.current_a[0]), float(out.torque_nm[0])
        if i <= 0:
            assert rpm >= 300 and drive.reachable_speed_rad_s(0.0) * RPM_PER_RAD_S < rpm  # beyond no-load speed: no torque either side
            continue
        req = JointRequirement(joint=name, speed_rad_s=np.array([w]), torque_nm=np.array([tau]), weight_s=np.array([1.0]), rms_torque_nm=tau)
        u = check_drive(drive, req).utilization
        assert float(drive.motor.current_a(drive.gear.motor_torque_nm(tau, w), w * drive.gear.ratio)) == pytest.approx(i, rel=1e-6)
        if i < p.peak_current_a * (1 - 1e-9):
            assert u[Limit.VOLTAGE] == pytest.approx(1.0, rel=1e-6), rpm
            assert drive.reachable_speed_rad_s(tau) == pytest.approx(w, rel=1e-6), rpm
        else:
            assert u[Limit.PEAK_CURRENT] == pytest.approx(1.0, rel=1e-9) and u[Limit.VOLTAGE] <= 1.0 + 1e-9, rpm
            assert drive.reachable_speed_rad_s(tau) >= w * (1 - 1e-9), rpm


def test_neither_side_drops_the_reactive_voltage():
    """The AK10-9 at 48 V: its peak current holds up to 211 rpm with the reactive p w L i (the row's check of 2026-12-21),
    268 rpm without it. At 240 rpm the loop's current stays 10 % under the peak, and the selection's reachable speed at
    the peak torque is the 211 rpm: either model without the term would give the peak there, or 268 rpm."""
    drive, p = _module("CubeMars AK10-9 V2.0 KV60")
    peak_tau = drive.peak_output_torque_nm()
    assert drive.reachable_speed_rad_s(peak_tau) * RPM_PER_RAD_S == pytest.approx(211.0, abs=1.0)
    m = drive.motor
    no_reactance = (48.0 - m.resistance_ohm * drive.peak_current_a) / m.back_emf_constant_v_s_rad / drive.gear.ratio * RPM_PER_RAD_S
    assert no_reactance == pytest.approx(268.0, abs=1.0)
    out = _settled(p, 240.0 / RPM_PER_RAD_S)
    assert out.current_a[0] < 0.9 * p.peak_current_a and out.pwm_ratio[0] == pytest.approx(1.0)


@pytest.mark.parametrize("name", AK)
def test_the_saturated_current_settles_on_the_envelope_without_ringing_at_the_plant_step(name):
    """A 1 ms plant step at 240 rpm under a full command (the reactance four times R): the current rises to the envelope's
    current and stays, monotonic (a fixed-point on the last current's d-axis voltage would ring here)."""
    drive, p = _module(name)
    drv = FocDrive(p, 1)
    w = 240.0 / RPM_PER_RAD_S
    got = [drv.step(np.array([1.0]), np.array([w]), 1e-3).current_a[0] for _ in range(30)]
    from bipedlab.actuators.voltage_limit import current_range_a

    _, hi = current_range_a(48.0, w * p.gear_ratio, resistance_ohm=p.resistance_ohm, back_emf_v_s_rad=p.back_emf_v_s_rad,
                            inductance_h=p.inductance_h, pole_pairs=p.pole_pairs)
    assert np.all(np.diff(got) >= -1e-12) and got[-1] == pytest.approx(min(float(hi), p.peak_current_a), rel=1e-9)


def test_pole_pairs_come_from_the_row_and_a_negative_count_is_an_error():
    motor, gear = MODULES["CubeMars AK80-9 V3.0 KV100"]
    assert FocParams.from_datasheet(motor, gear).pole_pairs == motor.pole_pairs == 21
    with pytest.raises(ConfigError, match="FOC drive pole_pairs must be finite and >= 0, got -21"):
        FocParams(bus_voltage_v=48, resistance_ohm=1, inductance_h=1e-4, torque_constant_nm_a=0.1, gear_ratio=9, pole_pairs=-21)


def test_the_loops_back_emf_is_the_datasheets_speed_constant():
    """The FOC loop's k_e is the motor record's 1 / k_n (the selection's), not k_t: at the datasheet's no-load speed a
    full command settles at no current (the BLDC motor whose k_t k_n is farthest from 1)."""
    motor = max((m for m in CAT.motors if str(m.technology) == "bldc"), key=lambda m: abs(m.torque_constant_nm_a * m.speed_constant_rad_s_v - 1))
    assert abs(motor.torque_constant_nm_a * motor.speed_constant_rad_s_v - 1) > 1e-3
    p = FocParams.from_datasheet(motor, GEAR, peak_current_a=50.0)
    assert p.back_emf_v_s_rad == pytest.approx(1 / motor.speed_constant_rad_s_v)
    assert _settled(p, p.bus_voltage_v * motor.speed_constant_rad_s_v / GEAR.ratio).current_a[0] == pytest.approx(0.0, abs=1e-6)
