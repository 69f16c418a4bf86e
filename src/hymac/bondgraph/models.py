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
reduced into the 2-DOF mass matrix.  When Ke ≠ Kt (the servo: 0.2435 vs 0.244), the
gyrator carries Kt and the non-power-conserving rest, -(Ke - Kt) θ̇, is a modulated
effort source on the armature junction.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from importlib import resources
from pathlib import Path

import numpy as np
import sympy as sp
import tomllib

from hymac._validate import finite, in_open_interval, non_negative, positive
from hymac.errors import InputError

from .elements import GY, MTF, TF, I, One, R, Se, Zero
from .expressions import as_expression, symbol
from .graph import Bond, BondGraph, Signal

__all__ = ["HybridRig", "hybrid_graph", "constant_speed_motor_graph", "servo_motor_graph",
           "two_input_graph", "slider_crank_ratio"]


@dataclass(frozen=True)
class HybridRig:
    """Parameters of the thesis rig (thesis-rig.toml; SI units).

    Friction coefficients ``Cd1``, ``Cd2`` [N m s/rad] are not given by the thesis: they
    default to 0 (the Lagrange model has none).  ``command`` is the servo command θc(t)
    [rad], an expression of ``t`` [s].
    """

    rho: float = 0.739285714285714
    g: float = 0.533333333333333
    J_a: float = 0.029
    J_m: float = 0.0062
    J_s: float = 0.0012
    R1: float = 1.93
    L1: float = 0.040
    Ke1: float = 1.146
    Kt1: float = 1.146
    R2: float = 0.460
    L2: float = 0.0001
    Ke2: float = 0.2435
    Kt2: float = 0.244
    r: float = 0.060
    l: float = 0.20
    m_a: float = 0.3330
    m_b: float = 1.3532
    J_c: float = 0.0050
    Kg1: float = 171.0
    Kg2: float = 80.0
    Kv2: float = 3.0
    Cd1: float = 0.0
    Cd2: float = 0.0
    command: str = "0.2*sin(2*pi*t/0.3)"

    def __post_init__(self) -> None:
        in_open_interval("rho", self.rho, 0.0, 1.0)
        for name in ("g", "J_m", "J_s", "R1", "L1", "Ke1", "Kt1", "R2", "L2", "Ke2", "Kt2",
                     "r", "l", "m_b"):
            positive(name, getattr(self, name))
        for name in ("J_a", "m_a", "J_c", "Cd1", "Cd2"):
            non_negative(name, getattr(self, name))
        for name in ("Kg1", "Kg2", "Kv2"):
            finite(name, getattr(self, name))
        if self.l <= self.r:
            raise InputError("l", self.l, f"must exceed the crank radius r = {self.r:g} m (the linkage cannot assemble)")
        expr = as_expression("command", self.command)
        bad = {s.name for s in expr.free_symbols} - {"t"}
        if bad:
            raise InputError("command", self.command, "may only use t (time [s])")

    @property
    def k(self) -> tuple[float, float]:
        """Velocity ratios of the differential, θ̇3 = k1 θ̇1 + k2 θ̇2 (eq. (8.6)) [-]."""
        return ((1.0 - self.rho) * self.g, self.rho)

    @property
    def J1(self) -> float:
        """Inertia on the constant-speed motor shaft, J_m + J_a g² (A.3.7) [kg m^2]."""
        return self.J_m + self.J_a * self.g**2

    def mean_crank_inertia(self) -> float:
        """Mean over a revolution of J_eff(θ3) = J_c + m_a r² + m_b (dx/dθ3)² [kg m^2]."""
        th = np.linspace(0.0, 2 * np.pi, 4096, endpoint=False)
        s = np.sin(th)
        xp = self.r * s + self.r**2 * s * np.cos(th) / np.sqrt(self.l**2 - (self.r * s) ** 2)
        return self.J_c + self.m_a * self.r**2 + self.m_b * float(np.mean(xp**2))

    @classmethod
    def from_toml(cls, path: str | Path | None = None, gains: str = "rr", **overrides) -> HybridRig:
        """Read the rig from a thesis-rig TOML file (the bundled one by default).

        Parameters
        ----------
        path : path, optional
            A file with the layout of ``hymac/data/thesis-rig.toml``.
        gains : str
            Which ``[gains.<name>]`` table gives Kg1, Kg2, Kv2 (``rr``, ``rdr``, ``rrd``).
        **overrides
            Field values replacing those read.
        """
        if path is None:
            text = resources.files("hymac.data").joinpath("thesis-rig.toml").read_text()
        else:
            text = Path(path).read_text()
        d = tomllib.loads(text)
        try:
            sc, df, m1, m2 = d["slider_crank"], d["differential"], d["constant_speed_motor"], d["servo_motor"]
            gn = d["gains"][gains]
        except KeyError as exc:
            raise InputError("rig", str(exc), "the TOML lacks a required table") from None
        vals = dict(rho=df["basic_ratio"], g=df["belt_ratio"], J_a=df["annulus_inertia"],
                    J_m=m1["inertia"], J_s=m2["inertia"], R1=m1["resistance"], L1=m1["inductance"],
                    Ke1=m1["emf_constant"], Kt1=m1["torque_constant"], R2=m2["resistance"],
                    L2=m2["inductance"], Ke2=m2["emf_constant"], Kt2=m2["torque_constant"],
                    r=sc["crank_radius"], l=sc["rod_length"], m_a=sc["lumped_mass_crank_pin"],
                    m_b=sc["lumped_mass_slider"], J_c=sc["crankshaft_inertia"],
                    Kg1=gn["Kg1"], Kg2=gn["Kg2"], Kv2=gn["Kv2"])
        vals.update(overrides)
        return cls(**vals)

    def parameters(self) -> dict[str, float]:
        """The numerical fields as graph parameters."""
        return {f.name: float(getattr(self, f.name)) for f in fields(self) if f.name != "command"}


