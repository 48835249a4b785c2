"""Selection across technologies: filter, objectives, thermal limit, FOC envelope, the side-by-side rows."""

from __future__ import annotations

import csv
import io
from importlib import resources

import numpy as np
import pytest

from bipedlab.actuators.analytic_gait import AnalyticGait
from bipedlab.actuators.catalog import load_catalog
from bipedlab.actuators.drive import Drive, Limit, check_drive
from bipedlab.actuators.requirements import joint_requirements, merge_symmetric
from bipedlab.actuators.selection import Objective, SelectionParams, Technology, objective_value, select_drives
from bipedlab.actuators.technology_table import CLASSES, technology_rows, totals
from bipedlab.actuators.thermal import ThermalParams
from bipedlab.exceptions import ConfigError

CAT = load_catalog()


@pytest.fixture(scope="module")
def reqs():
    tr, _ = AnalyticGait(mass_kg=12.0, speed_m_s=0.555).trajectory()
    return merge_symmetric(joint_requirements(tr.t, tr.qd, tr.u, tr.joint_names))


@pytest.mark.parametrize("tech, allowed", [(Technology.DC, {"dc"}), (Technology.BLDC, {"bldc"}), (Technology.ALL, {"dc", "bldc"})])
def test_the_technology_filter_decides_which_motors_are_ranked(reqs, tech, allowed):
    sel = select_drives(reqs, CAT, SelectionParams(technology=tech, voltages_v=(48.0,)))
    seen = {r.drive.motor.technology for items in sel.ranking.values() for r in items}
    assert seen == allowed and sel.feasible


def test_each_objective_picks_the_minimum_of_its_figure(reqs):
    for obj in (Objective.MASS, Objective.LOSSES):
        sel = select_drives(reqs, CAT, SelectionParams(technology=Technology.ALL, objective=obj, voltages_v=(48.0,)))
        for joint, chosen in sel.chosen.items():
            ok = [r for r in sel.candidates(joint) if r.feasible]
            fig = (lambda r: r.drive.mass_kg) if obj is Objective.MASS else (lambda r: max(c.joule_loss_w for c in r.checks))
            assert fig(chosen) == pytest.approx(min(fig(r) for r in ok))


def test_cost_ranks_the_priced_entries_and_leaves_the_unpriced_out(reqs):
    """The bundled catalog prices two CubeMars modules and the maxon motors and gearheads of the 2019 shop listing
    (docs/actuators.md): --objective cost takes, per joint, the cheapest feasible priced candidate; feasible unpriced
    candidates exist and are left out (an infinite figure); a DC-only selection ranks priced motor + gear pairs."""
    sel = select_drives(reqs, CAT, SelectionParams(technology=Technology.ALL, objective=Objective.COST, voltages_v=(48.0,)))
    assert sel.feasible
    unpriced = set(CAT.unpriced())
    for joint, chosen in sel.chosen.items():
        cands = sel.candidates(joint)
        priced = [r for r in cands if r.feasible and np.isfinite(objective_value(r, Objective.COST))]
        assert chosen.drive.motor.name not in unpriced and chosen.drive.motor.price_eur > 0
        assert objective_value(chosen, Objective.COST) == pytest.approx(min(objective_value(r, Objective.COST) for r in priced))
        left_out = [r for r in cands if r.feasible and r.drive.motor.name in unpriced]
        assert left_out and all(objective_value(r, Objective.COST) == np.inf for r in left_out)
    dc = select_drives(reqs, CAT, SelectionParams(technology=Technology.DC, objective=Objective.COST, voltages_v=(48.0,)))
    assert dc.feasible
    for joint, chosen in dc.chosen.items():  # a free pair is priced only if both its motor and its gear are
        assert chosen.drive.motor.technology == "dc" and chosen.drive.motor.price_eur > 0 and chosen.drive.gear.price_eur > 0
        assert objective_value(chosen, Objective.COST) == pytest.approx(chosen.drive.motor.price_eur + chosen.drive.gear.price_eur)
        assert objective_value(chosen, Objective.COST) == pytest.approx(min(objective_value(r, Objective.COST) for r in dc.candidates(joint) if r.feasible))


