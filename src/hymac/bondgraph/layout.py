"""Automatic placement of the elements of a bond graph for drawing (no matplotlib here)."""

from __future__ import annotations

import math
from collections import defaultdict

from .graph import BondGraph

__all__ = ["auto_layout"]


def auto_layout(graph: BondGraph) -> dict[str, tuple[float, float]]:
    """Positions for every element and signal of ``graph``: the given ``pos`` where set,
    else an automatic layout in the style of Figs. 8.2-8.5.

    The junction structure (junctions and two-ports) is laid out in layers, breadth-first
    from the junction nearest the first source; every one-port is then put beside its
    junction: sources to the left or right, storage and resistors above and below.

    Returns
    -------
    dict
        Element name or ``"signal:<name>"`` -> (x, y) [layout units].
    """
    given = {e.name: e.pos for e in graph.elements if e.pos is not None}
    pos: dict[str, tuple[float, float]] = dict(given)
    nbr: dict[str, list[str]] = defaultdict(list)
    for b in graph.bonds:
        nbr[b.tail].append(b.head)
        nbr[b.head].append(b.tail)
    kind = {e.name: e.kind for e in graph.elements}
    backbone = [e.name for e in graph.elements if e.kind in ("0", "1", "TF", "GY", "MTF", "MGY")]
    sources = [e.name for e in graph.elements if e.kind in ("Se", "Sf", "S")]
    start = [m for s_ in sources for m in nbr[s_] if m in backbone][:1] or backbone[:1]
    depth: dict[str, int] = {}
    for root in start + backbone:
        if root in depth:
            continue
        depth[root] = max(depth.values(), default=-1) + 1
        queue = [root]
        while queue:
            n = queue.pop(0)
            for m in nbr[n]:
                if m in backbone and m not in depth:
                    depth[m] = depth[n] + 1
                    queue.append(m)
    layers: dict[int, list[str]] = defaultdict(list)
    for n in backbone:
        layers[depth[n]].append(n)
    for d in sorted(layers):
        names = layers[d]
        names.sort(key=lambda n: sum(pos.get(m, (0, 0))[1] for m in nbr[n]) / max(1, len(nbr[n])))
        for i, n in enumerate(names):
            pos.setdefault(n, (2.0 * d, (i - (len(names) - 1) / 2) * -3.0))

    def free(p: tuple[float, float]) -> bool:
        return all(math.dist(p, q) > 0.9 for q in pos.values())

    side = [(0.0, 1.3), (0.0, -1.3), (-0.9, 1.3), (0.9, 1.3), (-0.9, -1.3), (0.9, -1.3)]
    ends = [(-1.9, 0.0), (1.9, 0.0), (-1.9, 1.3), (1.9, -1.3)]
    loose = 0
    for e in graph.elements:
        n = e.name
        if n in pos:
            continue
        anchor = next((m for m in nbr[n] if m in pos), None)
        if anchor is None:
            pos[n] = (2.0 * loose, -5.0)
            loose += 1
            continue
        x, y = pos[anchor]
        slots = ends + side if kind[n] in ("Se", "Sf", "S") else side + ends
        slots += [(dx * k, dy * k) for k in (2, 3) for dx, dy in side + ends]
        pos[n] = next(((x + dx, y + dy) for dx, dy in slots if free((x + dx, y + dy))), (x, y - 4.0))
    ys = [p[1] for p in pos.values()] or [0.0]
    low = min(ys) - 1.4
    for i, s in enumerate(graph.signals):
        if s.pos is not None:
            pos[f"signal:{s.name}"] = s.pos
        elif s.kind != "expression" and s.of in pos:
            x, y = pos[s.of]
            pos[f"signal:{s.name}"] = (x + 0.7 + 0.5 * (i % 2), y - 1.5 - 0.5 * (i % 3))
        else:
            users = [u for u in graph.signal_users(s.name) if u in pos]
            x = pos[users[0]][0] if users else 0.0
            pos[f"signal:{s.name}"] = (x - 1.0, low - 0.6 * i)
    return pos