def slider_crank_ratio(theta: sp.Expr, r: sp.Expr, l: sp.Expr) -> sp.Expr:
    """dx/dθ of the lumped in-line slider-crank, x = r + l - r cos θ - sqrt(l² - r² sin² θ)
    (eq. (A.3.8)-(A.3.9) with y = 0) [m/rad]."""
    return r * sp.sin(theta) + r**2 * sp.sin(theta) * sp.cos(theta) / sp.sqrt(l**2 - r**2 * sp.sin(theta) ** 2)


def _servo_signals(rig: HybridRig, junction: str) -> list[Signal]:
    cmd = as_expression("command", rig.command)
    return [
        Signal("theta_c", "expression", expr=cmd, label="θc(t)", pos=(-1.6, -2.2)),
        Signal("omega_c", "expression", expr=sp.diff(cmd, symbol("t")), label="θ̇c(t)", pos=(-1.6, -3.2)),
        Signal("theta2", "displacement", of=junction, label="θ2"),
        Signal("omega2", "flow", of=junction, label="θ̇2"),
        Signal("v_servo", "expression", expr="Kg2*(theta_c - theta2) + Kv2*(omega_c - omega2)",
               label="PD: Kg2, Kv2", pos=(0.0, -2.7)),
    ]


def _motor(prefix: str, source: Se, R_: str, L_: str, K: str, J: str, Cd: str, y: float,
           side: int, group: str) -> tuple[list, list]:
    """One dc motor: source -> 1(I) {R, L} -> GY -> 1(θ̇) {J, Cd}.  Returns (elements, bonds)."""
    jI, jw = f"j_I{prefix}", f"j_w{prefix}"
    els = [
        source,
        One(jI, group=group, pos=(2.0, y)),
        R(f"R{prefix}", resistance=R_, label=R_, group=group, pos=(1.4, y + 1.3 * side)),
        I(f"L{prefix}", inertance=L_, label=L_, group=group, pos=(2.6, y + 1.3 * side)),
        GY(f"K{prefix}", modulus=K, label=K, group=group, pos=(3.8, y)),
        One(jw, group=group, pos=(5.6, y)),
        I(f"J{prefix}", inertance=J, label=J, group=group, pos=(5.0, y + 1.3 * side)),
        R(f"Cd{prefix}", resistance=Cd, label=Cd, group=group, pos=(6.2, y + 1.3 * side)),
    ]
    bonds = [
        Bond(source.name, jI, effort_label=source.label, flow_label=f"I{prefix}"),
        Bond(jI, f"R{prefix}", effort_label=f"E_r{prefix}", flow_label=f"I{prefix}"),
        Bond(jI, f"L{prefix}", effort_label=f"E_l{prefix}", flow_label=f"I{prefix}"),
        Bond(jI, f"K{prefix}", effort_label=f"E_b{prefix}", flow_label=f"I{prefix}"),
        Bond(f"K{prefix}", jw, effort_label=f"T_g{prefix}", flow_label=f"θ̇{prefix}"),
        Bond(jw, f"J{prefix}", effort_label=f"T_J{prefix}", flow_label=f"θ̇{prefix}"),
        Bond(jw, f"Cd{prefix}", effort_label=f"T_d{prefix}", flow_label=f"θ̇{prefix}"),
    ]
    return els, bonds