def test_a_cheaper_priced_user_entry_wins_under_cost(reqs, tmp_path):
    """The same module rows, renamed and priced at 100 EUR in a user file, undercut the bundled prices wherever they
    are feasible."""
    text = (resources.files("bipedlab.actuators") / "data" / "modules.csv").read_text()
    reader = csv.DictReader(io.StringIO(text))
    src = tmp_path / "priced.csv"
    with src.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=reader.fieldnames or [])
        w.writeheader()
        w.writerows({**r, "name": "Priced " + r["name"], "price_eur": "100"} for r in reader)
    sel = select_drives(reqs, load_catalog([src]), SelectionParams(technology=Technology.ALL, objective=Objective.COST, voltages_v=(48.0,)))
    assert sel.feasible and all(c.drive.motor.name.startswith("Priced") and c.drive.motor.price_eur == 100.0 for c in sel.chosen.values())


def test_winding_temperature_is_a_limit_that_can_bind(reqs):
    knee = next(r for r in reqs if r.joint == "knee")
    motor = next(m for m in CAT.motors if m.name.startswith("maxon EC 45 flat 30 W 200142"))
    gear = next(g for g in CAT.gears if g.name == "maxon GP 32 C 166939 51:1")
    params = SelectionParams(technology=Technology.BLDC)
    cool = check_drive(Drive(motor, gear, params.electronics(48.0, "bldc")), knee)
    hot_params = SelectionParams(technology=Technology.BLDC, thermal=ThermalParams(ambient_c=100.0, cycles=100000))
    hot = check_drive(Drive(motor, gear, hot_params.electronics(48.0, "bldc")), knee)
    assert cool.thermal_data and np.isfinite(cool.peak_winding_c)
    assert hot.utilization[Limit.WINDING_TEMPERATURE] > cool.utilization[Limit.WINDING_TEMPERATURE]
    assert hot.peak_winding_c > cool.peak_winding_c > 25.0


def test_a_motor_without_thermal_data_keeps_the_rms_check_only(reqs):
    dc = next(m for m in CAT.motors if m.technology == "dc" and not m.has_thermal_data)
    c = check_drive(Drive(dc, CAT.gears[0], SelectionParams().electronics(30.0)), reqs[0])
    assert not c.thermal_data and np.isnan(c.peak_winding_c) and Limit.WINDING_TEMPERATURE not in c.utilization


def test_foc_inductance_only_raises_the_voltage_need(reqs):
    from dataclasses import replace

    m = next(m for m in CAT.motors if m.technology == "bldc")
    g = next(g for g in CAT.gears if g.ratio > 40)
    e = SelectionParams().electronics(48.0, "bldc")
    with_l = check_drive(Drive(m, g, e), reqs[0]).utilization[Limit.VOLTAGE]
    without = check_drive(Drive(replace(m, inductance_h=0.0), g, e), reqs[0]).utilization[Limit.VOLTAGE]
    assert with_l >= without


def test_side_by_side_rows_have_every_class_and_the_issue_keys(reqs):
    params = SelectionParams(technology=Technology.ALL, voltages_v=(48.0,))
    sel = select_drives(reqs, CAT, params)
    rows = technology_rows(sel, reqs, params)
    for joint in (r.joint for r in reqs):
        choices = {r["choice"] for r in rows if r["joint"] == joint}
        assert choices == {"selected", *CLASSES}
    for r in rows:
        assert {"technology", "mass_kg", "peak_winding_temp_c", "rms_current_a", "reflected_inertia_kgm2"} <= set(r)
    t = totals(rows, robot_mass_kg=12.0, speed_m_s=0.555)
    assert t["selected"]["mass_kg"] <= t["dc-planetary"]["mass_kg"] + 1e-12  # "all" can only do better on mass
    assert t["selected"]["joule_cost_of_transport"] > 0


def test_unknown_technology_is_a_config_error():
    with pytest.raises(ConfigError, match="technology must be one of"):
        SelectionParams(technology="steam")


