"""Module rows (modules.csv -> module_entry): the CubeMars rows' stated figures, their DC-equivalent, the rated point."""

from __future__ import annotations

import csv
import io
import math
from importlib import resources

import numpy as np
import pytest

from bipedlab.actuators.catalog import load_catalog
from bipedlab.actuators.drive import Drive, Limit, check_drive
from bipedlab.actuators.joint_side import backdrive_torque_nm
from bipedlab.actuators.requirements import JointRequirement
from bipedlab.actuators.selection import SelectionParams
from bipedlab.exceptions import ModelError
from bipedlab.units import RPM_PER_RAD_S

CAT = load_catalog()
MODULES = {m.name: (m, g) for m, g in CAT.modules}
# The distributor's product pages as the rows' sources quote them (picassoai/picasso-store): Kt [N m/A], phase to phase
# resistance [Ohm] and inductance [H], rotor inertia [kg m^2], weight [kg], rated and peak current [A], rated speed at
# 48 V [rpm], back drive torque [N m]; kt_per_amp_rms: the page's Kt is sqrt(3/2) times its Ke (the AK10-9's).
PAGE = {
    "CubeMars AK80-9 V3.0 KV100": dict(kt=0.095, r_ll=0.160, l_ll=116e-6, j=579e-7, mass=0.490, i_rated=12.0, i_peak=28.0,
                                       rated_rpm=390.0, back_drive=0.51, page="ak80-9-v3-0-kv100-with-driver.html", kt_per_amp_rms=False),
    "CubeMars AK10-9 V2.0 KV60": dict(kt=0.198, r_ll=0.195, l_ll=181e-6, j=1002e-7, mass=0.960, i_rated=10.6, i_peak=29.8,
                                      rated_rpm=228.0, back_drive=0.8, page="ak10-9-v2-0-kv60.html", kt_per_amp_rms=True),
}
FOC = SelectionParams()


@pytest.mark.parametrize("name", PAGE)
def test_the_cubemars_rows_take_their_distributor_pages_figures(name):
    """Rotor inertia, phase-to-phase inductance, pole pairs and weight as the page states them; the resistance is the
    page's phase-to-phase one (R_dc = R_ll, DERIVED with its formula), no longer an estimate."""
    m, _ = MODULES[name]
    p = PAGE[name]
    assert (m.rotor_inertia_kgm2, m.inductance_h, m.pole_pairs, m.mass_kg) == pytest.approx((p["j"], p["l_ll"], 21, p["mass"]), rel=1e-9)
    assert m.resistance_ohm == pytest.approx(p["r_ll"], rel=1e-9)
    assert p["page"] in m.source and "STATED" in m.source and "resistance_ohm DERIVED: R_dc = R_ll" in m.source
    assert "thin-ring" not in m.source and "mass 485 g: approximate" not in m.source


@pytest.mark.parametrize("name", PAGE)
def test_a_per_amp_rms_torque_constant_becomes_the_dc_equivalent_and_keeps_the_torques(name):
    """A page whose Kt is per A RMS is entered as k_t = Kt / sqrt(3/2) with its currents times sqrt(3/2): the same
    torque k_t i at the rated and peak current, k_t k_n = 1; a page whose Kt is its Ke is entered as it is."""
    m, _ = MODULES[name]
    p = PAGE[name]
    s = math.sqrt(1.5) if p["kt_per_amp_rms"] else 1.0
    assert m.torque_constant_nm_a == pytest.approx(p["kt"] / s, rel=1e-4)
    assert (m.max_continuous_current_a, m.peak_current_a) == pytest.approx((p["i_rated"] * s, p["i_peak"] * s), rel=1e-3)
    assert m.torque_constant_nm_a * m.peak_current_a == pytest.approx(p["kt"] * p["i_peak"], rel=1e-3)
    assert m.torque_constant_nm_a * m.speed_constant_rad_s_v == pytest.approx(1.0, rel=1e-4)


