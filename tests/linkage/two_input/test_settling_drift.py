"""The settling check's drift line (:meth:`hymac.simulation.two_input_settling.Settling.drift_text`):
the audit's defect 2 (session 11) printed "servo peak torque <= 0 N m (ratio below floor)"
and "<= inf N m (ratio inf)" for a peak the check had NOT TESTED.  Since the check compares
crank turns at every step, every figure is tested; the line says what each bound is."""

import math

from hymac.simulation.two_input_settling import Settling, remaining_drift


def _settling(contraction, drift, limits=(1e-5, 1.0, 1e-3)):
    return Settling(4, False, 1e-4, 1e-4, 1e-5, 100.0, 100.0, 0.05, 0.05, (0.0, 0.0),
                    earlier=(1e-4, 100.0, 0.05), contraction=contraction,
                    remaining_drift=drift, limits=limits, phase_slip=0.0, turns=(2, 3, 4),
                    turn_time=0.6)


def test_a_change_that_does_not_contract_is_named_not_bounded():
    rho, bound = remaining_drift(101.0, 100.5, 100.2, 1.0)     # changes 0.3 then 0.5
    assert rho > 1 and bound == math.inf
    s = _settling((float("nan"), rho, 0.2), (0.0, bound, 1e-5))
    text = s.drift_text()
    assert "inf" not in text and "servo peak torque not bounded" in text
    assert "ratio 1.67 >= 1" in text and text.endswith("beyond the limits")
    assert s.to_dict()["drift"]["servo_peak_torque_Nm"]["remaining"] is None


def test_changes_below_the_floor_say_so_rather_than_a_ratio():
    rho, bound = remaining_drift(100.0, 100.0 + 1e-4, 100.0, 1.0)   # 1e-4 < 1e-3 x limit
    assert bound == 0.0 and rho != rho
    text = _settling((0.5, rho, 0.2), (1e-6, bound, 1e-5)).drift_text()
    assert "servo peak torque <= 0 N m (changes below the floor)" in text
    assert "output error <= 0.001 mm (ratio 0.5)" in text