def _emf_mismatch(prefix: str, Ke: float, Kt: float, y: float, side: int, group: str, signal: str):
    """Extra Se carrying -(Ke - Kt) θ̇ when the emf and torque constants differ."""
    if Ke == Kt:
        return [], []
    name = f"dKe{prefix}"
    return ([Se(name, effort=f"-(Ke{prefix} - Kt{prefix})*{signal}", label=f"-(Ke{prefix}-Kt{prefix})θ̇{prefix}",
                group=group, pos=(3.0, y - 1.2 * side))],
            [Bond(name, f"j_I{prefix}", effort_label="ΔE", flow_label=f"I{prefix}")])


def hybrid_graph(rig: HybridRig | None = None) -> BondGraph:
    """The full nonlinear bond graph of the hybrid arrangement (module docstring, (b)).

    States: p_L1, p_J1 (constant-speed motor), p_L2, p_J2 (servo), θ2 and θ3 (integrating
    signals); the crank inertia ``Jc`` and the slider mass ``mb`` are in derivative
    causality.  Parameters are the fields of :class:`HybridRig`.
    """
    rig = rig or HybridRig()
    p = rig.parameters()
    p.update(J1=rig.J1, n1=rig.k[0], Jc3=rig.J_c + rig.m_a * rig.r**2)
    els, bonds = _motor("1", Se("Kg", effort="Kg1", label="Kg1", group="supply", pos=(0.0, 2.5)),
                        "R1", "L1", "Kt1", "J1", "Cd1", 2.5, 1, "constant-speed motor")
    s_els, s_bonds = _motor("2", Se("Kgv", effort="v_servo", label="Kgv", group="PD amplifier", pos=(0.0, -1.0)),
                            "R2", "L2", "Kt2", "J_s", "Cd2", -1.0, -1, "servo motor")
    els[6] = I("J1", inertance="J1", label="J1", group="constant-speed motor", pos=(5.0, 3.8))
    els += s_els
    bonds += s_bonds
    e1, b1 = _emf_mismatch("1", rig.Ke1, rig.Kt1, 2.5, 1, "constant-speed motor", "omega1")
    e2, b2 = _emf_mismatch("2", rig.Ke2, rig.Kt2, -1.0, -1, "servo motor", "omega2")
    diff = "differential"
    mech = "slider-crank"
    els += e1 + e2 + [
        TF("TF1", modulus="n1", label="(1-ρ)g", group=diff, pos=(7.4, 2.5)),
        TF("TF2", modulus="rho", label="ρ", group=diff, pos=(7.4, -1.0)),
        Zero("z_diff", group=diff, pos=(8.8, 0.75)),
        One("j_w3", group=mech, pos=(10.4, 0.75)),
        I("Jc", inertance="Jc3", label="Jc+m_a r²", group=mech, pos=(10.4, 2.1)),
        MTF("crank", modulus=slider_crank_ratio(symbol("theta3"), symbol("r"), symbol("l")),
            label="dx/dθ3", group=mech, pos=(12.2, 0.75)),
        One("j_v", group=mech, pos=(14.0, 0.75)),
        I("mb", inertance="m_b", label="m_b", group=mech, pos=(14.0, 2.1)),
    ]
    bonds += b1 + b2 + [
        Bond("j_w1", "TF1", effort_label="T1", flow_label="θ̇1"),
        Bond("TF1", "z_diff", effort_label="T3", flow_label="(1-ρ)gθ̇1"),
        Bond("j_w2", "TF2", effort_label="T2", flow_label="θ̇2"),
        Bond("TF2", "z_diff", effort_label="T3", flow_label="ρθ̇2"),
        Bond("z_diff", "j_w3", effort_label="T3", flow_label="θ̇3"),
        Bond("j_w3", "Jc", effort_label="T_c", flow_label="θ̇3"),
        Bond("j_w3", "crank", effort_label="T_x", flow_label="θ̇3"),
        Bond("crank", "j_v", effort_label="F", flow_label="ẋ"),
        Bond("j_v", "mb", effort_label="F", flow_label="ẋ"),
    ]
    signals = _servo_signals(rig, "j_w2") + [Signal("theta3", "displacement", of="j_w3", label="θ3")]
    if rig.Ke1 != rig.Kt1:
        signals.append(Signal("omega1", "flow", of="j_w1", label="θ̇1"))
    return BondGraph(els, bonds, signals, p, name="hybrid",
                     description="full nonlinear hybrid arrangement (thesis ch. 8, extended)")


