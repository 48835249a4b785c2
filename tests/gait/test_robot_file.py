"""`--robot` given as a file: a URDF that fits the planar model solves; one that does not is a clear error."""

from __future__ import annotations

import re
import shutil

import numpy as np
import pytest

from bipedlab.cli.main import main
from bipedlab.exceptions import ModelError
from bipedlab.gait import GaitOptions, solve_gait
from bipedlab.models import get_robot
from bipedlab.models.urdf import to_urdf

from .conftest import SMALL

MAPPING = """root = "planar"
[feet.l_foot]
link = "l_shank"
pos = [0.0, 0.0, -0.15]
half_size = [0.0, 0.0]
side = "left"
[feet.r_foot]
link = "r_shank"
pos = [0.0, 0.0, -0.15]
half_size = [0.0, 0.0]
side = "right"
[legs]
left = ["l_hip_pitch", "l_knee"]
right = ["r_hip_pitch", "r_knee"]
"""


@pytest.fixture(scope="module")
def user_urdf(tmp_path_factory):
    """planar5-12kg as a user would write it: the torso is the URDF root, the mapping says planar."""
    text = to_urdf(get_robot("planar5-12kg"))
    text, n = re.subn(r'\s*<link name="(world|root_x_link|root_z_link)" />', "", text)
    text, m = re.subn(r'\s*<joint name="root_(x|z|pitch)" type="\w+">.*?</joint>', "", text, flags=re.S)
    assert (n, m) == (3, 3)
    d = tmp_path_factory.mktemp("robotfile")
    (d / "five.urdf").write_text(text)
    (d / "five.bipedlab.toml").write_text(MAPPING)
    return d / "five.urdf"


def test_fitting_urdf_gives_the_built_in_gait(user_urdf, small_result):
    r = solve_gait(GaitOptions(**{**SMALL, "robot": str(user_urdf)}))
    assert r.converged and r.spec_joint_names == small_result.spec_joint_names
    assert r.cost == pytest.approx(small_result.cost, rel=1e-6)
    np.testing.assert_allclose(r.u, small_result.u, atol=1e-5)


def test_urdf_without_the_planar_mapping_is_a_clear_error(user_urdf, tmp_path, capsys):
    bare = tmp_path / "bare.urdf"
    shutil.copy(user_urdf, bare)  # no bare.bipedlab.toml: read as a floating-base robot
    with pytest.raises(ModelError, match='planar root, not floating .*root = "planar"'):
        solve_gait(GaitOptions(**{**SMALL, "robot": str(bare)}))
    assert main(["gait", "--robot", str(bare), "--nodes", "6", "--no-replay", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "planar root" in err and err.count("\n") == 1


def test_missing_robot_file_exits_2(tmp_path, capsys):
    assert main(["gait", "--robot", str(tmp_path / "nope.urdf"), "--out", str(tmp_path / "o")]) == 2
    assert "robot file not found" in capsys.readouterr().err


def test_design_accepts_a_robot_file(user_urdf, tmp_path):
    from bipedlab.actuators.optimized_gait import joint_parents, mass_scaling

    assert joint_parents(str(user_urdf)) == joint_parents("planar5-12kg")
    assert mass_scaling(str(user_urdf), 15.0) == pytest.approx(mass_scaling("planar5-12kg", 15.0))
