"""Time series (``*.npz``, or JSON with a ``t`` list) as interactive line charts."""

from __future__ import annotations

import math
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import plotly.graph_objects as go

from bipedlab.report.html_parts import is_number
from bipedlab.report.params import ReportParams

#: Array names taken as the time axis, in order of preference.
TIME_KEYS = ("t", "time", "t_s", "time_s")
#: Array names whose strings label the columns of every other 2-D array.
GENERIC_LABEL_KEYS = ("names", "labels", "joint_names", "columns")


@dataclass(frozen=True)
class SeriesCharts:
    """What a set of arrays turns into.

    Attributes:
        figures: ``(title, figure)`` per plotted array.
        scalars: 0-d / single-value arrays, by name (shown as a table).
        skipped: why arrays could not be plotted (e.g. length differs from ``t``).
        omitted: charts left out by ``max_charts_per_file``.
    """

    figures: tuple[tuple[str, go.Figure], ...] = ()
    scalars: dict[str, Any] = field(default_factory=dict)
    skipped: tuple[str, ...] = ()
    omitted: tuple[str, ...] = ()


def _labels(name: str, shape: tuple[int, ...], labels: Mapping[str, np.ndarray]) -> list[str]:
    width = int(np.prod(shape[1:], dtype=int))
    for key in (f"{name}_names", f"{name}_labels", *GENERIC_LABEL_KEYS):
        names = labels.get(key)
        if names is not None and names.ndim == 1 and len(names) == width:
            return [str(n) for n in names]
    if width == 1:
        return [name]
    index = np.unravel_index(np.arange(width), shape[1:])
    return [f"{name}[{','.join(str(int(i[k])) for i in index)}]" for k in range(width)]


def _time_key(name: str, times: Mapping[str, np.ndarray], default: str | None) -> str | None:
    """The time axis of array ``name``: ``<prefix>_t`` for ``<prefix>_...`` (longest prefix), else ``default``."""
    own = [k for k in times if k not in TIME_KEYS and name.startswith(k.rsplit("_", 1)[0] + "_")]
    return max(own, key=len) if own else default


