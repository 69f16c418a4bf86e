"""The thesis' hybrid arrangement: simplified graphs (Figs. 8.2-8.5) and the full nonlinear
graph cross-checked against an independent Lagrange model and hymac.simulation."""

from __future__ import annotations

import numpy as np
import pytest

from hymac.bondgraph import (HybridRig, assign_causality, constant_speed_motor_graph, derive,
                             hybrid_graph, servo_motor_graph, simulate, two_input_graph)
from hymac.bondgraph.crosscheck import compare_with_lagrange, compare_with_production
from hymac.bondgraph.lagrange import slider_derivatives
from hymac.errors import HymacError, InputError


def test_rig_defaults_are_the_thesis_rig_toml():
    assert HybridRig.from_toml() == HybridRig()
    assert HybridRig.from_toml(gains="rdr").Kg1 == 85.0


def test_full_graph_causality_reduces_crank_and_slider():
    c = assign_causality(hybrid_graph())
    assert c.integral == ("L1", "J1", "L2", "J2")
    assert c.derivative == ("Jc", "mb")
    assert {k.elements for k in c.conflicts} == {("Jc",), ("mb",)}
    eq = derive(hybrid_graph())
    assert eq.state_names == ("p_L1", "p_J1", "p_L2", "p_J2", "theta2", "theta3")


def test_slider_crank_modulus_and_its_derivative():
    rig = HybridRig()
    th = np.linspace(-3, 3, 41)
    xp, xpp = slider_derivatives(th, rig.r, rig.l)
    x = lambda a: rig.r + rig.l - rig.r * np.cos(a) - np.sqrt(rig.l**2 - (rig.r * np.sin(a)) ** 2)  # noqa: E731
    h = 1e-5
    np.testing.assert_allclose(xp, (x(th + h) - x(th - h)) / (2 * h), atol=1e-9)
    np.testing.assert_allclose(xpp, (x(th + h) - 2 * x(th) + x(th - h)) / h**2, atol=1e-4)


@pytest.mark.parametrize("rig", [
    HybridRig(),
    HybridRig(Cd1=0.01, Cd2=0.003, Ke1=1.10, command="0.5*sin(2*pi*t/0.2)"),
    HybridRig(command="0"),
], ids=["thesis-rig", "friction-and-Ke1-not-Kt1", "zero-command"])
def test_bond_graph_agrees_with_the_lagrange_model(rig):
    cc = compare_with_lagrange(rig, t_end=0.3, n=301)
    assert cc.max_relative < 1e-7, cc.max_abs
    # the run is not trivial: the constant-speed motor runs up, the servo moves
    assert np.max(cc.lagrange["omega1"]) > 100.0
    assert np.max(np.abs(cc.lagrange["I2"])) > 1.0


def test_agreement_is_integration_error_not_model_error():
    loose = compare_with_lagrange(t_end=0.2, n=201, rtol=1e-6, atol=1e-8)
    tight = compare_with_lagrange(t_end=0.2, n=201, rtol=1e-10, atol=1e-12)
    assert tight.max_relative < loose.max_relative / 100


def test_wrong_inertia_would_be_detected():
    """The comparison is sensitive: a 1 % error in the crank inertia of the bond graph shows."""
    rig = HybridRig()
    eq = derive(hybrid_graph(rig).with_parameters(Jc3=1.01 * (rig.J_c + rig.m_a * rig.r**2)))
    cc = compare_with_lagrange(rig, t_end=0.3, n=301, equations=eq)
    assert cc.max_relative > 1e-4


def test_bond_graph_agrees_with_hymac_simulation():
    pytest.importorskip("hymac.simulation.model")
    cc = compare_with_lagrange(HybridRig(Cd1=0.01, Cd2=0.003), t_end=0.3, n=301)
    prod = compare_with_production(cc, HybridRig(Cd1=0.01, Cd2=0.003))
    assert prod["available"], prod
    assert prod["max_relative"] < 1e-7, prod


def test_simplified_constant_speed_motor_reaches_kg1_over_k1():
    g = constant_speed_motor_graph()
    eq = derive(g)
    assert not eq.conflicts
    sim = simulate(eq, 1.5)
    w = sim.state("p_J1")[-1] / g.parameter_values["J1"]
    assert w == pytest.approx(171.0 / 1.146, rel=1e-6)


def test_simplified_servo_follows_its_command():
    rig = HybridRig(command="0.2")
    eq = derive(servo_motor_graph(rig))
    sim = simulate(eq, 1.0)
    assert sim.state("theta2")[-1] == pytest.approx(0.2, rel=1e-6)


def test_two_input_form_of_eq_8_19_is_not_determined():
    g = two_input_graph()
    c = assign_causality(g)
    assert c.derivative == ("J2",)
    with pytest.raises(HymacError, match="undetermined"):
        derive(g)


def test_bad_rig_values_are_rejected():
    with pytest.raises(InputError, match="rho"):
        HybridRig(rho=1.2)
    with pytest.raises(InputError, match="crank radius"):
        HybridRig(l=0.05)
    with pytest.raises(InputError, match="command"):
        HybridRig(command="theta2")


