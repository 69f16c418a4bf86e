"""Drawings: a half-arrow on every bond at its head, a causal stroke at the effort-receiving
end, signal bonds as full arrows; SVG and PNG files; matplotlib only imported lazily."""

from __future__ import annotations

import math
import subprocess
import sys

import matplotlib
import numpy as np
import pytest

from hymac.bondgraph import assign_causality, hybrid_graph, two_input_graph
from hymac.bondgraph.draw import auto_layout, draw, draw_word_graph, save_figure

from . import graphs

matplotlib.use("Agg")


def _segments(fig):
    ax = fig.axes[0]
    return [np.column_stack(line.get_data()) for line in ax.lines]


@pytest.mark.parametrize("make", [graphs.dc_motor, graphs.rigid_pair, graphs.crank_with_damper, hybrid_graph])
def test_every_bond_has_a_half_arrow_at_its_head_and_a_stroke_at_the_right_end(make):
    import matplotlib.pyplot as plt

    g = make()
    c = assign_causality(g)
    fig = draw(g, c)
    seg = _segments(fig)
    assert len(seg) == 3 * len(g.bonds)
    for k, b in enumerate(g.bonds):
        line, barb, stroke = seg[3 * k], seg[3 * k + 1], seg[3 * k + 2]
        tail, head = line[0], line[1]
        assert np.allclose(barb[0], head)  # the half-arrow starts at the head
        v = head - tail
        w = barb[1] - barb[0]
        assert np.dot(v, w) < 0 and abs(v[0] * w[1] - v[1] * w[0]) > 0  # it points back and to one side
        mid = stroke.mean(axis=0)
        at = head if c.stroke[b.name] == b.head else tail
        assert np.allclose(mid, at, atol=1e-9), b.name
        u = stroke[1] - stroke[0]
        assert abs(np.dot(u, v)) < 1e-9 * np.linalg.norm(u) * np.linalg.norm(v)  # perpendicular
    plt.close(fig)


def test_power_graph_has_no_strokes_and_signal_bonds_are_full_arrows():
    import matplotlib.pyplot as plt
    from matplotlib.patches import FancyArrowPatch

    g = hybrid_graph()
    fig = draw(g, None, show_variables=True)
    assert len(fig.axes[0].lines) == 2 * len(g.bonds)
    arrows = [p for p in fig.axes[0].patches if isinstance(p, FancyArrowPatch)]
    heads = [p for p in arrows if p.get_arrowstyle().__class__.__name__ == "CurveFilledB"]
    # one arrow head per signal edge: 3 sensing lines (theta2, omega2, theta3), theta3 -> crank,
    # theta2/omega2/theta_c/omega_c -> PD, PD -> Kgv, omega2 -> emf-mismatch source
    assert len(heads) == 10
    texts = {t.get_text() for t in fig.axes[0].texts}
    assert {"0", "1", "MTF:$dx/d\\theta_3$", "$T_3$", "MSe:$K_{gv}$", "Se:$K_{g1}$"} <= texts
    plt.close(fig)


def test_files_are_written(tmp_path):
    g = two_input_graph()
    svg, png = save_figure(draw(g, assign_causality(g)), tmp_path / "fig.8.5")
    assert svg.name == "fig.8.5.svg" and png.name == "fig.8.5.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    assert "<svg" in svg.read_text()[:2000]
    w_svg, _ = save_figure(draw_word_graph(g), tmp_path / "word")
    assert w_svg.stat().st_size > 1000
    assert not list(tmp_path.glob("*.part*"))


def test_auto_layout_places_every_element_apart():
    g = graphs.resistor_ladder(True)
    pos = auto_layout(g)
    pts = [pos[e.name] for e in g.elements]
    assert len(pts) == len(g.elements)
    assert min(math.dist(a, b) for i, a in enumerate(pts) for b in pts[i + 1:]) > 1.0


def test_word_bond_graph_of_the_hybrid_rig():
    w = hybrid_graph().word_graph()
    assert set(w.components) == {"supply", "constant-speed motor", "amplifier", "servo motor", "differential",
                                 "slider-crank", "command", "PD controller"}
    assert ("constant-speed motor", "differential") in w.power_bonds
    assert ("servo motor", "differential") in w.power_bonds
    assert ("servo motor", "PD controller") in w.signal_bonds  # the position / speed feedback
    assert ("command", "PD controller") in w.signal_bonds
    assert ("PD controller", "amplifier") in w.signal_bonds


def test_physics_modules_do_not_import_matplotlib():
    code = ("import sys, hymac.bondgraph, hymac.bondgraph.api; "
            "from hymac.bondgraph import derive, hybrid_graph; derive(hybrid_graph()); "
            "assert 'matplotlib' not in sys.modules, 'matplotlib imported'")
    subprocess.run([sys.executable, "-c", code], check=True)