def _linear_parts(rig: HybridRig, which: str):
    n = {"1": rig.k[0], "2": rig.k[1]}[which]
    J = (rig.J1 if which == "1" else rig.J_s) + rig.mean_crank_inertia() * n**2
    return n, J


def constant_speed_motor_graph(rig: HybridRig | None = None) -> BondGraph:
    """Fig. 8.2: constant-speed motor with belt and differential as one TF, eq. (8.2)-(8.14).

    ``J1`` lumps J_m + J_a g² and the mean crank inertia reflected through (1-ρ)g (the
    thesis' "equivalent inertia ... of the mechanism"); ``T3`` is the load torque on the
    crank (0 by default).  K1 = Kt1 = Ke1.
    """
    rig = rig or HybridRig()
    n, J = _linear_parts(rig, "1")
    els, bonds = _motor("1", Se("Kg", effort="Kg1", label="Kg1", group="supply", pos=(0.0, 0.0)),
                        "R1", "L1", "K1", "J1", "Cd1", 0.0, 1, "dc motor")
    els += [TF("TF1", modulus="n1", label="g(1-ρ)", group="differential", pos=(7.4, 0.0)),
            One("j_w3", group="mechanism", pos=(9.2, 0.0)),
            Se("load", effort="T3", label="T3", group="mechanism", pos=(11.0, 0.0))]
    bonds += [Bond("j_w1", "TF1", effort_label="T1", flow_label="θ̇1"),
              Bond("TF1", "j_w3", effort_label="T3", flow_label="θ̇3"),
              Bond("j_w3", "load", effort_label="T3", flow_label="θ̇3")]
    p = dict(Kg1=rig.Kg1, R1=rig.R1, L1=rig.L1, K1=rig.Kt1, J1=J, Cd1=rig.Cd1, n1=n, T3=0.0)
    return BondGraph(els, bonds, (), p, name="constant-speed-motor",
                     description="thesis Fig. 8.2: constant-speed motor driving the load")


