"""Equation/component graph export and LaTeX printing, checked against the structure.

The thermal RC system (mass -- wall -- ambient) is small enough to count by
hand: 10 flat equations (HeatCapacitor 2, ThermalConductor 3,
FixedTemperature 1, two thermal connection sets 2 each), 7 aliases, leaving
3 equations in der(mass.T), wall.Q_flow and wall.port_b.T.
"""

import json
import os
import re
import shutil
import subprocess

import casadi as ca
import networkx as nx
import numpy as np
import pytest
import sympy as sp

import benchtwin
from benchtwin.examples import thermal_rc
from benchtwin.io.graph import component_graph, equation_graph, to_dot, to_json, write_graph
from benchtwin.io.latex import (equation_latex, equation_sympy, latex_document, latex_name,
                                markdown_document, symbol_path, to_sympy)

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.fixture(scope="module")
def sdae():
    return benchtwin.build(thermal_rc.build()).sdae


def _symbol(sdae, path):
    """The SX symbol of a path among the flat residuals (independent of graph.py)."""
    syms = ca.symvar(ca.vertcat(*[e.residual for e in sdae.flat.equations]))
    return {symbol_path(s): s for s in syms}[path]


# -- equation graph ---------------------------------------------------------------
def test_equation_graph_counts_and_incidence(sdae):
    g = equation_graph(sdae)
    eqs = [n for n, d in g.nodes(data=True) if d["node_type"] == "equation"]
    roles = {}
    for _, d in g.nodes(data=True):
        if d["node_type"] == "variable":
            roles.setdefault(d["role"], []).append(d["path"])
    assert len(eqs) == len(sdae.equations) == 3
    # square after alias elimination: one unknown per equation
    assert len(roles["derivative"]) + len(roles.get("algebraic", [])) == len(sdae.equations)
    assert roles["state"] == sdae.x_paths == ["mass.T"]
    assert roles["derivative"] == ["der(mass.T)"]
    assert sorted(roles["parameter"]) == sorted(sdae.p_paths)
    # edges are exactly where a residual depends on a symbol (checked with depends_on,
    # not the jacobian sparsity graph.py uses)
    paths = roles["derivative"] + roles.get("algebraic", []) + roles["state"] + roles["parameter"]
    for n in eqs:
        res = sdae.equations[g.nodes[n]["index"]].residual
        for path in paths:
            sym = _symbol(sdae, path)
            assert g.has_edge(n, path) == bool(ca.depends_on(res, sym)), (n, path)


def test_equation_graph_blocks_are_an_evaluation_order(sdae):
    g = equation_graph(sdae)
    for n, d in g.nodes(data=True):
        if d["node_type"] != "equation":
            continue
        k = d["block"]
        assert k >= 0
        matched = [v for v in g[n] if g.edges[n, v]["matched"]]
        assert len(matched) == 1 and g.nodes[matched[0]]["block"] == k
        for v in g[n]:  # every unknown an equation uses is computed in its block or before
            if g.nodes[v]["role"] in ("derivative", "algebraic"):
                assert g.nodes[v]["block"] <= k
    # the energy balance of the mass computes der(mass.T), last
    (eq,) = [n for n in g["der(mass.T)"] if g.edges[n, "der(mass.T)"]["matched"]]
    assert g.nodes[eq]["origin"] == "mass"
    assert g.nodes[eq]["block"] == len(sdae.blocks) - 1


def test_graphml_round_trip(sdae, tmp_path):
    g = equation_graph(sdae)
    path = tmp_path / "rc.graphml"
    write_graph(g, path, "graphml")
    h = nx.read_graphml(path)
    assert h.number_of_nodes() == g.number_of_nodes() == 3 + 3 + 1 + 3
    assert h.number_of_edges() == g.number_of_edges()
    kinds = [d["node_type"] for _, d in h.nodes(data=True)]
    assert kinds.count("equation") == len(sdae.equations)
    assert h.nodes["der(mass.T)"]["unit"] == "K/s"
    assert h.nodes["mass.C"]["value"] == pytest.approx(thermal_rc.C)
    assert h.graph["aliases"] == sdae.stats["aliases"] == 7


