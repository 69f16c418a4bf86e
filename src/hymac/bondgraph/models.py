"""Bond graphs of the thesis' hybrid arrangement (chapter 8), linear and full nonlinear.

(a) The thesis' simplified graphs (sections 8.4-8.5, Figs. 8.2-8.5): each motor with its
gyrator (Kt = Ke = K), armature R and L (I on the electrical side), shaft inertia and
friction; the belt and differential as constant TFs (eqs. (8.14), (8.18)); and the
two-input form of Fig. 8.4 with the velocity-ratio moduli θ̇3/θ̇1, θ̇3/θ̇2 of eq. (8.19).

(b) The full nonlinear graph :func:`hybrid_graph`::

    Se:Kg1 -> 1(I1) -> GY:K1 -> 1(θ̇1) -> TF:(1-ρ)g -\
                |  |             |  |                 0(T3) -> 1(θ̇3) -> MTF:dx/dθ3 -> 1(ẋ) -> I:m_b
              R:R1 I:L1     I:J1 R:Cd1                /          |           ^ θ3
    MSe:PD -> 1(I2) -> GY:K2 -> 1(θ̇2) -> TF:ρ -------/      I:Jc+m_a r²

The differential adds flows, θ̇3 = (1-ρ) g θ̇1 + ρ θ̇2 (eq. (8.6)), with the torques in a
fixed ratio: two TFs into a common-effort **0-junction**.  The crank shaft is a
1-junction with the crank inertia J_c + m_a r² and the slider-crank MTF (modulus
dx/dθ3, eq. (A.3.9) with y = 0) modulated by the crank angle θ3 = ∫θ̇3 dt; the slider
mass m_b sits on the slider 1-junction.  The PD law Kg2 (θc - θ2) + Kv2 (θ̇c - θ̇2)
(eq. (8.15)) reaches the servo's voltage source on a signal bond.  Crank and slider
inertias are tied rigidly to the motor inertias: they take derivative causality and are
reduced into the 2-DOF mass matrix.

Note on Fig. 8.5: the thesis' junction equations (8.20)-(8.25) take E_l1 and T1 as junction
*inputs* and let R1 and C_d1 set the flows (I1 = E_r1 / R1, θ̇1 = T_d1 / C_d1), i.e. the
inductance and the inertia in derivative causality.  The procedure of section 8.5 that
hymac follows gives them their preferred integral causality instead (states p_L1 = L1 I1,
p_J1 = J1 θ̇1, the resistors in resistance causality), which is what yields the state
equations (8.2)-(8.3).  When Ke ≠ Kt (the servo: 0.2435 vs 0.244), the
gyrator carries Kt and the non-power-conserving rest, -(Ke - Kt) θ̇, is a modulated
effort source on the armature junction.
"""

from __future__ import annotations

from dataclasses import replace

import sympy as sp

from .elements import GY, MTF, TF, I, One, R, Se, Zero
from .expressions import as_expression, symbol
from .graph import Bond, BondGraph, Signal
from .rig import HybridRig

__all__ = ["HybridRig", "hybrid_graph", "constant_speed_motor_graph", "servo_motor_graph",
           "two_input_graph", "slider_crank_ratio"]


def slider_crank_ratio(theta: sp.Expr, r: sp.Expr, l: sp.Expr) -> sp.Expr:
    """dx/dθ of the lumped in-line slider-crank, x = r + l - r cos θ - sqrt(l² - r² sin² θ)
    (eq. (A.3.8)-(A.3.9) with y = 0) [m/rad], as a sympy expression of the crank angle
    ``theta`` [rad], the crank radius ``r`` [m] and the rod length ``l`` [m]."""
    return r * sp.sin(theta) + r**2 * sp.sin(theta) * sp.cos(theta) / sp.sqrt(l**2 - r**2 * sp.sin(theta) ** 2)


