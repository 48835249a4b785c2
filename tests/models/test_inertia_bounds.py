"""MuJoCo's inertia fixes (boundmass, boundinertia, balanceinertia) as opt-in mapping keys, on hand-made and real files."""

from __future__ import annotations

import shutil

import numpy as np
import pinocchio as pin
import pytest

from bipedlab.exceptions import ModelError
from bipedlab.models import load_robot
from bipedlab.models.importers.inertia_bounds import InertiaBounds
from bipedlab.models.spec import Inertial

from .corpus import _erd, erd_share

FIX = "bound_mass = 0.01\nbound_inertia = 1e-6\nbalance_inertia = true\n"


def _moments(inertial: Inertial) -> np.ndarray:
    return np.linalg.eigvalsh(inertial.matrix())


def test_valid_inertia_is_kept_bit_for_bit():
    box = Inertial.box(2.0, (0.1, 0.2, 0.3))
    assert InertiaBounds(mass=0.01, inertia=1e-6, balance=True).apply(box) is box


def test_each_fix_as_mujoco_does():
    zero = Inertial(mass=0.0, com=(0.0, 0.0, 0.0), inertia=(0.0,) * 6)
    fixed = InertiaBounds(mass=0.01, inertia=1e-6).apply(zero)
    assert fixed.mass == 0.01 and np.allclose(_moments(fixed), 1e-6)
    flat = Inertial(mass=1.0, com=(0.0, 0.0, 0.0), inertia=(1e-3, 1e-3, 5e-3, 0.0, 0.0, 0.0))  # 1 + 1 < 5
    assert np.allclose(_moments(InertiaBounds(balance=True).apply(flat)), 7e-3 / 3)  # all three set to their mean
    assert InertiaBounds(mass=0.01).apply(flat) is flat
    fixed.validated("fixed")  # both now pass the checks MuJoCo and the spec apply
    InertiaBounds(balance=True).apply(flat).validated("balanced")


@pytest.mark.parametrize(("key", "value"), [("bound_mass", -1), ("bound_inertia", float("nan")), ("bound_mass", "x"), ("balance_inertia", 1)])
def test_bad_mapping_values_are_named(key, value):
    with pytest.raises(ModelError, match=key):
        InertiaBounds.from_mapping({key: value})


@pytest.mark.parametrize(("name", "suffix"), [("icub", "robots/icub_description/robots/icub_reduced.urdf"), ("romeo", "robots/romeo_description/urdf/romeo_small.urdf")])
def test_real_files_refused_then_read_with_the_fixes(name, suffix, tmp_path):
    src = _erd(suffix)
    with pytest.raises(ModelError, match="problems:") as info:
        load_robot(src)
    bad = sorted(e.element for e in info.value.problems)
    path = tmp_path / src.name
    shutil.copy(src, path)
    path.with_name(path.stem + ".bipedlab.toml").write_text(FIX)
    spec = load_robot(path, package_path=[erd_share()])
    warning = next(w for w in spec.warnings if w.startswith("inertia changed as the mapping asked"))
    assert all(n in warning for n in bad[:12])  # every link the refusal named is among those changed
    pm = pin.buildModelFromUrdf(str(src))
    massless = sum(1 for i in pm.inertias[1:] if i.mass == 0.0)
    assert spec.mass == pytest.approx(sum(i.mass for i in pm.inertias) + 0.01 * massless, rel=1e-9)
