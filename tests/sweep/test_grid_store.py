import pytest

from bipedlab.exceptions import ConfigError
from bipedlab.sweep import Evaluator, SweepSpec, SweepStore, parse_list, parse_range


def test_parse_range_inclusive_and_lists():
    assert parse_range("10:20:2", "masses") == (10, 12, 14, 16, 18, 20)
    assert parse_range("0.3:0.6:0.05", "speeds") == (0.3, 0.35, 0.4, 0.45, 0.5, 0.55, 0.6)
    assert parse_range("0.5", "speeds") == (0.5,)
    assert parse_list("30,42,48", "voltages") == (30, 42, 48)


@pytest.mark.parametrize("text", ["10:5:2", "10:20:0", "a:b:c", "10:20"])
def test_parse_range_errors_name_the_option(text):
    with pytest.raises(ConfigError, match="--masses: expected START:STOP:STEP"):
        parse_range(text, "masses")


def test_parse_list_errors():
    with pytest.raises(ConfigError, match="--voltages: expected positive numbers"):
        parse_list("30,-1", "voltages")
    with pytest.raises(ConfigError, match="--voltages: expected numbers"):
        parse_list("30,x", "voltages")


def test_store_binds_spec_and_keeps_rows(tmp_path):
    spec = SweepSpec(masses_kg=(10, 12), speeds_m_s=(0.3,), evaluator=Evaluator.ANALYTIC)
    with SweepStore(tmp_path / "s.sqlite") as st:
        st.bind(spec)
        st.put({"mass_kg": 10.0, "speed_m_s": 0.3, "voltage_v": 30.0, "status": "converged", "feasible": True,
                "drive_mass_kg": 1.0, "min_margin": 0.2, "iterations": 2, "converged": True,
                "selected_json": {"knee": {"motor": "m"}}, "closest_json": None, "message": "", "elapsed_s": 0.1})
    with SweepStore(tmp_path / "s.sqlite") as st:
        st.bind(spec)
        assert st.done() == {(10.0, 0.3, 30.0)}
        assert st.rows()[0]["selected_json"] == {"knee": {"motor": "m"}}
        with pytest.raises(ConfigError, match="holds a different sweep"):
            st.bind(SweepSpec(masses_kg=(10,), speeds_m_s=(0.3,), evaluator=Evaluator.ANALYTIC))


def test_spec_validation_and_roundtrip():
    spec = SweepSpec(masses_kg=(10,), speeds_m_s=(0.3, 0.4), voltages_v=(30,), evaluator=Evaluator.ANALYTIC)
    assert SweepSpec.from_json(spec.to_json()) == spec
    assert len(spec.points()) == 2
    with pytest.raises(ConfigError, match="sweep speeds_m_s must be non-empty positive numbers"):
        SweepSpec(masses_kg=(10,), speeds_m_s=())