def _servo_signals(rig: HybridRig, junction: str, y0: float = 0.0) -> list[Signal]:
    cmd = as_expression("command", rig.command)
    return [
        Signal("theta_c", "expression", expr=cmd, label=r"$\theta_c(t)$", pos=(-2.3, y0 - 2.4),
               group="command"),
        Signal("omega_c", "expression", expr=sp.diff(cmd, symbol("t")), label=r"$\dot\theta_c(t)$",
               pos=(-2.3, y0 - 3.8), group="command"),
        Signal("theta2", "displacement", of=junction, label=r"$\theta_2$", pos=(8.4, y0 - 3.1)),
        Signal("omega2", "flow", of=junction, label=r"$\dot\theta_2$", pos=(6.9, y0 - 1.9)),
        Signal("v_servo", "expression", expr="Kg2*(theta_c - theta2) + Kv2*(omega_c - omega2)",
               label=r"PD: $K_{g2}(\theta_c-\theta_2)+K_{v2}(\dot\theta_c-\dot\theta_2)$", pos=(1.0, y0 - 3.1), group="PD controller"),
    ]


def _motor(prefix: str, source: Se, R_: str, L_: str, K: str, J: str, Cd: str, y: float,
           group: str) -> tuple[list, list]:
    """One dc motor: source -> 1(I) {R, L} -> GY -> 1(θ̇) {J, Cd}.  Returns (elements, bonds)."""
    jI, jw = f"j_I{prefix}", f"j_w{prefix}"
    tex = {name: _tex(name) for name in (R_, L_, K, J, Cd)}
    els = [
        source,
        One(jI, group=group, pos=(2.0, y)),
        R(f"R{prefix}", resistance=R_, label=tex[R_], group=group, pos=(2.0, y + 1.3)),
        I(f"L{prefix}", inertance=L_, label=tex[L_], group=group, pos=(2.0, y - 1.3)),
        GY(f"K{prefix}", modulus=K, label=tex[K], group=group, pos=(3.9, y)),
        One(jw, group=group, pos=(5.8, y)),
        I(f"J{prefix}", inertance=J, label=tex[J], group=group, pos=(5.8, y + 1.3)),
        R(f"Cd{prefix}", resistance=Cd, label=tex[Cd], group=group, pos=(5.8, y - 1.3)),
    ]
    w = rf"$\dot\theta_{prefix}$"
    bonds = [
        Bond(source.name, jI, effort_label=source.label, flow_label=f"$I_{prefix}$"),
        Bond(jI, f"R{prefix}", effort_label=f"$E_{{r{prefix}}}$", flow_label=f"$I_{prefix}$"),
        Bond(jI, f"L{prefix}", effort_label=f"$E_{{l{prefix}}}$", flow_label=f"$I_{prefix}$"),
        Bond(jI, f"K{prefix}", effort_label=f"$E_{{b{prefix}}}$", flow_label=f"$I_{prefix}$"),
        Bond(f"K{prefix}", jw, effort_label=f"$T_{{g{prefix}}}$", flow_label=w),
        Bond(jw, f"J{prefix}", effort_label=f"$T_{{J{prefix}}}$", flow_label=w),
        Bond(jw, f"Cd{prefix}", effort_label=f"$T_{{d{prefix}}}$", flow_label=w),
    ]
    return els, bonds


def _tex(name: str) -> str:
    """Mathtext label of a parameter name: ``Kt1`` -> ``$K_{t1}$``, ``J_s`` -> ``$J_s$``."""
    if "_" in name:
        head, tail = name.split("_", 1)
        return f"${head}_{{{tail}}}$"
    head = name[0]
    return f"${head}_{{{name[1:]}}}$" if len(name) > 1 else f"${name}$"


def _emf_mismatch(prefix: str, Ke: float, Kt: float, y: float, group: str, signal: str):
    """Extra Se carrying -(Ke - Kt) θ̇ when the emf and torque constants differ."""
    if Ke == Kt:
        return [], []
    name = f"dKe{prefix}"
    return ([Se(name, effort=f"-(Ke{prefix} - Kt{prefix})*{signal}",
                label=rf"$-(K_{{e{prefix}}}-K_{{t{prefix}}})\dot\theta_{prefix}$",
                group=group, pos=(3.7, y - 1.7))],
            [Bond(name, f"j_I{prefix}", effort_label=r"$\Delta E$", flow_label=f"$I_{prefix}$")])


