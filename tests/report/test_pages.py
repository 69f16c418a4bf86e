"""hymac.pages without a browser: the renderer escapes what it is given, states units,
embeds figures with alt text, links only the data files that exist; the index rule; the
figure conventions (readable log ticks, legends outside the data)."""

from __future__ import annotations

import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

from hymac.pages import (Column, DataFile, Equations, Figure, Finding, Paragraph,  # noqa: E402
                         Report, Section, Table, Verdict)
from hymac.pages.figures import legend_below, plain_number, readable_log_ticks  # noqa: E402
from hymac.pages.index import find_reports, refresh  # noqa: E402
from hymac.pages.render import render, write_report  # noqa: E402
from hymac.pages.templating import fmt_cell  # noqa: E402


def _png(path):
    fig, ax = plt.subplots(figsize=(2, 1.5))
    ax.plot([0, 1], [0, 1])
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def _report(tmp_path, **kw):
    return Report("demo", kw.pop("title", "rig <b>"), reproduce="hymac demo --x '<y>'",
                  config="my rig.toml", **kw)


def test_everything_given_is_escaped_and_the_header_is_there(tmp_path):
    r = _report(tmp_path, verdict=Verdict("a < b & c", "warn", ("<i>d</i>",)),
                findings=[Finding("<script>alert(1)</script>")],
                sections=[Section("<s>", ("<p>text</p>",
                                          Table(("<th>",), [("<td>",)], title="<t>")))])
    html = render(r, tmp_path)
    assert "<script>alert" not in html and "&lt;script&gt;" in html
    assert "<b>" not in html.split("<body>")[1].split("</h1>")[0]
    assert "a &lt; b &amp; c" in html and "&lt;i&gt;d&lt;/i&gt;" in html
    for head in ("hymac", "command", "config", "date"):
        assert f"<dt>{head}</dt>" in html
    assert "my rig.toml" in html and 'content="demo"' in html
    assert "<pre" not in html


def test_tables_state_units_and_format_numbers():
    assert fmt_cell(1.23456789) == "1.235" and fmt_cell(-0.0) == "0"
    assert fmt_cell(None) == "–" and fmt_cell(float("nan")) == "–" and fmt_cell(True) == "yes"
    with pytest.raises(ValueError, match="row 0 has 1 cells for 2 columns"):
        Table(("a", "b"), [(1,)])


def test_a_table_has_its_units_row_and_a_scrolling_container(tmp_path):
    html = render(_report(tmp_path, sections=[Section("s", (
        Table((Column("T", "N m"), "name"), [(1.5, "x")]),))]), tmp_path)
    assert re.search(r"<th scope=\"col\">T<br><span class=\"unit\">\[N m\]</span></th>", html)
    assert '<div class="table-wrap"' in html and '<td class="n">1.5</td><td>x</td>' in html


def test_figures_are_embedded_with_alt_text_and_linked(tmp_path):
    png = _png(tmp_path / "f.png")
    (tmp_path / "f.svg").write_text("<svg xmlns='http://www.w3.org/2000/svg'/>")
    html = render(_report(tmp_path, sections=[Section("s", (
        Figure(png, "the caption", alt="what it shows"),))]), tmp_path)
    img = re.search(r"<img [^>]+>", html).group()
    assert 'src="data:image/png;base64,' in img and 'alt="what it shows"' in img
    assert 'width="200"' in img and 'height="150"' in img     # read from the PNG (100 dpi)
    assert 'href="f.png"' in html and 'href="f.svg"' in html
    assert Figure(png, "caption only").alt_text == "caption only"


def test_only_existing_data_files_are_linked(tmp_path):
    (tmp_path / "a.csv").write_text("x\n1\n")
    html = render(_report(tmp_path, data=[DataFile("a.csv", "numbers"), DataFile("b.csv")]),
                  tmp_path)
    assert 'href="a.csv"' in html and "b.csv" not in html


def test_equations_are_mathml_and_refuse_markup_outside_it():
    e = Equations([("x", "<mi>x</mi><mo>=</mo><mn>1</mn>")])
    assert e.rows == (("x", "<mi>x</mi><mo>=</mo><mn>1</mn>"),)
    with pytest.raises(ValueError):
        Equations([("x", "<script>1</script>")])
    with pytest.raises(TypeError):
        Section("s", (object(),))
    with pytest.raises(ValueError):
        Verdict("x", "great")


