"""``write_analysis``: figures as PNG by default and SVG on request, each drawn once per
file, the same images from the worker pool as from one process, and neither matplotlib nor
numba when no figure is wanted (issue "One front door", item 2)."""

import subprocess
import sys

import pytest

from hymac.analysis.analyse import analyse
from hymac.config import load_rig
from hymac.report import analysis_report


@pytest.fixture(scope="module")
def result():
    rig = load_rig()
    return analyse(rig, ["rr"], arrangements=["programmable", "hybrid"])


def _count_draws(monkeypatch):
    from matplotlib.figure import Figure
    calls = []
    real = Figure.draw

    def draw(self, renderer):
        calls.append(type(renderer).__name__)
        return real(self, renderer)
    monkeypatch.setattr(Figure, "draw", draw)
    return calls


def test_png_by_default_each_figure_drawn_once(result, tmp_path, monkeypatch):
    draws = _count_draws(monkeypatch)
    written = analysis_report.write_analysis(result, tmp_path, workers=1)
    n = len(analysis_report.figure_jobs(result))
    pngs = sorted((tmp_path / "figures").glob("*.png"))
    assert len(pngs) == n == len(written["figures"]) and not list(tmp_path.rglob("*.svg"))
    # the layout is measured without drawing; the file is the one drawing
    assert len(draws) == n and set(draws) == {"CachingRenderer"}     # Agg, text cached
    html = (tmp_path / "report.html").read_text()
    assert html.count("<img") == n and ".svg" not in html


def test_svg_on_request_and_a_stale_svg_is_removed(result, tmp_path, monkeypatch):
    analysis_report.write_analysis(result, tmp_path, workers=1, formats=("png", "svg"))
    n = len(analysis_report.figure_jobs(result))
    svgs = list((tmp_path / "figures").glob("*.svg"))
    assert len(svgs) == n and all("<svg" in p.read_text()[:2000] for p in svgs)
    assert "rr-servo.svg" in (tmp_path / "report.html").read_text()
    draws = _count_draws(monkeypatch)
    analysis_report.write_analysis(result, tmp_path, workers=1)          # PNG only again
    # the stale SVGs go; the PNGs, drawn from the same data, are kept (test_figure_cache)
    assert not list(tmp_path.rglob("*.svg")) and len(draws) == 0
    analysis_report.write_analysis(result, tmp_path, workers=1, reuse_figures=False)
    assert len(draws) == n
    with pytest.raises(ValueError, match="pdf"):
        analysis_report.write_analysis(result, tmp_path, workers=1, formats=("pdf",))


def test_the_pools_draw_the_same_pixels_as_one_process(result, tmp_path):
    from PIL import Image, ImageChops
    one, forked, early = tmp_path / "one", tmp_path / "forked", tmp_path / "early"
    analysis_report.write_analysis(result, one, workers=1)
    analysis_report.write_analysis(result, forked, workers=2)       # forked after the analysis
    pool = analysis_report.start_figure_pool(2)                     # forked before it
    assert pool is not None
    with pool:
        analysis_report.write_analysis(result, early, pool=pool)
    for out in (forked, early):
        for p in sorted((one / "figures").glob("*.png")):
            a, b = Image.open(p), Image.open(out / "figures" / p.name)
            assert a.size == b.size and ImageChops.difference(a, b).getbbox() is None, p.name
        assert (one / "summary.json").read_bytes() == (out / "summary.json").read_bytes()
        assert sorted(q.name for q in out.iterdir()) == sorted(q.name for q in one.iterdir())
    assert analysis_report.start_figure_pool(1) is None


def test_no_figures_imports_neither_matplotlib_nor_numba(tmp_path):
    probe = ("import sys; from hymac.cli import main; "
             f"main(['analyse', '--motion', 'rr', '--no-figures', '-q', '--out', {str(tmp_path)!r}]); "
             "print('HEAVY:' + ','.join(sorted({m.split('.')[0] for m in sys.modules} "
             "& {'matplotlib', 'numba', 'scipy', 'sympy', 'dask', 'pyarrow'})))")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert out.stdout.strip().splitlines()[-1] == "HEAVY:"
    assert (tmp_path / "summary.json").is_file()
    # the report is written all the same, saying that its figures were skipped, and listed
    html = (tmp_path / "report.html").read_text()
    assert "Figures were skipped (--no-figures)" in html and "<img" not in html
    assert "Servo requirements" in html or "servo" in html.lower()
    assert 'href="report.html"' in (tmp_path / "index.html").read_text()


def test_motion_no_figures_writes_its_report_too(tmp_path):
    probe = ("import sys; from hymac.cli import main; "
             f"s = main(['motion', '--motion', 'rr', '--no-figures', '-q', '--out', {str(tmp_path)!r}]); "
             "print('STATUS', s, 'matplotlib' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert out.stdout.strip().splitlines()[-1] == "STATUS 0 False"
    html = (tmp_path / "report.html").read_text()
    assert "Figures were skipped (--no-figures)" in html and "<img" not in html
    assert 'href="report.html"' in (tmp_path / "index.html").read_text()


def test_the_command_draws_in_workers_forked_before_the_analysis(tmp_path):
    # the parent only analyses, writes the data and the page: matplotlib is the workers'
    probe = ("import sys; from hymac.cli import main; "
             f"s = main(['analyse', '--motion', 'rr', '--arrangements', 'hybrid', '-q', '--out', {str(tmp_path)!r}]); "
             "print('STATUS', s, 'matplotlib' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert out.stdout.strip().splitlines()[-1] == "STATUS 0 False"
    names = {p.name for p in (tmp_path / "figures").iterdir()}
    assert {"rr-servo.png", "rr-torque-speed.png", "comparison.png"} <= names
    assert not any(n.endswith(".svg") for n in names)
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".figures-input")]
    assert (tmp_path / "report.html").read_text().count("<img") == len(names)


def test_the_page_is_written_after_the_data_by_a_child_and_its_errors_surface_here(tmp_path):
    import os
    data, page = tmp_path / "data.csv", tmp_path / "report.html"

    def write_data():
        data.write_text("t\n0\n")

    def write_page():
        assert data.is_file()                          # the page comes after the data
        page.write_text(str(os.getpid()))
        return page
    assert analysis_report._data_then_page(write_data, write_page, page) == page
    assert page.read_text() != str(os.getpid())        # written by the forked child

    def broken_page():
        raise ValueError("no page")
    page.unlink()
    with pytest.raises(ValueError, match="no page"):   # the child failed: retried here
        analysis_report._data_then_page(write_data, broken_page, page)