def hybrid_graph(rig: HybridRig | None = None) -> BondGraph:
    """The full nonlinear bond graph of the hybrid arrangement (module docstring, (b)) for
    the parameters ``rig`` (default: the thesis rig).

    States: p_L1, p_J1 (constant-speed motor), p_L2, p_J2 (servo), θ2 and θ3 (integrating
    signals), and the slider position x when the slider force uses it (an Se ``process``
    on the slider junction carries the force); the crank inertia ``Jc`` and the slider
    mass ``mb`` are in derivative
    causality.  Parameters are the fields of :class:`HybridRig` plus ``J1`` = J_m + J_a g²,
    ``n1`` = (1-ρ) g and ``Jc3`` = J_c + m_a r².
    """
    rig = rig or HybridRig()
    p = rig.parameters()
    p.update(J1=rig.J1, n1=rig.k[0], Jc3=rig.J_c + rig.m_a * rig.r**2)
    y1, y2 = 3.2, -1.2
    els, bonds = _motor("1", Se("Kg", effort="Kg1", label="$K_{g1}$", group="supply", pos=(0.0, y1)),
                        "R1", "L1", "Kt1", "J1", "Cd1", y1, "constant-speed motor")
    s_els, s_bonds = _motor("2", Se("Kgv", effort="v_servo", label="$K_{gv}$", group="amplifier",
                                    pos=(0.0, y2)),
                            "R2", "L2", "Kt2", "J_s", "Cd2", y2, "servo motor")
    els += s_els
    bonds += s_bonds
    e1, b1 = _emf_mismatch("1", rig.Ke1, rig.Kt1, y1 + 2.8, "constant-speed motor", "omega1")
    e2, b2 = _emf_mismatch("2", rig.Ke2, rig.Kt2, y2, "servo motor", "omega2")
    diff, mech = "differential", "slider-crank"
    ym = 1.0
    els += e1 + e2 + [
        TF("TF1", modulus="n1", label=r"$(1-\rho)g$", group=diff, pos=(7.8, y1)),
        TF("TF2", modulus="rho", label=r"$\rho$", group=diff, pos=(7.8, y2)),
        Zero("z_diff", group=diff, pos=(9.3, ym)),
        One("j_w3", group=mech, pos=(10.9, ym)),
        I("Jc", inertance="Jc3", label="$J_c+m_a r^2$", group=mech, pos=(10.9, ym + 1.4)),
        MTF("crank", modulus=slider_crank_ratio(symbol("theta3"), symbol("r"), symbol("l")),
            label=r"$dx/d\theta_3$", group=mech, pos=(12.8, ym)),
        One("j_v", group=mech, pos=(14.7, ym)),
        I("mb", inertance="m_b", label="$m_b$", group=mech, pos=(14.7, ym + 1.4)),
    ]
    bonds += b1 + b2 + [
        Bond("j_w1", "TF1", effort_label="$T_1$", flow_label=r"$\dot\theta_1$"),
        Bond("TF1", "z_diff", effort_label="$T_3$", flow_label=r"$(1-\rho)g\dot\theta_1$"),
        Bond("j_w2", "TF2", effort_label="$T_2$", flow_label=r"$\dot\theta_2$"),
        Bond("TF2", "z_diff", effort_label="$T_3$", flow_label=r"$\rho\dot\theta_2$"),
        Bond("z_diff", "j_w3", effort_label="$T_3$", flow_label=r"$\dot\theta_3$"),
        Bond("j_w3", "Jc", effort_label="$T_c$", flow_label=r"$\dot\theta_3$"),
        Bond("j_w3", "crank", effort_label="$T_x$", flow_label=r"$\dot\theta_3$"),
        Bond("crank", "j_v", effort_label="$F$", flow_label=r"$\dot x$"),
        Bond("j_v", "mb", effort_label="$F$", flow_label=r"$\dot x$"),
    ]
    signals = _servo_signals(rig, "j_w2", y2) + [
        Signal("theta3", "displacement", of="j_w3", label=r"$\theta_3$", pos=(11.9, ym - 1.3))]
    if rig.Ke1 != rig.Kt1:
        signals.append(Signal("omega1", "flow", of="j_w1", label=r"$\dot\theta_1$", pos=(6.9, y1 + 1.4)))
    force = as_expression("slider_force", rig.slider_force)
    if force != 0:
        names = {s.name for s in force.free_symbols}
        els.append(Se("process", effort=force, label="$F_{load}$", group="process", pos=(16.6, ym)))
        bonds.append(Bond("j_v", "process", effort_label="$F_{load}$", flow_label=r"$\dot x$"))
        if "x" in names:
            signals.append(Signal("x", "displacement", of="j_v", label="$x$", pos=(15.65, ym - 0.75)))
        if "v" in names:
            signals.append(Signal("v", "flow", of="j_v", label=r"$\dot x$", pos=(15.65, ym - 1.6)))
    return BondGraph(els, bonds, signals, p, name="hybrid",
                     description="full nonlinear hybrid arrangement (thesis ch. 8, extended)")