@pytest.mark.parametrize("name", PAGE)
def test_the_stated_rated_point_is_reachable_on_the_voltage_line_with_the_reactive_voltage(name):
    """The page's rated torque at its rated speed, at 48 V: the drive check's voltage need is
    sqrt((R i + k_e w)^2 + (p w L i)^2) with the row's inductance and pole pairs, and it stays below the bus."""
    m, g = MODULES[name]
    w_out = PAGE[name]["rated_rpm"] / RPM_PER_RAD_S
    req = JointRequirement(joint="rated", speed_rad_s=np.array([w_out]), torque_nm=np.array([g.max_continuous_torque_nm]),
                           weight_s=np.array([1.0]), rms_torque_nm=g.max_continuous_torque_nm)
    check = check_drive(Drive(m, g, FOC.electronics(48.0, "bldc")), req)
    w_m = w_out * g.ratio
    i = float(m.current_a(g.motor_torque_nm(g.max_continuous_torque_nm, w_out), w_m))
    need = math.hypot(m.resistance_ohm * i + w_m / m.speed_constant_rad_s_v, m.pole_pairs * w_m * m.inductance_h * i)
    assert check.utilization[Limit.VOLTAGE] == pytest.approx(need / 48.0, rel=1e-9)
    assert m.pole_pairs * w_m * m.inductance_h * i > 2.0 * m.resistance_ohm * i  # the inductive drop outweighs the resistive one
    assert check.utilization[Limit.VOLTAGE] < 1.0


@pytest.mark.parametrize("name", PAGE)
def test_the_no_load_current_gives_back_the_pages_back_drive_torque(name):
    """i0 = eta tau_bd / (N k_t) (DERIVED): the joint side's backdrive torque of the unpowered module is the page's."""
    m, g = MODULES[name]
    assert backdrive_torque_nm(m, g) == pytest.approx(PAGE[name]["back_drive"], rel=1e-3)


def _module_file(tmp_path, **fields: str):
    text = (resources.files("bipedlab.actuators") / "data" / "modules.csv").read_text()
    reader = csv.DictReader(io.StringIO(text))
    row = next(r for r in reader if r["name"].startswith("CubeMars AK80-9"))
    f = tmp_path / "mine.csv"
    with f.open("w", newline="") as out:
        w = csv.DictWriter(out, fieldnames=reader.fieldnames or [])
        w.writeheader()
        w.writerow({**row, "name": "Mine", **fields})
    return f


def test_inductance_and_pole_pairs_are_optional_and_a_module_without_them_pays_no_reactive_voltage(tmp_path):
    """Empty inductance/pole pairs load as 0 (not given); the voltage need is then R i + k_e w alone."""
    m, g = next(pair for pair in load_catalog([_module_file(tmp_path, inductance_h="", pole_pairs="")]).modules if pair[0].name == "Mine")
    assert m.inductance_h == 0.0 and m.pole_pairs == 0.0
    w_out = 300.0 / RPM_PER_RAD_S
    req = JointRequirement(joint="j", speed_rad_s=np.array([w_out]), torque_nm=np.array([5.0]), weight_s=np.array([1.0]), rms_torque_nm=5.0)
    i = float(m.current_a(g.motor_torque_nm(5.0, w_out), w_out * g.ratio))
    util = check_drive(Drive(m, g, FOC.electronics(48.0, "bldc")), req).utilization[Limit.VOLTAGE]
    assert util == pytest.approx((m.resistance_ohm * i + w_out * g.ratio / m.speed_constant_rad_s_v) / 48.0, rel=1e-9)


@pytest.mark.parametrize("field, value, message", [
    ("inductance_h", "abc", r"module 'Mine': field 'inductance_h' must be a number, got 'abc' \(mine.csv line 2\)"),
    ("pole_pairs", "-21", r"field 'pole_pairs' must be a finite non-negative number, got -21"),
    ("inductance_h", "nan", r"field 'inductance_h' must be a finite non-negative number"),
    ("price_eur", "n/a", r"module 'Mine': field 'price_eur' must be a number, got 'n/a'"),
])
def test_a_bad_optional_module_field_is_one_error_naming_it(tmp_path, field, value, message):
    with pytest.raises(ModelError, match=message):
        load_catalog([_module_file(tmp_path, **{field: value})])
