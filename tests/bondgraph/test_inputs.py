"""Bad input through the Python API raises InputError(field, value, constraint)."""

from __future__ import annotations

import pytest
import sympy as sp

from hymac.bondgraph import (GY, MTF, TF, Bond, BondGraph, C, I, One, R, Se, Signal, Zero, derive,
                             numeric, simulate)
from hymac.bondgraph.expressions import as_expression
from hymac.errors import InputError

from . import graphs


@pytest.mark.parametrize("make, field, words", [
    (lambda: R("r1", resistance=1.0, effort="f"), "r1", "exactly one"),
    (lambda: R("r1", resistance=-2.0), "r1.resistance", ">= 0"),
    (lambda: C("c1", capacitance=0.0), "c1.capacitance", "> 0"),
    (lambda: I("i1"), "i1", "exactly one"),
    (lambda: I("i1", inertance=1.0, initial="x"), "i1.initial", "real number"),
    (lambda: TF("t1", modulus=0), "t1.modulus", "non-zero"),
    (lambda: Se("s1", effort=True), "s1.effort", "number"),
    (lambda: Se("s1", effort="f*2"), "s1.effort", "port variable"),
    (lambda: R("r1", effort="e*2"), "r1.effort", "port variable"),
    (lambda: Se("lambda", effort=1), "element['lambda'].name", "reserved"),
    (lambda: Se("sin", effort=1), "element['sin'].name", "reserved"),
    (lambda: Se("a b", effort=1), "element['a b'].name", "identifier"),
    (lambda: Se("s1", effort=1, pos=(1,)), "s1.pos", "pair"),
    (lambda: Signal("s", "expression"), "signal[s].expr", "needs expr"),
    (lambda: Signal("s", "flow"), "signal[s].of", "needs 'of'"),
])
def test_element_and_signal_errors(make, field, words):
    with pytest.raises(InputError) as info:
        make()
    assert info.value.field == field and words in info.value.constraint


def test_imaginary_or_infinite_expressions_are_refused():
    with pytest.raises(InputError, match="finite real"):
        as_expression("x", "sqrt(-1)")
    with pytest.raises(InputError, match="finite real"):
        as_expression("x", "1/0")
    assert as_expression("x", "I*E*S*Q") == sp.Symbol("I", real=True) * sp.Symbol("E", real=True) \
        * sp.Symbol("S", real=True) * sp.Symbol("Q", real=True)


def _two(tf, bonds):
    return BondGraph([Se("s", 1), One("a"), tf, One("b"), I("m", inertance=1)], bonds)


def test_graph_level_errors():
    with pytest.raises(InputError, match="one pointing in"):
        _two(TF("n", modulus=2), [Bond("s", "a"), Bond("a", "n"), Bond("b", "n"), Bond("b", "m")])
    with pytest.raises(InputError, match="use MTF/MGY"):
        BondGraph([Se("s", 1), One("a"), GY("k", modulus="w"), One("b"), I("m", inertance=1)],
                  [Bond("s", "a"), Bond("a", "k"), Bond("k", "b"), Bond("b", "m")],
                  [Signal("w", "flow", of="a")])
    with pytest.raises(InputError, match="two bonds"):
        BondGraph([Se("s", 1), One("a"), MTF("k", modulus="w"), One("b"), I("m", inertance=1)],
                  [Bond("s", "a"), Bond("a", "k"), Bond("k", "b"), Bond("b", "m")],
                  [Signal("w", "flow", of="k")])
    with pytest.raises(InputError, match="different elements"):
        BondGraph([Zero("z")], [Bond("z", "z")])
    with pytest.raises(InputError, match="must be finite"):
        BondGraph([Se("s", "V"), I("m", inertance=1)], [Bond("s", "m")], parameters={"V": float("nan")})
    with pytest.raises(InputError, match="e, f, p, q"):
        BondGraph([Se("s", "2"), I("m", inertance=1)], [Bond("s", "m")], parameters={"q": 1.0})


def test_junction_signal_must_be_its_common_variable():
    with pytest.raises(InputError, match="no common effort"):
        BondGraph([Se("s", "1"), One("a"), I("m", inertance=1), R("r", resistance="z")],
                  [Bond("s", "a"), Bond("a", "m"), Bond("a", "r")],
                  [Signal("z", "effort", of="a")])


def test_simulation_inputs():
    eq = derive(graphs.dc_motor())
    with pytest.raises(InputError, match="t_end"):
        simulate(eq, -1.0)
    with pytest.raises(InputError, match="x0"):
        simulate(eq, 1.0, x0=[0.0])
    with pytest.raises(InputError, match="not a parameter"):
        numeric(eq, {"nope": 1.0})
    with pytest.raises(InputError, match="without inputs"):
        numeric(derive(graphs.dc_motor(), inputs=["V"]))
    with pytest.raises(InputError, match="Se or Sf"):
        derive(graphs.dc_motor(), inputs=["Ra"])
    with pytest.raises(InputError, match="must be one of"):
        simulate(eq, 0.1).state("p_X")


def test_zero_resistance_in_conductance_causality_is_reported():
    from hymac.errors import HymacError

    eq = derive(graphs.parallel_rlc(R=0.0))
    with pytest.raises(HymacError, match="not finite"):
        numeric(eq)


def test_signal_of_a_junction_must_be_its_common_variable_at_construction():
    with pytest.raises(InputError, match="no common flow"):
        BondGraph([Se("s", "1"), Zero("a"), I("m", inertance=1)], [Bond("s", "a"), Bond("a", "m")],
                  [Signal("th", "displacement", of="a")])


def test_names_clashing_with_generated_variables_are_refused():
    with pytest.raises(InputError, match="generated variable"):
        BondGraph([Se("s", "p_m"), I("m", inertance=1)], [Bond("s", "m")], parameters={"p_m": 1.0})
    with pytest.raises(InputError, match="generated variable"):
        BondGraph([Se("s", "e_b1"), I("m", inertance=1)], [Bond("s", "m")],
                  [Signal("e_b1", "expression", expr="1")])
