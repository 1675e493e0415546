"""Like terms of the residuals' sums collected over their parameter coefficients.

* ``K1 Q s + K2 Q s + c1 + c2`` becomes ``(K1 + K2) Q s + (c1 + c2)``: fewer operations,
  the same value at any point, signs and negations kept; an expression with nothing
  alike is returned as the very node it was.
* On the cooling ladder the loop equations' two hoses on one flow share one product and
  the elevation terms one hoisted sum: the span DAE takes fewer operations for the same
  residuals, and the run follows the same trajectory.
"""

import importlib

import casadi as ca
import numpy as np
import pytest

from benchtwin.solver import CompiledSystem, Simulator, flatten, structure
from benchtwin.solver.like_terms import collect_like_terms

from bench import ladder

compile_module = importlib.import_module("benchtwin.solver.compile")


def _ops(exprs, inputs):
    return ca.Function("f", inputs, [ca.vertcat(*exprs)]).n_instructions()


def _values(exprs, inputs, point):
    return np.array(ca.Function("f", inputs, [ca.vertcat(*exprs)])(*point)).ravel()


def test_losses_on_one_flow_and_unknown_free_terms_are_collected():
    Q, R = ca.SX.sym("Q"), ca.SX.sym("R")
    K1, K2, K3, dz1, dz2 = (ca.SX.sym(n) for n in ("K1", "K2", "K3", "dz1", "dz2"))
    s = ca.sqrt(Q * Q + 1e-12)  # one node, as common subexpressions leave it
    loop = -(((K1 * Q) * s + 9.81 * dz1) - K3 * R + ((K2 * Q) * s + 9.81 * dz2))
    (out,) = collect_like_terms([loop], ca.vertcat(Q, R))
    inputs = [ca.vertcat(Q, R), ca.vertcat(K1, K2, K3, dz1, dz2)]
    assert _ops([out], inputs) < _ops([loop], inputs)
    rng = np.random.default_rng(3)
    for _ in range(5):
        point = [rng.normal(size=2), rng.uniform(0.5, 2.0, size=5)]
        assert _values([out], inputs, point) == pytest.approx(
            _values([loop], inputs, point), rel=1e-14, abs=1e-14)
    # what remains of the hoses is one product of the summed coefficients with Q and s
    text = str(out)
    assert text.count("sqrt") == 1 and "(K1+K2)" in text.replace(" ", "")


def test_subtracted_and_negated_like_terms_keep_their_signs():
    x, a, b = ca.SX.sym("x"), ca.SX.sym("a"), ca.SX.sym("b")
    e = (a * x) - (-(b * x)) - 3.0 * x
    (out,) = collect_like_terms([e], x)
    f_in, f_out = ca.Function("f", [x, a, b], [e]), ca.Function("g", [x, a, b], [out])
    for args in [(1.5, 2.0, 3.0), (-0.7, 0.1, -4.0)]:
        assert float(f_out(*args)) == pytest.approx(float(f_in(*args)), rel=1e-15)
    assert len(ca.symvar(out)) == 3 and str(out).count("x") == 1


def test_nothing_alike_returns_the_same_node():
    x, y, k = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("k")
    exprs = [k * x + y, k * x * y - x * y * y, ca.sin(x), x]
    # the second: same columns {x, y}, different factors (x y against x y y)
    out = collect_like_terms(exprs, ca.vertcat(x, y))
    assert all(o.element_hash() == e.element_hash() for o, e in zip(out, exprs))


def _ladder_dae(one_way, collect):
    old = compile_module.COLLECT_LIKE_TERMS
    compile_module.COLLECT_LIKE_TERMS = collect
    try:
        sd = structure(flatten(ladder.cooling_ladder(12, allow_flow_reversal=not one_way)))
        return CompiledSystem(sd)
    finally:
        compile_module.COLLECT_LIKE_TERMS = old


@pytest.mark.parametrize("one_way", [False, True])
def test_ladder_loop_equations_cost_fewer_operations_for_the_same_residuals(one_way):
    on, off = _ladder_dae(one_way, True), _ladder_dae(one_way, False)
    assert on.span_dae.n_instructions() < 0.95 * off.span_dae.n_instructions()
    rng = np.random.default_rng(7)
    for c in (on, off):
        assert c.nx == on.nx and c.nz == on.nz
    x = 330.0 + rng.normal(size=on.nx)
    z = np.array(off.sdae.z_start) * (1.0 + 0.1 * rng.normal(size=on.nz))
    p = np.array(on.sdae.p_values, dtype=float)
    u = np.array([1.0, 40e3, 2.0])[:on.nu]
    values = []
    for c in (on, off):
        extra = np.array(c.derived(p)).ravel()
        args = [0.5, x, z, np.concatenate([p, extra, u, u, [0.0, 1.0]]), []]
        ode, alg = c.span_dae(*args)[:2]
        values.append(np.concatenate([np.array(ode).ravel(), np.array(alg).ravel()]))
    scale = np.maximum(1.0, np.abs(values[1]))
    assert np.max(np.abs(values[0] - values[1]) / scale) < 1e-9


def test_ladder_runs_the_same_trajectory():
    grid = np.linspace(0.0, 600.0, 31)
    finals = []
    for collect in (True, False):
        c = _ladder_dae(True, collect)
        res = Simulator(c).simulate(600.0, t=grid, inputs=ladder.LADDER_INPUTS,
                                    rtol=1e-9, atol=1e-9)
        finals.append(np.array([res.final(p) for p in c.sdae.x_paths]))
    assert np.max(np.abs(finals[0] - finals[1])) < 1e-6
