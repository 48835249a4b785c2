"""Teach-in offsets: interpolation, storage, Cartesian offsets through Jacobi Compensation."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab.dynamics.pinocchio_model import build_model
from bipedlab.exceptions import ConfigError
from bipedlab.posture import ComTask, Configuration, FrameTask, TeachInTable, cartesian_offset

JOINTS = ("a", "b")


def test_linear_interpolation_held_outside():
    table = TeachInTable(JOINTS, np.array([0.0, 2.0, 4.0]), np.array([[0.0, 0.0], [0.2, -0.2], [0.0, 0.1]]))
    np.testing.assert_allclose(table.offset(1.0), [0.1, -0.1])
    np.testing.assert_allclose(table.offset(3.0), [0.1, -0.05])
    np.testing.assert_allclose(table.offset(-1.0), [0.0, 0.0])
    np.testing.assert_allclose(table.offset(9.0), [0.0, 0.1])


def test_save_load_roundtrip(tmp_path):
    table = TeachInTable(JOINTS, np.array([0.0, 2.0]), np.array([[0.01, 0.02], [0.03, -0.04]]))
    back = TeachInTable.load(table.save(tmp_path / "t.json"))
    assert back.joints == JOINTS
    np.testing.assert_array_equal(back.offsets, table.offsets)
    np.testing.assert_array_equal(back.times_s, table.times_s)


def test_arrays_are_copied_and_read_only():
    off = np.zeros((1, 2))
    table = TeachInTable(JOINTS, np.array([0.0]), off)
    off[0, 0] = 1.0
    assert table.offsets[0, 0] == 0.0
    with pytest.raises(ValueError):
        table.offsets[0, 0] = 1.0


def test_bad_tables_and_files(tmp_path):
    with pytest.raises(ConfigError, match=r"shape \(2, 2\)"):
        TeachInTable(JOINTS, np.array([0.0, 1.0]), np.zeros((2, 3)))
    with pytest.raises(ConfigError, match="strictly increasing"):
        TeachInTable(JOINTS, np.array([1.0, 1.0]), np.zeros((2, 2)))
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(ConfigError, match="cannot read teach-in file"):
        TeachInTable.load(bad)
    with pytest.raises(ConfigError, match="cannot read teach-in file"):
        TeachInTable.load(tmp_path / "missing.json")


def test_cartesian_offset_shifts_the_com_and_keeps_the_foot(prototype17):
    model = build_model(prototype17)
    legs = [j for side in ("left", "right") for j in prototype17.legs[side]]
    conf = Configuration(model, legs)
    tasks = [ComTask("xy", relative_to="l_foot"), FrameTask("r_foot", relative_to="l_foot")]
    q = conf.joint_positions()
    before = np.concatenate([t.compute_position(conf) for t in tasks])
    dq = cartesian_offset(conf, tasks, q, np.array([0.0, 0.01, 0.0, 0.0, 0.0]), k=1e-8)
    conf.update_joints(q + dq)
    after = np.concatenate([t.compute_position(conf) for t in tasks])
    np.testing.assert_allclose(after - before, [0.0, 0.01, 0.0, 0.0, 0.0], atol=1e-6)


def test_offset_equals_np_interp_per_joint():
    """The all-joints interpolation gives np.interp's values per joint exactly, keyframes and outside included."""
    import numpy as np

    from bipedlab.posture.teach_in import TeachInTable

    rng = np.random.default_rng(0)
    ts = np.cumsum(rng.uniform(0.1, 1.0, 8))
    d = rng.normal(size=(8, 3))
    table = TeachInTable(("a", "b", "c"), ts, d)
    for t in np.r_[rng.uniform(-1.0, ts[-1] + 1.0, 500), ts]:
        assert np.array_equal(table.offset(float(t)), [np.interp(t, ts, col) for col in d.T]), t
