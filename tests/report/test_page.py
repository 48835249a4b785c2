import re

from bipedlab.report import HeatmapSpec, ReportParams, build_page, load_run_folder


def _sections(html):
    return re.findall(r'<section class="card" id="([^"]+)"><h2>([^<]+)</h2>', html)


def test_full_page_has_every_section(full_run):
    html = build_page(load_run_folder(full_run))
    assert [a for a, _ in _sections(html)] == ["comparison", "parameters", "metrics", "figures", "video", "interactive-plots", "tables", "sweep"]
    assert "<h1>ch3-drive-sizing</h1>" in html and "run 20" in html and "Size the knee drive" in html
    nav = re.search(r'<nav class="toc">(.*?)</nav>', html).group(1)
    assert nav.count("<a ") == 8 and 'href="#sweep"' in nav


def test_page_is_self_contained(full_run):
    html = build_page(load_run_folder(full_run))
    assert html.count("window.PlotlyConfig") == 1  # plotly.js inline exactly once
    assert not re.search(r"<script[^>]*\ssrc=", html) and not re.search(r"<link[^>]*href=", html)
    assert html.count('<img src="data:image/png;base64,') == 2
    assert html.count('<source src="data:video/mp4;base64,') == 1
    assert html.count('class="plotly-graph-div"') == 4  # q, tau, com_x_m, heat map


def test_disagreements_highlighted_and_notes_shown(full_run):
    html = build_page(load_run_folder(full_run))
    assert '<tr class="disagree"><td>switch time [ms]</td>' in html
    assert '<tr class="agree"><td>peak knee torque [N m]</td>' in html
    assert html.index("<h3>results <code>sweep.sqlite") < html.index("<h3>meta <code>sweep.sqlite")  # heat-map table first
    assert "1 of 3 agree" in html and "more backlash" in html


def test_metrics_with_units_and_parameters(full_run):
    html = build_page(load_run_folder(full_run))
    assert "<td>peak_torque_nm</td><td>1.23457</td><td>N\u00b7m</td>" in html
    assert "<td>gait.period_s</td><td>0.8</td>" in html and "<h3>trajectory.json</h3>" in html


def test_missing_optional_parts_leave_sections_out(tmp_path, make_run):
    folder = make_run(tmp_path / "r", video=False, experiment=False, sweep=False)
    for name in ("gait.npz", "requirements.csv", "selection.md", "params.json", "trajectory.json", "torque.png", "speed.png"):
        (folder / name).unlink()
    html = build_page(load_run_folder(folder))
    assert [a for a, _ in _sections(html)] == ["metrics"]
    assert "<video" not in html and "PlotlyConfig" not in html


def test_unreadable_optional_files_are_listed(tmp_path):
    (tmp_path / "metrics.json").write_text('{"x": 1}')
    (tmp_path / "broken.sqlite").write_text("not a database at all" * 20)
    (tmp_path / "broken.npz").write_text("nope")
    (tmp_path / "extra.json").write_text("{")
    html = build_page(load_run_folder(tmp_path))
    skipped = re.search(r'<ul class="problems">(.*?)</ul>', html).group(1)
    assert skipped.count("<li>") == 3 and "broken.sqlite: not an SQLite database" in skipped


def test_heatmap_spec_is_used(full_run):
    html = build_page(load_run_folder(full_run), ReportParams(heatmap=HeatmapSpec(x="mass_kg", y="speed_m_s", value="id")))
    assert "min id (feasible rows) over speed_m_s" in html  # y axis speed, x axis mass, colour id


def test_chart_limit_is_a_note_not_a_problem(full_run):
    html = build_page(load_run_folder(full_run), ReportParams(max_charts_per_file=1))
    assert "not plotted (limit 1 charts per file): tau" in html and 'class="problems"' not in html


def test_heatmap_columns_without_a_sweep_database_are_an_error(tmp_path, make_run):
    import pytest

    from bipedlab.exceptions import ConfigError

    folder = make_run(tmp_path / "run", video=False, sweep=False)
    run = load_run_folder(folder)
    build_page(run, ReportParams(heatmap=HeatmapSpec()))  # nothing named: nothing to check
    with pytest.raises(ConfigError, match=r"heat-map x, value given, but .* holds no sweep database"):
        build_page(run, ReportParams(heatmap=HeatmapSpec(x="speed_m_s", value="drive_mass_kg")))


def test_nested_metrics_get_dotted_keys_and_units(tmp_path):
    import json

    (tmp_path / "metrics.json").write_text(json.dumps({"robots": {"theta": {"mass_kg": 47.0, "dof": 25}}, "distance_m": 1.5, "empty": {}}))
    html = build_page(load_run_folder(tmp_path))
    body = html[html.index('id="metrics"'):]
    assert "<td>robots.theta.mass_kg</td>" in body and "<td>robots.theta.dof</td>" in body
    assert re.search(r"<td>robots\.theta\.mass_kg</td><td[^>]*>47</td><td[^>]*>kg</td>", body), body[:2000]
    assert "<td>distance_m</td>" in body and "<td>empty</td>" in body
