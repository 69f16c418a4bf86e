"""Bond graphs for hybrid machines (thesis chapter 8, extended to the nonlinear rig).

Describe a machine as a bond graph, let hymac assign causality (section 8.5), draw it with
causal strokes and power half-arrows, read its state equations and simulate them::

    from hymac.bondgraph import (BondGraph, Bond, Se, R, I, GY, One,
                                 assign_causality, derive, simulate)
    g = BondGraph(
        [Se("V", "12"), One("j1"), R("Ra", resistance="Ra"), I("La", inertance="La"),
         GY("K", modulus="K"), One("j2"), I("J", inertance="J"), R("b", resistance="b")],
        [Bond("V", "j1"), Bond("j1", "Ra"), Bond("j1", "La"), Bond("j1", "K"),
         Bond("K", "j2"), Bond("j2", "J"), Bond("j2", "b")],
        parameters={"Ra": 1.0, "La": 0.5, "K": 0.1, "J": 0.01, "b": 0.001})
    eq = derive(g)            # causality assigned on the way
    print(eq.text())
    result = simulate(eq, 1.0)

Modules, one concept each: :mod:`.expressions` (parsing of constitutive expressions),
:mod:`.elements` (table A.4.1), :mod:`.graph` (bonds, signals, the graph, word bond
graph), :mod:`.causality` (SCAP, section 8.5), :mod:`.ordering` (dependency order and
algebraic loops), :mod:`.equations` (sympy state equations), :mod:`.printing` (text and
LaTeX), :mod:`.simulate` (lambdify + scipy), :mod:`.linear` (A, B, C, D and the
python-control export), :mod:`.layout` and :mod:`.draw` (matplotlib, imported lazily),
:mod:`.toml_io` (TOML form), :mod:`.rig` and :mod:`.models` (the hybrid arrangement),
:mod:`.lagrange` and :mod:`.crosscheck` (independent references), :mod:`.api` (the
``hymac bondgraph`` job).
"""

from .causality import CausalityResult, Conflict, assign_causality
from .elements import GY, MGY, MTF, TF, C, Element, I, One, R, S, Se, Sf, Zero
from .equations import CausalityError, StateEquations, derive
from .graph import Bond, BondGraph, Signal, WordBondGraph
from .linear import LinearModel, linearize, to_statespace
from .models import (HybridRig, constant_speed_motor_graph, hybrid_graph, servo_motor_graph,
                     two_input_graph)
from .simulate import NumericModel, SimulationResult, numeric, simulate
from .toml_io import dump, dumps, load, loads

__all__ = [
    "Element", "Se", "Sf", "S", "R", "C", "I", "TF", "GY", "MTF", "MGY", "Zero", "One",
    "Bond", "Signal", "BondGraph", "WordBondGraph",
    "assign_causality", "CausalityResult", "Conflict", "CausalityError",
    "derive", "StateEquations", "numeric", "NumericModel", "simulate", "SimulationResult",
    "linearize", "LinearModel", "to_statespace",
    "load", "loads", "dump", "dumps",
    "HybridRig", "hybrid_graph", "constant_speed_motor_graph", "servo_motor_graph", "two_input_graph",
]