def test_json_has_provenance_for_every_equation(sdae, tmp_path):
    path = tmp_path / "rc.json"
    write_graph(equation_graph(sdae), path, "json")
    data = json.loads(path.read_text())
    h = nx.node_link_graph(data, edges="edges")
    eq_nodes = [d for d in data["nodes"] if d["node_type"] == "equation"]
    assert len(eq_nodes) == len(sdae.equations)
    assert h.number_of_nodes() == len(data["nodes"])
    for d in eq_nodes:
        prov = d["provenance"]
        assert prov["origin"] == sdae.equations[d["index"]].origin
        assert prov["kind"] in ("component", "connection", "default", "derived")
        if prov["kind"] == "component":
            # the source line is the equations() method of the component's class
            file, line = prov["source"].rsplit(":", 1)
            text = open(os.path.join(REPO, file)).read().splitlines()[int(line) - 1]
            assert "def equations" in text
    classes = {d["component"]: d["component_class"] for d in eq_nodes}
    assert classes == {"mass": "HeatCapacitor", "wall": "ThermalConductor",
                       "ambient": "FixedTemperature"}


def _parse_dot(text):
    """Nodes (with attributes) and edges of the DOT subset :func:`to_dot` writes."""
    qs = r'"((?:[^"\\]|\\.)*)"'
    unq = lambda s: re.sub(r"\\(.)", lambda m: {"n": "\n"}.get(m.group(1), m.group(1)), s)  # noqa: E731
    nodes, edges = {}, []
    for line in text.splitlines()[3:-1]:
        m = re.match(rf"\s*{qs}\s*--\s*{qs}", line)
        if m:
            edges.append((unq(m.group(1)), unq(m.group(2))))
            continue
        m = re.match(rf"\s*{qs} \[(.*)\];$", line)
        assert m, line
        nodes[unq(m.group(1))] = {k: unq(v) for k, v in re.findall(rf"(\w+)={qs}", m.group(2))}
    return nodes, edges


def test_dot_keeps_nodes_edges_and_attributes(sdae):
    g = equation_graph(sdae)
    text = to_dot(g)
    assert text.startswith('graph "thermal_rc" {') and text.rstrip().endswith("}")
    nodes, edges = _parse_dot(text)
    assert set(nodes) == set(g.nodes)
    assert {frozenset(e) for e in edges} == {frozenset(e) for e in g.edges}
    for n, d in g.nodes(data=True):
        assert nodes[n]["block"] == str(d["block"])
    assert nodes["eq:0"]["residual"] == g.nodes["eq:0"]["residual"]


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz 'dot' not installed")
def test_dot_is_accepted_by_graphviz(sdae, tmp_path):
    for g in (equation_graph(sdae), component_graph(sdae)):
        path = tmp_path / "g.dot"
        write_graph(g, path, "dot")
        out = subprocess.run(["dot", "-Tsvg", str(path)], capture_output=True, text=True)
        assert out.returncode == 0, out.stderr
        assert out.stdout.count('class="node"') == g.number_of_nodes()


def test_component_graph(sdae, tmp_path):
    g = component_graph(sdae)
    comps = {n: d for n, d in g.nodes(data=True) if d["node_type"] == "component"}
    sets = {n: d for n, d in g.nodes(data=True) if d["node_type"] == "connection"}
    assert {n: d["class"] for n, d in comps.items()} == {
        "thermal_rc": "Component", "mass": "HeatCapacitor", "wall": "ThermalConductor",
        "ambient": "FixedTemperature"}
    assert len(sets) == 2 and all(d["domain"] == "thermal" for d in sets.values())
    port_edges = [(a, b, d) for a, b, d in g.edges(data=True) if d["edge_type"] == "port"]
    assert len(port_edges) == 4  # mass.port, wall.port_a, wall.port_b, ambient.port
    assert sorted(d["ports"] for a, b, d in port_edges if "wall" in (a, b)) == ["port_a", "port_b"]
    assert sum(d["edge_type"] == "contains" for _, _, d in g.edges(data=True)) == 3
    write_graph(g, tmp_path / "c.graphml", "graphml")
    assert nx.read_graphml(tmp_path / "c.graphml").number_of_nodes() == 6
    data = to_json(g)
    assert nx.node_link_graph(data, edges="edges").number_of_edges() == 7


# -- SX -> sympy ------------------------------------------------------------------
X, Y = sp.symbols("x y")


