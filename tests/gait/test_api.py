"""The public API of bipedlab.gait imports and is what docs/gait.md documents."""

from __future__ import annotations

import dataclasses

import bipedlab.gait as gait


def test_all_names_import():
    for name in gait.__all__:
        assert getattr(gait, name) is not None, name


def test_options_are_frozen_and_documented_fields_exist():
    fields = {f.name for f in dataclasses.fields(gait.GaitOptions)}
    assert {"robot", "speed_m_s", "power_w", "cost", "nodes", "collocation", "step_length_m", "step_time_s",
            "clearance_m", "mu", "bounds", "motor_lines", "link_mass_add_kg"} <= fields
    o = gait.GaitOptions()
    try:
        o.nodes = 3  # type: ignore[misc]
    except dataclasses.FrozenInstanceError:
        pass
    else:  # pragma: no cover
        raise AssertionError("GaitOptions must be frozen")


def test_result_fields():
    fields = {f.name for f in dataclasses.fields(gait.GaitResult)}
    assert {"t", "q", "qd", "qdd", "u", "contact_force", "power", "joint_names", "converged", "solver_status",
            "iterations", "solve_time_s", "cost", "dynamics_residual", "step_length_m", "step_time_s"} <= fields
