"""Cross-check of the full nonlinear hybrid bond graph against the Lagrange model.

The bond graph (:func:`hymac.bondgraph.models.hybrid_graph`) is derived, lambdified and
integrated; the hand-written Lagrange model (:mod:`hymac.bondgraph.lagrange`) is
integrated with the same solver settings on the same time grid, both from rest.  The two
share only the rig parameters.  Compared quantities (bond graph state -> physical value):

=========  ===================  ===========================
quantity   bond graph           Lagrange
=========  ===================  ===========================
θ2 [rad]   signal state theta2  θ2
θ3 [rad]   signal state theta3  k1 θ1 + k2 θ2
θ̇1 [rad/s] p_J1 / J1            θ̇1
θ̇2 [rad/s] p_J2 / J_s           θ̇2
I1 [A]     p_L1 / L1            I1
I2 [A]     p_L2 / L2            I2
=========  ===================  ===========================
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hymac.errors import InputError

from .equations import StateEquations, derive
from .lagrange import simulate_lagrange
from .models import HybridRig, hybrid_graph
from .simulate import SimulationResult, simulate

__all__ = ["CrossCheck", "hybrid_physical", "compare_with_lagrange", "QUANTITIES"]

QUANTITIES = ("theta2", "theta3", "omega1", "omega2", "I1", "I2")


@dataclass(frozen=True)
class CrossCheck:
    """Both responses on one grid and their deviations.

    ``max_abs[q]`` is max |bond graph - Lagrange| of quantity q (SI units) and
    ``max_relative`` the largest of max_abs[q] / max |Lagrange q| over the quantities.
    """

    t: np.ndarray
    bondgraph: dict[str, np.ndarray]
    lagrange: dict[str, np.ndarray]
    max_abs: dict[str, float]
    max_relative: float
    equations: StateEquations
    simulation: SimulationResult


def hybrid_physical(sim: SimulationResult, rig: HybridRig) -> dict[str, np.ndarray]:
    """Physical quantities (``QUANTITIES``) from the states of the hybrid bond graph."""
    return {
        "theta2": sim.state("theta2"),
        "theta3": sim.state("theta3"),
        "omega1": sim.state("p_J1") / rig.J1,
        "omega2": sim.state("p_J2") / rig.J_s,
        "I1": sim.state("p_L1") / rig.L1,
        "I2": sim.state("p_L2") / rig.L2,
    }


def compare_with_lagrange(rig: HybridRig | None = None, t_end: float = 0.5, n: int = 1001, *,
                          rtol: float = 1e-10, atol: float = 1e-12, method: str = "Radau",
                          equations: StateEquations | None = None) -> CrossCheck:
    """Simulate the hybrid bond graph and the Lagrange model from rest and compare.

    Parameters
    ----------
    rig : HybridRig, optional
    t_end : float
        Duration [s].
    n : int
        Number of output points.
    rtol, atol, method
        Integrator settings used for both models.
    equations : StateEquations, optional
        Already derived equations of ``hybrid_graph(rig)``.
    """
    rig = rig or HybridRig()
    if n < 2:
        raise InputError("n", n, "must be >= 2 output points")
    t = np.linspace(0.0, float(t_end), int(n))
    eq = equations or derive(hybrid_graph(rig))
    sim = simulate(eq, float(t_end), t_eval=t, rtol=rtol, atol=atol, method=method)
    bg = hybrid_physical(sim, rig)
    y = simulate_lagrange(rig, t, rtol=rtol, atol=atol, method=method)
    k1, k2 = rig.k
    lg = {"theta2": y[1], "theta3": k1 * y[0] + k2 * y[1], "omega1": y[2], "omega2": y[3],
          "I1": y[4], "I2": y[5]}
    max_abs = {q: float(np.max(np.abs(bg[q] - lg[q]))) for q in QUANTITIES}
    rel = max(max_abs[q] / max(float(np.max(np.abs(lg[q]))), 1e-300) for q in QUANTITIES)
    return CrossCheck(t, bg, lg, max_abs, float(rel), eq, sim)
