"""Property-based tests of causality and equations on random tree-shaped bond graphs:
whenever SCAP reports no junction conflict every constraint of section 8.3.3 holds, the
equations derive, and every junction and two-port conserves power at random states."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from hymac.bondgraph import (GY, TF, Bond, BondGraph, C, CausalityError, I, One, R, Se, Sf, Zero,
                             assign_causality, derive, numeric)
from hymac.errors import HymacError

from .test_energy import _check_power

LEAVES = ("R", "C", "I", "Se", "Sf")


@st.composite
def tree_graphs(draw):
    els, bonds, params = [], [], {}
    counter = iter(range(10_000))

    def new(kind):
        return f"{kind.lower()}{next(counter)}"

    def grow(junction, depth):
        for _ in range(draw(st.integers(1, 3))):
            choice = draw(st.sampled_from(LEAVES + ("J", "TF", "GY") if depth < 3 else LEAVES))
            out = draw(st.booleans())  # power direction of the new bond
            if choice in LEAVES:
                name = new(choice)
                val = draw(st.floats(0.2, 5.0))
                params[f"k_{name}"] = val
                cls = {"R": R, "C": C, "I": I, "Se": Se, "Sf": Sf}[choice]
                kw = {"R": "resistance", "C": "capacitance", "I": "inertance", "Se": "effort", "Sf": "flow"}[choice]
                els.append(cls(name, **{kw: f"k_{name}"}))
                # passive elements take power in (an R fed backwards would be a negative
                # resistance); a source may deliver or absorb
                if choice in ("R", "C", "I"):
                    out = True
                bonds.append(Bond(junction, name) if out else Bond(name, junction))
            else:
                jn = new("j")
                els.append((Zero if draw(st.booleans()) else One)(jn))
                if choice == "J":
                    bonds.append(Bond(junction, jn) if out else Bond(jn, junction))
                else:
                    tn = new(choice)
                    params[f"k_{tn}"] = draw(st.floats(0.3, 3.0))
                    els.append((TF if choice == "TF" else GY)(tn, modulus=f"k_{tn}"))
                    bonds.extend([Bond(junction, tn), Bond(tn, jn)] if out else [Bond(jn, tn), Bond(tn, junction)])
                grow(jn, depth + 1)

    root = "root"
    els.append((Zero if draw(st.booleans()) else One)(root))
    grow(root, 0)
    return BondGraph(els, bonds, parameters=params)


def _constraints_hold(g, c):
    for el in g.elements:
        bonds = g.bonds_of(el.name)
        at = [c.stroke[b.name] == el.name for b in bonds]
        if el.kind == "0":
            assert sum(at) == 1, el.name
        elif el.kind == "1":
            assert sum(not a for a in at) == 1, el.name
        elif el.kind == "TF":
            assert sum(at) == 1, el.name
        elif el.kind == "GY":
            assert at[0] == at[1], el.name
        elif el.kind == "Se":
            assert not at[0]
        elif el.kind == "Sf":
            assert at[0]
        elif el.kind == "I":
            assert at[0] == (el.name in c.integral)
        elif el.kind == "C":
            assert (not at[0]) == (el.name in c.integral)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(g=tree_graphs(), seed=st.integers(0, 2**31 - 1))
def test_random_tree_graphs(g, seed):
    c = assign_causality(g)
    assert set(c.stroke) == {b.name for b in g.bonds}
    storage = {e.name for e in g.elements if e.kind in ("C", "I")}
    assert set(c.integral) | set(c.derivative) == storage and not set(c.integral) & set(c.derivative)
    if not c.is_solvable:
        event("junction conflict")
        with pytest.raises(CausalityError):
            derive(g, c)
        return
    _constraints_hold(g, c)
    try:
        eq = derive(g, c)
    except HymacError as exc:  # a dependent storage fed by another dependent storage
        assert "second order" in str(exc)
        event("second-order derivative causality")
        return
    event("derived" + (" with derivative causality" if c.derivative else "")
          + (" with algebraic loop" if eq.algebraic_loops else ""))
    assert len(eq.states) == len(c.integral)
    model = numeric(eq)
    rng = np.random.default_rng(seed)
    for _ in range(3):
        x = rng.normal(size=len(eq.states)) * 3
        vals = model.bonds(float(rng.uniform(0, 1)), x)
        assert all(np.isfinite(v).all() for v in vals.values())
        _check_power(g, vals)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(g=tree_graphs())
def test_random_graphs_round_trip_through_toml(g):
    from hymac.bondgraph import dumps, loads

    assert loads(dumps(g)) == g