def _linear_parts(rig: HybridRig, which: str) -> tuple[float, float]:
    n = {"1": rig.k[0], "2": rig.k[1]}[which]
    J = (rig.J1 if which == "1" else rig.J_s) + rig.mean_crank_inertia() * n**2
    return n, J


def _load(prefix: str, n_name: str, label: str, y: float) -> tuple[list, list]:
    els = [TF(f"TF{prefix}", modulus=n_name, label=label, group="differential", pos=(7.8, y)),
           One("j_w3", group="mechanism", pos=(9.6, y)),
           Se("load", effort="T3", label="$T_3$", group="mechanism", pos=(11.4, y))]
    bonds = [Bond(f"j_w{prefix}", f"TF{prefix}", effort_label=f"$T_{prefix}$", flow_label=rf"$\dot\theta_{prefix}$"),
             Bond(f"TF{prefix}", "j_w3", effort_label="$T_3$", flow_label=r"$\dot\theta_3$"),
             Bond("j_w3", "load", effort_label="$T_3$", flow_label=r"$\dot\theta_3$")]
    return els, bonds


def constant_speed_motor_graph(rig: HybridRig | None = None) -> BondGraph:
    """Fig. 8.2: constant-speed motor with belt and differential as one TF, eq. (8.2)-(8.14),
    for the parameters ``rig``.

    ``J1`` lumps J_m + J_a g² and the mean crank inertia (over a revolution) reflected
    through (1-ρ)g, the thesis' "equivalent inertia ... of the mechanism"; ``T3`` is the
    load torque on the crank (0 by default).  K1 = Kt1 (= Ke1 on the rig).
    """
    rig = rig or HybridRig()
    n, J = _linear_parts(rig, "1")
    els, bonds = _motor("1", Se("Kg", effort="Kg1", label="$K_{g1}$", group="supply", pos=(0.0, 0.0)),
                        "R1", "L1", "K1", "J1", "Cd1", 0.0, "dc motor")
    le, lb = _load("1", "n1", r"$g(1-\rho)$", 0.0)
    p = dict(Kg1=rig.Kg1, R1=rig.R1, L1=rig.L1, K1=rig.Kt1, J1=J, Cd1=rig.Cd1, n1=n, T3=0.0)
    return BondGraph(els + le, bonds + lb, (), p, name="constant-speed-motor",
                     description="thesis Fig. 8.2: constant-speed motor driving the load")


