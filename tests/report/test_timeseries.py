import numpy as np
import pytest

from bipedlab.report import ReportParams
from bipedlab.report.timeseries import json_series, npz_charts, series_charts


def test_npz_arrays_against_t_with_labels(full_run):
    charts = npz_charts(full_run / "gait.npz", ReportParams())
    titles = [title for title, _ in charts.figures]
    assert titles == ["q", "tau"]
    q = dict(charts.figures)["q"]
    assert [tr.name for tr in q.data] == [f"joint{k}" for k in range(6)]
    assert q.layout.xaxis.title.text == "t [s]"
    t = np.linspace(0.0, 3.0, 300)
    np.testing.assert_allclose(q.data[2].x, t)
    np.testing.assert_allclose(q.data[2].y, np.sin(3 * t))
    assert charts.scalars == {"energy_j": pytest.approx(3.5)}


def test_caps_traces_charts_and_points():
    t = np.linspace(0, 1, 1000)
    arrays = {"t": t, **{f"a{i}": np.ones((1000, 20)) for i in range(5)}}
    charts = series_charts(arrays, ReportParams(max_traces=3, max_charts_per_file=2, max_points=100))
    assert len(charts.figures) == 2
    fig = charts.figures[0][1]
    assert len(fig.data) == 3 and len(fig.data[0].x) == 100
    assert "first 3 of 20 columns" in fig.layout.title.text
    assert charts.omitted == ("a2", "a3", "a4") and charts.skipped == ()


def test_without_t_plots_against_sample_index_and_skips_mismatch():
    charts = series_charts({"x": np.arange(5.0)}, ReportParams())
    assert charts.figures[0][1].layout.xaxis.title.text == "sample"
    charts = series_charts({"t": np.arange(5.0), "x": np.arange(7.0), "img": np.zeros((5, 2, 2))}, ReportParams())
    assert [t for t, _ in charts.figures] == ["img"] and len(charts.figures[0][1].data) == 4
    assert charts.skipped == ("x: shape (7,) does not match t",)


def test_unreadable_npz(tmp_path):
    (tmp_path / "bad.npz").write_bytes(b"not a zip")
    charts = npz_charts(tmp_path / "bad.npz", ReportParams())
    assert charts.figures == () and "not readable" in charts.skipped[0]


def test_json_series():
    arrays = json_series({"t": [0, 1, 2], "x": [1, None, 3], "label": "a", "short": [1]})
    assert set(arrays) == {"t", "x"} and np.isnan(arrays["x"][1])
    assert json_series({"robot": "theta"}) is None
    assert json_series([1, 2]) is None
    assert json_series({"t": [0, 1], "names": ["a", "b"]}) is None


def test_prefixed_time_axes_and_nd_labels():
    t0, t1 = np.linspace(0, 1, 10), np.linspace(0, 2, 20)
    arrays = {"case0_t": t0, "case0_points": np.zeros((10, 2, 2)), "case1_t": t1, "case1_points": np.ones((20, 3)), "t": t0, "x": t0}
    charts = dict(series_charts(arrays, ReportParams()).figures)
    assert set(charts) == {"case0_points", "case1_points", "x"}
    np.testing.assert_allclose(charts["case1_points"].data[0].x, t1)
    assert [tr.name for tr in charts["case0_points"].data] == ["case0_points[0,0]", "case0_points[0,1]", "case0_points[1,0]", "case0_points[1,1]"]
    np.testing.assert_allclose(charts["x"].data[0].x, t0)


def test_one_d_series_of_one_stem_share_a_chart():
    t = np.linspace(0, 1, 5)
    arrays = {"t": t, "kappa_sr_0": t, "kappa_sr_1e-06": 2 * t, "sigma_1": t, "sigma_m": t, "kappa": t, "delta": t, "q_x": np.ones((5, 2))}
    charts = dict(series_charts(arrays, ReportParams()).figures)
    assert list(charts) == ["kappa_sr_*", "sigma_*", "kappa", "delta", "q_x"]
    assert [tr.name for tr in charts["kappa_sr_*"].data] == ["kappa_sr_0", "kappa_sr_1e-06"]
    np.testing.assert_allclose(charts["kappa_sr_*"].data[1].y, 2 * t)
