"""Energy bookkeeping: every junction and two-port conserves power at any state
(thesis section 8.3.2: "the junctions are power conserving at each instant"), and the
stored energy of the full hybrid graph, including its dependent inertias, changes by
exactly the supplied minus the dissipated work."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hymac.bondgraph import HybridRig, derive, hybrid_graph, numeric, simulate

from . import graphs

_CASES = {
    "dc-motor": graphs.dc_motor,
    "rigid-pair": graphs.rigid_pair,
    "ladder": lambda: graphs.resistor_ladder(True),
    "parallel-rlc": graphs.parallel_rlc,
    "crank-damper": graphs.crank_with_damper,
    "hybrid": lambda: hybrid_graph(HybridRig(Cd1=0.01, Cd2=0.002)),
}
_MODELS: dict = {}


def _model(name):
    if name not in _MODELS:
        g = _CASES[name]()
        _MODELS[name] = (g, numeric(derive(g)))
    return _MODELS[name]


def _check_power(g, vals):
    scale = max(1.0, max(abs(e * f) for e, f in vals.values()))
    for el in g.elements:
        bonds = g.bonds_of(el.name)
        if el.kind in ("0", "1"):
            total = sum((1 if b.head == el.name else -1) * vals[b.name][0] * vals[b.name][1] for b in bonds)
            assert abs(total) <= 1e-10 * scale, (el.name, total)
            common = 0 if el.kind == "0" else 1
            ref = vals[bonds[0].name][common]
            for b in bonds:
                assert vals[b.name][common] == pytest.approx(ref, rel=1e-12, abs=1e-12 * scale)
        elif el.kind in ("TF", "GY", "MTF", "MGY"):
            b_in = next(b for b in bonds if b.head == el.name)
            b_out = next(b for b in bonds if b.tail == el.name)
            p_in = vals[b_in.name][0] * vals[b_in.name][1]
            p_out = vals[b_out.name][0] * vals[b_out.name][1]
            assert p_in == pytest.approx(p_out, rel=1e-10, abs=1e-10 * scale), el.name


@pytest.mark.parametrize("name", sorted(_CASES))
@settings(max_examples=30, deadline=None)
@given(data=st.data())
def test_junctions_and_two_ports_conserve_power(name, data):
    g, model = _model(name)
    n = len(model.x0)
    x = np.array(data.draw(st.lists(st.floats(-50, 50, allow_nan=False), min_size=n, max_size=n)))
    t = data.draw(st.floats(0, 2))
    _check_power(g, model.bonds(t, x))


def test_hybrid_energy_balance_over_a_run():
    rig = HybridRig(Cd1=0.01, Cd2=0.002)
    g = hybrid_graph(rig)
    eq = derive(g)
    model = numeric(eq)
    t = np.linspace(0.0, 0.2, 4001)
    sim = simulate(model, 0.2, t_eval=t, rtol=1e-11, atol=1e-12)
    storage = [e.name for e in g.elements if e.kind in ("I", "C")]
    sources = [e.name for e in g.elements if e.kind in ("Se", "Sf")]
    resist = [e.name for e in g.elements if e.kind == "R"]
    H, P = [], []
    for k in range(t.size):
        v = model.bonds(t[k], sim.x[:, k])
        bond = {el: g.bonds_of(el)[0] for el in storage + sources + resist}
        # stored energy 1/2 I f^2 of every inertia, dependent ones included
        H.append(sum(0.5 * float(g.element(el).inertance.xreplace(
            {s: val for s, val in eq.parameters.items()})) * v[bond[el].name][1] ** 2 for el in storage))
        P.append(sum(v[bond[el].name][0] * v[bond[el].name][1] for el in sources)
                 - sum(v[bond[el].name][0] * v[bond[el].name][1] for el in resist))
    H, P = np.array(H), np.array(P)
    work = np.concatenate([[0.0], np.cumsum(0.5 * (P[1:] + P[:-1]) * np.diff(t))])
    assert H[-1] > 100.0  # the machine has run up
    np.testing.assert_allclose(H - H[0], work, atol=2e-4 * H[-1])
