"""`bipedlab export` then load the file back: the same robot (dynamics and feet).

A user who exports a built-in robot to start their own model from it must be able
to read the file back. Without a mapping file the feet are detected from names,
so only the dynamics and the feet's positions are compared (the sole rectangles
live in the mapping).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from bipedlab.dynamics import build_model
from bipedlab.models import get_robot, load_robot
from bipedlab.models.mjcf import to_mjcf
from bipedlab.models.urdf import to_urdf

from .oblique_robot import oblique_robot


CASES = [
    pytest.param("oblique", "urdf", id="oblique-urdf"),
    pytest.param("oblique", "mjcf", id="oblique-mjcf"),
    pytest.param("prototype17", "urdf", id="prototype17-urdf"),
    pytest.param("prototype17", "mjcf", id="prototype17-mjcf"),
    pytest.param("theta", "mjcf", id="theta-mjcf"),
]


@pytest.mark.parametrize("name, fmt", CASES)
def test_exported_file_loads_back_as_the_same_robot(tmp_path, name, fmt):
    spec = oblique_robot() if name == "oblique" else get_robot(name)
    path = tmp_path / f"{name}.{'urdf' if fmt == 'urdf' else 'xml'}"
    path.write_text(to_urdf(spec) if fmt == "urdf" else to_mjcf(spec))
    back = load_robot(path)
    assert back.dof == spec.dof and back.mass == pytest.approx(spec.mass, rel=1e-12)
    assert sorted(f.name for f in back.feet) == sorted(f.name for f in spec.feet)
    a, b = build_model(spec), build_model(back)
    rng = np.random.default_rng(2)
    joints = {j.name: rng.uniform(j.lower, j.upper) for j in spec.moving_joints()}
    base = (0.1, -0.2, 0.8, 0.2, -0.1, 0.3)
    qa, qb = a.q_from_joints(joints, base), b.q_from_joints(joints, base)
    ia = list(range(6)) + [a.joint_v_index[n] for n in joints]
    ib = list(range(6)) + [b.joint_v_index[n] for n in joints]
    Ma, Mb = pin.crba(a.model, a.data(), qa), pin.crba(b.model, b.data(), qb)
    Ma, Mb = np.triu(Ma) + np.triu(Ma, 1).T, np.triu(Mb) + np.triu(Mb, 1).T
    if fmt == "urdf":  # URDF has no armature field: the file cannot carry the rotor inertias
        Ma = Ma - np.diag(a.model.armature)
    np.testing.assert_allclose(Mb[np.ix_(ib, ib)], Ma[np.ix_(ia, ia)], rtol=0, atol=1e-9 * np.abs(Ma).max())
    for foot in spec.feet:
        np.testing.assert_allclose(b.frame_position(qb, foot.name), a.frame_position(qa, foot.name), atol=1e-9)
    if name == "theta":  # legs detected from the feet: the actuated chain only (the knee-clutch gaps are passive)
        assert back.legs == spec.legs
    if fmt == "mjcf":  # what only MJCF carries: stiff limits, dry friction, the nominal pose (keyframe)
        for j in spec.moving_joints():
            k = back.joint(j.name)
            assert (k.limit_stiff, k.friction) == (j.limit_stiff, pytest.approx(j.friction, abs=1e-12)), j.name
        assert back.nominal_q() == pytest.approx(spec.nominal_q(), abs=1e-12)


@pytest.mark.parametrize("fmt", ["urdf", "mjcf"])
def test_exported_planar_robot_loads_back_planar(tmp_path, fmt):
    """A sagittal robot's explicit root (x, z, pitch) is recognised, so the file fits the gait model."""
    from bipedlab.models import RootType

    spec = get_robot("planar5-12kg")
    path = tmp_path / f"p5.{'urdf' if fmt == 'urdf' else 'xml'}"
    path.write_text(to_urdf(spec) if fmt == "urdf" else to_mjcf(spec))
    back = load_robot(path)
    assert back.root is RootType.PLANAR and back.dof == 4
    assert sorted(f.name for f in back.feet) == ["l_foot", "r_foot"]
    a, b = build_model(spec), build_model(back)
    rng = np.random.default_rng(4)
    joints = {j.name: rng.uniform(j.lower, j.upper) for j in spec.moving_joints()}
    base = (0.3, 0.0, 0.5, 0.0, 0.2, 0.0)
    qa, qb = a.q_from_joints(joints, base), b.q_from_joints(joints, base)
    names = ["root_x", "root_z", "root_pitch", *joints]
    ia, ib = [a.joint_v_index[n] for n in names], [b.joint_v_index[n] for n in names]
    Ma, Mb = pin.crba(a.model, a.data(), qa), pin.crba(b.model, b.data(), qb)
    Ma, Mb = np.triu(Ma) + np.triu(Ma, 1).T, np.triu(Mb) + np.triu(Mb, 1).T
    np.testing.assert_allclose(Mb[np.ix_(ib, ib)], Ma[np.ix_(ia, ia)], rtol=0, atol=1e-9 * np.abs(Ma).max())
    for foot in spec.feet:
        np.testing.assert_allclose(b.frame_position(qb, foot.name), a.frame_position(qa, foot.name), atol=1e-9)
