"""The hybrid controller's mode logic and laws on synthetic sensor readings."""

from __future__ import annotations

import math

import pytest

from bipedlab.knee import KneeCommand, KneeController, KneeMode, KneeParams, KneePhase, KneeSensors, KneeVariant, PDKneeController

GAP = KneeParams().theta_gap_rad


def _sensors(drive, shank, v_d=0.0, v_s=0.0):
    return KneeSensors(theta_drive=drive, theta_drive_dot=v_d, theta_shank=shank, theta_shank_dot=v_s)


def test_free_mode_follows_the_shank_mid_gap():
    c = KneeController()
    tau = c.step(0.0, _sensors(0.0, 0.02), KneeCommand(mode=KneeMode.FREE, theta_cmd=0.0))
    assert c.phase is KneePhase.FREE and tau > 0  # drive pulled towards the shank
    assert c.step(0.001, _sensors(0.02, 0.02), KneeCommand(mode=KneeMode.FREE)) == pytest.approx(0.0)


def test_transition_accelerates_towards_the_commanded_side_then_contact_starts_the_spline():
    p = KneeParams()
    c = KneeController(p)
    # flexion contact (drive = shank + gap); extension commanded: drive must move negative
    tau = c.step(0.0, _sensors(0.3 + GAP, 0.3), KneeCommand(mode=KneeMode.EXTENSION, theta_cmd=0.1))
    assert c.phase is KneePhase.TRANSITION and tau == pytest.approx(-p.torque_limit_nm)
    assert c.status.q == pytest.approx(2 * GAP)
    # at contact (drive = shank - gap, at rest): contact mode, reference = current drive position
    tau = c.step(0.03, _sensors(0.3 - GAP, 0.3), KneeCommand(mode=KneeMode.EXTENSION, theta_cmd=0.1))
    assert c.phase is KneePhase.CONTACT
    assert c.status.theta_ref == pytest.approx(0.3 - GAP) and tau == pytest.approx(0.0, abs=1e-9)
    # half-way through the spline the reference has moved half-way to theta_cmd - gap
    c.step(0.03 + p.spline_time_s / 2, _sensors(0.3 - GAP, 0.3), KneeCommand(mode=KneeMode.EXTENSION, theta_cmd=0.1))
    assert c.status.theta_ref == pytest.approx(0.2 - GAP, abs=1e-9)


def test_shank_beyond_the_commanded_angle_goes_free_and_waits_at_the_contact_point():
    c = KneeController()
    cmd = KneeCommand(mode=KneeMode.EXTENSION, theta_cmd=0.3)
    c.step(0.0, _sensors(0.3 - GAP, 0.3), cmd)
    assert c.phase is KneePhase.CONTACT
    c.step(0.001, _sensors(0.3 - GAP, 0.25), cmd)  # pushed 0.05 rad further into extension
    assert c.phase is KneePhase.FREE and c.status.theta_ref == pytest.approx(0.3 - GAP)
    c.step(0.002, _sensors(0.3 - GAP, 0.1), cmd)  # beyond the contact point: stay mid-gap
    assert c.status.theta_ref == pytest.approx(0.1)
    c.step(0.003, _sensors(0.3 - GAP, 0.3), cmd)  # back at the commanded angle: position control again
    assert c.phase is KneePhase.CONTACT


def test_position_variant_switches_sides_instead_of_going_free():
    c = KneeController(KneeParams(variant=KneeVariant.POSITION))
    cmd = KneeCommand(mode=KneeMode.EXTENSION, theta_cmd=0.3)
    c.step(0.0, _sensors(0.3 - GAP, 0.3), cmd)
    c.step(0.001, _sensors(0.25 - GAP, 0.25), cmd)
    assert c.phase is KneePhase.TRANSITION and c.status.side == -1


