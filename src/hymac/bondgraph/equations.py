"""State equations of a causal bond graph, derived symbolically (sympy).

States (section 8.5: "causality gives an automatic formulation of the system
equations") are the momentum ``p_<I>`` of every I and the displacement ``q_<C>`` of every
C in integral causality, plus one state per integrating signal (``displacement`` or
``momentum`` signals, e.g. the crank angle θ3 that modulates the slider-crank MTF).

Every bond has an effort ``e_<bond>`` and a flow ``f_<bond>``; the causal strokes say
which element computes which of the two (eqs. (8.20)-(8.26) are examples).  The
assignments are ordered by dependency; a cycle among them is an **algebraic loop**, whose
equations are solved together (reported with the elements taking part).

A storage element in **derivative causality** (a dependent inertia) computes its effort
as the time derivative of its momentum, ``e = d/dt p(f)``, with ``f`` a function of the
states; the chain rule brings the state derivatives ``ẋ`` into the right-hand sides, which
then take the implicit form ``M(x) ẋ = F(x, t)``.  This is the reduction of dependent
inertias into the independent ones that 20-sim performs: for the hybrid rig it yields
the 2-DOF mass matrix ``diag(J1, J2) + J_eff(θ3) k kᵀ`` of the Lagrange model.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import sympy as sp

from hymac.errors import HymacError, InputError

from .causality import CausalityResult, Conflict, assign_causality
from .expressions import TIME, symbol
from .graph import BondGraph
from .ordering import solve_loop, strongly_connected

__all__ = ["StateEquations", "CausalityError", "derive", "effort_symbol", "flow_symbol"]

_MAX_SYMBOLIC_BLOCK = 4


class CausalityError(HymacError):
    """The causal graph has a junction conflict: its equations are not defined."""

    def __init__(self, conflicts: Iterable[Conflict]) -> None:
        self.conflicts = tuple(conflicts)
        super().__init__("; ".join(c.message for c in self.conflicts))


def effort_symbol(bond: str) -> sp.Symbol:
    """Symbol of the effort of ``bond``."""
    return symbol(f"e_{bond}")


def flow_symbol(bond: str) -> sp.Symbol:
    """Symbol of the flow of ``bond``."""
    return symbol(f"f_{bond}")


@dataclass(frozen=True)
class StateEquations:
    """Symbolic state equations ``M(x) ẋ = F(x, u, t)`` of a bond graph.

    Attributes
    ----------
    graph, causality
        The graph and its causal assignment.
    states : tuple of sympy.Symbol
        x: ``p_<I>`` [N m s, V s, N s], ``q_<C>`` [m, rad, C] and integrating signals.
    state_origin : tuple of str
        What each state is, e.g. ``"p of I:L1"`` or ``"signal theta3 = ∫ f of 1:w3"``.
    initial : tuple of float
        x(0) from the elements' and signals' ``initial``.
    xdot : tuple of sympy.Symbol
        Symbols for ẋ used in the implicit form.
    mass_matrix, forcing : sympy.Matrix
        ``M(x)`` (identity when there is no derivative causality) and ``F(x, u, t)``.
    rhs : sympy.Matrix or None
        Explicit ``ẋ = f(x, u, t)``; None if the coupled block was too large to invert
        symbolically (the numerical model then solves ``M ẋ = F`` at each step).
    explicit_rows : tuple of bool
        Rows whose equation is explicit in ``F`` (no coupling through M).
    bond_expressions : dict
        ``e_<b>`` and ``f_<b>`` in terms of (t, x, ẋ).
    signal_expressions : dict
        Each non-state signal in terms of (t, x, ẋ).
    inputs : tuple of sympy.Symbol
        Input symbols ``u_<source>`` of the sources named in :func:`derive`'s ``inputs``.
    algebraic_loops : tuple of Conflict
    dependent : tuple of str
        Storage elements reduced into the independent states.
    parameters : dict
        Parameter symbol -> value.
    """

    graph: BondGraph
    causality: CausalityResult
    states: tuple[sp.Symbol, ...]
    state_origin: tuple[str, ...]
    initial: tuple[float, ...]
    xdot: tuple[sp.Symbol, ...]
    mass_matrix: sp.Matrix
    forcing: sp.Matrix
    rhs: sp.Matrix | None
    explicit_rows: tuple[bool, ...]
    bond_expressions: dict
    signal_expressions: dict
    inputs: tuple[sp.Symbol, ...]
    algebraic_loops: tuple[Conflict, ...]
    dependent: tuple[str, ...]
    parameters: dict

    @property
    def state_names(self) -> tuple[str, ...]:
        """Names of the states."""
        return tuple(s.name for s in self.states)

    @property
    def conflicts(self) -> tuple[Conflict, ...]:
        """Causality conflicts and algebraic loops together."""
        return tuple(self.causality.conflicts) + tuple(self.algebraic_loops)

    def text(self) -> str:
        """Readable state equations (see :mod:`hymac.bondgraph.printing`)."""
        from .printing import equations_text
        return equations_text(self)

    def latex(self) -> str:
        """LaTeX state equations (see :mod:`hymac.bondgraph.printing`)."""
        from .printing import equations_latex
        return equations_latex(self)


class _Deriv:
    """Marker of a derivative-causality assignment: value = d/dt ``func(inner)``."""

    def __init__(self, inner: sp.Symbol, func) -> None:
        self.inner = inner
        self.func = func


def derive(graph: BondGraph, causality: CausalityResult | None = None,
           inputs: Iterable[str] = ()) -> StateEquations:
    """Derive the state equations of ``graph``.

    Parameters
    ----------
    graph : BondGraph
    causality : CausalityResult, optional
        Defaults to :func:`assign_causality` of the graph.
    inputs : iterable of str
        Names of sources whose value is replaced by an input symbol ``u_<name>`` (used
        for the linear state-space export); the others keep their expressions.

    Returns
    -------
    StateEquations

    Raises
    ------
    CausalityError
        If the causality has a junction conflict.
    hymac.errors.InputError
        If an input names no source.
    hymac.errors.HymacError
        If an algebraic loop has no unique solution or the implicit equations are not
        linear in ẋ.
    """
    c = causality or assign_causality(graph)
    if not c.is_solvable:
        raise CausalityError([k for k in c.conflicts if k.kind == "junction_conflict"])
    inputs = tuple(inputs)
    u_syms: dict[str, sp.Symbol] = {}
    for name in inputs:
        if name not in {e.name for e in graph.elements} or graph.element(name).kind not in ("Se", "Sf"):
            raise InputError("inputs", name, "must name an Se or Sf element of the graph")
        u_syms[name] = symbol(f"u_{name}")

    assign: dict[sp.Symbol, object] = {}
    owner: dict[sp.Symbol, str] = {}
    states: list[sp.Symbol] = []
    origin: list[str] = []
    initial: list[float] = []
    deriv_of_state: list[sp.Symbol] = []
    dependent: list[str] = []

    def put(var: sp.Symbol, value: object, el: str) -> None:
        if var in assign:  # pragma: no cover - guarded by the causality rules
            raise HymacError(f"{var} is computed twice ({owner[var]} and {el})")
        assign[var] = value
        owner[var] = el

    E, F = effort_symbol, flow_symbol
    for el in graph.elements:
        bonds = graph.bonds_of(el.name)
        n = el.name
        if el.kind in ("Se", "Sf", "S", "R", "C", "I"):
            b = bonds[0].name
            at = c.stroke[b] == n
            if el.kind == "Se":
                put(E(b), u_syms.get(n, el.effort), n)
            elif el.kind == "Sf":
                put(F(b), u_syms.get(n, el.flow), n)
            elif el.kind in ("R", "S"):
                if at:
                    put(F(b), el.flow_of(E(b)), n)
                else:
                    put(E(b), el.effort_of(F(b)), n)
            elif el.kind == "I":
                if at:
                    p = symbol(f"p_{n}")
                    states.append(p)
                    origin.append(f"p of I {n}")
                    initial.append(el.initial)
                    deriv_of_state.append(E(b))
                    put(F(b), el.flow_of(p), n)
                else:
                    dependent.append(n)
                    put(E(b), _Deriv(F(b), el.momentum_of), n)
            else:  # C
                if not at:
                    q = symbol(f"q_{n}")
                    states.append(q)
                    origin.append(f"q of C {n}")
                    initial.append(el.initial)
                    deriv_of_state.append(F(b))
                    put(E(b), el.effort_of(q), n)
                else:
                    dependent.append(n)
                    put(F(b), _Deriv(E(b), el.charge_of), n)
        elif el.kind in ("TF", "MTF", "GY", "MGY"):
            b1 = next(b.name for b in bonds if b.head == n)
            b2 = next(b.name for b in bonds if b.tail == n)
            m = el.modulus
            if el.kind in ("TF", "MTF"):
                if c.stroke[b2] == n:
                    put(E(b1), m * E(b2), n)
                    put(F(b2), m * F(b1), n)
                else:
                    put(E(b2), E(b1) / m, n)
                    put(F(b1), F(b2) / m, n)
            else:
                if c.stroke[b1] == n:
                    put(F(b1), E(b2) / m, n)
                    put(F(b2), E(b1) / m, n)
                else:
                    put(E(b1), m * F(b2), n)
                    put(E(b2), m * F(b1), n)
        else:  # junctions
            common, other = (E, F) if el.kind == "0" else (F, E)
            if el.kind == "0":
                strong = next(b.name for b in bonds if c.stroke[b.name] == n)
            else:
                strong = next(b.name for b in bonds if c.stroke[b.name] != n)
            sig = {b.name: (1 if b.head == n else -1) for b in bonds}
            for b in bonds:
                if b.name != strong:
                    put(common(b.name), common(strong), n)
            total = sum((sig[b.name] * other(b.name) for b in bonds if b.name != strong), sp.Integer(0))
            put(other(strong), -sig[strong] * total, n)

    # signals
    sig_state_deriv: dict[sp.Symbol, sp.Symbol] = {}
    for s in graph.signals:
        sym = symbol(s.name)
        if s.kind == "expression":
            put(sym, s.expr, f"signal:{s.name}")
            continue
        var = _sensed(graph, s.of, "e" if s.kind in ("effort", "momentum") else "f")
        if s.is_state:
            states.append(sym)
            origin.append(f"signal {s.name} = integral of {'effort' if s.kind == 'momentum' else 'flow'} of {s.of}")
            initial.append(s.initial)
            deriv_of_state.append(var)
            sig_state_deriv[sym] = var
        else:
            put(sym, var, f"signal:{s.name}")

    xdot = tuple(sp.Symbol(f"xdot_{x.name}", real=True) for x in states)
    resolved, loops = _resolve(assign, owner, states, xdot)
    Fvec = sp.Matrix([resolved.get(v, v) for v in deriv_of_state])
    J = Fvec.jacobian(sp.Matrix(xdot)) if xdot else sp.zeros(0, 0)
    if any(x in J.free_symbols for x in xdot):
        raise HymacError("the state equations are not linear in the state derivatives "
                         "(derivative causality through a nonlinear storage)")
    zero = {x: 0 for x in xdot}
    Fz = Fvec.xreplace(zero)
    M = sp.eye(len(states)) - J
    rhs, explicit = _explicit(M, Fz, xdot)
    params = {symbol(k): v for k, v in graph.parameters}
    bond_expr = {}
    for b in graph.bonds:
        for v in (E(b.name), F(b.name)):
            bond_expr[v] = resolved[v]
    sig_expr = {symbol(s.name): resolved[symbol(s.name)] for s in graph.signals if not s.is_state}
    return StateEquations(graph, c, tuple(states), tuple(origin), tuple(initial), xdot, M, Fz,
                          rhs, explicit, bond_expr, sig_expr, tuple(u_syms.values()),
                          tuple(loops), tuple(dependent), params)


def _sensed(graph: BondGraph, of: str, which: str) -> sp.Symbol:
    if of in {b.name for b in graph.bonds}:
        return effort_symbol(of) if which == "e" else flow_symbol(of)
    el = graph.element(of)
    b = graph.bonds_of(of)[0].name
    if el.kind in ("0", "1"):
        # a junction's common variable: any of its bonds carries it; the other one is ambiguous
        if (el.kind == "0") != (which == "e"):
            raise InputError("signal.of", of, f"a {el.kind}-junction has no common "
                             f"{'effort' if which == 'e' else 'flow'}: name a bond instead")
    return effort_symbol(b) if which == "e" else flow_symbol(b)


def _resolve(assign: dict, owner: dict, states: list, xdot: tuple) -> tuple[dict, list[Conflict]]:
    unknown = list(assign)
    uset = set(unknown)
    deps = {}
    for v, val in assign.items():
        if isinstance(val, _Deriv):
            deps[v] = [val.inner] if val.inner in uset else []
        else:
            deps[v] = sorted((s for s in val.free_symbols if s in uset), key=str)
    resolved: dict[sp.Symbol, sp.Expr] = {}
    loops: list[Conflict] = []
    sx = dict(zip(states, xdot))
    for comp in strongly_connected(unknown, deps):
        if len(comp) == 1 and comp[0] not in deps[comp[0]]:
            v = comp[0]
            val = assign[v]
            if isinstance(val, _Deriv):
                inner = resolved[val.inner] if val.inner in resolved else val.inner
                if inner.free_symbols & set(xdot):
                    raise HymacError(f"{owner[v]}: derivative causality of second order "
                                     "(its flow depends on state derivatives) is not supported")
                mom = val.func(inner)
                if any(s.name.startswith("u_") for s in mom.free_symbols):
                    raise InputError("inputs", owner[v], "a dependent storage needs the derivative of an input")
                resolved[v] = sum((sp.diff(mom, x) * sx[x] for x in states), sp.diff(mom, TIME))
            else:
                resolved[v] = val.xreplace(resolved)
            continue
        if any(isinstance(assign[v], _Deriv) for v in comp):
            raise HymacError("an algebraic loop passes through a dependent storage element: "
                             + ", ".join(sorted({owner[v] for v in comp})))
        eqs = [v - assign[v].xreplace(resolved) for v in comp]
        sol = solve_loop(eqs, comp)
        elements = tuple(sorted({owner[v] for v in comp if not owner[v].startswith("signal:")}
                                | {owner[v] for v in comp if owner[v].startswith("signal:")}))
        if not sol:
            raise HymacError(f"algebraic loop through {', '.join(elements)} has no solution "
                             "(its equations contradict each other)")
        if len(sol) != 1 or set(sol[0]) != set(comp):
            free = sorted(str(v) for v in comp if len(sol) == 1 and v not in sol[0])
            raise HymacError(f"algebraic loop through {', '.join(elements)} has no unique solution"
                             + (f": its equations are dependent and leave {', '.join(free)} undetermined"
                                if free else f" ({len(sol)} solutions)"))
        for v in comp:
            resolved[v] = sol[0][v]
        loops.append(Conflict("algebraic_loop", elements,
                              f"algebraic loop through {', '.join(elements)} "
                              f"({len(comp)} variables solved together)"))
    return resolved, loops


def _explicit(M: sp.Matrix, F: sp.Matrix, xdot: tuple) -> tuple[sp.Matrix | None, tuple[bool, ...]]:
    n = len(xdot)
    explicit = tuple(all(M[i, j] == (1 if i == j else 0) for j in range(n)) for i in range(n))
    known: dict[int, sp.Expr] = {i: F[i] for i in range(n) if explicit[i]}
    coupled = [i for i in range(n) if not explicit[i]]
    if not coupled:
        return sp.Matrix(F), explicit
    # move columns of explicit states to the right-hand side, then solve the coupled block
    rhs_c = []
    for i in coupled:
        r = F[i]
        for j in range(n):
            if j in known and M[i, j] != 0:
                r -= M[i, j] * known[j]
        rhs_c.append(r)
    block = M.extract(coupled, coupled)
    others = [j for j in range(n) if j not in known and j not in coupled]
    if others or len(coupled) > _MAX_SYMBOLIC_BLOCK:
        return None, explicit
    sol = block.LUsolve(sp.Matrix(rhs_c))
    out = [known.get(i) for i in range(n)]
    for k, i in enumerate(coupled):
        out[i] = sol[k]
    return sp.Matrix(out), explicit