@pytest.mark.parametrize("build, expected", [
    (lambda x, y: 3 * x - y / 2 + x * y, 3 * X - Y / 2 + X * Y),
    (lambda x, y: x ** 2 + y ** 3 + x ** y + x ** 2.5, X ** 2 + Y ** 3 + X ** Y + X ** sp.Float(2.5)),
    (lambda x, y: ca.sqrt(x) + ca.exp(-y) + ca.log(x), sp.sqrt(X) + sp.exp(-Y) + sp.log(X)),
    (lambda x, y: ca.sin(x) * ca.cos(y) - ca.tan(x) + ca.atan(y) + ca.tanh(x),
     sp.sin(X) * sp.cos(Y) - sp.tan(X) + sp.atan(Y) + sp.tanh(X)),
    (lambda x, y: ca.fabs(x - y) + ca.fmin(x, y) - ca.fmax(x, 1), sp.Abs(X - Y) + sp.Min(X, Y) - sp.Max(1, X)),
    (lambda x, y: 1 / x + ca.atan2(y, x), 1 / X + sp.atan2(Y, X)),
    (lambda x, y: ca.if_else(x > y, 2 * x, ca.sin(y)), sp.Piecewise((2 * X, Y < X), (sp.sin(Y), True))),
    (lambda x, y: ca.if_else(x <= 1, y, 0), sp.Piecewise((Y, X <= 1), (0, True))),
])
def test_to_sympy_matches_expected(build, expected):
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    e = build(x, y)
    got = to_sympy(e)
    assert sp.simplify(got - expected) == 0
    # and the two agree numerically with CasADi at seeded random points
    f = ca.Function("f", [x, y], [e])
    g = sp.lambdify((X, Y), got, "numpy")
    rng = np.random.default_rng(0)
    for xv, yv in rng.uniform(0.1, 3.0, size=(20, 2)):
        assert float(g(xv, yv)) == pytest.approx(float(f(xv, yv)), rel=1e-12)


def test_comparisons_and_logic():
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    assert to_sympy(x < y) == sp.Lt(X, Y)
    assert to_sympy(x >= y) == sp.Le(Y, X)
    assert to_sympy(ca.eq(x, y)) == sp.Eq(X, Y)
    assert to_sympy(ca.ne(x, y)) == sp.Ne(X, Y)
    assert to_sympy(ca.logic_and(x < 1, y > 2)) == sp.And(sp.Lt(X, 1), sp.Lt(2, Y))
    assert to_sympy(ca.logic_not(x < 1)) == sp.Not(X < 1)


def test_deep_sum_converts_without_recursion():
    xs = ca.SX.sym("q", 3000)
    total = xs[0]
    for k in range(1, 3000):
        total = total + xs[k]
    assert to_sympy(total) == sp.Add(*[sp.Symbol(f"q_{k}") for k in range(3000)])


def test_equation_sides_and_names(sdae):
    flat = sdae.flat
    (energy,) = [e for e in flat.equations if e.origin == "mass"
                 and ca.depends_on(e.residual, _symbol(sdae, "der(mass.T)"))]
    eq = equation_sympy(energy.residual)
    C, dT, Q = sp.symbols("mass.C der(mass.T) mass.port.Q_flow")
    assert eq == sp.Eq(C * dT, Q, evaluate=False)
    assert latex_name("der(mass.T)") == r"\dot{T}_{\mathrm{mass}}"
    tex = equation_latex(energy.residual)
    assert tex == r"C_{\mathrm{mass}} \dot{T}_{\mathrm{mass}} = Q_{\mathrm{flow},\,\mathrm{mass.port}}" \
        or tex == r"\dot{T}_{\mathrm{mass}} C_{\mathrm{mass}} = Q_{\mathrm{flow},\,\mathrm{mass.port}}"


def test_reduced_ode_is_the_rc_law(sdae):
    # der(T) = -G (T - T_amb) / C, whatever order sympy keeps the factors in
    T, Ta, C, G = sp.symbols("mass.T ambient.T mass.C wall.G")
    assert sp.simplify(to_sympy(sdae.ode[0]) - (-G * (T - Ta) / C)) == 0


def test_markdown_has_a_section_per_component(sdae):
    md = markdown_document(sdae)
    heads = re.findall(r"^## (.*)$", md, flags=re.M)
    assert heads[:3] == ["mass (HeatCapacitor)", "wall (ThermalConductor)",
                         "ambient (FixedTemperature)"]
    assert "connect(mass.port, wall.port_a)" in heads
    # one display formula per flat equation, plus one per row of the reduced system
    assert md.count("$$\n") == 2 * (len(sdae.flat.equations) + len(sdae.ode) + len(sdae.alg))
    assert r"\dot{T}_{\mathrm{mass}}" in md


def test_latex_document_is_well_formed(sdae):
    tex = latex_document(sdae)
    assert tex.startswith(r"\documentclass{article}")
    assert tex.count(r"\begin{align*}") == tex.count(r"\end{align*}") == 6
    depth = 0
    for ch in re.sub(r"\\[{}]", "", tex):  # escaped braces are text
        depth += {"{": 1, "}": -1}.get(ch, 0)
        assert depth >= 0
    assert depth == 0
    assert r"thermal\_rc" in tex


