"""What can be tuned about a report page: :class:`ReportParams`, :class:`HeatmapSpec`."""

from __future__ import annotations

import enum
from dataclasses import dataclass

from bipedlab.exceptions import ConfigError


class Aggregate(enum.Enum):
    """How sweep rows that share a grid cell are combined into one heat-map value."""

    MIN = "min"
    MAX = "max"
    MEAN = "mean"


@dataclass(frozen=True, kw_only=True)
class HeatmapSpec:
    """Which columns of a sweep table make the heat map.

    Any field left ``None`` is autodetected (see :func:`bipedlab.report.sweep.detect_heatmap`).

    Attributes:
        table: SQLite table name.
        x: column on the horizontal axis (a grid parameter, e.g. ``speed_m_s``).
        y: column on the vertical axis (a grid parameter, e.g. ``mass_kg``).
        value: column shown as colour (e.g. ``drive_mass_kg``).
        aggregate: how rows sharing an (x, y) cell are combined; ``MIN`` gives
            e.g. the *lightest* drive mass of a cell.
        feasible: 0/1 column; rows with 0 are left out (``None``: autodetect a
            column named ``feasible`` / ``is_feasible`` / ``ok``).
    """

    table: str | None = None
    x: str | None = None
    y: str | None = None
    value: str | None = None
    aggregate: Aggregate = Aggregate.MIN
    feasible: str | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.aggregate, Aggregate):
            raise ConfigError(
                f"heat-map aggregate must be one of {', '.join(a.value for a in Aggregate)}, got {self.aggregate!r}",
                field="aggregate",
            )
        given = [c for c in (self.x, self.y) if c is not None]
        if len(given) == 2 and given[0] == given[1]:
            raise ConfigError(f"heat-map x and y must be different columns, both are {self.x!r}", field="y")


@dataclass(frozen=True, kw_only=True)
class ReportParams:
    """Limits that keep a page readable and its size sane.

    Attributes:
        video_embed_max_bytes: videos up to this size [bytes] are embedded as a
            data URI; larger ones are linked relatively (the page then needs
            the video file next to it).
        max_traces: most traces in one time-series chart (columns beyond are dropped).
        max_charts_per_file: most charts made from one ``*.npz`` file.
        max_points: time-series traces longer than this are decimated [samples].
        max_table_rows: most rows rendered for one CSV or SQLite table.
        heatmap: which sweep columns to plot; ``None`` autodetects everything.
        page_max_bytes: videos are embedded only while the page stays within this size
            [bytes] (20 MB: a 12-step walk's page with its replay); one that would pass it is
            linked, like a video over ``video_embed_max_bytes``.
        replay_expected: the page must show a 3D replay (``bipedlab replay``): a folder
            without a replay file gets a message in place of the viewer.
    """

    video_embed_max_bytes: int = 50 * 1024 * 1024
    max_traces: int = 24
    max_charts_per_file: int = 32
    max_points: int = 4000
    max_table_rows: int = 200
    heatmap: HeatmapSpec | None = None
    page_max_bytes: int = 20 * 1024 * 1024
    replay_expected: bool = False

    def __post_init__(self) -> None:
        for name in ("video_embed_max_bytes", "page_max_bytes", "max_traces", "max_charts_per_file", "max_points", "max_table_rows"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise ConfigError(f"report parameter {name} must be a positive integer, got {value!r}", field=name)
