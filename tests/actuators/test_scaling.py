import json

import numpy as np
import pytest

from bipedlab.actuators import AnalyticGait, CodesignStatus, Electronics, check_drive, joint_requirements, load_catalog
from bipedlab.actuators.continuous import run_continuous_codesign
from bipedlab.actuators.scaling import catalog_continuous_fraction, scaled_motor, size_drive
from bipedlab.cli.main import main
from bipedlab.exceptions import ConfigError

CAT = load_catalog()


def test_scaled_motor_follows_the_laws():
    m = scaled_motor(0.3, 30.0, 0.1)
    line = m.line(30.0)
    assert line.stall_torque_nm == pytest.approx(0.570 * 0.3**1.2, rel=0.01)
    assert line.no_load_speed_rad_s == pytest.approx(1350 * 0.3**-0.182, rel=0.01)
    assert m.rotor_inertia_kgm2 == pytest.approx(2.85e-5 * 0.3**1.72)
    with pytest.raises(ConfigError, match="scaled motor mass must be > 0 kg"):
        scaled_motor(0.0, 30.0, 0.1)


def test_sized_drive_is_the_lightest_feasible_on_the_grid():
    t = np.linspace(0, 0.5, 41)
    reqs = joint_requirements(t, 5 * np.sin(8 * t)[:, None], (2 + 3 * np.cos(8 * t))[:, None], ["knee"])
    e = Electronics(supply_voltage_v=30.0)
    masses = np.geomspace(0.02, 2.0, 40)
    frac = catalog_continuous_fraction(CAT)
    s = size_drive(reqs[0], e, margin=0.1, continuous_fraction=frac, masses_kg=masses)
    assert s is not None and s.margin >= 0.1
    assert check_drive(s.drive, reqs[0]).margin == pytest.approx(s.margin)
    lighter = masses[masses < s.motor_mass_kg]
    if lighter.size:
        assert size_drive(reqs[0], e, margin=0.1, continuous_fraction=frac, masses_kg=lighter[-1:]) is None


def test_continuous_loop_converges_and_snaps(tmp_path):
    res = run_continuous_codesign(AnalyticGait(mass_kg=12, speed_m_s=0.555), CAT)
    assert res.status is CodesignStatus.CONVERGED
    assert all(c is not None and c.feasible for c in res.snapped.values())
    out = tmp_path / "o"
    assert main(["design", "--gait", "analytic", "--continuous", "--max-iterations", "3", "--out", str(out)]) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert set(m["continuous_sizes"]) == {"hip_pitch", "knee"} and (out / "continuous.md").exists()


def test_continuous_same_drive_snaps_every_joint_to_one_drive():
    """Same-drive mode: the snapped catalog drive is one feasible drive for all joints (it was None for every joint)."""
    from bipedlab.actuators import CodesignParams, SelectionMode, SelectionParams

    params = CodesignParams(selection=SelectionParams(mode=SelectionMode.SAME_DRIVE))
    res = run_continuous_codesign(AnalyticGait(mass_kg=12, speed_m_s=0.555), CAT, params)
    drives = {c.drive for c in res.snapped.values() if c is not None}
    assert len(res.snapped) >= 2 and None not in res.snapped.values() and len(drives) == 1
    assert all(c.feasible for c in res.snapped.values())