@pytest.mark.parametrize("kv2, underdamped", [(0.10, True), (0.80, False)])
def test_servo_test_loop_damping_from_the_linear_graph(kv2, underdamped):
    """Rig README: with Kg2 = 100 V/rad the servo loop is underdamped at Kv2 = 0.1 and close
    to critical near Kv2 = 0.8 (servo inertia alone; closed form with L2 neglected)."""
    from hymac.bondgraph import linearize

    rig = HybridRig(Kg2=100.0, Kv2=kv2, command="0")
    g = servo_motor_graph(rig).with_parameters(J2=rig.J_s)
    lm = linearize(g)
    assert lm.inputs == ("load",) and lm.states == ("p_L2", "p_J2", "theta2")
    lam = np.sort_complex(np.linalg.eigvals(lm.A))
    # exact characteristic polynomial by hand: L J s^3 + R J s^2 + K (K + Kv) s + K Kg = 0
    K, L, R_, J = rig.Kt2, rig.L2, rig.R2, rig.J_s
    roots = np.sort_complex(np.roots([L * J, R_ * J, K * (K + kv2), K * rig.Kg2]))
    np.testing.assert_allclose(lam, roots, rtol=1e-9)
    slow = sorted(lam, key=abs)[:2]
    zeta = -(slow[0] + slow[1]).real / (2 * np.sqrt(abs(slow[0] * slow[1])))
    zeta_l2_neglected = K * (K + kv2) / R_ / (2 * np.sqrt(J * K * rig.Kg2 / R_))
    assert zeta == pytest.approx(zeta_l2_neglected, rel=0.08)  # L2 shifts it by a few %
    if underdamped:
        assert abs(slow[0].imag) > 0 and zeta < 0.5
    else:
        assert 0.9 < zeta_l2_neglected < 1.2 and 0.85 < zeta < 1.2


def test_differential_satisfies_eq_8_6_and_8_19_at_random_states():
    """θ̇3 = (1-ρ) g θ̇1 + ρ θ̇2 (8.6) and T3 = (θ̇1/θ̇3) T1 + (θ̇2/θ̇3) T2 (8.19) on the bonds."""
    from hymac.bondgraph import numeric

    rig = HybridRig(Cd1=0.01)
    g = hybrid_graph(rig)
    model = numeric(derive(g))
    name = {(b.tail, b.head): b.name for b in g.bonds}
    rng = np.random.default_rng(3)
    for _ in range(10):
        x = rng.normal(size=6) * [0.1, 2.0, 0.001, 0.01, 1.0, 3.0]
        v = model.bonds(0.1, x)
        T1, w1 = v[name[("j_w1", "TF1")]]
        T2, w2 = v[name[("j_w2", "TF2")]]
        T3, w3 = v[name[("z_diff", "j_w3")]]
        assert w3 == pytest.approx((1 - rig.rho) * rig.g * w1 + rig.rho * w2, rel=1e-12)
        assert T3 == pytest.approx(w1 / w3 * T1 + w2 / w3 * T2, rel=1e-9)
        # and the fixed torque ratios of the differential: T1 = (1-ρ) g T3, T2 = ρ T3
        assert T1 == pytest.approx((1 - rig.rho) * rig.g * T3, rel=1e-12)
        assert T2 == pytest.approx(rig.rho * T3, rel=1e-12)


def test_rig_file_goes_through_the_config_parser(tmp_path):
    """Units in strings are read, and what the rig's bond graphs do not model is refused by
    name instead of being dropped."""
    from importlib import resources
    text = resources.files("hymac.data").joinpath("thesis-rig.toml").read_text()
    p = tmp_path / "units.toml"
    p.write_text(text.replace("crank_radius = 0.060", 'crank_radius = "60 mm"'))
    assert HybridRig.from_toml(p) == HybridRig()
    offset = text.replace("offset = 0.0 ", "offset = 0.01 ").replace("stroke = 0.12 ", "# ")
    lossy = text.replace("annulus_inertia = 0.029", "annulus_inertia = 0.029\nefficiency = 0.9")
    for changed, field in ((offset, "slider_crank.offset"), (lossy, "differential.efficiency")):
        p.write_text(changed)
        with pytest.raises(InputError, match=field):
            HybridRig.from_toml(p)


def test_rig_file_errors():
    with pytest.raises(InputError, match="unknown rig field"):
        HybridRig.from_toml(rho2=0.5)
    with pytest.raises(InputError, match="gains"):
        HybridRig.from_toml(gains="fast")
    assert HybridRig.from_toml(command="0", Cd1=0.01).Cd1 == 0.01


@pytest.mark.parametrize("force", ["3000*x", "40 + 20*v + 50*sin(10*t)"])
def test_loaded_slider_agrees_with_lagrange_and_hymac_simulation(force):
    rig = HybridRig(slider_force=force, Cd2=0.002)
    g = hybrid_graph(rig)
    assert "process" in {e.name for e in g.elements}
    cc = compare_with_lagrange(rig, t_end=0.3, n=301)
    assert cc.max_relative < 1e-7, cc.max_abs
    unloaded = compare_with_lagrange(HybridRig(Cd2=0.002), t_end=0.3, n=301)
    assert np.max(np.abs(unloaded.lagrange["omega1"] - cc.lagrange["omega1"])) > 0.1  # the load matters
    pytest.importorskip("hymac.simulation.model")
    prod = compare_with_production(cc, rig)
    assert prod["available"] and prod["max_relative"] < 1e-7, prod
