"""Sequential causality assignment procedure (SCAP), thesis section 8.5 and 8.3.3.

The causal stroke of a bond sits at the end that *receives the effort* (section 8.3.3:
"the effort causality exists in the direction towards the bar").  The procedure:

1. assign the fixed causality of every source (Se: stroke away from the source; Sf:
   stroke at the source) and propagate the constraints of the junctions (a 0-junction
   has exactly one bond that imposes its effort, a 1-junction exactly one bond that
   imposes its flow), of TF/MTF (causality passes straight through) and of GY/MGY
   (causality is inverted);
2. take the storage elements in the order they appear in the graph; give each that is
   still free its preferred integral causality (I receives effort, C receives flow) and
   propagate.  A storage element whose causality was already forced the other way by
   propagation is in *derivative causality*: it is a dependent storage (for instance the
   crank inertia, rigidly tied to the motor inertias through the differential);
3. give each still-free R its resistance causality (receives flow) and propagate; such
   arbitrary choices flag possible algebraic loops, which :mod:`.equations` confirms;
4. any bond still free (junction-only loops) gets an arbitrary stroke; propagate; iterate.

A junction or two-port whose constraint cannot be met (two effort sources on one
0-junction, two flow sources on a 1-junction...) is reported as a causal *conflict*.
"""

from __future__ import annotations

from dataclasses import dataclass

from .graph import BondGraph

__all__ = ["Conflict", "CausalityResult", "assign_causality"]


@dataclass(frozen=True)
class Conflict:
    """A causality problem.

    ``kind`` is ``"derivative_causality"`` (a dependent storage element, still solvable),
    ``"junction_conflict"`` (an over- or under-determined constraint: no equations) or
    ``"algebraic_loop"`` (found while deriving equations; solved implicitly).
    """

    kind: str
    elements: tuple[str, ...]
    message: str

    def as_dict(self) -> dict[str, object]:
        """JSON-friendly form."""
        return {"kind": self.kind, "elements": list(self.elements), "message": self.message}


@dataclass(frozen=True)
class CausalityResult:
    """The causal bond graph.

    Attributes
    ----------
    stroke : dict
        For every bond name, the name of the element at the stroke end (the element that
        receives the effort).
    integral, derivative : tuple of str
        Storage elements in integral / derivative causality.
    arbitrary : tuple of str
        R elements (and bonds) whose causality was chosen arbitrarily in step 3/4.
    conflicts : tuple of Conflict
    log : tuple of str
        One line per assignment, in order (for explaining the result).
    """

    graph: BondGraph
    stroke: dict[str, str]
    integral: tuple[str, ...]
    derivative: tuple[str, ...]
    arbitrary: tuple[str, ...]
    conflicts: tuple[Conflict, ...]
    log: tuple[str, ...]

    @property
    def is_solvable(self) -> bool:
        """False when a junction conflict leaves the equations undefined."""
        return not any(c.kind == "junction_conflict" for c in self.conflicts)

    def receives_effort(self, bond: str, element: str) -> bool:
        """True if ``element`` receives the effort of ``bond`` (the stroke is at it)."""
        return self.stroke[bond] == element


