"""KneeDrive.for_joint: a robot's knee drive read from its spec (the knee package imports no robot module)."""

from __future__ import annotations

import pytest

from bipedlab.exceptions import ConfigError
from bipedlab.knee.drive import KneeDrive
from bipedlab.models import load_robot


def test_theta_knee_from_its_spec_is_the_default_drive():
    spec = load_robot("theta")
    drive = KneeDrive.for_joint(spec, "l_knee")
    assert drive.armature_kgm2 == pytest.approx(spec.joint("l_knee").armature, rel=1e-12)
    assert drive.disk_inertia_kgm2 == pytest.approx(KneeDrive().disk_inertia_kgm2, rel=1e-12)
    assert drive.inertia_kgm2 == pytest.approx(KneeDrive().inertia_kgm2, rel=1e-12)


def test_for_joint_keeps_overrides_and_refuses_unknown_joints():
    spec = load_robot("theta")
    assert KneeDrive.for_joint(spec, "r_knee", max_current_a=5.0).max_current_a == 5.0
    with pytest.raises(ConfigError, match="no joint 'knee'"):
        KneeDrive.for_joint(spec, "knee")
    with pytest.raises(ConfigError, match="no armature"):
        KneeDrive.for_joint(spec, "l_knee_gap")