def test_a_dc_drive_with_thermal_data_heats_more_with_more_rms_current(reqs):
    """Real two-node model on a brushed motor with datasheet thermal data (RE 40 148877 + GP 42 C 113:1, the H-bridge at
    48 V): the knee's requirement scaled up raises the RMS current, and the peak winding temperature rises with it."""
    from dataclasses import replace

    knee = next(r for r in reqs if r.joint == "knee")
    drive = Drive(CAT.motor("maxon RE 40 148877 48V"), CAT.gear("maxon GP 42 C 113:1 (derived)"), SelectionParams().electronics(48.0))
    checks = [check_drive(drive, replace(knee, torque_nm=k * knee.torque_nm, rms_torque_nm=k * knee.rms_torque_nm)) for k in (0.5, 1.0, 1.5)]
    rms = [c.rms_current_a for c in checks]
    peak = [c.peak_winding_c for c in checks]
    assert all(c.thermal_data for c in checks) and np.all(np.isfinite(peak))
    assert rms[0] < rms[1] < rms[2]
    assert 25.0 < peak[0] < peak[1] < peak[2]
    assert Limit.WINDING_TEMPERATURE in checks[1].utilization


def test_the_thermal_classes_take_each_class_best_motor_with_thermal_data(reqs):
    params = SelectionParams(technology=Technology.ALL, voltages_v=(48.0,))
    sel = select_drives(reqs, CAT, params)
    rows = technology_rows(sel, reqs, params, thermal_classes=True)
    hot = [r for r in rows if r["choice"] == "dc-planetary, thermal data"]
    assert len(hot) == len(reqs)
    for r in hot:
        assert CAT.motor(r["motor"]).has_thermal_data and r["technology"] == "dc+planetary"
        if r["feasible"]:
            assert 25.0 < r["peak_winding_temp_c"] < CAT.motor(r["motor"]).max_winding_temperature_c
    assert {r["choice"] for r in technology_rows(sel, reqs, params)} == {"selected", *CLASSES}  # off by default


def test_a_motor_with_thermal_data_keeps_its_datasheet_rms_check_too():
    """Peak, RMS and thermal limits (issue 17): a short run whose winding stays cool still fails on an RMS
    current above the datasheet's continuous current."""
    from bipedlab.actuators.requirements import JointRequirement

    motor = next(m for m in CAT.motors if m.has_thermal_data and m.technology == "dc")
    gear = next(g for g in CAT.gears if g.name == "maxon GP 32 C 166939 51:1")
    params = SelectionParams(thermal=ThermalParams(ambient_c=25.0, cycles=1))
    drive = Drive(motor, gear, params.electronics(48.0))
    i_target = 1.2 * min(motor.max_continuous_current_a, drive.electronics.continuous_current_a)
    tau_m = motor.torque_constant_nm_a * i_target
    tau = np.full(20, tau_m * gear.ratio * 0.5)  # a first guess of the joint torque at that current ...
    c = check_drive(drive, JointRequirement(joint="j", speed_rad_s=np.zeros(20), torque_nm=tau, weight_s=np.full(20, 0.01), rms_torque_nm=float(tau[0])))
    i_rms = c.rms_current_a
    scale = i_target / i_rms  # ... then scaled to 1.2x the continuous current exactly
    tau = tau * scale
    c = check_drive(drive, JointRequirement(joint="j", speed_rad_s=np.zeros(20), torque_nm=tau, weight_s=np.full(20, 0.01), rms_torque_nm=float(tau[0])))
    assert c.rms_current_a == pytest.approx(i_target, rel=1e-6)
    assert c.thermal_data and c.peak_winding_c < motor.max_winding_temperature_c - 10.0  # 0.2 s at 1.2x: the winding barely warms
    assert c.utilization[Limit.THERMAL_CURRENT] == pytest.approx(1.2, rel=1e-6)
    assert not c.feasible(0.0) and c.utilization[c.worst] >= 1.2
    assert c.utilization[Limit.WINDING_TEMPERATURE] < 0.9  # the winding-temperature check alone would have passed it
