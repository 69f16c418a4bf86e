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

__all__ = ["CrossCheck", "hybrid_physical", "compare_with_lagrange", "compare_with_production", "QUANTITIES"]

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
    solver: str = ""


def hybrid_physical(sim: SimulationResult, rig: HybridRig) -> dict[str, np.ndarray]:
    """Physical quantities (``QUANTITIES``) from the states of the hybrid bond graph.

    Parameters
    ----------
    sim : SimulationResult
        A simulation of :func:`hymac.bondgraph.models.hybrid_graph` of ``rig``.
    rig : HybridRig
        Its parameters (J1, J_s, L1, L2 convert momenta to speeds and currents).
    """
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
    return CrossCheck(t, bg, lg, max_abs, float(rel), eq, sim,
                      f"scipy solve_ivp {method}, rtol={rtol:g}, atol={atol:g} (both models)")


def compare_with_production(check: CrossCheck, rig: HybridRig | None = None, *,
                            rtol: float = 1e-10, atol: float = 1e-12,
                            method: str = "Radau") -> dict[str, object]:
    """Compare the bond graph response of ``check`` with ``hymac.simulation``'s plant model.

    The production right-hand side :func:`hymac.simulation.model.rhs` (with the slider-crank
    inertia kernel of :mod:`hymac.linkage`) is integrated here with ``solve_ivp`` on the
    same grid and with the same command θc(t) as the bond graph.

    Parameters
    ----------
    check : CrossCheck
        The bond graph run (its grid and response are reused).
    rig : HybridRig, optional
        The rig of ``check``.
    rtol, atol, method
        Integrator settings of ``solve_ivp`` for the production model.

    Returns
    -------
    dict
        ``{"available": False, "reason": ...}`` if the production modules cannot be used,
        else ``{"available": True, "max_abs": {...}, "max_relative": float}``.
    """
    rig = rig or HybridRig()
    try:
        from scipy.integrate import solve_ivp

        from hymac.drives.dc_motor import DCMotor
        from hymac.linkage.inertia import LumpedInertia
        from hymac.linkage.slider_crank import SliderCrank
        from hymac.simulation import model as m

        from .lagrange import command_functions, slider_force_function

        kernel, kp = SliderCrank(rig.r, rig.l, 0.0, LumpedInertia(rig.m_a, rig.m_b, rig.J_c)).kernel()
        plant = m.PlantParameters(
            k_constant=rig.k[0], k_servo=rig.k[1], inertia_constant=rig.J1, inertia_servo=rig.J_s,
            constant_motor=DCMotor(rig.R1, rig.L1, rig.Ke1, rig.Kt1, rig.J_m, name="constant_speed_motor"),
            servo_motor=DCMotor(rig.R2, rig.L2, rig.Ke2, rig.Kt2, rig.J_s, name="servo_motor"),
            supply_voltage=rig.Kg1, proportional_gain=rig.Kg2, derivative_gain=rig.Kv2,
            viscous_constant=rig.Cd1, viscous_servo=rig.Cd2).to_vector()
    except (ImportError, AttributeError, TypeError) as exc:
        return {"available": False, "reason": f"hymac.simulation not usable here: {type(exc).__name__}: {exc}"}
    th_c, om_c = command_functions(rig)
    force = slider_force_function(rig)
    r, l = rig.r, rig.l

    def f(t: float, y: np.ndarray) -> np.ndarray:
        th3 = plant[m.K1] * y[0] + plant[m.K2] * y[3] + plant[m.TH30]
        J, dJ = kernel(float(th3), kp)
        s, c = np.sin(th3), np.cos(th3)
        root = np.sqrt(l * l - (r * s) ** 2)
        xp = r * s + r * r * s * c / root
        x = r + l - r * c - root
        w3 = plant[m.K1] * y[1] + plant[m.K2] * y[4]
        load = -force(x, xp * w3, t) * xp  # tau_load = F dx/dθ3 with F = -F_load
        return m.rhs(y, plant, J, dJ, th_c(t), om_c(t), load)

    sol = solve_ivp(f, (0.0, float(check.t[-1])), np.zeros(m.N_STATE), method=method,
                    t_eval=check.t, rtol=rtol, atol=atol)
    if not sol.success:
        return {"available": False, "reason": f"integration failed: {sol.message}"}
    y = sol.y
    k1, k2 = rig.k
    prod = {"theta2": y[3], "theta3": k1 * y[0] + k2 * y[3], "omega1": y[1], "omega2": y[4],
            "I1": y[2], "I2": y[5]}
    max_abs = {q: float(np.max(np.abs(check.bondgraph[q] - prod[q]))) for q in QUANTITIES}
    rel = max(max_abs[q] / max(float(np.max(np.abs(prod[q]))), 1e-300) for q in QUANTITIES)
    return {"available": True, "max_abs": max_abs, "max_relative": float(rel),
            "model": "hymac.simulation.model.rhs + hymac.linkage SliderCrank kernel, solve_ivp "
                     f"{method} rtol={rtol:g} atol={atol:g}"}
