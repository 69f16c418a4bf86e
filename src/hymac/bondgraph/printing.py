"""Readable text and LaTeX forms of derived state equations.

Explicit rows are printed as ``d<x>/dt = f(x, t)``; rows coupled through derivative
causality (dependent storage reduced into the independent states) are printed in the
implicit form ``sum_j M_ij dx_j/dt = F_i`` — the mass-matrix form of the Lagrange model.
"""

from __future__ import annotations

import sympy as sp

from .equations import StateEquations

__all__ = ["equations_text", "equations_latex", "causality_text"]


def _d(x: sp.Symbol) -> str:
    return f"d{x.name}/dt"


def causality_text(eq: StateEquations) -> str:
    """Summary of the causal analysis: states, dependent storage, conflicts, loops."""
    c = eq.causality
    lines = [f"# causal analysis of bond graph '{eq.graph.name}' (thesis section 8.5)",
             f"integral causality   : {', '.join(c.integral) or '-'}",
             f"derivative causality : {', '.join(c.derivative) or '-'}",
             f"arbitrary choices    : {', '.join(c.arbitrary) or '-'}"]
    for k in eq.conflicts:
        lines.append(f"[{k.kind}] {k.message}")
    return "\n".join(lines)


def equations_text(eq: StateEquations) -> str:
    """The state equations as plain text, with the meaning of each state and the
    parameter values."""
    out = [causality_text(eq), "", "# states"]
    for x, o, x0 in zip(eq.states, eq.state_origin, eq.initial):
        out.append(f"  {x.name:<14} {o}   (initial {x0:g})")
    if eq.inputs:
        out.append("# inputs: " + ", ".join(u.name for u in eq.inputs))
    sigs = [s for s in eq.graph.signals if not s.is_state]
    if sigs:
        out.append("# signals (activated bonds)")
        for s in sigs:
            out.append(f"  {s.name} = {sp.sstr(eq.signal_expressions[sp.Symbol(s.name, real=True)])}")
    out.append("# state equations")
    dsub = {xd: sp.Symbol(_d(x)) for x, xd in zip(eq.states, eq.xdot)}
    for i, x in enumerate(eq.states):
        if eq.explicit_rows[i]:
            out.append(f"  {_d(x)} = {sp.sstr(eq.forcing[i])}")
        else:
            lhs = sum((eq.mass_matrix[i, j] * eq.xdot[j] for j in range(len(eq.states))), sp.Integer(0))
            out.append(f"  {sp.sstr(lhs.xreplace(dsub))} = {sp.sstr(eq.forcing[i])}")
    if eq.parameters:
        out.append("# parameters [SI]")
        out += [f"  {k.name} = {v:.12g}" for k, v in eq.parameters.items()]
    return "\n".join(out) + "\n"


def equations_latex(eq: StateEquations) -> str:
    """The state equations as a LaTeX ``align*`` environment (a standalone snippet)."""
    rows = []
    dsub = {xd: sp.Symbol(r"\dot{" + sp.latex(x) + "}") for x, xd in zip(eq.states, eq.xdot)}
    for i, x in enumerate(eq.states):
        if eq.explicit_rows[i]:
            rows.append(r"\dot{" + sp.latex(x) + "} &= " + sp.latex(eq.forcing[i]))
        else:
            lhs = sum((eq.mass_matrix[i, j] * eq.xdot[j] for j in range(len(eq.states))), sp.Integer(0))
            rows.append(sp.latex(lhs.xreplace(dsub)) + " &= " + sp.latex(eq.forcing[i]))
    sig = []
    for s in eq.graph.signals:
        if not s.is_state:
            sig.append(sp.latex(sp.Symbol(s.name)) + " &= "
                       + sp.latex(eq.signal_expressions[sp.Symbol(s.name, real=True)]))
    body = " \\\\\n".join(sig + rows)
    return (f"% state equations of bond graph '{eq.graph.name}' derived by hymac.bondgraph\n"
            "\\begin{align*}\n" + body + "\n\\end{align*}\n")
