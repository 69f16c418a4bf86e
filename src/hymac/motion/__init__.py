"""Motion design (thesis chapter 2): motion laws, segmented periodic profiles, the batch
evaluator for design sweeps and the thesis' three designed motions.

- :mod:`hymac.motion.laws` — polynomials through boundary conditions (eq. 2.9-2.13)
  (re-exporting the cam laws too);
- :mod:`hymac.motion.cam_laws` — the normalised cam laws (cycloidal, modified sine, ...);
- :mod:`hymac.motion.segments` — polynomial, cam, dwell and constant-velocity segments;
- :mod:`hymac.motion.profile` — :class:`MotionProfile`: evaluation, continuity, range,
  construction from knot tables;
- :mod:`hymac.motion.batch` — :func:`evaluate_knots_batch` for many knot tables at once;
- :mod:`hymac.motion.presets` — :func:`thesis_motion` ("rr", "rdr", "rrd").
"""

from hymac.motion.batch import evaluate_knots_batch
from hymac.motion.cam_laws import (
    CAM_LAWS,
    cam_law,
    cycloidal,
    modified_sine,
    modified_trapezoid,
    polynomial_345,
    polynomial_4567,
    simple_harmonic,
)
from hymac.motion.laws import polynomial_coefficients, polynomial_derivatives, quintic_coefficients
from hymac.motion.presets import THESIS_MOTIONS, thesis_knots, thesis_motion, thesis_numerical_step
from hymac.motion.profile import Discontinuity, MotionProfile, MotionSample
from hymac.motion.segments import CamSegment, ConstantVelocity, Dwell, PolynomialSegment

__all__ = [
    "CAM_LAWS",
    "cam_law",
    "cycloidal",
    "modified_sine",
    "modified_trapezoid",
    "polynomial_345",
    "polynomial_4567",
    "simple_harmonic",
    "polynomial_coefficients",
    "polynomial_derivatives",
    "quintic_coefficients",
    "PolynomialSegment",
    "CamSegment",
    "Dwell",
    "ConstantVelocity",
    "MotionProfile",
    "MotionSample",
    "Discontinuity",
    "evaluate_knots_batch",
    "THESIS_MOTIONS",
    "thesis_motion",
    "thesis_knots",
    "thesis_numerical_step",
]
