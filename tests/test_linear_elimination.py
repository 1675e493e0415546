"""Potentials eliminated by row operations: Kirchhoff's loop law comes out."""

from types import SimpleNamespace

import casadi as ca
import numpy as np

from benchtwin.solver.flatten import FlatEquation
from benchtwin.solver.linear_elimination import eliminate_linear_only


def _decl(name):
    return SimpleNamespace(sym=ca.SX.sym(name))


def test_a_triangle_of_drops_leaves_its_loop_equation_and_the_node_pressures():
    # nodes 1, 2 and the reference (p_ref, a parameter); drops d1 (1 -> 2), d2 (2 -> ref),
    # d3 (1 -> ref), each with a nonlinear law elsewhere: only the pressures go
    p1, p2 = _decl("p1"), _decl("p2")
    d1, d2, d3, p_ref = (ca.SX.sym(n) for n in ("d1", "d2", "d3", "p_ref"))
    law = ca.SX.sym("q")  # stands for a flow the laws use
    residuals = [p1.sym - p2.sym - d1, p2.sym - p_ref - d2, p1.sym - p_ref - d3,
                 d1 - law ** 2]
    eqs = [FlatEquation(r, f"e{k}") for k, r in enumerate(residuals)]
    kept, vec, eliminated, exprs, wide = eliminate_linear_only(
        eqs, ca.vertcat(*residuals), [p1, p2])
    assert wide == []  # a loop of three drops
    assert {str(s) for s in eliminated} == {"p1", "p2"}
    assert len(kept) == 2 and vec.numel() == 2  # the law and one loop equation
    loop = [e for e in kept if "combined" in e.label]
    assert len(loop) == 1
    # around the loop the drops sum to zero: the residual is +-(d1 + d2 - d3), no pressure
    f = ca.Function("f", [d1, d2, d3, p_ref, law], [loop[0].residual])
    rng = np.random.default_rng(3)
    for _ in range(5):
        a, b, c, pr, q = rng.normal(size=5) * 1e5
        assert abs(abs(float(f(a, b, c, pr, q))) - abs(a + b - c)) < 1e-9 * 1e5
    # the node pressures from the reference: p2 = p_ref + d2, and p1 = p2 + d1 or p_ref + d3,
    # equal on the loop
    by_name = dict(zip(map(str, eliminated), exprs))
    g = ca.Function("g", [d1, d2, d3, p_ref], [by_name["p1"], by_name["p2"]])
    p1_value, p2_value = (float(v) for v in g(2.0, 3.0, 5.0, 1e5))
    assert p2_value == 1e5 + 3.0 and p1_value == 1e5 + 5.0


def test_unknowns_a_nonlinear_equation_uses_are_left():
    p1 = _decl("p1")
    d = ca.SX.sym("d")
    residuals = [p1.sym - d, p1.sym ** 2 - 4.0]
    eqs = [FlatEquation(r, f"e{k}") for k, r in enumerate(residuals)]
    kept, _, eliminated, _, _ = eliminate_linear_only(eqs, ca.vertcat(*residuals), [p1])
    assert eliminated == [] and kept is eqs


def test_a_long_loop_is_reported_wide_and_its_incidence_read_apart_is_the_same(monkeypatch):
    # a chain of n drops from node 0 through nodes 1 .. n-1 to the reference, and a
    # closing drop from node 0 to the reference: one loop of n + 1 drops
    import importlib
    structure_module = importlib.import_module("benchtwin.solver.structure")
    le = importlib.import_module("benchtwin.solver.linear_elimination")
    monkeypatch.setattr(le, "WIDE_ROW", 8)
    n = 12
    ps = [_decl(f"p{k}") for k in range(n)]
    ds = [ca.SX.sym(f"d{k}") for k in range(n + 1)]
    p_ref = ca.SX.sym("p_ref")
    residuals = [ps[k].sym - ps[k + 1].sym - ds[k] for k in range(n - 1)]
    residuals += [ps[n - 1].sym - p_ref - ds[n - 1], ps[0].sym - p_ref - ds[n]]
    residuals += [ds[k] - 0.5 * k for k in range(n + 1)]  # something that fixes the drops
    eqs = [FlatEquation(r, f"e{k}") for k, r in enumerate(residuals)]
    kept, vec, eliminated, _, wide = eliminate_linear_only(eqs, ca.vertcat(*residuals), ps)
    assert len(eliminated) == n
    assert len(wide) == 1 and "combined" in kept[wide[0]].label
    decls = [SimpleNamespace(sym=d, h=d.element_hash()) for d in ds]
    apart = structure_module._Pattern(vec, decls, wide)
    together = structure_module._Pattern(vec, decls)
    hashes = [d.h for d in decls]
    assert apart.rows(hashes) == together.rows(hashes)
    assert len(apart.rows(hashes)[wide[0]]) == n + 1
