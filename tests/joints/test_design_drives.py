"""A walk on a design's drives runs each drive at the voltage the selection sized it at (issue 17).

One real chain: ``bipedlab walk --drive free`` (4 steps of prototype17 at 0.5 m/s, its ``trajectory.npz``), then
``bipedlab design --trajectory ... --technology bldc --voltage 30``, whose BLDC set holds 12 V (maxon EC 45 flat) and
24 V (AK40-10 / AK80-6) motors under the 30 V supply; the selection drives those at min(supply, rating)
(:func:`bipedlab.actuators.drive.applied_voltage_v`), and so must the walk.
"""

from __future__ import annotations

import csv
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from bipedlab.actuators.catalog import load_catalog
from bipedlab.actuators.drive import Drive
from bipedlab.actuators.selection import SelectionParams, Technology
from bipedlab.cli.commands.walk_mpc import drive_setup
from bipedlab.cli.main import main
from bipedlab.exceptions import ConfigError
from bipedlab.joints.design_drives import _motor_and_gear, drives_from_design
from bipedlab.joints.foc_drive import FocDrive
from bipedlab.joints.motor_drive import no_load_speed_rad_s
from bipedlab.sim.dcm_walk import DcmWalkSetup, build_dcm_walk

SUPPLY_V = 30.0
CAT = load_catalog()


@pytest.fixture(scope="module")
def design(tmp_path_factory) -> Path:
    """The folder of a real BLDC design at 30 V on a real (short) walk's trajectory."""
    tmp = tmp_path_factory.mktemp("design_drives")
    assert main(["walk", "--robot", "prototype17", "--speed", "0.5", "--steps", "4", "--drive", "free", "--no-video", "--out", str(tmp / "walk")]) == 0
    out = tmp / "design"
    assert main(["design", "--robot", "prototype17", "--trajectory", str(tmp / "walk" / "trajectory.npz"), "--technology", "bldc",
                 "--voltage", f"{SUPPLY_V:g}", "--margin", "0.1", "--out", str(out)]) == 0
    return out


def _selected(design: Path) -> dict:
    return json.loads((design / "metrics.json").read_text())["selected"]


def _sized_voltage(entry: dict) -> float:
    """The voltage the selection's own drive record of ``entry`` applies (its electronics at the design's supply)."""
    motor, gear = _motor_and_gear(CAT, entry["motor"], entry["gear"])
    electronics = SelectionParams(voltages_v=(SUPPLY_V,), technology=Technology.BLDC).electronics(entry["voltage_v"], str(motor.technology))
    return Drive(motor, gear, electronics).applied_voltage_v


def test_the_design_has_12_v_and_24_v_motors_under_its_30_v_supply(design):
    """The precondition of the tests below: the set they check holds motors rated below the supply."""
    selected = _selected(design)
    rated = {_motor_and_gear(CAT, s["motor"], s["gear"])[0].nominal_voltage_v for s in selected.values()}
    assert {12.0, 24.0} <= rated
    assert all(s["voltage_v"] == SUPPLY_V for s in selected.values())


def test_each_drive_of_the_walk_runs_at_the_voltage_the_selection_sized_it_at(design):
    selected = _selected(design)
    drives = drives_from_design(design)
    seen = set()
    for joint, entry in selected.items():
        sized = _sized_voltage(entry)
        rated = _motor_and_gear(CAT, entry["motor"], entry["gear"])[0].nominal_voltage_v
        assert entry["bus_voltage_v"] == sized == min(SUPPLY_V, rated)  # the design writes what it sized at
        assert drives[joint].bus_voltage_v == sized, joint  # and the walk's drive record runs there
        seen.add(sized)
    assert {12.0, 24.0, SUPPLY_V} <= seen  # not the full supply for the 12 V and 24 V motors


def test_the_walks_joints_get_those_drives(design):
    """``bipedlab walk --drive DIR``'s setup: each of the robot's joints (both sides of a joint kind) gets its kind's drive at
    its sized voltage, and the FOC model in the loop holds the 12 V motor's current to its 12 V envelope."""
    selected = _selected(design)
    sim = build_dcm_walk(DcmWalkSetup(robot="prototype17", steps=1, **drive_setup(str(design))))
    below = [kind for kind, entry in selected.items() if entry["bus_voltage_v"] < SUPPLY_V]
    assert below
    for kind in below:
        joints = [n for n in sim.drives if n == kind or n in (f"l_{kind}", f"r_{kind}")]
        assert joints and all(sim.drives[n].bus_voltage_v == selected[kind]["bus_voltage_v"] for n in joints), kind
    twelve = next(sim.drives[n] for n in sim.drives if sim.drives[n].bus_voltage_v == 12.0)
    loop, full = FocDrive(twelve, 1), FocDrive(replace(twelve, bus_voltage_v=SUPPLY_V), 1)
    w = np.array([0.6 * float(no_load_speed_rad_s(twelve))])  # 60 % of the 12 V no-load speed
    for _ in range(400):
        a, b = loop.step(np.ones(1), w, 1e-3), full.step(np.ones(1), w, 1e-3)
    assert a.current_a[0] < 0.6 * b.current_a[0]  # the bus it gets sets what it can give there


def test_the_design_files_record_each_joints_bus_voltage(design):
    selected = _selected(design)
    rows = [r for r in csv.DictReader((design / "selection.csv").open()) if r["rank"] == "1"]
    for r in rows:
        if r["joint"] in selected and r["motor"] == selected[r["joint"]]["motor"] and r["gear"] == selected[r["joint"]]["gear"]:
            assert float(r["bus_voltage_v"]) == selected[r["joint"]]["bus_voltage_v"]
    assert {float(r["bus_voltage_v"]) for r in rows} >= {12.0, 24.0}
    md = (design / "selection.md").read_text()
    assert "| bus [V] |" in md and any(l.startswith("| ") and " | 12 | " in l for l in md.splitlines())


def test_a_run_without_the_bus_key_gets_it_from_the_same_rule(design, tmp_path):
    """Design runs written before ``bus_voltage_v`` existed: the same rule on their supply and the catalog's rating."""
    m = json.loads((design / "metrics.json").read_text())
    for entry in m["selected"].values():
        del entry["bus_voltage_v"]
    (tmp_path / "metrics.json").write_text(json.dumps(m))
    old, new = drives_from_design(tmp_path), drives_from_design(design)
    assert {j: d.bus_voltage_v for j, d in old.items()} == {j: d.bus_voltage_v for j, d in new.items()}


@pytest.mark.parametrize(("bus", "match"), [(float("nan"), "must be > 0"), (0.0, "must be > 0"), (36.0, "bus_voltage_v 36 V is above the supply voltage_v 30 V")])
def test_a_bad_bus_voltage_names_the_joint(design, tmp_path, bus, match):
    m = json.loads((design / "metrics.json").read_text())
    m["selected"]["knee"]["bus_voltage_v"] = bus
    (tmp_path / "metrics.json").write_text(json.dumps(m))
    with pytest.raises(ConfigError, match=f"joint 'knee'.*{match}"):
        drives_from_design(tmp_path)