def test_a_new_mode_starts_a_new_transition_and_reset_forgets():
    c = KneeController()
    c.step(0.0, _sensors(0.3 - GAP, 0.3), KneeCommand(mode=KneeMode.EXTENSION, theta_cmd=0.3))
    c.step(0.001, _sensors(0.3 - GAP, 0.3), KneeCommand(mode=KneeMode.FLEXION, theta_cmd=0.35))
    assert c.phase is KneePhase.TRANSITION and c.status.side == -1
    c.reset()
    assert c.phase is KneePhase.FREE and math.isnan(c.status.q)


def test_torque_is_always_within_the_limit():
    p = KneeParams()
    c, pd = KneeController(p), PDKneeController(p)
    for k, (d, s) in enumerate([(0.0, 1.0), (1.0, 0.0), (0.5, 0.5 + GAP), (0.5, 0.5 - GAP)]):
        for mode in KneeMode:
            cmd = KneeCommand(mode=mode, theta_cmd=-2.0)
            assert abs(c.step(k * 1e-3, _sensors(d, s, 3.0, -3.0), cmd)) <= p.torque_limit_nm + 1e-9
            assert abs(pd.step(k * 1e-3, _sensors(d, s, 3.0, -3.0), cmd)) <= p.torque_limit_nm + 1e-9


def test_position_variant_with_anticipation_switches_before_the_shank_is_beyond():
    base = KneeParams(variant=KneeVariant.POSITION)
    ahead = KneeParams(variant=KneeVariant.POSITION, anticipation_s=0.03)
    cmd = KneeCommand(mode=KneeMode.EXTENSION, theta_cmd=0.3)
    moving = _sensors(0.3 - GAP, 0.3, -1.0, -1.0)  # at the commanded angle, extending at 1 rad/s
    for p, side in ((base, 1), (ahead, -1)):
        c = KneeController(p)
        c.step(0.0, _sensors(0.3 - GAP, 0.3), cmd)
        c.step(0.001, moving, cmd)
        assert c.status.side == side


def test_free_follows_shank_keeps_the_drive_mid_gap_instead_of_waiting():
    cmd = KneeCommand(mode=KneeMode.EXTENSION, theta_cmd=0.3)
    for follows, ref in ((False, 0.3 - GAP), (True, 0.27)):
        c = KneeController(KneeParams(free_follows_shank=follows))
        c.step(0.0, _sensors(0.3 - GAP, 0.3), cmd)
        c.step(0.001, _sensors(0.3 - GAP, 0.27), cmd)  # pushed beyond the commanded angle
        assert c.phase is KneePhase.FREE and c.status.theta_ref == pytest.approx(ref)


@pytest.mark.parametrize("field", ["theta_drive", "theta_drive_dot", "theta_shank", "theta_shank_dot"])
def test_a_non_finite_reading_is_an_error_not_a_nan_torque(field):
    from bipedlab.exceptions import ConfigError

    good = dict(theta_drive=0.3 - GAP, theta_drive_dot=0.0, theta_shank=0.3, theta_shank_dot=0.0)
    cmd = KneeCommand(mode=KneeMode.EXTENSION, theta_cmd=0.3)
    for ctrl in (KneeController(), PDKneeController()):
        with pytest.raises(ConfigError, match=f"knee sensor reading {field} is not finite: nan") as exc:
            ctrl.step(0.0, KneeSensors(**{**good, field: math.nan}), cmd)
        assert exc.value.field == field


def test_a_non_finite_command_is_an_error():
    from bipedlab.exceptions import ConfigError

    with pytest.raises(ConfigError, match="theta_cmd must be a finite number"):
        KneeCommand(mode=KneeMode.EXTENSION, theta_cmd=math.inf)
    with pytest.raises(ConfigError, match="theta_cmd_dot must be a finite number"):
        KneeCommand(mode=KneeMode.FREE, theta_cmd_dot=math.nan)


def _ext(theta_cmd=0.1):
    return KneeCommand(mode=KneeMode.EXTENSION, theta_cmd=theta_cmd)


