from bipedlab.report.tables import csv_html, markdown_html


def test_csv_table(full_run):
    html = csv_html(full_run / "requirements.csv", max_rows=100)
    assert '<th class="num">peak_torque_nm</th>' in html and "<td>knee</td>" in html
    assert html.count("<tr>") == 3


def test_csv_semicolons_ragged_rows_and_row_cap(tmp_path):
    path = tmp_path / "ranking.csv"
    path.write_text("motor;mass_kg\n" + "".join(f"m{i};{i}\n" for i in range(10)) + "short\n")
    html = csv_html(path, max_rows=4)
    assert html.count("<tr>") == 5 and "first 4 of 11 rows" in html
    assert "<td>m0</td>" in html


def test_empty_csv(tmp_path):
    (tmp_path / "e.csv").write_text("")
    assert "is empty" in csv_html(tmp_path / "e.csv", max_rows=5)


def test_markdown_table_and_escaping(tmp_path):
    path = tmp_path / "selection.md"
    path.write_text("| rank | motor |\n| --- | --- |\n| 1 | RE 25 |\n\n<script>alert(1)</script>\n")
    html = markdown_html(path)
    assert '<table class="data">' in html and "<td>RE 25</td>" in html
    assert "<script>" not in html and "&lt;script&gt;" in html