class _Assigner:
    def __init__(self, g: BondGraph) -> None:
        self.g = g
        self.stroke: dict[str, str] = {}
        self.conflicts: list[Conflict] = []
        self.log: list[str] = []
        self._conflicted: set[str] = set()

    def other(self, bond: str, el: str) -> str:
        b = self.g.bond(bond)
        return b.head if b.tail == el else b.tail

    def set(self, bond: str, at: str, why: str) -> bool:
        cur = self.stroke.get(bond)
        if cur is None:
            self.stroke[bond] = at
            self.log.append(f"{why}: bond {bond} stroke at {at}")
            return True
        return False

    def conflict(self, el: str, others: tuple[str, ...], msg: str) -> None:
        if el in self._conflicted:
            return
        self._conflicted.add(el)
        self.conflicts.append(Conflict("junction_conflict", (el, *others), msg))

    def propagate(self) -> None:
        changed = True
        while changed:
            changed = False
            for el in self.g.elements:
                changed |= self._rule(el)

    def _rule(self, el) -> bool:
        bonds = [b.name for b in self.g.bonds_of(el.name)]
        n = el.name
        changed = False
        if el.kind in ("0", "1"):
            # "strong" bond: the one that sets the junction's common variable
            if el.kind == "0":
                strong = [b for b in bonds if self.stroke.get(b) == n]
                weak = [b for b in bonds if b in self.stroke and self.stroke[b] != n]
            else:
                strong = [b for b in bonds if b in self.stroke and self.stroke[b] != n]
                weak = [b for b in bonds if self.stroke.get(b) == n]
            free = [b for b in bonds if b not in self.stroke]
            var = "effort" if el.kind == "0" else "flow"
            if len(strong) > 1:
                who = tuple(self.other(b, n) for b in strong)
                self.conflict(n, who, f"{el.kind}-junction {n}: its {var} is imposed by "
                              f"{len(strong)} bonds (from {', '.join(who)}); only one may impose it")
            elif len(strong) == 1:
                for b in free:
                    at = self.other(b, n) if el.kind == "0" else n
                    changed |= self.set(b, at, f"{el.kind}-junction {n} constraint")
            elif not free and weak:
                who = tuple(self.other(b, n) for b in weak)
                self.conflict(n, who, f"{el.kind}-junction {n}: no bond imposes its {var}")
            elif len(free) == 1:
                at = n if el.kind == "0" else self.other(free[0], n)
                changed |= self.set(free[0], at, f"{el.kind}-junction {n} constraint")
        elif el.kind in ("TF", "MTF", "GY", "MGY"):
            b1, b2 = bonds
            known = [b for b in bonds if b in self.stroke]
            if len(known) == 1:
                k = known[0]
                u = b2 if k == b1 else b1
                at_me = self.stroke[k] == n
                if el.kind in ("TF", "MTF"):
                    at = self.other(u, n) if at_me else n
                else:
                    at = n if at_me else self.other(u, n)
                changed |= self.set(u, at, f"{el.kind} {n} constraint")
            elif len(known) == 2:
                s1, s2 = self.stroke[b1] == n, self.stroke[b2] == n
                if (el.kind in ("TF", "MTF")) == (s1 == s2):
                    rule = "one effort in, one out" if el.kind in ("TF", "MTF") else "both efforts in or both out"
                    self.conflict(n, tuple(self.other(b, n) for b in bonds),
                                  f"{el.kind} {n}: causality must be {rule}")
        return changed


def assign_causality(graph: BondGraph) -> CausalityResult:
    """Assign causality to every bond of ``graph`` (section 8.5).

    Parameters
    ----------
    graph : BondGraph

    Returns
    -------
    CausalityResult
        Strokes, integral/derivative storage, arbitrary choices and conflicts.  A
        junction conflict does not raise here; :func:`hymac.bondgraph.equations.derive`
        refuses such a graph.
    """
    a = _Assigner(graph)
    port: dict[str, str] = {}  # one-port element -> its bond
    for el in graph.elements:
        if el.kind in ("Se", "Sf", "S", "R", "C", "I"):
            port[el.name] = graph.bonds_of(el.name)[0].name
    # 1. fixed causality of all sources, then propagation (so that a junction fought over by
    #    two sources reports both)
    for el in graph.elements:
        b = port.get(el.name)
        if el.kind == "Se":
            if not a.set(b, a.other(b, el.name), f"fixed causality of Se {el.name}"):
                if a.stroke[b] == el.name:
                    a.conflict(el.name, (a.other(b, el.name),), f"Se {el.name} is forced to receive an effort")
        elif el.kind == "Sf":
            if not a.set(b, el.name, f"fixed causality of Sf {el.name}"):
                if a.stroke[b] != el.name:
                    a.conflict(el.name, (a.other(b, el.name),), f"Sf {el.name} is forced to receive a flow")
    a.propagate()
    # 2. preferred integral causality of storage
    derivative: list[str] = []
    integral: list[str] = []
    for el in graph.elements:
        if el.kind not in ("C", "I"):
            continue
        b = port[el.name]
        want = el.name if el.kind == "I" else a.other(b, el.name)
        if b in a.stroke:
            (integral if a.stroke[b] == want else derivative).append(el.name)
            continue
        a.set(b, want, f"preferred integral causality of {el.kind} {el.name}")
        integral.append(el.name)
        a.propagate()
    # 3. indifferent R (and general sources S)
    arbitrary: list[str] = []
    for el in graph.elements:
        if el.kind in ("R", "S"):
            b = port[el.name]
            if b not in a.stroke:
                a.set(b, a.other(b, el.name), f"arbitrary resistance causality of {el.kind} {el.name}")
                arbitrary.append(el.name)
                a.propagate()
    # 4. leftovers
    for bd in graph.bonds:
        if bd.name not in a.stroke:
            a.set(bd.name, bd.head, f"arbitrary causality of bond {bd.name}")
            arbitrary.append(bd.name)
            a.propagate()
    conflicts = list(a.conflicts)
    for name in derivative:
        el = graph.element(name)
        conflicts.append(Conflict(
            "derivative_causality", (name,),
            f"{el.kind} {name} has derivative causality: it is a dependent storage element "
            f"(rigidly tied to other storage); it is reduced into the independent states"))
    return CausalityResult(graph, dict(a.stroke), tuple(integral), tuple(derivative),
                           tuple(arbitrary), tuple(conflicts), tuple(a.log))
