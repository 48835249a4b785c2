import bipedlab.report as report


def test_public_api_imports():
    for name in report.__all__:
        assert getattr(report, name) is not None, name
    assert report.write_report.__module__ == "bipedlab.report.write_report"