def servo_motor_graph(rig: HybridRig | None = None) -> BondGraph:
    """Fig. 8.3: servo motor with PD control on an activated bond, eqs. (8.15)-(8.18), for
    the parameters ``rig``.

    ``J2`` lumps J_s and the mean crank inertia reflected through ρ.  K2 = Kt2 (the
    simplified graph takes Ke2 = Kt2).
    """
    rig = rig or HybridRig()
    n, J = _linear_parts(rig, "2")
    els, bonds = _motor("2", Se("Kgv", effort="v_servo", label="$K_{gv}$", group="amplifier", pos=(0.0, 0.0)),
                        "R2", "L2", "K2", "J2", "Cd2", 0.0, "servo motor")
    le, lb = _load("2", "n2", r"$\rho$", 0.0)
    p = dict(R2=rig.R2, L2=rig.L2, K2=rig.Kt2, J2=J, Cd2=rig.Cd2, n2=n, T3=0.0, Kg2=rig.Kg2, Kv2=rig.Kv2)
    return BondGraph(els + le, bonds + lb, _servo_signals(rig, "j_w2"), p, name="servo-motor",
                     description="thesis Fig. 8.3: servo motor with PD feedback driving the load")


def two_input_graph(rig: HybridRig | None = None) -> BondGraph:
    """Figs. 8.4-8.5: both motors into one 1-junction θ̇3 through MTFs whose moduli are
    the velocity ratios θ̇3/θ̇1 and θ̇3/θ̇2 of eq. (8.19), for the parameters ``rig``.

    This is the thesis' two-input form, kept as drawn.  Causality analysis shows its
    defect: the second motor inertia is forced into derivative causality and its flow is
    then defined only through itself (θ̇2 = θ̇3 · θ̇2/θ̇3), an algebraic loop without a
    unique solution, so no state equations follow.  :func:`hybrid_graph` replaces it by
    the 0-junction form.
    """
    rig = rig or HybridRig()
    g1, g2 = constant_speed_motor_graph(rig), servo_motor_graph(rig)
    drop = {"TF1", "TF2", "j_w3", "load"}

    def shifted(g: BondGraph, dy: float) -> list:
        return [replace(e, pos=(e.pos[0], e.pos[1] + dy)) for e in g.elements if e.name not in drop]

    y1, y2, ym = 3.2, -1.2, 1.0
    els = shifted(g1, y1) + shifted(g2, y2) + [
        MTF("MTF1", modulus="omega3/omega1", label=r"$\dot\theta_3/\dot\theta_1$", group="differential", pos=(7.9, y1)),
        MTF("MTF2", modulus="omega3/omega2", label=r"$\dot\theta_3/\dot\theta_2$", group="differential", pos=(7.9, y2)),
        One("j_w3", group="mechanism", pos=(11.0, ym)),
        Se("load", effort="T3", label="$T_3$", group="mechanism", pos=(12.8, ym)),
    ]
    keep = [b for b in g1.bonds + g2.bonds if not ({b.tail, b.head} & drop)]
    bonds = [Bond(b.tail, b.head, None, b.effort_label, b.flow_label) for b in keep] + [
        Bond("j_w1", "MTF1", effort_label="$T_1$", flow_label=r"$\dot\theta_1$"),
        Bond("MTF1", "j_w3", effort_label=r"$T_1\dot\theta_1/\dot\theta_3$", flow_label=r"$\dot\theta_3$"),
        Bond("j_w2", "MTF2", effort_label="$T_2$", flow_label=r"$\dot\theta_2$"),
        Bond("MTF2", "j_w3", effort_label=r"$T_2\dot\theta_2/\dot\theta_3$", flow_label=r"$\dot\theta_3$"),
        Bond("j_w3", "load", effort_label="$T_3$", flow_label=r"$\dot\theta_3$"),
    ]
    sig = [replace(s, pos=(s.pos[0], s.pos[1] + y2)) if s.pos else s for s in g2.signals] + [
        Signal("omega1", "flow", of="j_w1", label=r"$\dot\theta_1$", pos=(6.9, 2.1)),
        Signal("omega3", "expression", expr="n1*omega1 + n2*omega2", label=r"$\dot\theta_3$ (8.6)", pos=(8.8, ym)),
    ]
    p = g1.parameter_values | g2.parameter_values
    return BondGraph(els, bonds, sig, p, name="two-input",
                     description="thesis Figs. 8.4-8.5: two-input form with velocity-ratio moduli (8.19)")
