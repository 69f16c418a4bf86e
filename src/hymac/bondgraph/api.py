"""The ``bondgraph`` job: describe -> assign causality -> draw -> equations -> simulate.

:func:`run` is the orchestrator behind ``hymac bondgraph``; :func:`add_arguments` and
:func:`main_from_args` let the CLI delegate to it.  Every output is written as soon as it
exists, each file atomically (a temporary file renamed into place), and ``summary.json``
is rewritten after every step, so a failing step loses nothing already written; the
summary then carries the error.

Outputs in ``out`` (for model ``hybrid``; other models use their graph name):

``<name>.toml``                  the graph in the TOML form (see :mod:`.toml_io`)
``<name>_graph.txt``             word bond graph and power graph as text, causal strokes
``<name>_word.svg/.png``         word bond graph (section 8.3.1)
``<name>_power.svg/.png``        power graph with variables (section 8.4)
``<name>_causal.svg/.png``       causal bond graph (section 8.5)
``<name>_equations.txt/.tex``    state equations
``<name>_simulation.csv/.svg/.png``  simulated response (with the Lagrange model for hybrid)
``summary.json``                 causality conflicts, states, deviation from Lagrange
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from hymac import console
from hymac._validate import COUNT_LIMITS
from hymac.errors import HymacError, InputError
from hymac.io import output_file

from . import draw as _draw
from .causality import assign_causality
from .crosscheck import QUANTITIES, compare_with_lagrange, compare_with_production
from .equations import StateEquations, derive
from .graph import BondGraph
from .printing import graph_text
from .models import HybridRig, constant_speed_motor_graph, hybrid_graph, servo_motor_graph, two_input_graph
from .simulate import simulate
from .toml_io import dumps, load

__all__ = ["BondGraphResult", "run", "add_arguments", "main_from_args", "MODELS"]

MODELS = ("hybrid", "hybrid-simplified")
_UNITS = {"theta2": "rad", "theta3": "rad", "omega1": "rad/s", "omega2": "rad/s", "I1": "A", "I2": "A"}


@dataclass
class BondGraphResult:
    """What :func:`run` produced.

    Attributes
    ----------
    model : str
    out : Path
    graphs : dict of str -> BondGraph
    equations : dict of str -> StateEquations (graphs whose equations could be derived)
    files : list of Path (every file written)
    summary : dict (the content of summary.json)
    """

    model: str
    out: Path
    graphs: dict[str, BondGraph] = field(default_factory=dict)
    equations: dict[str, StateEquations] = field(default_factory=dict)
    files: list[Path] = field(default_factory=list)
    summary: dict = field(default_factory=dict)


def _atomic_text(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.parent / (path.name + ".part")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)
    return path


def _csv_text(t: np.ndarray, columns: dict[str, np.ndarray]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["t"] + list(columns))
    data = np.column_stack([t] + [np.asarray(v) for v in columns.values()])
    for row in data:
        w.writerow([f"{v:.12g}" for v in row])
    return buf.getvalue()


class _Job:
    def __init__(self, model: str, out: Path, progress: Callable[[str], None] | None,
                 figures: bool = True) -> None:
        self.res = BondGraphResult(model, out)
        self.progress = progress or (lambda msg: None)
        self.figures = figures
        self.res.summary = {"model": model, "status": "running", "graphs": {},
                            "causality": {"conflicts": []}, "states": [],
                            "max_deviation_from_lagrange": None, "files": []}
        out.mkdir(parents=True, exist_ok=True)
        self.flush()

    def note(self, path: Path) -> None:
        self.res.files.append(path)
        self.res.summary["files"].append(path.name)

    def text(self, name: str, text: str) -> None:
        self.note(_atomic_text(output_file(self.res.out, name), text))   # a graph's name

    def figure(self, draw: Callable[[], object], stem: str) -> None:
        """Draw (``draw()`` returns the figure) and save ``stem``.svg/.png, unless the job
        draws no figures (``--no-figures``)."""
        if not self.figures:
            return
        for p in _draw.save_figure(draw(), output_file(self.res.out, stem)):
            self.note(p)

    def flush(self) -> None:
        _atomic_text(self.res.out / "summary.json", json.dumps(self.res.summary, indent=2) + "\n")

    def graph(self, g: BondGraph, title: str) -> StateEquations | None:
        """TOML, drawings and equations of one graph; returns its equations if derivable."""
        name = g.name
        self.res.graphs[name] = g
        self.progress(f"{name}: writing the graph and its word bond graph")
        self.text(f"{name}.toml", dumps(g))
        self.figure(lambda: _draw.draw_word_graph(g, title=f"{title}: word bond graph"),
                    f"{name}_word")
        self.figure(lambda: _draw.draw(g, None, show_variables=True, title=f"{title}: power graph"),
                    f"{name}_power")
        self.progress(f"{name}: assigning causality")
        c = assign_causality(g)
        self.text(f"{name}_graph.txt", graph_text(g, c))
        self.figure(lambda: _draw.draw(g, c, title=f"{title}: causal bond graph"), f"{name}_causal")
        info = {"integral": list(c.integral), "derivative": list(c.derivative),
                "arbitrary": list(c.arbitrary), "states": [], "derived": False}
        self.res.summary["graphs"][name] = info
        conflicts = self.res.summary["causality"]["conflicts"]
        conflicts += [dict(k.as_dict(), graph=name) for k in c.conflicts]
        self.flush()
        self.progress(f"{name}: deriving the state equations")
        try:
            eq = derive(g, c)
        except HymacError as exc:
            info["error"] = str(exc)
            conflicts.append({"kind": "not_derivable", "elements": [], "message": str(exc), "graph": name})
            self.flush()
            return None
        conflicts += [dict(k.as_dict(), graph=name) for k in eq.algebraic_loops]
        info.update(states=list(eq.state_names), derived=True)
        self.res.equations[name] = eq
        self.text(f"{name}_equations.txt", eq.text())
        self.text(f"{name}_equations.tex", eq.latex())
        self.flush()
        return eq


#: Longest simulated time of one run [s], and why: the hybrid graph, the Lagrange model and
#: hymac.simulation are each integrated at rtol 1e-10, ~17 s of CPU a simulated second
#: (measured on this project's 2-core machine, loaded; the rig is in its steady cycle
#: after ~1 s).
MAX_T_END = 10.0
_WHY_T_END = ("each simulated second costs ~17 s of CPU: three integrations at rtol 1e-10; "
              "the rig reaches its steady cycle in ~1 s")


def run(model: str = "hybrid", out: Path = Path("hymac-out/bondgraph"),
        progress: Callable[[str], None] | None = None, *,
        t_end: float = 1.0, samples: int = 2001, rig: HybridRig | None = None,
        figures: bool = True) -> BondGraphResult:
    """Run the bond graph job.

    Parameters
    ----------
    model : str
        ``"hybrid"`` (full nonlinear graph, cross-checked against the Lagrange model),
        ``"hybrid-simplified"`` (the thesis' graphs of Figs. 8.2-8.5) or the path of a
        TOML bond graph.
    out : Path
        Output folder (created).
    progress : callable, optional
        Called with a short message before each step.
    t_end : float
        Simulated time from rest [s].
    samples : int
        Output points of the simulation.
    rig : HybridRig, optional
        Rig parameters of the ``hybrid`` models (default: the thesis rig, gains "rr").
    figures : bool
        Draw the graphs and the responses (False: no figure, no matplotlib).

    Returns
    -------
    BondGraphResult

    Raises
    ------
    hymac.errors.InputError
        For an unknown model or a bad TOML file.
    """
    model = str(model)  # a pathlib.Path to a TOML file is accepted too
    if isinstance(t_end, bool) or not (isinstance(t_end, (int, float)) and np.isfinite(t_end)
                                       and 0 < t_end <= MAX_T_END):
        raise InputError("t_end", t_end, f"must be a time in (0, {MAX_T_END:g}] s ({_WHY_T_END})")
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 2:
        raise InputError("samples", samples, "must be an integer >= 2")
    if samples > COUNT_LIMITS["--samples"][1]:
        raise InputError("samples", samples, f"must be <= {COUNT_LIMITS['--samples'][1]:,} "
                         f"({COUNT_LIMITS['--samples'][2]})")
    if model not in MODELS:
        p = Path(model)
        if p.suffix.lower() != ".toml" or not p.is_file():
            raise InputError("model", model, f"must be one of {MODELS} or the path of a .toml bond graph")
    graph = load(model) if model not in MODELS else None   # parsed before --out is made
    job = _Job(model, Path(out), progress, figures)
    try:
        if model == "hybrid":
            _hybrid(job, t_end, samples, rig or HybridRig())
        elif model == "hybrid-simplified":
            _simplified(job, t_end, samples, rig or HybridRig())
        else:
            _generic(job, graph, t_end, samples)
    except Exception as exc:
        job.res.summary.update(status="failed", error=f"{type(exc).__name__}: {exc}")
        job.flush()
        raise
    job.res.summary["status"] = "ok"
    job.note(job.res.out / "summary.json")
    job.flush()
    return job.res


def _hybrid(job: _Job, t_end: float, samples: int, rig: HybridRig) -> None:
    g = hybrid_graph(rig)
    eq = job.graph(g, "Hybrid arrangement (full nonlinear)")
    if eq is None:  # pragma: no cover - the shipped graph derives
        raise HymacError("the hybrid graph has no state equations")
    job.res.summary["states"] = list(eq.state_names)
    job.progress("hybrid: simulating from rest and cross-checking with the Lagrange model")
    cc = compare_with_lagrange(rig, t_end, samples, equations=eq)
    cols = {name: cc.simulation.x[i] for i, name in enumerate(cc.simulation.state_names)}
    cols |= {f"{q}_bondgraph": cc.bondgraph[q] for q in QUANTITIES}
    cols |= {f"{q}_lagrange": cc.lagrange[q] for q in QUANTITIES}
    job.text("hybrid_simulation.csv", _csv_text(cc.t, cols))
    job.res.summary["max_deviation_from_lagrange"] = cc.max_relative
    job.res.summary["lagrange_check"] = {
        "definition": "max over quantities of max|bond graph - Lagrange| / max|Lagrange|",
        "max_abs": cc.max_abs, "t_end": t_end, "samples": samples,
        "solver": cc.solver,
        "command": rig.command,
    }
    job.flush()
    job.progress("hybrid: cross-checking with the production model hymac.simulation")
    prod = compare_with_production(cc, rig)
    job.res.summary["production_simulation_check"] = prod
    job.res.summary["max_deviation_from_production_simulation"] = prod.get("max_relative")
    job.flush()
    job.figure(lambda: _draw.plot_responses(
        cc.t, cc.bondgraph, cc.lagrange, units=_UNITS, reference_name="Lagrange",
        title="Hybrid rig from rest: bond graph vs Lagrange model"), "hybrid_simulation")


def _simplified(job: _Job, t_end: float, samples: int, rig: HybridRig) -> None:
    t = np.linspace(0.0, t_end, samples)
    cols: dict[str, np.ndarray] = {}
    series: dict[str, np.ndarray] = {}
    for g, title in ((constant_speed_motor_graph(rig), "Constant-speed motor (Fig. 8.2)"),
                     (servo_motor_graph(rig), "Servo motor (Fig. 8.3)"),
                     (two_input_graph(rig), "Two-input form (Figs. 8.4-8.5)")):
        eq = job.graph(g, title)
        if eq is None:
            continue
        job.res.summary["states"] += [f"{g.name}.{s}" for s in eq.state_names]
        job.progress(f"{g.name}: simulating from rest")
        sim = simulate(eq, t_end, t_eval=t)
        for i, s in enumerate(sim.state_names):
            cols[f"{g.name}.{s}"] = sim.x[i]
        if g.name == "constant-speed-motor":
            series["omega1"] = sim.state("p_J1") / g.parameter_values["J1"]
            series["I1"] = sim.state("p_L1") / g.parameter_values["L1"]
        elif g.name == "servo-motor":
            series["theta2"] = sim.state("theta2")
            series["omega2"] = sim.state("p_J2") / g.parameter_values["J2"]
            series["I2"] = sim.state("p_L2") / g.parameter_values["L2"]
    job.res.summary["max_deviation_from_lagrange"] = None
    job.res.summary["lagrange_check"] = ("not applicable: the simplified graphs are the thesis' decoupled "
                                         "linear approximations (mean crank inertia lumped on each motor)")
    job.text("hybrid-simplified_simulation.csv", _csv_text(t, cols))
    job.flush()
    job.figure(lambda: _draw.plot_responses(t, series, units=_UNITS,
                                            title="Decoupled linear graphs from rest"),
               "hybrid-simplified_simulation")


def _generic(job: _Job, g: BondGraph, t_end: float, samples: int) -> None:
    eq = job.graph(g, g.name)
    if eq is None:
        raise HymacError(job.res.summary["graphs"][g.name]["error"])
    job.res.summary["states"] = list(eq.state_names)
    job.res.summary["lagrange_check"] = "not applicable to a user graph"
    if not eq.states:
        return
    job.progress(f"{g.name}: simulating")
    t = np.linspace(0.0, t_end, samples)
    sim = simulate(eq, t_end, t_eval=t)
    cols = {s: sim.x[i] for i, s in enumerate(sim.state_names)}
    job.text(f"{g.name}_simulation.csv", _csv_text(t, cols))
    job.flush()
    job.figure(lambda: _draw.plot_responses(t, cols,
                                            title=f"{g.name}: states from the initial values"),
               f"{g.name}_simulation")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options of ``hymac bondgraph`` to ``parser`` (an ``argparse.ArgumentParser``):
    ``[CONFIG]`` (the rig; ``--rig`` is its deprecated spelling), ``--model``, ``--out``,
    ``--t-end``, ``--samples``, ``--gains``, ``--command``, ``--slider-force``,
    ``--no-figures``, ``-q/--quiet``."""
    console.add_config(parser, "rig parameters of the hybrid models")
    console.add_deprecated(parser, "--rig", "config", "the positional CONFIG", type=Path)
    parser.add_argument("--model", default="hybrid",
                        help="hybrid | hybrid-simplified | path/to/graph.toml (default: hybrid)")
    console.add_out(parser, "bondgraph", "output folder")
    parser.add_argument("--t-end", type=float, default=1.0,
                        help=f"simulated time from rest [s] (default 1.0, at most {MAX_T_END:g})")
    parser.add_argument("--samples", type=int, default=2001, help="output points (default 2001)")
    parser.add_argument("--gains", default="rr", help="[gains.<name>] table of the rig file: rr | rdr | rrd")
    parser.add_argument("--command", default=None,
                        help="servo command theta_c(t) [rad] as an expression of t, e.g. '0.2*sin(2*pi*t/0.3)'")
    parser.add_argument("--slider-force", default=None,
                        help="process force on the slider [N] resisting its motion, an expression of "
                             "x [m], v [m/s] and t [s], e.g. '3000*x'")
    console.add_no_figures(parser)
    console.add_quiet(parser)


def main_from_args(args: argparse.Namespace) -> int:
    """Run the job from parsed arguments and print a short report.

    Parameters
    ----------
    args : argparse.Namespace
        As parsed with the options of :func:`add_arguments`.

    Returns
    -------
    int
        Exit status 0 (bad input raises an :class:`~hymac.errors.InputError`, which the CLI
        maps to exit 2).
    """
    console.resolve_aliases(args)           # --rig, when called without hymac.cli.main
    progress = console.progress("bondgraph", getattr(args, "quiet", False))
    overrides = {k: getattr(args, k) for k in ("command", "slider_force") if getattr(args, k, None) is not None}
    rig = None
    if getattr(args, "config", None) is not None or overrides or getattr(args, "gains", "rr") != "rr":
        rig = HybridRig.from_toml(getattr(args, "config", None), gains=getattr(args, "gains", "rr"), **overrides)
    no_figures = getattr(args, "no_figures", False)
    res = run(args.model, Path(args.out), progress, t_end=args.t_end, samples=args.samples, rig=rig,
              figures=not no_figures)
    from hymac.pages.render import command_line
    from .report import write_bondgraph_report
    write_bondgraph_report(res, command_line(args),
                           str(args.config) if getattr(args, "config", None) is not None else None,
                           figures_skipped=no_figures)
    s = res.summary
    print(f"bond graph '{args.model}': {len(res.files)} files in {res.out}")
    print(f"states: {', '.join(s['states']) or '-'}")
    for c in s["causality"]["conflicts"]:
        print(f"  [{c['kind']}] {c['message']}")
    dev = s.get("max_deviation_from_lagrange")
    if dev is not None:
        print(f"max relative deviation from the Lagrange model: {dev:.3g}")
    dev = s.get("max_deviation_from_production_simulation")
    if dev is not None:
        print(f"max relative deviation from hymac.simulation: {dev:.3g}")
    return 0
