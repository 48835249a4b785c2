"""One source of truth for a drive's limits: a robot that declares its joints' drives (``DRIVES``, joint ->
:class:`DriveSpec`) has each joint's effort and speed limit from the drive models built from that record."""

from __future__ import annotations

import dataclasses
import importlib
import pkgutil

import numpy as np
import pytest

from bipedlab.exceptions import ConfigError, ModelError
from bipedlab.joints.motor_drive import DriveParams, no_load_speed_rad_s, peak_torque_nm
from bipedlab.joints.rig import RigParams, drive_params
from bipedlab.knee.drive import KneeDrive
from bipedlab.models import robots
from bipedlab.models.drive_spec import DriveSpec
from bipedlab.models.spec import RobotSpec
from bipedlab.models.thesis_drives import APP_A_JOINT, THETA_KNEE


def _declaring_modules():
    """(robot name, factory, DRIVES) of every built-in robot module that declares drives."""
    out = []
    for info in pkgutil.iter_modules(robots.__path__):
        module = importlib.import_module(f"{robots.__name__}.{info.name}")
        drives = getattr(module, "DRIVES", None)
        if drives:
            out += [(name, factory, drives) for name, factory in module.ROBOTS.items()]
    return out


DECLARING = _declaring_modules()


def joint_model(drive: DriveSpec) -> DriveParams:
    """The joint loop's drive model (bipedlab.joints) of a record: its fields by name."""
    return DriveParams(**{f.name: getattr(drive, f.name) for f in dataclasses.fields(DriveParams) if hasattr(drive, f.name)})


def mismatches(spec: RobotSpec, drives: dict[str, DriveSpec]) -> list[str]:
    """The joints whose spec limits are not what their drive model delivers (rel. 1e-9)."""
    bad = []
    for name, drive in drives.items():
        j, model = spec.joint(name), joint_model(drive)
        for what, spec_value, drive_value in (("effort", j.effort_limit, peak_torque_nm(model)), ("velocity", j.velocity_limit, no_load_speed_rad_s(model))):
            if spec_value is None or not np.isclose(spec_value, drive_value, rtol=1e-9, atol=0.0):
                bad.append(f"{name} {what}: spec {spec_value!r}, drive {float(drive_value)!r}")
    return bad


def test_theta_declares_its_knee_drives():
    assert "theta" in {name for name, _, _ in DECLARING}


def test_prototype17_limits_are_app_a_drives():
    from bipedlab.models import load_robot

    spec = load_robot("prototype17")
    assert mismatches(spec, {j.name: APP_A_JOINT for j in spec.joints if j.actuated and j.moving}) == []


@pytest.mark.parametrize("name,factory,drives", DECLARING, ids=[d[0] for d in DECLARING])
def test_every_declared_joint_limit_is_its_drive_models(name, factory, drives):
    spec = factory()
    assert drives and set(drives) <= {j.name for j in spec.joints if j.actuated}
    assert mismatches(spec, drives) == []
    for joint, drive in drives.items():  # the record's figures are the joint model's (one law, models.drive_spec; the literals elsewhere check the formula)
        assert drive.peak_torque_nm == pytest.approx(float(peak_torque_nm(joint_model(drive))), rel=1e-12)
        assert drive.no_load_speed_rad_s == pytest.approx(float(no_load_speed_rad_s(joint_model(drive))), rel=1e-12)


def test_a_limit_typed_beside_the_drive_is_caught():
    factory, drives = next((f, d) for n, f, d in DECLARING if n == "theta")
    spec = factory()
    typed = dataclasses.replace(spec, joints=tuple(dataclasses.replace(j, effort_limit=120.0) if j.name == "l_knee" else j for j in spec.joints))
    assert mismatches(typed, drives) == [f"l_knee effort: spec 120.0, drive {float(peak_torque_nm(joint_model(drives['l_knee'])))!r}"]


def test_thetas_knee_drive_model_delivers_the_knees_limits():
    factory, drives = next((f, d) for n, f, d in DECLARING if n == "theta")
    spec = factory()
    for side in "lr":
        j = spec.joint(f"{side}_knee")
        knee = KneeDrive.for_joint(spec, j.name, drive=drives[j.name])
        assert knee.drive is THETA_KNEE and knee.armature_kgm2 == pytest.approx(j.armature, rel=1e-12)
        assert knee.joint_torque(1e6, 1e-9) == pytest.approx(j.effort_limit, rel=1e-6)  # current limit, motoring, at rest
        # no driving torque past the no-load speed (the motor's friction takes the last R i_0 / U = 0.1 % of it)
        assert knee.joint_torque(1e6, 0.99 * j.velocity_limit) > 0.0 >= knee.joint_torque(1e6, j.velocity_limit)
    assert KneeDrive().drive is THETA_KNEE  # the knee package's default is theta's knee


def test_the_knee_refuses_a_drive_its_joint_does_not_have():
    factory, _ = next((f, d) for n, f, d in DECLARING if n == "theta")
    with pytest.raises(ConfigError, match="armature .* but drive .*App. A"):
        KneeDrive.for_joint(factory(), "l_knee", drive=APP_A_JOINT)


def test_app_a_record_is_the_rigs_catalog_drive():
    rig, record = drive_params(RigParams()), joint_model(APP_A_JOINT)
    for f in ("bus_voltage_v", "resistance_ohm", "torque_constant_nm_a", "gear_ratio", "gear_efficiency", "inductance_h",
              "friction_torque_nm", "current_limit_a", "reflected_inertia_kgm2", "strain_wave_rated_torque_nm"):
        assert getattr(record, f) == pytest.approx(getattr(rig, f), rel=1e-9, abs=1e-15), f
    assert peak_torque_nm(rig) == pytest.approx(12.31, abs=0.01) and no_load_speed_rad_s(rig) == pytest.approx(8.15, abs=0.01)


@pytest.mark.parametrize("change,match", [
    (dict(gear_efficiency=1.2), "gear_efficiency must be in"),
    (dict(current_limit_a=0.05), "must exceed the no-load current"),
    (dict(resistance_ohm=0.0), "resistance_ohm must be a finite number > 0"),
    (dict(rotor_inertia_kgm2=-1e-6), "rotor_inertia_kgm2 must be a finite number >= 0"),
    (dict(source=" "), "source must be a non-empty text"),
])
def test_bad_drive_records_are_model_errors_naming_the_field(change, match):
    with pytest.raises(ModelError, match=match) as exc:
        dataclasses.replace(THETA_KNEE, **change)
    assert isinstance(exc.value, ValueError)
