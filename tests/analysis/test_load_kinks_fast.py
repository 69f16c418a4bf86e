"""load_kinks bisects every crossing at once and stops when a halving changes no bracket:
the times are those of the former loop (each breakpoint on its own, 60 halvings), to the
bit (a halving is a function of the bracket alone: once it leaves every bracket as it
was, so would every later one)."""

from pathlib import Path

import numpy as np
import pytest

from hymac.analysis.extremes import load_kinks
from hymac.config import load_rig
from hymac.config_two_input import load_two_input

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _former(load, t_s, x_s, profile):
    """The former load_kinks (one breakpoint at a time, always 60 halvings)."""
    t_next = np.append(t_s[1:], profile.knot_times[-1])
    x_next = np.append(x_s[1:], x_s[0])
    out = []
    for xb in np.asarray(load.position, float):
        i = np.flatnonzero((x_s - xb) * (x_next - xb) < 0)
        lo, hi = t_s[i], t_next[i]
        up = x_next[i] > x_s[i]
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            below = profile.evaluate(mid).x < xb
            lo, hi = np.where(below == up, mid, lo), np.where(below == up, hi, mid)
        out.append(0.5 * (lo + hi))
        out.append(t_s[x_s == xb])
    return np.unique(np.concatenate(out)) if out else np.zeros(0)


def _specs():
    press = load_two_input(EXAMPLES / "seven-link-press.toml")
    out = [(f"press {k}", s) for k, s in press.motions.items()]
    rig = load_rig(EXAMPLES / "dwell-cure.toml")
    out += [(f"dwell-cure {k}", s) for k, s in rig.motions.items() if s.load is not None]
    return out


@pytest.mark.parametrize("points", [16, 60, 120, 361, 2000])
def test_same_times_as_the_former_loop(points):
    specs = _specs()
    assert len(specs) >= 3
    found = 0
    for name, spec in specs:
        pr = spec.profile
        t = pr.knot_times[0] + np.arange(points) * (pr.period / points)
        x = pr.evaluate(t).x
        new, old = load_kinks(spec.load, t, x, pr), _former(spec.load, t, x, pr)
        assert new.shape == old.shape and np.array_equal(new, old), name
        found += new.size
        # each time is a crossing: x there within a few ulps of a breakpoint
        xb = np.asarray(spec.load.position, float)
        xk = pr.evaluate(new).x
        assert np.all(np.min(np.abs(xk[:, None] - xb[None, :]), axis=1)
                      <= 1e-12 * np.max(np.abs(x))), name
    assert found > 0


def test_no_load_no_kinks():
    spec = _specs()[0][1]
    t = np.linspace(0, spec.profile.period, 50, endpoint=False)
    assert load_kinks(None, t, spec.profile.evaluate(t).x, spec.profile).size == 0
