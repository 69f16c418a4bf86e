"""Ordering of the causal assignments: strongly connected components (algebraic loops)."""

from __future__ import annotations

__all__ = ["strongly_connected"]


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
