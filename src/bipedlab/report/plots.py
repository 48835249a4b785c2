"""Plotly figures in the page: the library's JavaScript inline once, no CDN."""

from __future__ import annotations

import plotly.graph_objects as go
import plotly.io as pio

#: Shared look of every interactive chart.
LAYOUT = dict(
    template="plotly_white",
    height=360,
    margin=dict(l=60, r=10, t=44, b=46),
    legend=dict(orientation="v", x=1.01, y=1.0, yanchor="top", font=dict(size=10)),
    font=dict(family="system-ui, -apple-system, Segoe UI, Roboto, sans-serif", size=12),
)


class PlotlyEmbedder:
    """Turns figures into HTML fragments; the first one carries plotly.js.

    Every page needs one embedder, so plotly's JavaScript appears exactly once
    and the page works offline.
    """

    def __init__(self) -> None:
        self.count = 0

    def __call__(self, fig: go.Figure) -> str:
        """The figure as a ``<div>`` (plus plotly.js inline for the first figure)."""
        fig.update_layout(**LAYOUT)
        fragment = pio.to_html(
            fig,
            full_html=False,
            include_plotlyjs=self.count == 0,
            config={"displaylogo": False, "responsive": True},
            div_id=f"plot-{self.count}",
        )
        self.count += 1
        return f'<div class="plot">{fragment}</div>'
