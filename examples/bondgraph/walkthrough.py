"""Describe -> causality -> drawing -> equations -> simulation, with hymac.bondgraph.

Run:  python examples/bondgraph/walkthrough.py [output folder]   (default: hymac-out/walkthrough)
"""

from __future__ import annotations

import sys
from pathlib import Path

from hymac.bondgraph import (GY, Bond, BondGraph, I, One, R, Se, assign_causality, derive,
                             hybrid_graph, linearize, simulate)
from hymac.bondgraph.crosscheck import compare_with_lagrange
from hymac.bondgraph.draw import draw, save_figure


def main(out: Path) -> None:
    # 1. a dc motor with an inertia load and viscous friction (thesis eq. (8.2)-(8.3))
    motor = BondGraph(
        [Se("V", "V"), One("i"), R("Ra", resistance="Ra"), I("La", inertance="La"),
         GY("K", modulus="K"), One("w"), I("J", inertance="J"), R("b", resistance="b")],
        [Bond("V", "i"), Bond("i", "Ra"), Bond("i", "La"), Bond("i", "K"),
         Bond("K", "w"), Bond("w", "J"), Bond("w", "b")],
        parameters=dict(V=12.0, Ra=1.2, La=0.05, K=0.3, J=0.02, b=0.004), name="dc-motor")
    causal = assign_causality(motor)                 # section 8.5
    eq = derive(motor, causal)                       # states p_La, p_J
    print(eq.text())
    save_figure(draw(motor, causal, title="dc motor: causal bond graph"), out / "dc_motor")
    sim = simulate(eq, 1.0)
    print("speed after 1 s:", sim.state("p_J")[-1] / 0.02, "rad/s")
    lm = linearize(motor, outputs=["f_b6"])          # speed = flow of the inertia bond
    print("A =", lm.A.tolist(), " B =", lm.B.tolist())

    # 2. the full nonlinear hybrid rig: crank and slider reduced into the motor inertias
    hybrid = hybrid_graph()
    c = assign_causality(hybrid)
    print("derivative causality:", c.derivative)
    save_figure(draw(hybrid, c, title="hybrid rig: causal bond graph"), out / "hybrid")
    check = compare_with_lagrange(t_end=0.3, n=301)
    print(f"max relative deviation from the Lagrange model: {check.max_relative:.2e}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("hymac-out/walkthrough"))