def test_contact_waits_until_the_closing_rate_is_low_and_the_landing_brakes():
    # 1.5e-4 rad short of extension contact (within the position tolerance), closing at 0.2 rad/s
    p = KneeParams()
    c = KneeController(p)
    tau = c.step(0.0, _sensors(0.3 - GAP + 1.5e-4, 0.3, v_d=-0.2), _ext())
    assert 0.2 > p.contact_vel_tol_rad_s and c.phase is KneePhase.TRANSITION
    assert tau > 0.0  # braking the drive's negative motion: the two-sample landing
    c.step(0.001, _sensors(0.3 - GAP + 2e-5, 0.3, v_d=-0.005), _ext())
    assert c.phase is KneePhase.CONTACT


def test_the_drive_moving_away_gets_the_full_current_towards_contact():
    """Accelerating towards contact while the drive still moves the other way brakes it (a_max,brake), so the
    full current is right even though a_max,accel would need less on the braking map."""
    p = KneeParams()
    c = KneeController(p)
    tau = c.step(0.0, _sensors(0.3 + GAP, 0.3, v_d=1.0, v_s=1.0), _ext())
    assert tau == -p.torque_limit_nm


def test_the_transition_feeds_the_shank_acceleration_forward_and_bounds_it():
    """In the landing the drive must follow an accelerating shank; a reading jump (noise) is bounded."""
    near = 0.3 - GAP + 1e-4  # close to contact: the landing, not full torque

    def tau_after(w_prev, **kw):
        c = KneeController(KneeParams(**kw))
        c.step(0.0, _sensors(near, 0.3, v_d=w_prev - 0.05, v_s=w_prev), _ext())
        tau = c.step(0.001, _sensors(near + 0.0005, 0.3005, v_d=0.45, v_s=0.5), _ext())
        assert c.phase is KneePhase.TRANSITION
        return tau

    steady, accel = tau_after(0.5), tau_after(0.48)  # shank steady / accelerating at 20 rad/s^2 (positive)
    assert accel > steady  # the drive gets ~20 rad/s^2 more in the positive direction
    jump, jump_unbounded = tau_after(-0.5), tau_after(-0.5, shank_acc_max_rad_s2=1e3)  # a 1 rad/s reading jump
    assert jump_unbounded - steady > 5 * (jump - steady) > 0.0


def test_contact_follows_a_shank_that_runs_ahead_and_holds_without_the_option():
    cmd = KneeCommand(mode=KneeMode.EXTENSION, theta_cmd=0.1)
    for follows in (True, False):
        c = KneeController(KneeParams(contact_follows_shank=follows))
        c.step(0.0, _sensors(0.3 - GAP, 0.3), cmd)
        assert c.phase is KneePhase.CONTACT
        # the shank runs ahead towards extension (negative) at 1 rad/s, faster than the blending spline
        c.step(0.002, _sensors(0.3 - GAP, 0.298, v_s=-1.0), cmd)
        if follows:
            assert c.status.theta_ref == pytest.approx(0.298 - GAP)  # the drive keeps touching
        else:
            assert c.status.theta_ref > 0.2999 - GAP  # the spline reference, the gap opens


def test_contact_friction_feed_forward_along_the_reference_rate():
    cmd = KneeCommand(mode=KneeMode.EXTENSION, theta_cmd=0.1, theta_cmd_dot=-0.5)
    taus = []
    for ff in (True, False):
        p = KneeParams(contact_friction_ff=ff)
        c = KneeController(p)
        c.step(0.0, _sensors(0.3 - GAP, 0.3, v_d=-0.5, v_s=-0.5), cmd)
        taus.append(c.step(0.001, _sensors(0.2995 - GAP, 0.2995, v_d=-0.5, v_s=-0.5), cmd))
    tau_f = p.torque_limit_nm * p.friction_decel_rad_s2 / (p.a_max_accel_rad_s2 + p.friction_decel_rad_s2)
    assert taus[0] - taus[1] == pytest.approx(-tau_f)  # full friction torque along the negative reference rate
