"""`bipedlab catalog` and `bipedlab design --technology/--objective` (the real gait solver)."""

from __future__ import annotations

import csv
import io
import json

from importlib import resources

import pytest

from bipedlab.actuators.catalog import load_catalog
from bipedlab.cli.main import main

CAT = load_catalog()


def test_catalog_lists_entries_by_technology_and_writes_the_counts(tmp_path):
    assert main(["catalog", "--out", str(tmp_path)]) == 0
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["motors"] >= 40 and m["gears"] + m["modules"] >= 25
    assert m["counts"]["motors_bldc"] >= 30 and m["counts"]["gears_strain-wave"] >= 9 and m["counts"]["gears_cycloidal"] >= 3
    rows = list(csv.DictReader((tmp_path / "catalog.csv").open()))
    assert len(rows) == m["motors"] + m["gears"] + m["modules"] and all(r["source"] for r in rows)


@pytest.mark.parametrize("field, value, message", [
    ("resistance_ohm", "nan", "field 'resistance_ohm' must be a finite positive number, got 'nan'"),
    ("max_continuous_current_a", "-3", "field 'max_continuous_current_a' must be a finite positive number, got '-3'"),
])
def test_a_bad_rating_is_one_error_line_exit_2(tmp_path, capsys, field, value, message):
    from importlib import resources

    lines = (resources.files("bipedlab.actuators") / "data" / "bldc_motors.csv").read_text().splitlines()
    header = lines[0].split(",")
    row = lines[1].split(",")
    row[header.index(field)] = value
    row[0] = "my motor"
    bad = tmp_path / "bad.csv"
    bad.write_text(lines[0] + "\n" + ",".join(row) + "\n")
    assert main(["catalog", "--catalog", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: motor 'my motor'") and message in err[0] and "bad.csv line 2" in err[0]


def test_design_across_technologies_with_the_optimized_gait(tmp_path):
    out = tmp_path / "d"
    assert main(["design", "--technology", "all", "--objective", "mass", "--nodes", "12", "--max-iterations", "2", "--ambient", "35", "--out", str(out)]) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["technology"] == "all" and m["ambient_c"] == 35.0 and m["catalog_modules"] >= 5
    for joint in ("hip_pitch", "knee"):
        j = m["per_joint"][joint]
        assert set(j) == {"technology", "mass_kg", "peak_winding_temp_c", "rms_current_a", "reflected_inertia_kgm2"}
        assert j["mass_kg"] > 0 and j["reflected_inertia_kgm2"] > 0
    assert {"selected", "dc-planetary", "bldc-qdd", "strain-wave"} <= set(m["technology_totals"])
    assert m["technology_totals"]["selected"]["mass_kg"] <= m["technology_totals"]["dc-planetary"]["mass_kg"] + 1e-9
    assert (out / "technologies.csv").is_file() and "| joint | choice |" in (out / "technologies.md").read_text()


def test_design_dc_is_the_thesis_catalog_and_bad_options_exit_2(tmp_path, capsys):
    out = tmp_path / "d"
    assert main(["design", "--gait", "analytic", "--out", str(out)]) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert all(v["technology"] == "dc+planetary" for v in m["per_joint"].values())
    for args in (["--technology", "steam"], ["--objective", "speed"], ["--ambient", "nan"], ["--cycles", "0"], ["--foc-peak-current", "-1"]):
        assert main(["design", "--gait", "analytic", "--out", str(tmp_path / "x"), *args]) == 2
        assert capsys.readouterr().err.count("error:") == 1


def _priced_files(tmp_path):
    """One bundled EC 45 flat row and one bundled planetary row, renamed and given a price below every bundled one (a user's catalog)."""
    data = resources.files("bipedlab.actuators") / "data"
    m = tmp_path / "priced_motors.csv"
    _write_rows(m, data / "bldc_motors.csv", lambda r: "70 W" in r["name"], dict(price_eur="25"))
    g = tmp_path / "priced_gears.csv"
    _write_rows(g, data / "gears.csv", lambda r: "51:1" in r["name"], dict(price_eur="18"))
    return m, g


def _write_rows(path, bundled, keep, changes, *, first_only=True):
    """Rows of a bundled file that ``keep`` picks (the first one only, renamed 'my priced ...'), or all of them, with
    ``changes`` applied; written as a user file."""
    reader = csv.DictReader(io.StringIO(bundled.read_text()))
    rows = [r for r in reader if keep(r)]
    rows = [{**rows[0], "name": "my priced " + rows[0]["name"], **changes}] if first_only else [{**r, **changes} for r in rows]
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=reader.fieldnames or [])
        w.writeheader()
        w.writerows(rows)


def test_objective_cost_leaves_the_unpriced_entries_out_with_a_warning(tmp_path, capsys):
    """The bundled catalog prices some entries; a user file adds a cheaper priced BLDC motor and gear, which win
    wherever they are feasible; the unpriced entries are counted, warned about and left out."""
    bundled_priced = sum(e.price_eur > 0 for e in (*CAT.motors, *CAT.gears, *(m for m, _ in CAT.modules)))
    assert bundled_priced >= 2
    m, g = _priced_files(tmp_path)
    out = tmp_path / "cost"
    assert main(["design", "--gait", "analytic", "--technology", "bldc", "--objective", "cost", "--catalog", str(m), "--catalog", str(g),
                 "--voltage", "48", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "have no price: left out of --objective cost" in " ".join(printed.split())
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["catalog_unpriced"] == metrics["catalog_motors"] + metrics["catalog_gears"] + metrics["catalog_modules"] - 2 - bundled_priced
    for row in metrics["selected"].values():  # 25 + 18 EUR undercut every bundled price (73 EUR motor, 156.45 EUR gear, 623-860 EUR modules)
        assert row["motor"].startswith("my priced") and row["gear"].startswith("my priced")
    cat = tmp_path / "cat"
    assert main(["catalog", "--catalog", str(m), "--catalog", str(g), "--out", str(cat)]) == 0
    assert json.loads((cat / "metrics.json").read_text())["priced_entries"] == 2 + bundled_priced
    prices = {r["name"]: r["price_eur"] for r in csv.DictReader((cat / "catalog.csv").open())}
    assert prices[next(n for n in prices if n.startswith("my priced") and "51:1" in n)] == "18.0"
    assert prices["CubeMars AK80-9 V3.0 KV100"] == "623.38"
    assert sum(p == "no price" for p in prices.values()) == len(prices) - 2 - bundled_priced


def _unpriced_copy(tmp_path, name):
    """A bundled file with its price_eur column emptied (a user's catalog without prices)."""
    path = tmp_path / name
    _write_rows(path, resources.files("bipedlab.actuators") / "data" / name, lambda r: True, dict(price_eur=""), first_only=False)
    return path


def test_objective_cost_with_no_priced_entry_at_all_is_a_config_error(tmp_path):
    """With no priced entry (a user catalog without the bundled files, its prices removed) --objective cost has nothing
    to rank: one ConfigError naming the field (the CLI prints it as one error line, exit 2)."""
    from bipedlab.actuators.selection import Objective, SelectionParams, Technology
    from bipedlab.cli.commands.design import _catalog_notes
    from bipedlab.exceptions import ConfigError

    unpriced = load_catalog([_unpriced_copy(tmp_path, "bldc_motors.csv"), _unpriced_copy(tmp_path, "gears.csv")], bundled=False)
    assert len(unpriced.unpriced()) == len(unpriced.motors) + len(unpriced.gears)
    with pytest.raises(ConfigError, match="--objective cost: no bldc drive of the catalog has a price_eur; ") as exc:
        _catalog_notes(unpriced, SelectionParams(technology=Technology.BLDC, objective=Objective.COST))
    assert exc.value.field == "objective"


def test_objective_cost_with_prices_only_in_another_technology_names_them(tmp_path):
    """A catalog whose only prices are two BLDC modules (the bundled DC motors and gears with their prices removed, and
    the bundled modules): a dc cost selection is one error naming them instead of an infeasible run listing unpriced
    candidates."""
    from bipedlab.actuators.selection import Objective, SelectionParams, Technology
    from bipedlab.cli.commands.design import _catalog_notes
    from bipedlab.exceptions import ConfigError

    data = resources.files("bipedlab.actuators") / "data"
    cat = load_catalog([_unpriced_copy(tmp_path, "motors.csv"), _unpriced_copy(tmp_path, "gears.csv"), data / "modules.csv"], bundled=False)
    with pytest.raises(ConfigError) as exc:
        _catalog_notes(cat, SelectionParams(technology=Technology.DC, objective=Objective.COST))
    assert ("--objective cost: no dc drive of the catalog has a price_eur (priced: CubeMars AK80-9 V3.0 KV100, CubeMars AK10-9 V2.0 KV60, "
            "not a dc drive)") in str(exc.value)


def test_objective_cost_ranks_the_bundled_dc_drives(tmp_path):
    """The bundled catalog prices maxon DC motors and gearheads (the 2019 shop listing): a dc cost selection runs
    (exit 0) and every chosen drive is a priced DC motor with a priced gear."""
    out = tmp_path / "dc"
    assert main(["design", "--gait", "analytic", "--technology", "dc", "--objective", "cost", "--voltage", "48", "--out", str(out)]) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    for row in metrics["selected"].values():
        assert CAT.motor(row["motor"]).technology == "dc" and CAT.motor(row["motor"]).price_eur > 0
        assert CAT.gear(row["gear"]).price_eur > 0


def test_design_with_a_bad_user_catalog_is_one_error_line_exit_2(tmp_path, capsys):
    m, _ = _priced_files(tmp_path)
    lines = m.read_text().splitlines()
    header = lines[0].split(",")
    row = lines[1].split(",")
    row[header.index("torque_constant_nm_a")] = "nan"
    m.write_text(lines[0] + "\n" + ",".join(row) + "\n")
    assert main(["design", "--gait", "analytic", "--technology", "bldc", "--catalog", str(m), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "field 'torque_constant_nm_a' must be a finite positive number, got 'nan'" in err[0] and "line 2" in err[0]


def test_design_warns_about_motors_without_thermal_data(tmp_path, capsys):
    out = tmp_path / "w"
    assert main(["design", "--gait", "analytic", "--technology", "bldc", "--voltage", "48", "--out", str(out)]) == 0
    printed = " ".join(capsys.readouterr().out.split())
    n = json.loads((out / "metrics.json").read_text())["catalog_no_thermal_data"]
    assert n > 0 and f"warning: {n} motors/modules have no thermal data" in printed