def servo_motor_graph(rig: HybridRig | None = None) -> BondGraph:
    """Fig. 8.3: servo motor with PD control on an activated bond, eqs. (8.15)-(8.18).

    ``J2`` lumps J_s and the mean crank inertia reflected through ρ.  K2 = Kt2.
    """
    rig = rig or HybridRig()
    n, J = _linear_parts(rig, "2")
    els, bonds = _motor("2", Se("Kgv", effort="v_servo", label="Kgv", group="PD amplifier", pos=(0.0, 0.0)),
                        "R2", "L2", "K2", "J2", "Cd2", 0.0, 1, "servo motor")
    els += [TF("TF2", modulus="n2", label="ρ", group="differential", pos=(7.4, 0.0)),
            One("j_w3", group="mechanism", pos=(9.2, 0.0)),
            Se("load", effort="T3", label="T3", group="mechanism", pos=(11.0, 0.0))]
    bonds += [Bond("j_w2", "TF2", effort_label="T2", flow_label="θ̇2"),
              Bond("TF2", "j_w3", effort_label="T3", flow_label="θ̇3"),
              Bond("j_w3", "load", effort_label="T3", flow_label="θ̇3")]
    p = dict(R2=rig.R2, L2=rig.L2, K2=rig.Kt2, J2=J, Cd2=rig.Cd2, n2=n, T3=0.0, Kg2=rig.Kg2, Kv2=rig.Kv2)
    sig = _servo_signals(rig, "j_w2")
    return BondGraph(els, bonds, sig, p, name="servo-motor",
                     description="thesis Fig. 8.3: servo motor with PD feedback driving the load")


def two_input_graph(rig: HybridRig | None = None) -> BondGraph:
    """Figs. 8.4-8.5: both motors into one 1-junction θ̇3 through MTFs whose moduli are
    the velocity ratios θ̇3/θ̇1 and θ̇3/θ̇2 of eq. (8.19).

    This is the thesis' two-input form, kept as drawn.  Causality analysis shows its
    defect: the second motor inertia is forced into derivative causality and its flow is
    then defined only through itself (θ̇2 = θ̇3 · θ̇2/θ̇3), so no state equations follow;
    :func:`hybrid_graph` replaces it by the 0-junction form.
    """
    rig = rig or HybridRig()
    g1 = constant_speed_motor_graph(rig)
    g2 = servo_motor_graph(rig)
    e1 = [e for e in g1.elements if e.name not in ("TF1", "j_w3", "load")]
    e2 = [e for e in g2.elements if e.name not in ("TF2", "j_w3", "load")]
    e1 = [replace(e, pos=(e.pos[0], e.pos[1] + 2.5)) for e in e1]
    e2 = [replace(e, pos=(e.pos[0], -e.pos[1] - 1.0)) if e.pos else e for e in e2]
    els = e1 + e2 + [
        MTF("MTF1", modulus="omega3/omega1", label="θ̇3/θ̇1", group="differential", pos=(7.6, 2.5)),
        MTF("MTF2", modulus="omega3/omega2", label="θ̇3/θ̇2", group="differential", pos=(7.6, -1.0)),
        One("j_w3", group="mechanism", pos=(9.4, 0.75)),
        Se("load", effort="T3", label="T3", group="mechanism", pos=(11.2, 0.75)),
    ]
    keep1 = [b for b in g1.bonds if "TF1" not in (b.tail, b.head) and "j_w3" not in (b.tail, b.head)]
    keep2 = [b for b in g2.bonds if "TF2" not in (b.tail, b.head) and "j_w3" not in (b.tail, b.head)]
    bonds = [Bond(b.tail, b.head, None, b.effort_label, b.flow_label) for b in keep1 + keep2] + [
        Bond("j_w1", "MTF1", effort_label="T1", flow_label="θ̇1"),
        Bond("MTF1", "j_w3", effort_label="T1θ̇1/θ̇3", flow_label="θ̇3"),
        Bond("j_w2", "MTF2", effort_label="T2", flow_label="θ̇2"),
        Bond("MTF2", "j_w3", effort_label="T2θ̇2/θ̇3", flow_label="θ̇3"),
        Bond("j_w3", "load", effort_label="T3", flow_label="θ̇3"),
    ]
    sig = list(g2.signals) + [
        Signal("omega1", "flow", of="j_w1", label="θ̇1"),
        Signal("omega3", "expression", expr="n1*omega1 + n2*omega2", label="θ̇3 (8.6)", pos=(7.6, 0.75)),
    ]
    p = g1.parameter_values | g2.parameter_values
    return BondGraph(els, bonds, sig, p, name="two-input",
                     description="thesis Figs. 8.4-8.5: two-input form with velocity-ratio moduli (8.19)")

