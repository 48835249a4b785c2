"""Robots for the model tests: the built-in ones and the example files of a user's robot."""

from __future__ import annotations

from pathlib import Path

import pytest

from bipedlab.models import load_robot, robot_names

from .corpus import corpus
from .oblique_robot import oblique_robot

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "models"
FILE_ROBOTS = [str(EXAMPLES / "biped12.urdf"), str(EXAMPLES / "biped12.xml")] + [str(p) for p in corpus().values()]  # + real models
SYNTHETIC = {"oblique": oblique_robot}  # rotated joint frames, oblique axes, full inertias (see oblique_robot.py)


@pytest.fixture(scope="session", params=robot_names() + FILE_ROBOTS + list(SYNTHETIC), ids=lambda p: Path(p).name)
def spec_any(request):
    factory = SYNTHETIC.get(request.param)
    return factory() if factory is not None else load_robot(request.param)
