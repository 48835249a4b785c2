import pytest

from bipedlab.actuators.catalog import load_catalog
from bipedlab.exceptions import ModelError

MOTOR_HEADER = ("name,nominal_voltage_v,resistance_ohm,torque_constant_nm_a,speed_constant_rad_s_v,no_load_speed_rad_s,"
                "no_load_current_a,stall_torque_nm,max_continuous_current_a,rotor_inertia_kgm2,mass_kg,source\n")


def test_bundled_catalog_size_and_sources():
    cat = load_catalog()
    assert len(cat.motors) >= 12 and len(cat.gears) >= 6
    assert all(m.source.strip() for m in cat.motors) and all(g.source.strip() for g in cat.gears)
    volts = {m.nominal_voltage_v for m in cat.motors}
    assert {30.0, 42.0, 48.0} <= volts
    # 20-70 W class: at least 12 motors with continuous output power at nominal voltage in 10..100 W
    mid = [m for m in cat.motors if 10 <= m.max_continuous_torque_nm * m.no_load_speed_rad_s * 0.8 <= 100]
    assert len(mid) >= 12


def test_user_file_adds_entries(tmp_path):
    f = tmp_path / "mine.csv"
    f.write_text(MOTOR_HEADER + "my RE25,12,2.18,0.0234,42.735,508.9,0.042,0.129,1.24,1.03e-6,0.13,my datasheet\n")
    cat = load_catalog([f])
    assert cat.motor("my RE25").mass_kg == 0.13


def test_missing_field_names_entry_field_and_line(tmp_path):
    f = tmp_path / "bad.csv"
    f.write_text(MOTOR_HEADER + "broken motor,12,,0.0234,42.735,508.9,0.042,0.129,1.24,1.03e-6,0.13,x\n")
    with pytest.raises(ModelError, match=r"motor 'broken motor' \(bad.csv line 2\): missing field 'resistance_ohm'"):
        load_catalog([f])


def test_negative_field(tmp_path):
    f = tmp_path / "bad.csv"
    f.write_text(MOTOR_HEADER + "neg,12,2.18,0.0234,42.735,508.9,0.042,0.129,1.24,1.03e-6,-0.13,x\n")
    with pytest.raises(ModelError, match=r"motor 'neg': field 'mass_kg' must be a finite positive number.*bad.csv line 2"):
        load_catalog([f])


def test_duplicate_and_unknown_header(tmp_path):
    f = tmp_path / "dup.csv"
    f.write_text(MOTOR_HEADER + "maxon RE 25 118743 12V,12,2.18,0.0234,42.735,508.9,0.042,0.129,1.24,1.03e-6,0.13,x\n")
    with pytest.raises(ModelError, match="appears twice"):
        load_catalog([f])
    g = tmp_path / "what.csv"
    g.write_text("a,b\n1,2\n")
    with pytest.raises(ModelError, match="neither 'torque_constant_nm_a'"):
        load_catalog([g])