def test_the_index_rule(tmp_path):
    root = tmp_path / "hymac-out"
    write_report(_report(tmp_path, title="one"), root / "analyse")
    write_report(_report(tmp_path, title="two"), root / "simulate" / "run")
    # each out folder lists its reports; the common root (named hymac-out) lists all
    assert [r["href"] for r in find_reports(root / "analyse")] == ["report.html"]
    assert {r["href"] for r in find_reports(root)} == {"analyse/report.html",
                                                       "simulate/run/report.html"}
    index = (root / "index.html").read_text()
    assert 'href="analyse/report.html"' in index and 'href="simulate/run/report.html"' in index
    assert (root / "simulate" / "index.html").is_file() is False   # not a root: untouched
    # a folder that is neither called hymac-out nor holds a hymac index is never written
    other = tmp_path / "results"
    write_report(_report(tmp_path), other / "a")
    assert not (other / "index.html").exists() and (other / "a" / "index.html").is_file()
    # ... until it holds one: then it is a root too
    refresh(other)
    write_report(_report(tmp_path, title="three"), other / "b")
    assert 'href="b/report.html"' in (other / "index.html").read_text()
    # an index is never listed as a report, a foreign HTML file neither
    (root / "notes.html").write_text("<html><body>mine</body></html>")
    assert "notes.html" not in {r["href"] for r in find_reports(root)}


def test_plain_log_ticks():
    assert [plain_number(v) for v in (0.02, 5.0, 60.0, 2000.0, 1e6)] == \
        ["0.02", "5", "60", "2000", "1e+06"]
    fig, ax = plt.subplots()
    ax.bar([0, 1], [3.0, 9.0])
    ax.set_yscale("log")
    ax.set_ylim(2.5, 10.0)
    readable_log_ticks(ax)
    fig.canvas.draw()
    labels = [t.get_text() for t in ax.get_yticklabels() if t.get_text()]
    assert labels and all(re.fullmatch(r"\d+(\.\d+)?", s) for s in labels), labels
    assert "×" not in "".join(labels) and "10^" not in "".join(labels)
    plt.close(fig)


def test_a_log_axis_spanning_less_than_a_factor_two_gets_at_least_three_labels():
    # 85 .. 150 holds only 90 and 100 of the 1..9 x 10^k ticks: linear steps instead
    fig, ax = plt.subplots()
    ax.semilogy([1, 2, 3], [150.0, 120.0, 85.0])
    ax.set_ylim(85.0, 150.0)
    readable_log_ticks(ax)
    fig.canvas.draw()
    labels = [t.get_text() for t in ax.get_yticklabels() if t.get_text()]
    assert len(labels) >= 3, labels
    assert all(85.0 <= float(s) <= 150.0 for s in labels), labels
    plt.close(fig)
    # 13 .. 85 holds 20 and 50: the 1-2-5 labels stay (linear steps only below three of
    # the 1..9 x 10^k ticks)
    fig, ax = plt.subplots()
    ax.semilogy([1, 2], [13.0, 85.0])
    ax.set_ylim(13.0, 85.0)
    readable_log_ticks(ax)
    fig.canvas.draw()
    shown = [t.get_text() for t in ax.get_yticklabels()
             if t.get_text() and 13.0 <= t.get_position()[1] <= 85.0]
    assert shown == ["20", "50"]
    plt.close(fig)


def test_the_legend_is_outside_the_axes():
    fig, axes = plt.subplots(1, 2)
    for ax in axes:
        ax.plot([0, 1], [0, 1], label="a")
        ax.plot([0, 1], [1, 0], label="b")
    leg = legend_below(fig, axes)
    fig.tight_layout(rect=(0, 0.12, 1, 1))
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    box = leg.get_window_extent(r)
    assert [t.get_text() for t in leg.get_texts()] == ["a", "b"]     # one entry per label
    for ax in axes:
        assert box.y1 <= ax.get_window_extent(r).y0 + 1              # below every axes
    plt.close(fig)