def _time_arrays(numeric: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """1-D arrays named like a time axis: ``t``, ``time``, ... or ``<prefix>_t`` / ``<prefix>_time``."""
    return {
        k: v for k, v in numeric.items()
        if v.ndim == 1 and v.size > 1 and (k in TIME_KEYS or any(k.endswith("_" + t) for t in TIME_KEYS))
    }


def _chart(name: str, x: np.ndarray, y: np.ndarray, x_title: str, labels: list[str], params: ReportParams) -> go.Figure:
    stride = max(1, math.ceil(len(x) / params.max_points))
    fig = go.Figure()
    for i in range(min(y.shape[1], params.max_traces)):
        fig.add_trace(go.Scatter(x=x[::stride], y=y[::stride, i], mode="lines", name=labels[i], line=dict(width=1.5)))
    shown = f" (first {params.max_traces} of {y.shape[1]} columns)" if y.shape[1] > params.max_traces else ""
    fig.update_layout(title=dict(text=f"{name}{shown}", font=dict(size=14)), xaxis_title=x_title, yaxis_title=name, hovermode="x unified")
    return fig


def series_charts(arrays: Mapping[str, np.ndarray], params: ReportParams) -> SeriesCharts:
    """Charts of every numeric array against its time axis (else the sample index).

    The time axis of ``case0_q`` is ``case0_t`` when there is one, else ``t``
    (or ``time``, ``t_s``, ``time_s``); time arrays themselves are not plotted.

    Args:
        arrays: arrays by name; time along axis 0. String arrays are used as
            column labels (``q_names`` labels ``q``; ``names`` labels any array
            of matching width).
        params: caps on charts, traces per chart and points per trace.
    """
    arrays = {k: np.asarray(v) for k, v in arrays.items()}
    labels = {k: v for k, v in arrays.items() if v.dtype.kind in "US"}
    numeric = {k: v for k, v in arrays.items() if v.dtype.kind in "biuf"}
    times = _time_arrays(numeric)
    default = next((k for k in TIME_KEYS if k in times), None)
    charts: list[_Chart] = []
    scalars: dict[str, Any] = {}
    skipped: list[str] = []
    for name, value in numeric.items():
        if name in times:
            continue
        if value.size == 1:
            scalars[name] = value.reshape(()).item()
            continue
        time_key = _time_key(name, times, default)
        if value.ndim == 0 or (time_key is not None and value.shape[0] != len(numeric[time_key])):
            skipped.append(f"{name}: shape {value.shape} does not match {time_key or 't'}")
            continue
        y = value.reshape(value.shape[0], -1).astype(float)
        charts.append(_Chart(name, time_key, y, _labels(name, value.shape, labels)))
    figures, omitted = [], []
    for chart in _grouped(charts):
        if len(figures) >= params.max_charts_per_file:
            omitted.append(chart.title)
            continue
        x = numeric[chart.time_key].astype(float) if chart.time_key else np.arange(chart.y.shape[0], dtype=float)
        x_title = "t [s]" if chart.time_key else "sample"
        figures.append((chart.title, _chart(chart.title, x, chart.y, x_title, chart.labels, params)))
    return SeriesCharts(tuple(figures), scalars, tuple(skipped), tuple(omitted))


@dataclass(frozen=True)
class _Chart:
    title: str
    time_key: str | None
    y: np.ndarray
    labels: list[str]


def _group_key(chart: _Chart) -> tuple[str, str | None] | None:
    """1-D series named ``<stem>_<short or numeric tag>`` share a chart (``com_kappa_sr_1e-06``, ``com_sigma_m``)."""
    if chart.y.shape[1] != 1 or "_" not in chart.title:
        return None
    stem, tag = chart.title.rsplit("_", 1)
    return (stem, chart.time_key) if stem and (len(tag) <= 2 or is_number(tag)) else None


def _grouped(charts: list[_Chart]) -> list[_Chart]:
    """Charts with the 1-D series of one stem merged (in first-appearance order)."""
    members: dict[tuple[str, str | None], list[_Chart]] = {}
    for chart in charts:
        key = _group_key(chart)
        if key is not None:
            members.setdefault(key, []).append(chart)
    out, done = [], set()
    for chart in charts:
        key = _group_key(chart)
        if key is None or len(members[key]) < 2:
            out.append(chart)
        elif key not in done:
            done.add(key)
            group = members[key]
            out.append(_Chart(f"{key[0]}_*", key[1], np.hstack([c.y for c in group]), [c.title for c in group]))
    return out


def npz_charts(path: Path, params: ReportParams, *, leave_out: tuple[str, ...] = ()) -> SeriesCharts:
    """:func:`series_charts` of an ``*.npz`` file (object arrays are not loaded), without the arrays named in ``leave_out``.

    An unreadable file gives empty charts with the reason in ``skipped``.
    """
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files if k not in leave_out}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        return SeriesCharts(skipped=(f"{path.name}: not readable ({exc})",))
    return series_charts(arrays, params)


def json_series(data: Any) -> dict[str, np.ndarray] | None:
    """The numeric lists of a JSON object that has a ``t`` list, as arrays of ``t``'s length.

    Returns ``None`` when ``data`` does not look like a time series (e.g. a
    ``trajectory.json`` with ``t``, ``q``, ``tau`` gives those three arrays).
    """
    if not isinstance(data, Mapping):
        return None
    time_key = next((k for k in TIME_KEYS if isinstance(data.get(k), list) and len(data[k]) > 1), None)
    if time_key is None:
        return None
    arrays: dict[str, np.ndarray] = {}
    for key, value in data.items():
        if not isinstance(value, list) or len(value) != len(data[time_key]):
            continue
        try:
            array = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            continue
        arrays[key] = array
    return arrays if len(arrays) > 1 else None
