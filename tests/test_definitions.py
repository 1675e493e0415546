"""A build substitutes each class's explicit definitions (``V_flow == m_flow / rho``) once
per class: the same trajectories, fewer unknowns, every variable still in the results."""

import sys

import casadi as ca
import numpy as np
import pytest

import benchtwin as bt
from benchtwin import Component
from benchtwin.errors import StructuralError
from benchtwin.io.graph import equation_graph
from benchtwin.io.latex import latex_document, markdown_document
from benchtwin.library.thermofluid import ExpansionTank
from benchtwin.solver import flatten, structure

templates = sys.modules["benchtwin.solver.templates"]

sys.path.insert(0, "benchmarks")
try:
    import ladder
finally:
    sys.path.remove("benchmarks")

T_END = 600.0
GRID = np.linspace(0.0, T_END, 13)


class Probe(Component):
    """Reads another part's internal variable in an equation of its own."""

    traceable = False

    def __init__(self, name, target):
        super().__init__(name)
        self.target = target  # an SX of another component
        self.q = self.variable("q", unit="m3/s")

    def equations(self):
        return [self.q == self.target]


def _run(system, rtol=1e-10):
    # tight: both builds then agree far inside what either carries as integration error
    # at the default tolerances (at rtol 1e-8 each is 2e-5 K/s off a 1e-12 run, alike)
    return bt.simulate(system, T_END, t=GRID, inputs=ladder.LADDER_INPUTS, rtol=rtol,
                       atol=rtol)


def test_definitions_leave_the_unknowns_and_the_trajectories_unchanged(monkeypatch):
    monkeypatch.setattr(templates, "SUBSTITUTE_DEFINITIONS", False)
    written = bt.build(ladder.cooling_ladder(3))
    monkeypatch.setattr(templates, "SUBSTITUTE_DEFINITIONS", True)
    defined = bt.build(ladder.cooling_ladder(3))
    n_def = defined.sdae.stats["definitions"]
    # every hose, pipe and radiator defines its volume flow and its pressure drop (from
    # its friction law); the pump its head too
    assert n_def >= 2 * (3 + 3 + 3 + 2)
    assert written.sdae.stats["definitions"] == 0
    assert defined.sdae.stats["variables"] + n_def == written.sdae.stats["variables"]
    assert defined.sdae.stats["equations"] + n_def == written.sdae.stats["equations"]
    a, b = _run(written), _run(defined)
    assert set(a.paths) <= set(b.paths)
    for path in a.paths:
        scale = max(1.0, float(np.max(np.abs(a[path]))))
        assert np.max(np.abs(a[path] - b[path])) < 1e-6 * scale, path
    # a defined variable is reported from its definition: V = m / rho exactly
    rho = ladder.LADDER["medium"].rho()
    assert np.allclose(b["sup1.V_flow"], b["sup1.m_flow"] / rho, rtol=1e-12, atol=0.0)


def test_the_first_instance_of_a_class_is_reduced_like_the_others():
    # a flow-regularization no other test uses: a new class signature, traced here
    flat = flatten(_ladder_with_fresh_hoses(2), definitions=True)
    by_component = {}
    for v, _ in flat.definitions:
        by_component.setdefault(v.path.rsplit(".", 1)[0], []).append(v.name)
    # sup0 was traced (its equations are kept as written for checks and exports), sup1
    # replayed: both lose V_flow and dp
    assert sorted(by_component["sup0"]) == sorted(by_component["sup1"]) == ["V_flow", "dp"]


def _ladder_with_fresh_hoses(n):
    small = 1.2345e-7
    params = dict(ladder.LADDER)
    params["sup"] = dict(params["sup"], V_flow_small=small)
    original = ladder.LADDER
    ladder.LADDER = params
    try:
        return ladder.cooling_ladder(n)
    finally:
        ladder.LADDER = original


def test_a_defined_variable_used_elsewhere_stays_unknown_with_its_equation():
    s = ladder.cooling_ladder(2)
    s.probe = Probe("probe", s.sup0.V_flow)
    csys = bt.build(s)
    flat = csys.sdae.flat
    defined = {v.path for v, _ in flat.definitions}
    assert "sup0.V_flow" not in defined and "sup1.V_flow" in defined
    assert "sup0.V_flow" in {v.path for v in flat.variables}
    assert any(e.label == "definition of V_flow" and e.origin.endswith("sup0")
               for e in flat.equations)
    res = _run(csys)
    assert np.allclose(res["probe.q"], res["sup0.V_flow"], rtol=1e-10, atol=1e-14)


