"""rnea validate: the per-joint metrics, the HTML report, and the command."""

import base64
import re

import numpy as np
import pytest

from rnea.explain.report import Figure, Section, Table, html_report, markdown_report
from rnea.jobs.validate import MetricsAccumulator, torque_metrics


def _direct(m, p):
    """The metrics straight from their definitions (whole arrays, no streaming)."""
    e = m - p
    ss_tot = ((m - m.mean(axis=0)) ** 2).sum(axis=0)
    return dict(rms=np.sqrt((e ** 2).mean(axis=0)), max=np.abs(e).max(axis=0),
                bias=e.mean(axis=0), r2=1 - (e ** 2).sum(axis=0) / ss_tot,
                nrms=np.sqrt((e ** 2).mean(axis=0)) / np.sqrt((m ** 2).mean(axis=0)))


def test_metrics_match_their_definitions_streamed_in_any_blocks():
    rng = np.random.default_rng(3)
    m = 50.0 + rng.normal(size=(1001, 4)) * [1, 10, 0.1, 100]  # a large mean: cancellation
    p = m + rng.normal(size=m.shape) * 0.3 + 0.2
    want = _direct(m, p)
    whole = torque_metrics(m, p)
    acc = MetricsAccumulator(4)
    for a, b in ((0, 1), (1, 7), (7, 500), (500, 500), (500, 1001)):
        acc.add(m[a:b], p[a:b])
    streamed = acc.result()
    for got in (whole, streamed):
        assert got.rows == 1001
        for k, v in want.items():
            np.testing.assert_allclose(getattr(got, k), v, rtol=1e-9, err_msg=k)


def test_metrics_of_a_perfect_and_of_a_mean_prediction():
    m = np.sin(np.linspace(0, 6, 200))[:, None] * [1.0, 2.0]
    perfect = torque_metrics(m, m)
    assert (perfect.rms == 0).all() and (perfect.r2 == 1).all() and (perfect.nrms == 0).all()
    mean = torque_metrics(m, np.broadcast_to(m.mean(axis=0), m.shape))
    np.testing.assert_allclose(mean.r2, 0.0, atol=1e-12)
    flat = torque_metrics(np.ones((5, 1)), np.zeros((5, 1)))
    assert np.isnan(flat.r2[0]) and flat.nrms[0] == 1.0
    d = flat.as_dict(["j"])
    assert d["joints"][0]["r2"] is None and d["joints"][0]["joint"] == "j"


def _png():
    from rnea.explain.report import png_bytes
    plt = pytest.importorskip("matplotlib.pyplot")
    fig = plt.figure(figsize=(1, 1), dpi=20)
    return png_bytes(fig)


def test_html_report_is_self_contained():
    png = _png()
    page = html_report("A <title>", [
        Section("Figures", ["text & more", ["one", "two"],
                            Table(["joint", "rms"], [["j1", 0.123456], ["j2", float("nan")]],
                                  "per joint"),
                            Figure(png, "a plot")]),
        ("Second", ["x"])])
    assert page.startswith("<!DOCTYPE html>") and "A &lt;title&gt;" in page
    assert "text &amp; more" in page and "<li>two</li>" in page and ">0.1235<" in page
    # Nothing fetched: no http(s) link, no external script or style sheet.
    assert not re.search(r"(src|href)=\"(?!data:)", page)
    assert "http" not in page
    data = re.search(r'src="data:image/png;base64,([^"]+)"', page).group(1)
    assert base64.b64decode(data) == png
    md = markdown_report("T", [Section("S", [Table(["a|b"], [[1]]), Figure(png, "c", "x.png")])])
    assert "| a\\|b |" in md and "![c](x.png)" in md
