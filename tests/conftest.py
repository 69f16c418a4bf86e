"""Test-suite settings, and the one headless browser of every browser test.

Property-based tests (hypothesis) draw fresh examples on every developer run; under CI
(``CI`` set in the environment, as ``.ci/run`` has it) they are derandomised, so a CI run
is reproducible and its duration does not depend on the luck of the draw.
"""

import os
import shutil
from pathlib import Path

import pytest
from hypothesis import settings

settings.register_profile("ci", derandomize=True, deadline=None, print_blob=True)
settings.register_profile("dev", deadline=None)
settings.load_profile("ci" if os.environ.get("CI") else "dev")


#: Debian's chromium (``make test`` installs it), driven headless by Playwright.
CHROMIUM = os.environ.get("HYMAC_CHROMIUM", "/usr/bin/chromium")
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update",
                 "--disable-sync"]


@pytest.fixture(scope="session")
def browser():
    """One chromium for the whole session (the designer's and the reports' tests): two
    Playwright sync sessions cannot live in one process.  The tests FAIL (never skip) when
    chromium or Playwright is missing: ``make test`` installs both (``apt-get install -y
    chromium``; ``pip install playwright``, never ``playwright install``: no browser is
    downloaded)."""
    if not (Path(CHROMIUM).is_file() or shutil.which(CHROMIUM)):
        pytest.fail(f"chromium not found at {CHROMIUM}: the browser tests need Debian's "
                    "chromium (apt-get install -y chromium) or HYMAC_CHROMIUM=/path/to/chromium",
                    pytrace=False)
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.fail("playwright is not installed: pip install 'hymac[test]' (do not run "
                    "'playwright install'; the tests use the system chromium)", pytrace=False)
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        yield b
        b.close()


#: The smallest sweep and optimisation studies (two designs; three SLSQP iterations), for
#: the tests that run ``hymac sweep`` / ``hymac optimise`` only to look at their outputs.
SMALL_SWEEP = """
[study]
name = "small-sweep"
motion = "rr"
points = 90
chunk_size = 4
[[parameter]]
field = "differential.basic_ratio"
values = [0.7, 0.75]
"""

SMALL_OPTIMISE = """
[study]
name = "small-opt"
motion = "rr"
points = 90
[[parameter]]
field = "differential.basic_ratio"
low = 0.6
high = 0.9
[optimise]
objective = "servo_peak_power_W"
method = "slsqp"
maxiter = 3
"""


@pytest.fixture
def small_studies(tmp_path):
    """``(sweep, optimise)``: :data:`SMALL_SWEEP` and :data:`SMALL_OPTIMISE` written as
    ``s.toml`` and ``o.toml`` into ``tmp_path``."""
    (tmp_path / "s.toml").write_text(SMALL_SWEEP)
    (tmp_path / "o.toml").write_text(SMALL_OPTIMISE)
    return tmp_path / "s.toml", tmp_path / "o.toml"


@pytest.fixture(scope="session")
def validator():
    """A validator of the one summary schema every command's ``summary.json`` follows
    (``hymac/results/summary.schema.json``; the test is skipped without jsonschema)."""
    jsonschema = pytest.importorskip("jsonschema")
    from hymac.results.figures import summary_schema

    schema = summary_schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


@pytest.fixture(autouse=True)
def _mpmath_digits():
    """Every test leaves mpmath's working precision as it found it: a test that set
    ``mp.dps`` lower for itself would lower the 80-digit references of the tests after it
    (a 40-digit setting did: the dead-centre references failed by 1e-6 relative)."""
    import mpmath
    dps = mpmath.mp.dps
    yield
    mpmath.mp.dps = dps
