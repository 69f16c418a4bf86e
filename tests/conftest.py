"""Test-suite settings.

Property-based tests (hypothesis) draw fresh examples on every developer run; under CI
(``CI`` set in the environment, as ``.ci/run`` has it) they are derandomised, so a CI run
is reproducible and its duration does not depend on the luck of the draw.
"""

import os

from hypothesis import settings

settings.register_profile("ci", derandomize=True, deadline=None, print_blob=True)
settings.register_profile("dev", deadline=None)
settings.load_profile("ci" if os.environ.get("CI") else "dev")
