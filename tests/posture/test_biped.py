"""Which robots the ch4 biped experiments accept (built-in names and files), and the errors for the others."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from bipedlab.cli.main import main
from bipedlab.exceptions import ConfigError
from bipedlab.models import get_robot, load_robot
from bipedlab.models.spec import RootType
from bipedlab.posture.biped import biped_legs

BIPED12 = Path(__file__).resolve().parents[2] / "examples" / "models" / "biped12.urdf"


def test_prototype17_and_a_urdf_file_fit(prototype17):
    legs = biped_legs(prototype17, need_ft=True)
    assert legs.joints == prototype17.legs["left"] + prototype17.legs["right"] and len(legs.joints) == 12
    assert (legs.support, legs.swing) == ("l_foot", "r_foot")
    other = biped_legs(load_robot(str(BIPED12)), need_ft=True)
    assert (other.support, other.swing) == ("l_sole", "r_sole")  # the file's own foot frames


def test_short_legs_are_named():
    with pytest.raises(ConfigError, match=r"rabbit5.*6 joints each.*left: 2, right: 2"):
        biped_legs(get_robot("rabbit5"))


def test_missing_foot_sensor_or_base_is_named(prototype17):
    no_ft = dataclasses.replace(prototype17, feet=tuple(dataclasses.replace(f, ft_sensor=False) for f in prototype17.feet))
    biped_legs(no_ft)  # enough for the analysis
    with pytest.raises(ConfigError, match="force/torque sensor"):
        biped_legs(no_ft, need_ft=True)
    with pytest.raises(ConfigError, match="one left and one right foot"):
        biped_legs(dataclasses.replace(prototype17, feet=prototype17.feet[:1]))
    with pytest.raises(ConfigError, match="floating base, its base is fixed"):
        biped_legs(dataclasses.replace(prototype17, root=RootType.FIXED))


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["posture", "analyze", "--robot", "scara4"], "error: robot 'scara4' does not fit"),
        (["posture", "walk", "--robot", "no_such_robot.urdf"], "error: robot file not found"),
        (["experiment", "run", "ch4-walk", "--set", "robot=rabbit5"], "error: robot 'rabbit5' does not fit"),
    ],
)
def test_a_robot_that_does_not_fit_is_a_one_line_error(tmp_path, capsys, args, message):
    assert main([*args, "--out", str(tmp_path), "--fast"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(message) and err.count("\n") == 1
