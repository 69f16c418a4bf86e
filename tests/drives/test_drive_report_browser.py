"""The drive sizing report's tables fit the page at 800-1600 px in a real browser (the
session's headless chromium, tests/conftest.py): none scrolls sideways inside its
container (the report tests of tests/report allow a table to scroll; these tables must not,
so that a reader sees every column of the choice and its margins at once)."""

import pytest

from hymac.cli import main

WIDTHS = (800, 1200, 1400, 1600)

_SCROLLING = """() => Array.from(document.querySelectorAll('.table-wrap'))
  .filter(d => d.scrollWidth > d.clientWidth + 1)
  .map(d => [d.closest('section').querySelector('h2').textContent, d.scrollWidth,
             d.clientWidth])"""


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("size-report")
    assert main(["size", "--catalogue", "drives-example.toml", "--motion", "rr",
                 "--no-figures", "-q", "--out", str(out)]) == 0
    return out / "report.html"


def test_no_table_of_the_drive_sizing_report_scrolls(browser, report):
    page = browser.new_page(viewport={"width": WIDTHS[0], "height": 900})
    try:
        page.goto(report.as_uri())
        page.wait_for_load_state("load")
        headings = page.evaluate("() => Array.from(document.querySelectorAll('h2'))"
                                 ".map(h => h.textContent)")
        assert "Servo and gearbox" in headings
        for width in WIDTHS:
            page.set_viewport_size({"width": width, "height": 900})
            assert page.evaluate(_SCROLLING) == [], width
    finally:
        page.close()
