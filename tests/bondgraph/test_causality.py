"""Sequential causality assignment (thesis section 8.5) on textbook graphs with known answers."""

from __future__ import annotations

import pytest

from hymac.bondgraph import (GY, TF, Bond, BondGraph, CausalityError, I, One, Se, Sf, Zero,
                             assign_causality, derive)

from . import graphs


def test_mass_spring_damper_integral_storage_and_resistance_causality():
    c = assign_causality(graphs.mass_spring_damper())
    # force source imposes effort on the junction; I receives effort (integral),
    # C imposes effort on the junction (integral), the damper receives flow (e = b f)
    assert c.stroke == {"bF": "v", "bm": "m", "bk": "v", "bb": "v"}
    assert c.integral == ("m", "spring") and c.derivative == () and c.conflicts == ()
    assert c.arbitrary == ()


def test_parallel_rlc_on_a_zero_junction_gives_conductance_causality():
    c = assign_causality(graphs.parallel_rlc())
    # C sets the common voltage; R and L receive it; the current source receives it too
    assert c.stroke == {"b1": "Is", "b2": "R", "b3": "L", "b4": "u"}
    assert c.integral == ("L", "C") and not c.conflicts


def test_dc_motor_strokes_match_figure_8_5():
    c = assign_causality(graphs.dc_motor())
    # eq. (8.20)-(8.25): E_r = Kg - E_b - E_l computed at the junction, I = E_r / R ...
    assert c.stroke == {"b1": "ia", "b2": "ia", "b3": "La", "b4": "ia", "b5": "w", "b6": "J", "b7": "w"}
    assert c.integral == ("La", "J")
    assert c.log[0].startswith("fixed causality of Se V")


def test_transformer_passes_and_gyrator_inverts_causality():
    def graph(two_port):
        return BondGraph([Sf("S", "1"), two_port, One("j"), I("m", inertance="1")],
                         [Bond("S", "X", "b1"), Bond("X", "j", "b2"), Bond("j", "m", "b3")])

    tf = assign_causality(graph(TF("X", modulus="2")))
    gy = assign_causality(graph(GY("X", modulus="2")))
    # a flow source through a TF still imposes flow: the inertia becomes dependent
    assert tf.derivative == ("m",) and tf.stroke["b2"] == "X"
    # through a GY the flow becomes an effort: the inertia keeps integral causality
    assert gy.integral == ("m",) and gy.stroke["b2"] == "j"


def test_rigidly_coupled_inertias_are_reported_as_derivative_causality():
    c = assign_causality(graphs.rigid_pair())
    assert c.integral == ("m1",) and c.derivative == ("m2",)
    assert [k.kind for k in c.conflicts] == ["derivative_causality"]
    assert c.conflicts[0].elements == ("m2",)
    assert "m2" in c.conflicts[0].message and "dependent" in c.conflicts[0].message
    assert c.is_solvable


def test_storage_order_decides_which_inertia_is_dependent():
    g = graphs.rigid_pair()
    els = list(g.elements)
    i1, i2 = els.index(g.element("m1")), els.index(g.element("m2"))
    els[i1], els[i2] = els[i2], els[i1]
    c = assign_causality(BondGraph(els, g.bonds, g.signals, g.parameters))
    assert c.integral == ("m2",) and c.derivative == ("m1",)


@pytest.mark.parametrize("junction, source", [(Zero, Se), (One, Sf)])
def test_two_sources_fighting_over_a_junction_are_a_conflict(junction, source):
    g = BondGraph([source("A", "1"), source("B", "2"), junction("j"), I("m", inertance="1")],
                  [Bond("A", "j"), Bond("B", "j"), Bond("j", "m")])
    c = assign_causality(g)
    assert not c.is_solvable
    jc = [k for k in c.conflicts if k.kind == "junction_conflict"]
    assert len(jc) == 1 and set(jc[0].elements) >= {"j", "A", "B"}
    with pytest.raises(CausalityError, match="j"):
        derive(g)


def test_resistor_ladder_needs_an_arbitrary_choice():
    c = assign_causality(graphs.resistor_ladder())
    assert c.arbitrary == ("R1",)
    assert c.integral == () and not c.conflicts


def test_every_bond_gets_exactly_one_stroke_on_the_hybrid_graph():
    from hymac.bondgraph import hybrid_graph

    g = hybrid_graph()
    c = assign_causality(g)
    assert set(c.stroke) == {b.name for b in g.bonds}
    for b in g.bonds:
        assert c.stroke[b.name] in (b.tail, b.head)
