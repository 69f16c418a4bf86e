"""The every-step runs behind a two-input run's printed figures are deterministic: the
same run twice gives every recorded series bit for bit, all finite, and the last crank
turn's integrals from them (:mod:`hymac.simulation.two_input_integrals`) likewise.

Measured 2026-12-18 on the ac press: its servo RMS current came out 12.393773,
12.395646, 12.393735 A or NaN (``null`` in ``summary.json``) from one process to the
next.  The kernels' records were bit for bit the same in every process; the integral's
held (linear) rule on a piece between two located switches holding a single sample read
scipy's one-point ``k = 1`` spline, whose coefficients are uninitialised memory."""

from pathlib import Path

import numpy as np
import pytest

import hymac
from hymac.simulation import two_input_machine as tm
from hymac.simulation.two_input import MAX_CYCLES
from hymac.simulation.two_input_integrals import _pieces, last_turn_integrals

PRESS = Path(__file__).resolve().parents[3] / "examples" / "seven-link-press.toml"
_SERIES = ("t", "q1", "q2", "w1", "w2", "u", "u_design", "servo_torque", "motor_torque")


def _press_ac(tmp_path) -> Path:
    text = PRESS.read_text()
    for key in ("[servo]", "motor = \"Siemens", "[constant_drive]", "motor = \"EX-IM",
                "supply = \"mains\""):
        text = text.replace(f"# {key}", key)
    p = tmp_path / "press-ac.toml"
    p.write_text(text)
    return p


def _recorded(r) -> dict:
    """Every series the run records, its electrical ones and its load switches' rows."""
    out = {k: np.asarray(getattr(r, k), float) for k in _SERIES}
    out.update({"electrical." + k: np.asarray(v, float)
                for k, v in (r.electrical or {}).items()})
    ev = r.load_switches.events
    out["switches"] = np.array([[e["time_s"], e["position_m"], e["force_N"]] for e in ev])
    return out


def _twice(toml, drive):
    """The model's one-cycle run recorded at every step, twice in this process, and
    ``turn(r)``: the integrals of the first crank turn with ``r`` the one-cycle run (the
    longer runs the turn may need, when the crank lags, made once)."""
    m = hymac.load_machine(toml)
    an = hymac.analyse_machine(m, "dwell_press").motions["dwell_press"]
    plan = tm.plan_run(m, 1, drive)
    assert plan.drive == drive
    sim = tm._simulate(m, an, plan, 1)
    n = tm._every_step(plan, sim)
    longer = {}

    def turn(r):
        def run(c):
            if c == 1:
                return r
            if c not in longer:
                longer[c] = tm._simulate(m, an, plan, c, n)
            return longer[c]
        ig = last_turn_integrals(run, 1, float(an.motion.q1[0]), MAX_CYCLES)
        assert ig is not None
        return ig
    return [tm._simulate(m, an, plan, 1, n) for _ in range(2)], turn


@pytest.mark.parametrize("drive", ("ac", "dc"))
def test_the_every_step_run_is_bit_for_bit_and_finite(tmp_path, drive):
    toml = _press_ac(tmp_path) if drive == "ac" else PRESS
    (a, b), turn = _twice(toml, drive)
    ra, rb = _recorded(a), _recorded(b)
    assert ra.keys() == rb.keys()
    assert len(ra["switches"]) > 0                 # the load's switches are located
    for k in ra:
        assert np.all(np.isfinite(ra[k])), k
        assert ra[k].tobytes() == rb[k].tobytes(), k
    # the last crank turn's integrals: finite, and the same from either run
    ia, ib = turn(a), turn(b)
    assert ia == ib
    for side in ("servo", "motor"):
        d = getattr(ia, side)
        assert np.all(np.isfinite([d.torque_rms, d.torque_rms_bound, d.energy_motoring,
                                   d.energy_regenerating])), side
    for side, c in ia.currents.items():
        assert np.all(np.isfinite(list(c.values()))), (side, c)
    if drive == "ac":
        # the case that read uninitialised memory is in the turn: a piece of one sample
        from hymac.simulation.two_input_settling import joined
        rec = joined([a])
        assert any(len(idx) == 1 for idx, _, _ in _pieces(rec, ia.start, ia.end))
