"""Equations replayed from a traced template equal the ones built directly."""

import importlib
import sys

import casadi as ca
import numpy as np
import pytest

from benchtwin import HYDRAULIC, THERMAL, Component, der
from benchtwin.solver import flatten

templates = sys.modules["benchtwin.solver.templates"]


def _residual_function(system):
    """Residuals of the flat model as a Function of its symbols, ordered by path."""
    flat = flatten(system)
    decls = flat.variables + flat.parameters + flat.discretes
    syms = [d.sym for d in decls]
    ders = [d.der_sym for d in flat.variables if d.der_sym is not None]
    inputs = [u.sym for u in flat.inputs]
    order = sorted(range(len(flat.equations)),
                   key=lambda i: (flat.equations[i].origin, flat.equations[i].label, i))
    res = ca.vertcat(*[flat.equations[i].residual for i in order])
    return ca.Function("r", [ca.vertcat(*syms, *ders, *inputs)], [res]), res.numel()


def _evaluate(build, monkeypatch, traced):
    monkeypatch.setattr(templates, "ENABLED", traced)
    monkeypatch.setattr(templates, "_templates", {})
    f, n = _residual_function(build())
    rng = np.random.default_rng(3)
    x = 1.0 + rng.random(f.size1_in(0))  # positive: logs and square roots stay real
    return n, np.array(f(x)).ravel()


@pytest.mark.parametrize("example", ["cooling_loop", "parallel_cooling", "engine_cooling",
                                     "engine_step_loading", "pump_dropout"])
def test_traced_equations_equal_direct_ones(example, monkeypatch):
    module = importlib.import_module(f"examples.{example}")
    n_direct, direct = _evaluate(module.build, monkeypatch, False)
    n_traced, traced = _evaluate(module.build, monkeypatch, True)
    assert n_direct == n_traced
    assert np.allclose(direct, traced, rtol=1e-12, atol=1e-12, equal_nan=True)


@pytest.mark.parametrize("example", ["electric_pump", "engine_genset"])
def test_a_second_build_in_one_process_is_the_first(example, monkeypatch):
    # parts of a composite (the DC machine's resistor, inductor, EMF...) were materialized
    # as written by the composite's balance check once their class had been traced, so a
    # second build kept equations the first had substituted, and ran differently
    import benchtwin as bt
    monkeypatch.setattr(templates, "ENABLED", True)
    monkeypatch.setattr(templates, "_templates", {})
    module = importlib.import_module(f"examples.{example}")
    flats = [flatten(module.build(), definitions=True) for _ in range(2)]
    assert len(flats[0].equations) == len(flats[1].equations)
    assert len(flats[0].definitions) == len(flats[1].definitions)
    runs = [bt.simulate(module.build(), 2.0, dt=0.1) for _ in range(2)]
    for path in runs[0].paths:
        np.testing.assert_array_equal(runs[0][path], runs[1][path], err_msg=path)


def test_library_classes_are_traced_and_replayed(monkeypatch):
    monkeypatch.setattr(templates, "ENABLED", True)
    monkeypatch.setattr(templates, "_templates", {})
    calls = {"replayed": 0, "batches": 0}
    real = templates._replay_batch

    def counting(comps, template, *instream_values):
        calls["replayed"] += len(comps)
        calls["batches"] += 1
        return real(comps, template, *instream_values)

    monkeypatch.setattr(templates, "_replay_batch", counting)
    sys.path.insert(0, "benchmarks")
    try:
        import ladder
    finally:
        sys.path.remove("benchmarks")
    flatten(ladder.cooling_ladder(20))
    # 20 segments, 20 + 20 hoses, 20 radiators: all but the first of each class replayed,
    # in one batch per class
    assert calls["replayed"] >= 4 * 19
    assert calls["batches"] <= 6