class FlowAlarm(Component):
    """An event on another part's internal variable: no variables, no equations."""

    def __init__(self, name, target, level):
        super().__init__(name)
        self.event(target - level, direction=+1, label="flow above level")


def test_a_defined_variable_an_event_watches_stays_unknown():
    s = ladder.cooling_ladder(2)
    s.alarm = FlowAlarm("alarm", s.sup1.V_flow, 1e-9)
    flat = bt.build(s).sdae.flat
    defined = {v.path for v, _ in flat.definitions}
    assert "sup1.V_flow" not in defined and "sup0.V_flow" in defined
    assert "sup1.V_flow" in {v.path for v in flat.variables}
    res = _run(bt.build(s), rtol=1e-8)
    assert np.all(np.isfinite(res["sup1.V_flow"]))


def test_a_variable_given_a_start_value_stays_unknown():
    s = ladder.cooling_ladder(2)
    s.sup1.variables["V_flow"].start = 1e-4
    flat = bt.build(s).sdae.flat
    defined = {v.path for v, _ in flat.definitions}
    assert "sup1.V_flow" not in defined and "sup0.V_flow" in defined


def test_flatten_keeps_the_equations_as_written_by_default():
    s = ladder.cooling_ladder(2)
    flat = flatten(s)
    assert flat.definitions == []
    labels = {(e.origin, str(e.residual)) for e in flat.equations}
    assert any(origin.endswith("sup1") and "sup1.V_flow" in text for origin, text in labels)
    reduced = flatten(s, definitions=True)
    assert len(reduced.equations) == len(flat.equations) - len(reduced.definitions)
    # a defined variable is still a variable of the model, found by its path
    assert reduced.variable("sup1.V_flow") is s.sup1.variables["V_flow"]
    assert "sup1.V_flow" not in {v.path for v in reduced.variables}
    # the definitions are in terms of what stays unknown: no defined symbol is left
    defined = ca.vertcat(*[v.sym for v, _ in reduced.definitions])
    rest = ca.vertcat(*[e.residual for e in reduced.equations],
                      *[expr for _, expr in reduced.definitions])
    assert not ca.depends_on(rest, defined)


def _two_tanks_on_one_node():
    s = ladder.cooling_ladder(2)
    s.tank2 = ExpansionTank("tank2", p=1.2e5)
    bt.connect(s.tank2.port, s.pump.port_a)
    return s


def test_a_structural_error_names_the_equations_as_written():
    with pytest.raises(StructuralError) as built:
        bt.build(_two_tanks_on_one_node())
    with pytest.raises(StructuralError) as written:
        structure(flatten(_two_tanks_on_one_node()))
    assert str(built.value) == str(written.value)
    assert "tank2" in str(built.value)


def test_the_equation_graph_counts_the_definitions_it_does_not_draw():
    sdae = bt.build(ladder.cooling_ladder(2)).sdae
    g = equation_graph(sdae)
    assert g.graph["definitions"] == sdae.stats["definitions"] > 0
    paths = {d.get("path") for _, d in g.nodes(data=True)}
    assert "seg0.T" in paths  # variables are drawn by path: a state is
    assert "sup1.V_flow" not in paths and "sup1.dp" not in paths


def test_documents_of_a_build_print_the_equations_as_written():
    system = ladder.cooling_ladder(2)
    sdae = bt.build(system).sdae
    assert sdae.stats["definitions"] > 0
    text = markdown_document(sdae)
    written = markdown_document(flatten(system))
    # the same sections and equations as the model written out, every variable counted
    assert text.split("## ")[1:4] == written.split("## ")[1:4]
    assert f"{len(flatten(system).equations)} flat equations" in text
    # a hose's volume flow, which the build substituted, is printed with its equation
    assert r"V_{\mathrm{flow},\,\mathrm{sup1}}" in latex_document(sdae)
