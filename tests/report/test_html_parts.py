from hypothesis import given
from hypothesis import strategies as st

from bipedlab.report.html_parts import esc, flatten, format_value, is_number, key_value_table, section, slug, table


def test_format_value():
    assert format_value(None) == "\u2014"
    assert format_value(True) == "yes" and format_value(False) == "no"
    assert format_value(1.23456789) == "1.23457"
    assert format_value(float("nan")) == "nan"
    assert format_value([1, 2.5]) == "[1, 2.5]"
    assert format_value(list(range(20))) == "[20 values]"
    assert format_value("RE 25") == "RE 25"


def test_is_number():
    assert is_number(1) and is_number(2.5) and is_number("-1e-3") and is_number(" 4.2 ")
    assert not is_number(True) and not is_number("RE 25") and not is_number(None)


def test_numeric_columns_are_right_aligned():
    html = table(("motor", "mass_kg"), [("RE 25", 0.13), ("RE-max 17", "0.026")])
    assert '<th class="num">mass_kg</th>' in html and "<th>motor</th>" in html
    assert '<td class="num">0.13</td>' in html and "<td>RE 25</td>" in html


def test_row_classes_and_no_alignment():
    html = table(("a",), [(1,), (2,)], row_classes=["agree", "disagree"], align_numbers=False)
    assert '<tr class="disagree">' in html and 'class="num"' not in html


def test_flatten_nested_dicts():
    assert flatten({"gait": {"period_s": 0.8, "x": {"y": 1}}, "robot": "theta", "empty": {}}) == [
        ("gait.period_s", 0.8), ("gait.x.y", 1), ("robot", "theta"), ("empty", {})
    ]
    assert flatten([1, 2]) == [("value", [1, 2])]


def test_section_and_slug():
    assert slug("Thesis says / we measured") == "thesis-says-we-measured"
    html = section("Metrics", "<p>x</p>", subtitle="a<b")
    assert html.startswith('<section class="card" id="metrics"><h2>Metrics</h2>') and "a&lt;b" in html


@given(st.text())
def test_cell_text_is_always_escaped(text):
    html = table((text,), [(text,)]) + key_value_table({text: text})
    assert "<script" not in html.replace("&lt;script", "")
    assert esc(text).count("<") == 0
