"""The requirements table (thesis Table 3.3 layout)."""

from __future__ import annotations

import numpy as np

from bipedlab.gait import requirements_table
from bipedlab.gait.requirements import RPM_PER_RAD_S


def test_table_layout_and_values(small_result):
    r = small_result
    table = requirements_table(r)
    assert table.columns == r.joint_names
    assert [(g, s) for g, s, _, _ in table.rows] == [
        ("Velocities", "Aver."), ("Velocities", "Max."), ("Accelerations", "Max."),
        ("Torques", "Aver."), ("Torques", "Max."), ("Power", "Aver."), ("Power", "Max."),
    ]
    for i, col in enumerate(table.columns):
        assert table.value("Torques", "Max.", col) == np.abs(r.u[:, i]).max()
        assert table.value("Velocities", "Max.", col) == np.abs(r.qd[:, i]).max() * RPM_PER_RAD_S
        assert table.value("Torques", "Aver.", col) <= table.value("Torques", "Max.", col)
        assert table.value("Power", "Aver.", col) <= table.value("Power", "Max.", col)
    assert table.max_vertical_force_n == r.contact_force[:, 1].max()


def test_exports(small_result):
    table = requirements_table(small_result)
    csv = table.to_csv().splitlines()
    assert csv[0] == "quantity,statistic,unit,support hip,support knee,swing hip,swing knee"
    assert len(csv) == 1 + 7 + 1
    assert "| Torques | Max. (N m) |" in table.to_markdown()
    d = table.as_dict()
    assert d["support_knee_max_torque_nm"] == table.value("Torques", "Max.", "support knee")
    assert "swing_hip_avg_speed_rpm" in d and "max_vertical_force_n" in d