class Gain(Component):
    """y = k x with k a per-instance constant kept as a CasADi expression."""

    def __init__(self, name, k):
        super().__init__(name)
        self.x = self.variable("x")
        self.y = self.variable("y")
        self.k = ca.SX(k)

    def equations(self):
        return [self.x == 1.0, self.y == self.k * self.x]


class Follower(Component):
    """Uses a symbol of another component: cannot be replayed."""

    def __init__(self, name, leader_x):
        super().__init__(name)
        self.leader_x = leader_x
        self.y = self.variable("y")

    def equations(self):
        return [self.y == 2 * self.leader_x]


class Tank(Component):
    """Declares its event inside equations(): traced directly every time."""

    def __init__(self, name):
        super().__init__(name)
        self.port = self.port("port", THERMAL)
        self.T = self.variable("T", start=300.0)

    def equations(self):
        self.event(self.T - 310.0)
        return [der(self.T) == self.port.Q_flow / 100.0, self.port.T == self.T]


def test_per_instance_constants_change_the_signature(monkeypatch):
    monkeypatch.setattr(templates, "ENABLED", True)
    a, b = Gain("a", 2.0), Gain("b", 3.0)
    assert templates._signature(a) != templates._signature(b)
    assert templates._signature(a) == templates._signature(Gain("c", 2.0))
    ea, eb = templates.equations_of(a), templates.equations_of(b)
    assert float(ca.substitute(eb[1].residual, ca.vertcat(b.x, b.y), ca.DM([1, 3]))) == 0.0
    assert float(ca.substitute(ea[1].residual, ca.vertcat(a.x, a.y), ca.DM([1, 2]))) == 0.0


def test_foreign_symbols_and_events_are_not_replayed(monkeypatch):
    monkeypatch.setattr(templates, "ENABLED", True)
    monkeypatch.setattr(templates, "_templates", {})
    s = Component("s")
    s.lead = Gain("lead", 1.0)
    s.f1 = Follower("f1", s.lead.x)
    s.f2 = Follower("f2", s.lead.x)
    for comp in (s.f1, s.f2):
        (e,) = templates.equations_of(comp)
        assert ca.depends_on(e.residual, s.lead.x)
    t1, t2 = Tank("t1"), Tank("t2")
    templates.equations_of(t1)
    templates.equations_of(t2)
    assert len(t2._events) == 1 and len(t1._events) == 1
    assert templates._templates[templates._signature(Tank("t3"))] is None


def test_hydraulic_ports_keep_their_identity():
    from tests.models import QuadraticPipe
    p1, p2 = QuadraticPipe("p1", K=1.0), QuadraticPipe("p2", K=5.0)
    e1, e2 = templates.equations_of(p1), templates.equations_of(p2)
    assert len(e1) == len(e2) == 3
    assert ca.depends_on(e2[2].residual, p2.port_a.p)
    assert not ca.depends_on(e2[2].residual, p1.port_a.p)
    assert HYDRAULIC.name == "hydraulic"


class Coefficient:
    """A plain object a component keeps (as a medium or a curve would be)."""

    def __init__(self, k):
        self.k = k


class Scaled(Component):
    def __init__(self, name, coefficient):
        super().__init__(name)
        self.coefficient = coefficient
        self.x = self.variable("x")

    def equations(self):
        return [self.x == self.coefficient.k]


def test_objects_named_by_identity_stay_alive_with_their_signature(monkeypatch):
    import gc
    import weakref
    monkeypatch.setattr(templates, "ENABLED", True)
    monkeypatch.setattr(templates, "_templates", {})
    monkeypatch.setattr(templates, "_pinned", {})
    coefficient = Coefficient(2.0)
    ref = weakref.ref(coefficient)
    templates.equations_of(Scaled("a", coefficient))
    del coefficient
    gc.collect()
    # were it freed, a new object could take its id and replay the wrong constant
    assert ref() is not None
    b = Scaled("b", Coefficient(5.0))
    (e,) = templates.equations_of(b)
    assert float(ca.substitute(e.residual, b.x, ca.DM(5.0))) == 0.0
