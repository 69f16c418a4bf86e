"""Ordering of the causal assignments: strongly connected components of the dependency
graph (algebraic loops) and the solution of a loop's equations."""

from __future__ import annotations

import sympy as sp
from sympy.solvers.solveset import NonlinearError

__all__ = ["strongly_connected", "solve_loop"]


def strongly_connected(nodes: list, deps: dict) -> list[list]:
    """Strongly connected components of the dependency graph, dependencies first.

    Iterative Tarjan algorithm.  ``deps[v]`` lists the nodes ``v`` depends on; a component
    is returned only after every component it depends on, so evaluating the components in
    order resolves every assignment from already known values.  A component of more than
    one node (or a node depending on itself) is an algebraic loop.

    Parameters
    ----------
    nodes : list
        All nodes, in a deterministic order.
    deps : dict
        Node -> iterable of nodes it depends on (all in ``nodes``).

    Returns
    -------
    list of list
    """
    index: dict = {}
    low: dict = {}
    on: set = set()
    stack: list = []
    out: list[list] = []
    counter = [0]
    for root in nodes:
        if root in index:
            continue
        work = [(root, iter(deps[root]))]
        index[root] = low[root] = counter[0]
        counter[0] += 1
        stack.append(root)
        on.add(root)
        while work:
            v, it = work[-1]
            advanced = False
            for w in it:
                if w not in index:
                    index[w] = low[w] = counter[0]
                    counter[0] += 1
                    stack.append(w)
                    on.add(w)
                    work.append((w, iter(deps[w])))
                    advanced = True
                    break
                if w in on:
                    low[v] = min(low[v], index[w])
            if advanced:
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop()
                    on.discard(w)
                    comp.append(w)
                    if w == v:
                        break
                out.append(comp)
    return out


def solve_loop(eqs: list, unknowns: list) -> list[dict]:
    """Solve the equations ``eqs`` (expressions equal to zero) of an algebraic loop for
    ``unknowns``: a linear system by LU decomposition (the usual case), anything else
    with ``sympy.solve``.  Returns a list of solution dicts, as ``sympy.solve(dict=True)``."""
    try:
        A, b = sp.linear_eq_to_matrix(eqs, unknowns)
    except (sp.polys.polyerrors.PolynomialError, NonlinearError):  # nonlinear in the unknowns
        return sp.solve(eqs, unknowns, dict=True)
    if any(s in A.free_symbols for s in unknowns):  # pragma: no cover - guarded above
        return sp.solve(eqs, unknowns, dict=True)
    if A.rank(simplify=True) < len(unknowns):
        return sp.solve(eqs, unknowns, dict=True)  # dependent or contradictory: let sympy say which
    x = A.LUsolve(b)
    return [{u: sp.cancel(x[i]) for i, u in enumerate(unknowns)}]
