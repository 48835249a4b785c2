import pytest

from bipedlab.exceptions import ConfigError
from bipedlab.report import Aggregate, HeatmapSpec, ReportParams


@pytest.mark.parametrize("field, value", [("max_traces", 0), ("max_points", -5), ("max_table_rows", 2.5), ("video_embed_max_bytes", True)])
def test_report_params_must_be_positive_integers(field, value):
    with pytest.raises(ConfigError, match=f"{field} must be a positive integer") as info:
        ReportParams(**{field: value})
    assert info.value.field == field


def test_heatmap_spec_validation():
    with pytest.raises(ConfigError, match="aggregate must be one of min, max, mean"):
        HeatmapSpec(aggregate="min")
    with pytest.raises(ConfigError, match="x and y must be different"):
        HeatmapSpec(x="mass_kg", y="mass_kg")
    assert HeatmapSpec(aggregate=Aggregate.MEAN).aggregate is Aggregate.MEAN
