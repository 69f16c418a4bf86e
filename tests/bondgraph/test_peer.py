"""Peer checks on the linear dc motor with an inertia load and viscous friction:
a closed-form hand derivation, python-control, and BondGraphTools (when installed)."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

from hymac.bondgraph import derive, linearize, simulate, to_statespace

from . import graphs

P = dict(V=12.0, Ra=1.2, La=0.05, K=0.3, J=0.02, b=0.004)


def _closed_form_tf(s):
    """w(s)/V(s) = K / ((La s + Ra)(J s + b) + K^2), from eq. (8.2)-(8.3) by hand."""
    return P["K"] / ((P["La"] * s + P["Ra"]) * (P["J"] * s + P["b"]) + P["K"] ** 2)


def _closed_form_step(t):
    """Speed after a step of V from rest: partial fractions of K V / (s a (s - s1)(s - s2))."""
    a = P["La"] * P["J"]
    bb = P["La"] * P["b"] + P["Ra"] * P["J"]
    c = P["Ra"] * P["b"] + P["K"] ** 2
    s1, s2 = np.roots([a, bb, c]).astype(complex)
    kv = P["K"] * P["V"] / a
    y = kv * (1 / (s1 * s2) + np.exp(s1 * t) / (s1 * (s1 - s2)) + np.exp(s2 * t) / (s2 * (s2 - s1)))
    return y.real


def test_transfer_function_matches_the_hand_derivation():
    lm = linearize(graphs.dc_motor(**P), outputs=["f_b6"])  # flow of the inertia bond = speed
    assert lm.inputs == ("V",)
    for w in (0.0, 0.3, 3.0, 30.0, 300.0):
        s = 1j * w
        g = (lm.C @ np.linalg.solve(s * np.eye(2) - lm.A, lm.B) + lm.D)[0, 0]
        assert g == pytest.approx(_closed_form_tf(s), rel=1e-12)


def test_step_response_matches_the_closed_form():
    t = np.linspace(0.0, 2.0, 401)
    g = graphs.dc_motor(**P)
    sim = simulate(derive(g), 2.0, t_eval=t, rtol=1e-11, atol=1e-13)
    w = sim.state("p_J") / P["J"]
    np.testing.assert_allclose(w, _closed_form_step(t), rtol=1e-8, atol=1e-9)


def test_python_control_state_space():
    control = pytest.importorskip("control")
    sys_ = to_statespace(graphs.dc_motor(**P), outputs=["f_b6", "f_b3"])
    assert isinstance(sys_, control.StateSpace)
    assert sys_.input_labels == ["V"] and sys_.output_labels == ["f_b6", "f_b3"]
    assert sys_.state_labels == ["p_La", "p_J"]
    t = np.linspace(0, 2.0, 401)
    resp = control.forced_response(sys_, T=t, U=np.full_like(t, P["V"]))
    np.testing.assert_allclose(resp.outputs[0], _closed_form_step(t), rtol=1e-6, atol=1e-8)
    tf = control.ss2tf(sys_[0, 0])
    den = np.array(tf.den[0][0]) / tf.den[0][0][0]
    a = P["La"] * P["J"]
    np.testing.assert_allclose(den, [1, (P["La"] * P["b"] + P["Ra"] * P["J"]) / a,
                                     (P["Ra"] * P["b"] + P["K"] ** 2) / a], rtol=1e-10)


def test_statespace_refuses_a_nonlinear_graph():
    from hymac.errors import InputError

    with pytest.raises(InputError, match="not linear"):
        linearize(graphs.crank_with_damper())


def _bgt_model():
    bgt = pytest.importorskip("BondGraphTools")
    model = bgt.new(name="dc_motor")
    V = bgt.new("Se", name="V", value=P["V"])
    Ra = bgt.new("R", name="Ra", value=P["Ra"])
    La = bgt.new("I", name="La", value=P["La"])
    K = bgt.new("GY", name="K", value=P["K"])
    J = bgt.new("I", name="J", value=P["J"])
    b = bgt.new("R", name="b", value=P["b"])
    j1, j2 = bgt.new("1"), bgt.new("1")
    bgt.add(model, V, Ra, La, K, J, b, j1, j2)
    for a, c in [(V, j1), (j1, Ra), (j1, La), (j1, (K, 0)), ((K, 1), j2), (j2, J), (j2, b)]:
        bgt.connect(a, c)
    return model


def test_bondgraphtools_gives_the_same_system_and_response():
    model = _bgt_model()
    sv = model.state_vars  # {'x_0': (I: La, 'p_0'), 'x_1': (I: J, 'p_0')}
    names = [sv[k][0].name for k in sorted(sv)]
    assert names == ["La", "J"]
    x = [sp.Symbol(f"x_{i}") for i in range(2)]
    dx = [sp.Symbol(f"dx_{i}") for i in range(2)]
    sol = sp.solve(model.constitutive_relations, dx, dict=True)[0]
    f_bgt = sp.lambdify([x], [sol[d] for d in dx], "numpy")
    A_bgt = np.array(sp.Matrix([sol[d] for d in dx]).jacobian(x).tolist(), dtype=float)

    lm = linearize(graphs.dc_motor(**P))
    # BondGraphTools orients both gyrator ports inwards, hymac uses through power (port 2
    # out): the mechanical momentum has the opposite sign, x_bgt = T x with T = diag(1, -1).
    T = np.diag([1.0, -1.0])
    np.testing.assert_allclose(A_bgt, T @ lm.A @ T, rtol=1e-12)
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(A_bgt)),
                               np.sort_complex(np.linalg.eigvals(lm.A)), rtol=1e-12)

    t = np.linspace(0, 2.0, 201)
    peer = solve_ivp(lambda _t, y: f_bgt(y), (0, 2.0), [0.0, 0.0], t_eval=t, rtol=1e-11, atol=1e-13, method="Radau")
    ours = simulate(derive(graphs.dc_motor(**P)), 2.0, t_eval=t, rtol=1e-11, atol=1e-13)
    np.testing.assert_allclose(peer.y[0], ours.state("p_La"), rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(-peer.y[1], ours.state("p_J"), rtol=1e-8, atol=1e-10)


def test_linearize_reduces_a_dependent_inertia_and_its_effort_output():
    p = dict(F=3.0, m1=2.0, n=0.5, m2=8.0, c=0.7)
    lm = linearize(graphs.rigid_pair(**p), outputs=["p_m1", "e_b5"])
    m = p["m1"] + p["n"] ** 2 * p["m2"]
    np.testing.assert_allclose(lm.A, [[-p["n"] ** 2 * p["c"] / m]], rtol=1e-12)
    np.testing.assert_allclose(lm.B, [[p["m1"] / m]], rtol=1e-12)
    # effort on the dependent inertia: m2 d/dt(n p1 / m1) = m2 n / m1 (A p1 + B F)
    k = p["m2"] * p["n"] / p["m1"]
    np.testing.assert_allclose(lm.C, [[1.0], [k * lm.A[0, 0]]], rtol=1e-12)
    np.testing.assert_allclose(lm.D, [[0.0], [k * lm.B[0, 0]]], rtol=1e-12)
