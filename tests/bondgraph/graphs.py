"""Textbook bond graphs with known causality and hand-derived equations (Karnopp, Margolis
& Rosenberg, "System Dynamics", ch. 4-5; thesis section 8.5)."""

from __future__ import annotations

from hymac.bondgraph import GY, MTF, TF, BondGraph, Bond, C, I, One, R, Se, Sf, Signal, Zero


def mass_spring_damper(**p) -> BondGraph:
    """Force F on a mass m, spring k (C = 1/k), damper b, all at one velocity (1-junction)."""
    par = dict(F=2.0, m=1.5, k=40.0, b=0.8) | p
    return BondGraph(
        [Se("F", "F"), One("v"), I("m", inertance="m"), C("spring", capacitance="1/k"), R("b", resistance="b")],
        [Bond("F", "v", "bF"), Bond("v", "m", "bm"), Bond("v", "spring", "bk"), Bond("v", "b", "bb")],
        parameters=par, name="msd")


def series_rlc(**p) -> BondGraph:
    """Voltage source with R, L, C in series (one current: 1-junction)."""
    par = dict(V=5.0, R=10.0, L=0.1, Cap=1e-3) | p
    return BondGraph(
        [Se("V", "V"), One("i"), R("R", resistance="R"), I("L", inertance="L"), C("C", capacitance="Cap")],
        [Bond("V", "i", "b1"), Bond("i", "R", "b2"), Bond("i", "L", "b3"), Bond("i", "C", "b4")],
        parameters=par, name="rlc")


def parallel_rlc(**p) -> BondGraph:
    """Current source feeding R, L, C in parallel (one voltage: 0-junction)."""
    par = dict(Is=0.3, R=50.0, L=0.2, Cap=2e-3) | p
    return BondGraph(
        [Sf("Is", "Is"), Zero("u"), R("R", resistance="R"), I("L", inertance="L"), C("C", capacitance="Cap")],
        [Bond("Is", "u", "b1"), Bond("u", "R", "b2"), Bond("u", "L", "b3"), Bond("u", "C", "b4")],
        parameters=par, name="parallel-rlc")


def dc_motor(**p) -> BondGraph:
    """Armature V -> R, L -> GY(K) -> inertia J with viscous friction b (thesis eq. (8.2)-(8.3))."""
    par = dict(V=12.0, Ra=1.2, La=0.05, K=0.3, J=0.02, b=0.004) | p
    return BondGraph(
        [Se("V", "V"), One("ia"), R("Ra", resistance="Ra"), I("La", inertance="La"), GY("K", modulus="K"),
         One("w"), I("J", inertance="J"), R("b", resistance="b")],
        [Bond("V", "ia", "b1"), Bond("ia", "Ra", "b2"), Bond("ia", "La", "b3"), Bond("ia", "K", "b4"),
         Bond("K", "w", "b5"), Bond("w", "J", "b6"), Bond("w", "b", "b7")],
        parameters=par, name="dc-motor")


def rigid_pair(**p) -> BondGraph:
    """Force on m1, rigidly geared (TF n) to m2: the textbook derivative-causality case."""
    par = dict(F=3.0, m1=2.0, n=0.5, m2=8.0, c=0.7) | p
    return BondGraph(
        [Se("F", "F"), One("v1"), I("m1", inertance="m1"), TF("n", modulus="n"), One("v2"),
         I("m2", inertance="m2"), R("c", resistance="c")],
        [Bond("F", "v1", "b1"), Bond("v1", "m1", "b2"), Bond("v1", "n", "b3"), Bond("n", "v2", "b4"),
         Bond("v2", "m2", "b5"), Bond("v2", "c", "b6")],
        parameters=par, name="rigid-pair")


def resistor_ladder(with_inductor: bool = False, **p) -> BondGraph:
    """E -> R1 in series with (R2 || R3): the textbook algebraic loop (no storage decides
    the resistors' causality)."""
    par = dict(E=10.0, R1=1.0, R2=2.0, R3=3.0, L=0.5) | p
    els = [Se("E", "E"), One("a"), R("R1", resistance="R1"), Zero("z"), R("R2", resistance="R2"),
           R("R3", resistance="R3")]
    bonds = [Bond("E", "a", "b1"), Bond("a", "R1", "b2"), Bond("a", "z", "b3"), Bond("z", "R2", "b4"),
             Bond("z", "R3", "b5")]
    if with_inductor:
        els.append(I("L", inertance="L"))
        bonds.append(Bond("z", "L", "b6"))
    else:
        par.pop("L")
    return BondGraph(els, bonds, parameters=par, name="ladder")


def crank_with_damper(**p) -> BondGraph:
    """Torque T on a crank inertia J driving through an MTF (modulus mu(theta) = r sin theta)
    a damper b: the modulus is activated by the crank angle theta = integral of the crank speed."""
    par = dict(T=0.5, J=0.01, r=0.05, b=30.0) | p
    return BondGraph(
        [Se("T", "T"), One("w"), I("J", inertance="J"), MTF("crank", modulus="r*sin(theta)"), One("v"),
         R("b", resistance="b")],
        [Bond("T", "w", "b1"), Bond("w", "J", "b2"), Bond("w", "crank", "b3"), Bond("crank", "v", "b4"),
         Bond("v", "b", "b5")],
        [Signal("theta", "displacement", of="w", initial=0.3)],
        parameters=par, name="crank-damper")
