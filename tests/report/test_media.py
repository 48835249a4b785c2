import base64

from bipedlab.report.media import caption, data_uri, image_html, video_html


def test_data_uri_round_trips(full_run):
    uri = data_uri(full_run / "torque.png")
    head, payload = uri.split(",", 1)
    assert head == "data:image/png;base64"
    assert base64.b64decode(payload) == (full_run / "torque.png").read_bytes()


def test_image_figure(full_run):
    html = image_html(full_run / "torque.png")
    assert html.startswith('<figure class="figure"><img src="data:image/png;base64,')
    assert "<code>torque.png</code>" in html


def test_video_embedded_below_the_limit(full_run):
    html = video_html(full_run / "walk.mp4", embed_max_bytes=10**8)
    assert '<source src="data:video/mp4;base64,' in html and "embedded" in html


def test_video_linked_above_the_limit(full_run):
    html = video_html(full_run / "walk.mp4", embed_max_bytes=10)
    assert '<source src="walk.mp4"' in html and "linked" in html and "base64" not in html


def test_caption():
    from pathlib import Path

    assert caption(Path("knee_torque-trace.png")) == "knee torque trace"
