"""The direct compiled terms of the closed loop (issue 14, item 5, speed): the same mass
matrix, velocity, gravity and output terms as the polarisation route they replace
(:func:`hymac.linkage.two_input.compiled.dynamics_terms_into`) and as the numpy reference,
to round-off; the velocity terms' form ``c_i = sum m J_i . (J' q')`` equal to Lagrange's
textbook form (sympy, for arbitrary functions) and the kernel's algebraic closed forms
checked by sympy; the terms equal to Lagrange's equations of the whole mechanism from
40-digit mpmath derivatives of the closed-form positions; and the spline interval of the
kernel equal to scipy's ``PPoly`` reduction and ``searchsorted``."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from hymac.analysis.two_input import analyse_two_input
from hymac.config_two_input import load_two_input
from hymac.errors import InputError
from hymac.linkage.two_input.compiled import (DIRECT, direct_terms, dynamics_terms_into,
                                              pack)
from hymac.simulation.two_input_kernel import _locate

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"
CASES = [("seven-link-press.toml", "dwell_press"), ("five-bar.toml", "lift")]


@pytest.fixture(scope="module", params=CASES, ids=[c[1] for c in CASES])
def case(request):
    f, mot = request.param
    mach = load_two_input(EXAMPLES / f)
    return analyse_two_input(mach, [mot], points=72).motions[mot]


def _variants(link):
    """The example linkage, both mass models, and an output point off the joint E."""
    out = []
    for model in ("full", "lumped"):
        if hasattr(link, "loop"):
            out.append(dataclasses.replace(link, loop=dataclasses.replace(
                link.loop, mass_model=model)))
            out.append(dataclasses.replace(link, loop=dataclasses.replace(
                link.loop, mass_model=model, point=(0.8 * link.loop.coupler1, 0.03))))
        else:
            out.append(dataclasses.replace(link, mass_model=model))
            out.append(dataclasses.replace(link, mass_model=model, point=(0.1, 0.04)))
    return out


def _states(a, seed=0):
    """The designed states with the servo angle and speed off the design (the loop strays
    from its command)."""
    m = a.motion
    rng = np.random.default_rng(seed)
    n = len(m.q1)
    return (m.q1, m.q2 + rng.uniform(-0.05, 0.05, n), m.w1 * rng.uniform(0.9, 1.1, n),
            m.w2 + rng.uniform(-3.0, 3.0, n))


def test_the_direct_terms_are_the_polarised_ones_to_round_off(case):
    # the same sums of the same kinematic factors, regrouped by point pairs (the body
    # masses as a quadratic form K over the points) and with the velocity terms as
    # J_i . (J' q') instead of dM/dq by polarisation: both routes carry a few ulps of each
    # of their ~30 products; measured <= 2.4e-15 of each column's scale over these states,
    # required 1e-13 (450 ulp). A wrong body, pair or sign would show at >= 1e-4.
    X, V, A, ANG = (np.empty((3, 7, 2)), np.empty((3, 7, 2)), np.empty((3, 7, 2)),
                    np.empty((3, 5, 3)))
    for link in _variants(case.linkage):
        prm, bodies = pack(link)
        old, new = [], []
        for q1, q2, w1, w2 in zip(*_states(case)):
            ref = dynamics_terms_into(q1, q2, w1, w2, prm, bodies, X, V, A, ANG)
            if not np.all(np.isfinite(ref)):
                continue
            old.append(ref)
            new.append(direct_terms(q1, q2, w1, w2, prm))
        old, new = np.array(old), np.array(new)
        assert len(old) >= 60
        scale = np.max(np.abs(old), axis=0)
        assert np.all(np.abs(new - old) <= 1e-13 * scale + 1e-300), link


def test_the_direct_terms_are_the_numpy_reference(case):
    # against PlanarTwoInput.dynamics_terms (numpy, through the angles): the bound of
    # test_compiled.py's compiled-against-numpy comparison
    link = case.linkage
    prm, _ = pack(link)
    q1, q2, w1, w2 = _states(case, 1)
    M, (c1, c2), (g1, g2), (u, u1, u2) = link.dynamics_terms(q1, q2, w1, w2)
    ref = np.array([M.m11, M.m12, M.m22, c1, c2, g1, g2, u, u1, u2], float).T
    got = np.array([direct_terms(*z, prm) for z in zip(q1, q2, w1, w2)])
    scale = np.max(np.abs(ref), axis=0)
    assert np.all(np.abs(got - ref) <= 1e-12 * scale + 1e-300)


def test_nan_exactly_where_the_mechanism_does_not_assemble(case):
    # the numpy reference's assembly test on a grid over both turns (no grid point lies
    # within round-off of the assembly boundary), the ground link stretched so that the
    # loop opens for some crank angles
    link = case.linkage
    if hasattr(link, "loop"):
        link = dataclasses.replace(link, loop=dataclasses.replace(
            link.loop, ground=1.8 * link.loop.ground))
    else:
        link = dataclasses.replace(link, ground=1.8 * link.ground)
    prm, _ = pack(link)
    q1, q2 = np.meshgrid(np.linspace(0.0, 2 * np.pi, 41), np.linspace(0.0, 2 * np.pi, 37))
    ok = np.asarray(link.assembles(q1.ravel(), q2.ravel()))
    assert ok.any() and not ok.all()
    for a, b, good in zip(q1.ravel(), q2.ravel(), ok):
        r = direct_terms(a, b, 1.0, -2.0, prm)
        assert bool(np.all(np.isfinite(r))) == bool(good), (a, b)


def test_pack_appends_the_direct_coefficients(case):
    prm, bodies = pack(case.linkage)
    assert prm.shape == (17 + len(DIRECT),)
    # the gravity-weighted point masses of the moving points C ... G carry the bodies'
    # weight there: sum g mu = g sum m ((1 - f) [P0 moves] + f [P1 moves])
    g = prm[12]
    moving = sum(m * ((1.0 - f) * (i0 >= 2) + f * (i1 >= 2)) for m, _, i0, i1, f, _ in bodies)
    assert np.sum(prm[17 + DIRECT.index("gmu_c"):17 + DIRECT.index("gmu_g") + 1]) == \
        pytest.approx(g * moving, rel=1e-14)


def test_pack_refuses_a_body_it_has_no_terms_for(case):
    from hymac.linkage.two_input.base import Body
    link = case.linkage
    extra = Body("bar", 1.0, 0.0, ("C", "D"), 0.5, None)

    class Other(type(link)):
        def bodies(self):
            return super().bodies() + [extra]

    fields = {f.name: getattr(link, f.name) for f in dataclasses.fields(link)}
    with pytest.raises(InputError) as e:
        pack(Other(**fields))
    assert e.value.field == "linkage"


# ------------------------------------------------------------------ the spline interval
@pytest.mark.parametrize("kind", ["uniform", "uneven"])
def test_locate_is_ppolys_reduction_and_searchsorted(kind):
    rng = np.random.default_rng(4)
    if kind == "uniform":
        breaks = np.arange(361) * (2 * np.pi / 360)
    else:
        breaks = np.cumsum(np.r_[0.3, rng.uniform(0.01, 0.1, 100)])
    x0, n = breaks[0], len(breaks) - 1
    p = breaks[-1] - x0
    edges = [x0 - 1e-300, x0 - 1e-17, x0 + p - 1e-16, x0 + p, x0 + 2 * p - 1e-15, x0 - p]
    xs = np.concatenate([rng.uniform(x0 - p, x0 + 2 * p, 5000), breaks, breaks + p,
                         breaks - p + 1e-12, edges])
    for x in xs:
        # scipy PPoly (extrapolate="periodic"): x0 + (x - x0) mod P (Python's float %:
        # fmod, + P when negative), then the interval by searchsorted
        xr = x0 + (x - x0) % p
        i = min(max(int(np.searchsorted(breaks, xr, side="right")) - 1, 0), n - 1)
        gi, gs = _locate(x, breaks)
        if x - x0 < 2 * p:      # the same bits where fmod's result is reproduced exactly
            assert (gi, gs) == (i, xr - breaks[i]), x
    # beyond two periods: one rounding of the reduced phase at most
    for x in rng.uniform(x0 + 2 * p, x0 + 60 * p, 2000):
        gi, gs = _locate(x, breaks)
        xr = x0 + (x - x0) % p
        assert abs(breaks[gi] + gs - xr) <= 2 * np.spacing(x - x0)
        assert breaks[gi] <= breaks[gi] + gs <= breaks[gi + 1] or gi == n - 1
    gi, gs = _locate(math.nan, breaks)
    assert 0 <= gi < n and math.isnan(gs)


# ------------------------------------------ sympy: the identity and the closed forms
def test_the_velocity_terms_are_lagranges_by_sympy():
    # for any point X(q1, q2) of mass m and any angle th(q1, q2) of inertia I, the
    # textbook c_i = sum_jk (dM_ij/dq_k - 1/2 dM_jk/dq_i) w_j w_k of T = 1/2 q'^T M q'
    # equals m J_i . (J' q') + I W_i (W' q') (the kernel's form), J' q' the acceleration
    # at q'' = 0 -- symbolically, for arbitrary functions
    import sympy as sp
    q1, q2, w1, w2, m, inertia = sp.symbols("q1 q2 w1 w2 m I", real=True)
    q, w = (q1, q2), (w1, w2)
    x, y, th = (sp.Function(n)(q1, q2) for n in ("x", "y", "th"))

    def jac(f):
        return [sp.diff(f, v) for v in q]

    def vp_acc(f):                       # d/dt (J w) at q'' = 0
        return sum(sp.diff(f, a, b) * wa * wb for a, wa in zip(q, w) for b, wb in zip(q, w))

    J = [jac(x), jac(y)]
    W = jac(th)
    M = [[m * (J[0][i] * J[0][j] + J[1][i] * J[1][j]) + inertia * W[i] * W[j]
          for j in range(2)] for i in range(2)]
    for i in range(2):
        textbook = sum((sp.diff(M[i][j], q[k]) - sp.diff(M[j][k], q[i]) / 2) * w[j] * w[k]
                       for j in range(2) for k in range(2))
        kernel = (m * (J[0][i] * vp_acc(x) + J[1][i] * vp_acc(y))
                  + inertia * W[i] * vp_acc(th))
        assert sp.expand(textbook - kernel) == 0


def test_the_closed_forms_by_sympy():
    # the kernel's circle intersection e1 = (k r + sigma sqrt(4 b1^2 s^2 - k^2) r_perp)
    # / (2 b1 s^2), k = b1^2 - b2^2 + s^2, is the unit vector C -> E with |E - D| = b2
    # on the side sigma of C -> D; the rod's rho = -sqrt(c^2 - (x_g - P_x)^2) closes the
    # dyad, |G - P| = c, below P
    import sympy as sp
    rx, ry, b1, b2, sig = sp.symbols("r_x r_y b1 b2 sigma", real=True)
    ss = rx ** 2 + ry ** 2
    k = b1 ** 2 - b2 ** 2 + ss
    root = sp.sqrt(4 * b1 ** 2 * ss - k ** 2)
    e1 = sp.Matrix([rx * k - sig * root * ry, ry * k + sig * root * rx]) / (2 * b1 * ss)
    def zero(expr):                                   # sigma = +1 or -1: sigma^2 = 1
        return sp.simplify(sp.expand(sp.together(expr) * (4 * b1 ** 2 * ss ** 2)).subs(
            sig ** 2, 1)) == 0

    assert zero(e1.dot(e1) - 1)
    g = b1 * e1 - sp.Matrix([rx, ry])                 # E - D with C at the origin
    assert zero(g.dot(g) - b2 ** 2)
    cross = sp.simplify(rx * e1[1] - ry * e1[0])      # r x e1 = sigma root / (2 b1)
    assert sp.simplify(cross - sig * root / (2 * b1)) == 0
    # the loop's matrix [b1 n1, -b2 n2] = [(-b1 e1y, b1 e1x), (gy, -gx)] has the
    # determinant -sigma root / 2, so the kernel's inverse is -2 sigma root / disc
    det = (-b1 * e1[1]) * (-g[0]) - g[1] * (b1 * e1[0])
    assert zero(det + sig * root / 2)
    assert zero(1 / det - (-2 * sig * root / root ** 2))
    # the radicands as the kernel factors them (one subtraction from s^2 each, the
    # product: no cancellation of the expanded form near a singularity, disc -> 0)
    assert sp.expand(4 * b1 ** 2 * ss - k ** 2
                     - ((b1 + b2) ** 2 - ss) * (ss - (b1 - b2) ** 2)) == 0
    c, dxg = sp.symbols("c dx_g", positive=True)
    rho = -sp.sqrt(c ** 2 - dxg ** 2)
    assert sp.simplify(dxg ** 2 + rho ** 2 - c ** 2) == 0
    assert sp.expand(c ** 2 - dxg ** 2 - (c - dxg) * (c + dxg)) == 0


def test_the_loops_bodies_in_the_coupler_frame_by_sympy():
    # planar_terms_acc forms the loop's M and c from six dot products in the coupler's
    # frame (e1, n1) and the constants of _frame_coefficients; here they are the vector
    # forms sum K_ab J_a,i . J_b,j + I W_i W_j and sum K_ab J_a,i . a_b + I W_i (W' q')
    # for any crank pins C, D - B, coupler angle, Jacobians p_ij and accelerations: the
    # identities use only |e1| = 1, n1 = perp(e1), J_C,1 = perp(C), J_D,2 = perp(D - B)
    import sympy as sp
    cx, cy, dx, dy, al, p, h, b1 = sp.symbols("c_x c_y d_x d_y alpha p h b1", real=True)
    p11, p12, p21, p22, f1, f1d, f2d, w1, w2 = sp.symbols(
        "p11 p12 p21 p22 f1 f1dd f2dd w1 w2", real=True)
    kee, kce2, kde2, kpp, kcc, i1, i2, m0, m20 = sp.symbols(
        "k_ee k_ce2 k_de2 k_pp k_cc i1 i2 m0 m20", real=True)
    V = sp.Matrix
    perp = lambda v: V([-v[1], v[0]])
    C, D2 = V([cx, cy]), V([dx, dy])
    e1 = V([sp.cos(al), sp.sin(al)])
    n1 = perp(e1)
    k1, t, u1v = b1 * n1, p * n1 - h * e1, p * e1 + h * n1
    jc, jd = (perp(C), V([0, 0])), (V([0, 0]), perp(D2))
    pp1, pp2 = (p11, p12), (p21, p22)
    je = [jc[i] + k1 * pp1[i] for i in range(2)]
    jp = [jc[i] + t * pp1[i] for i in range(2)]
    ac, ad = -w1 ** 2 * C, -w2 ** 2 * D2
    ae = ac + k1 * f1d - b1 * f1 ** 2 * e1
    ap = ac + t * f1d - f1 ** 2 * u1v
    r1sq = cx ** 2 + cy ** 2                     # |C|^2 = r1^2

    def vec_m(i, j):
        # m0, m20: the crank pins' own and the cranks' terms, m11_0 and m22_0 of DIRECT
        const = (m0 - kcc * r1sq) if i == j == 0 else (m20 if i == j == 1 else 0)
        return (const + kcc * jc[i].dot(jc[j]) + kee * je[i].dot(je[j])
                + kce2 / 2 * (jc[i].dot(je[j]) + je[i].dot(jc[j]))
                + kde2 / 2 * (jd[i].dot(je[j]) + je[i].dot(jd[j]))
                + kpp * jp[i].dot(jp[j]) + i1 * pp1[i] * pp1[j] + i2 * pp2[i] * pp2[j])

    def vec_c(i):
        return (kee * je[i].dot(ae) + kce2 / 2 * (jc[i].dot(ae) + je[i].dot(ac))
                + kde2 / 2 * (jd[i].dot(ae) + je[i].dot(ad)) + kpp * jp[i].dot(ap)
                + kcc * jc[i].dot(ac) + i1 * pp1[i] * f1d + i2 * pp2[i] * f2d)

    # the kernel's forms (compiled.planar_terms_acc, the slots of _frame_coefficients)
    m11_r = m0 + (kee + kce2 + kpp) * r1sq
    a2 = kee * b1 ** 2 + kpp * (p ** 2 + h ** 2) + i1
    bc1, bc2, kdh, kdb = (kee + kce2 / 2) * b1 + kpp * p, kpp * h, kde2 / 2, kde2 / 2 * b1
    ce, cn = C.dot(e1), C.dot(n1)
    de, dn = D2.dot(e1), D2.dot(n1)
    cd, cxd = C.dot(D2), cx * dy - cy * dx
    l1, l2 = bc1 * ce + bc2 * cn, bc1 * cn - bc2 * ce
    ww1, ww2, ff = w1 ** 2, w2 ** 2, f1 ** 2
    m11 = m11_r + p11 * (2 * l1 + a2 * p11) + i2 * p21 ** 2
    m12 = p12 * (l1 + a2 * p11) + kdh * cd + kdb * p11 * de + i2 * p21 * p22
    m22 = m20 + p12 * (a2 * p12 + 2 * kdb * de) + i2 * p22 ** 2
    z = a2 * f1d - ww1 * l2 - kdb * ww2 * dn
    c1 = p11 * z + l1 * f1d + l2 * ff - kdh * ww2 * cxd + i2 * p21 * f2d
    c2 = p12 * z + kdh * ww1 * cxd + kdb * (f1d * de + ff * dn) + i2 * p22 * f2d
    for got, want in ((m11, vec_m(0, 0)), (m12, vec_m(0, 1)), (m22, vec_m(1, 1)),
                      (c1, vec_c(0)), (c2, vec_c(1))):
        assert sp.simplify(sp.trigsimp(sp.expand(got - want))) == 0


# ------------------------------------------ mpmath: Lagrange's equations, full mechanism
def _mp_positions(link, q1, q2):
    """Points and angles of ``link`` in mpmath at ``(q1, q2)``: the circle intersection
    through the angles (five_bar.py's route, not the kernel's algebraic one), the rod's
    angle ``atan2(-sqrt(1 - cos^2), cos)``."""
    import mpmath as mp
    press = hasattr(link, "loop")
    loop = link.loop if press else link
    r1, r2, b1, b2, d = (mp.mpf(v) for v in (loop.crank1, loop.crank2, loop.coupler1,
                                               loop.coupler2, loop.ground))
    p, h = (mp.mpf(v) for v in loop.point_offsets)
    C = (r1 * mp.cos(q1), r1 * mp.sin(q1))
    D = (d + r2 * mp.cos(q2), r2 * mp.sin(q2))
    rx, ry = D[0] - C[0], D[1] - C[1]
    s = mp.sqrt(rx * rx + ry * ry)
    phi1 = mp.atan2(ry, rx) + loop.assembly * mp.acos((b1 ** 2 + s ** 2 - b2 ** 2) / (2 * b1 * s))
    E = (C[0] + b1 * mp.cos(phi1), C[1] + b1 * mp.sin(phi1))
    phi2 = mp.atan2(E[1] - D[1], E[0] - D[0])
    P = (C[0] + p * mp.cos(phi1) - h * mp.sin(phi1), C[1] + p * mp.sin(phi1) + h * mp.cos(phi1))
    pts = {"A": (mp.mpf(0), mp.mpf(0)), "B": (d, mp.mpf(0)), "C": C, "D": D, "E": E, "P": P}
    ang = {"crank1": q1, "crank2": q2, "coupler1": phi1, "coupler2": phi2}
    if press:
        rod, guide = mp.mpf(link.rod), mp.mpf(link.guide)
        cp = (guide - P[0]) / rod
        spsi = -mp.sqrt(1 - cp ** 2)
        pts["G"] = (guide, P[1] + rod * spsi)
        ang["rod"] = mp.atan2(spsi, cp)
    return pts, ang


def test_the_direct_terms_are_lagranges_equations_in_mpmath(case):
    # M, c (the textbook sum_jk (dM_ij/dq_k - 1/2 dM_jk/dq_i) w_j w_k), dV/dq and u of
    # the bodies from the closed-form positions at 40 digits, their first and second
    # derivatives by mpmath.diff (step and order chosen by mpmath for 40 digits: errors
    # ~1e-25, far below the float kernel's ~1e-15 of each term's scale); required 1e-12 of
    # each term's largest value over the states
    import mpmath as mp
    link = case.linkage
    bodies = link.bodies()
    prm, _ = pack(link)
    n_out = link.output_direction_vector
    m = case.motion
    rng = np.random.default_rng(5)
    want, got = [], []
    with mp.workdps(40):
        def coord(kind, name, comp):
            def f(a, b):
                pts, ang = _mp_positions(link, a, b)
                return pts[name][comp] if kind == "p" else ang[name]
            return f

        def derivs(f, a, b):
            J = [mp.diff(f, (a, b), (1, 0)), mp.diff(f, (a, b), (0, 1))]
            H = [[mp.diff(f, (a, b), (2, 0)), mp.diff(f, (a, b), (1, 1))],
                 [mp.diff(f, (a, b), (1, 1)), mp.diff(f, (a, b), (0, 2))]]
            return J, H

        for k in rng.choice(len(m.q1), 4, replace=False):
            q1, q2 = float(m.q1[k]), float(m.q2[k]) + float(rng.uniform(-0.05, 0.05))
            w = (mp.mpf(float(m.w1[k])), mp.mpf(float(m.w2[k]) + float(rng.uniform(-3, 3))))
            a, b = mp.mpf(q1), mp.mpf(q2)
            cache = {}

            def d_of(kind, name, comp):
                key = (kind, name, comp)
                if key not in cache:
                    cache[key] = derivs(coord(kind, name, comp), a, b)
                return cache[key]

            M = [[mp.mpf(0)] * 2 for _ in range(2)]
            dM = [[[mp.mpf(0)] * 2 for _ in range(2)] for _ in range(2)]   # [k][i][j]
            g = [mp.mpf(0)] * 2
            for body in bodies:
                f = mp.mpf(body.fraction)
                parts = []
                if body.mass:
                    for comp in (0, 1):
                        (J0, H0), (J1, H1) = (d_of("p", body.points[0], comp),
                                              d_of("p", body.points[1], comp))
                        J = [(1 - f) * J0[i] + f * J1[i] for i in range(2)]
                        H = [[(1 - f) * H0[i][j] + f * H1[i][j] for j in range(2)]
                             for i in range(2)]
                        parts.append((mp.mpf(body.mass), J, H, comp == 1))
                if body.inertia and body.angle is not None:
                    J, H = d_of("a", body.angle, None)
                    parts.append((mp.mpf(body.inertia), J, H, False))
                for weight, J, H, vertical in parts:
                    for i in range(2):
                        for j in range(2):
                            M[i][j] += weight * J[i] * J[j]
                            for kk in range(2):
                                dM[kk][i][j] += weight * (H[i][kk] * J[j] + J[i] * H[j][kk])
                    if vertical:
                        for i in range(2):
                            g[i] += mp.mpf(link.gravity_acceleration) * weight * J[i]
            c = [sum((dM[kk][i][j] - dM[i][j][kk] / 2) * w[j] * w[kk]
                     for j in range(2) for kk in range(2)) for i in range(2)]
            pts, _ = _mp_positions(link, a, b)
            X = pts[link.output_point]
            u = n_out[0] * X[0] + n_out[1] * X[1] - mp.mpf(link.output_origin)
            Jx, _ = d_of("p", link.output_point, 0)
            Jy, _ = d_of("p", link.output_point, 1)
            ju = [n_out[0] * Jx[i] + n_out[1] * Jy[i] for i in range(2)]
            want.append([float(v) for v in (M[0][0], M[0][1], M[1][1], c[0], c[1], g[0], g[1],
                                            u, ju[0], ju[1])])
            got.append(direct_terms(q1, q2, float(w[0]), float(w[1]), prm))
    want, got = np.array(want), np.array(got)
    scale = np.max(np.abs(want), axis=0)
    assert np.all(np.abs(got - want) <= 1e-12 * scale + 1e-300)