# -- an index-2 system: blocks after index reduction ------------------------------
class _GearedPair(benchtwin.Component):
    """Two inertias rigidly geared, w_a = 3 w_b: index 2, der(w_b) becomes a dummy."""

    def __init__(self, name):
        super().__init__(name)
        self.wa = self.variable("wa", start=3.0, unit="rad/s")
        self.wb = self.variable("wb", start=1.0, unit="rad/s")
        self.tau = self.variable("tau", unit="N.m")

    def equations(self):
        return [benchtwin.der(self.wa) == -self.tau - self.wa,
                2 * benchtwin.der(self.wb) == 3 * self.tau, self.wa == 3 * self.wb]


def test_index_reduced_graph_uses_the_structures_blocks():
    s = benchtwin.Component("geared")
    s.pair = _GearedPair("pair")
    sd = benchtwin.build(s).sdae
    assert sd.stats.get("index_reduction")
    g = equation_graph(sd)
    assert g.graph["blt"] == "structure"
    # every block of the structure appears with the same equations
    for k, b in enumerate(sd.blocks):
        assert sorted(int(n[3:]) for n, d in g.nodes(data=True)
                      if d["node_type"] == "equation" and d["block"] == k) == sorted(b.equations)
    derived = [d for _, d in g.nodes(data=True) if d.get("kind") == "derived"]
    assert len(derived) == 1 and derived[0]["component"] == "pair"
    # the differentiated constraint is der(wa) = 3 der(wb)
    e = sd.equations[derived[0]["index"]]
    wa, wb = sp.symbols("der(pair.wa) der(pair.wb)")
    assert sp.simplify(to_sympy(e.residual) - (wa - 3 * wb)) == 0
    assert "Differentiated equations" in markdown_document(sd)


def test_long_sums_break_between_terms():
    from benchtwin.io.latex import aligned_rows
    q = ca.SX.sym("flow", 30)
    total = q[0]
    for k in range(1, 30):
        total = total + q[k]
    rows = aligned_rows(total)  # 0 = flow_0 + ... + flow_29
    assert len(rows) > 1 and rows[0].startswith("0 &= ")
    assert all(r.startswith(r"&\quad + ") for r in rows[1:])
    # every term printed exactly once (CasADi names the elements flow_0 ... flow_29)
    assert sorted(int(m) for r in rows for m in re.findall(r"\\mathit{flow}_{\\mathrm{(\d+)}}", r)) \
        == list(range(30))


@pytest.mark.skipif(shutil.which("pdflatex") is None, reason="pdflatex not installed")
def test_latex_document_compiles(sdae, tmp_path):
    (tmp_path / "rc.tex").write_text(latex_document(sdae))
    out = subprocess.run(["pdflatex", "-interaction=nonstopmode", "-halt-on-error", "rc.tex"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stdout[-2000:]
    assert (tmp_path / "rc.pdf").stat().st_size > 0


def test_plain_text_keeps_precedence():
    from benchtwin.io.latex import to_text
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    cases = [x - (y - x), x / (y * x), (x - y) ** 2, x ** (y + 1), -(x + y) * y, 1 / (x + y),
             2 * (x - y), x - y / (x - 2), ca.sqrt(x - y) ** 3, (x ** 2) ** y, x / y / (x + 1)]
    f_names = {"sqrt": sp.sqrt}
    for e in cases:
        text = to_text(e)
        parsed = sp.sympify(text.replace("^", "**"), locals={"x": X, "y": Y, **f_names})
        assert sp.simplify(parsed - to_sympy(e)) == 0, text


def test_huge_shared_expressions_print_as_placeholders():
    from benchtwin.io.latex import MAX_PRINTED, aligned_rows, expression_size, to_text
    x, z = ca.SX.sym("x"), ca.SX.sym("z")
    y = x
    for _ in range(30):  # each level uses the one below twice: a graph of ~90 nodes
        y = ca.sin(y) + ca.cos(y)
    # printed tree: S(k) = 1 + 2 (1 + S(k-1)), S(0) = 1, so S(k) = 4 2^k - 3
    assert expression_size(y) == 4 * 2 ** 30 - 3
    rows = aligned_rows(z - y)  # z = <huge>
    assert len(rows) == 1 and rows[0].startswith("z &= ") and "not printed" in rows[0]
    assert str(expression_size(y)) in rows[0]
    text = to_text(y)  # CasADi's own shared-subexpression text, linear in the graph
    assert len(text) < 100 * ca.n_nodes(y)
    assert expression_size(y) > MAX_PRINTED
