import math
import sqlite3

import numpy as np
import pytest

from bipedlab.exceptions import ConfigError
from bipedlab.report import Aggregate, HeatmapSpec
from bipedlab.report.sweep import detect_heatmap, heatmap_figure, read_sqlite


def test_reads_tables_and_numeric_columns(full_run):
    tables = {t.name: t for t in read_sqlite(full_run / "sweep.sqlite")}
    assert set(tables) == {"meta", "results"}
    assert tables["results"].numeric == ("id", "mass_kg", "speed_m_s", "drive_mass_kg", "feasible")
    assert len(tables["results"].rows) == 24 and tables["meta"].numeric == ()


def test_autodetects_mass_by_speed_lightest_feasible_drive(full_run):
    tables = read_sqlite(full_run / "sweep.sqlite")
    heat = detect_heatmap(tables)
    assert (heat.table, heat.y, heat.x, heat.value, heat.feasible, heat.aggregate) == (
        "results", "mass_kg", "speed_m_s", "drive_mass_kg", "feasible", Aggregate.MIN
    )
    results = next(t for t in tables if t.name == "results")
    z = np.array(heatmap_figure(results, heat).data[0].z, dtype=float)
    assert z.shape == (3, 4)
    for i, mass in enumerate((1.0, 1.5, 2.0)):
        for j, speed in enumerate((0.1, 0.2, 0.3, 0.4)):
            ok = [r[4] for r in results.rows if r[1] == mass and r[2] == speed and r[5]]
            assert (math.isnan(z[i, j]) and not ok) or z[i, j] == pytest.approx(min(ok))
    assert np.isnan(z).sum() == 1  # 2 kg at 0.4 m/s: no feasible drive
    assert "blank: no feasible row" in heatmap_figure(results, heat).layout.title.text


def test_spec_overrides_autodetection(full_run):
    tables = read_sqlite(full_run / "sweep.sqlite")
    heat = detect_heatmap(tables, HeatmapSpec(x="mass_kg", value="id", aggregate=Aggregate.MAX))
    assert (heat.x, heat.y, heat.value) == ("mass_kg", "speed_m_s", "id")
    fig = heatmap_figure(next(t for t in tables if t.name == "results"), heat)
    assert "max id" in fig.layout.title.text


@pytest.mark.parametrize(
    "spec, message",
    [
        (HeatmapSpec(table="nope"), "no table 'nope' for the heat map; tables: meta, results"),
        (HeatmapSpec(x="nope"), "no table has the heat-map columns nope"),
        (HeatmapSpec(table="results", value="motor"), "value column 'motor' is not a numeric column of table 'results'"),
    ],
)
def test_bad_spec(full_run, spec, message):
    with pytest.raises(ConfigError, match=message):
        detect_heatmap(read_sqlite(full_run / "sweep.sqlite"), spec)


def _db(path, rows, columns="a REAL, b REAL, c REAL"):
    con = sqlite3.connect(path)
    con.execute(f"CREATE TABLE r ({columns})")
    con.executemany(f"INSERT INTO r VALUES ({', '.join('?' * len(rows[0]))})", rows)
    con.commit()
    con.close()
    return read_sqlite(path)


def test_no_grid_no_heatmap(tmp_path):
    assert detect_heatmap(_db(tmp_path / "a.db", [(float(i), float(i), 1.0) for i in range(100)])) is None  # a, b not a grid
    assert detect_heatmap(_db(tmp_path / "b.db", [(1.0, 2.0), (2.0, 1.0)], "a REAL, b REAL")) is None  # no value column


def test_id_columns_are_never_axes(tmp_path):
    rows = [(i, s, m, m * s) for i, (s, m) in enumerate((s, m) for s in (1, 2) for m in (3, 4))]
    heat = detect_heatmap(_db(tmp_path / "c.db", rows, "run_id INTEGER, speed REAL, mass REAL, cost REAL"))
    assert (heat.y, heat.x, heat.value, heat.feasible) == ("speed", "mass", "cost", None)


def test_not_a_database(tmp_path):
    (tmp_path / "x.sqlite").write_text("hello, this is not sqlite" * 10)
    with pytest.raises(sqlite3.DatabaseError):
        read_sqlite(tmp_path / "x.sqlite")
