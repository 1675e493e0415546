"""Constant-coefficient linear equations solved by numeric composition (linear forms).

* Composition is exact arithmetic on coefficients: a telescoping chain of mass balances
  leaves one term, ``(rho V_a - rho V_b) / rho`` leaves ``V_a - V_b``; a parameter
  coefficient or a nonlinear row is not composed.
* On the cooling ladder the return-header flows then depend on one supply-header flow
  each (``q_i = s_i``, a consequence of every node balance together), so the fill limits
  substitute them instead of keeping them as algebraic unknowns, and the run is the same
  trajectory as with symbolic solutions, to the integration tolerance.
"""

import importlib

import casadi as ca
import numpy as np
import pytest

from benchtwin.solver import CompiledSystem, Simulator, flatten, structure
from benchtwin.solver.linear_forms import LinearForms

from bench import ladder

structure_module = importlib.import_module("benchtwin.solver.structure")


def _forms(residuals, unknowns):
    res = ca.vertcat(*residuals)
    return LinearForms(res, unknowns, range(len(residuals)))


def test_telescoping_chain_cancels_exactly():
    # supply header s1, s2, branch r1 = s1 - s2 (in volume flows V = m / rho), return
    # header q1 = r1 + q2 with q2 = s2: then q1 = s1, with nothing of s2 left
    rho = 1050.0
    s1, s2, r1, q1, q2, mr = (ca.SX.sym(n) for n in ("s1", "s2", "r1", "q1", "q2", "mr"))
    unknowns = [s1, s2, r1, q1, q2, mr]
    eqs = [mr - (rho * s1 - rho * s2),   # 0: branch mass flow from the node balance
           r1 - mr / rho,                # 1: its volume flow
           q2 - s2,                      # 2
           q1 - r1 - q2]                 # 3
    lf = _forms(eqs, unknowns)
    for i, j in [(0, 5), (1, 2), (2, 4), (3, 3)]:  # BLT order, (equation, unknown)
        form = lf.compose(i, j)
        assert form is not None
        lf.forms[j] = form
    assert lf.forms[2] == {("u", 0): pytest.approx(1.0), ("u", 1): pytest.approx(-1.0)}
    assert set(lf.forms[3]) == {("u", 0)}          # q1 = s1: s2 cancelled
    assert lf.forms[3][("u", 0)] == pytest.approx(1.0, rel=1e-15)
    e = lf.expression(lf.forms[3])
    assert ca.symvar(e)[0].name() == "s1" and len(ca.symvar(e)) == 1


def test_unknown_free_part_is_an_atom_of_its_own():
    T, h, k, g = ca.SX.sym("T"), ca.SX.sym("h"), ca.SX.sym("k"), ca.SX.sym("g")
    # h + k = 3500 (T - 273.15) and g = 2 h: g's form carries the state part as one atom
    lf = LinearForms(ca.vertcat(h + k - 3500.0 * (T - 273.15), g - 2.0 * h), [h, k, g],
                     [0, 1])
    lf.forms[0] = lf.compose(0, 0)
    form = lf.compose(1, 2)
    assert form == {("u", 1): pytest.approx(-2.0), ("b", 0): pytest.approx(-2.0)}
    f = ca.Function("f", [T, k], [lf.expression(form)])
    assert float(f(300.0, 0.0)) == pytest.approx(2 * 3500.0 * (300.0 - 273.15))
    assert float(f(300.0, 1.0)) == pytest.approx(2 * 3500.0 * (300.0 - 273.15) - 2.0)


def test_a_single_unknown_row_is_solved_as_before():
    T, h = ca.SX.sym("T"), ca.SX.sym("h")
    lf = LinearForms(ca.vertcat(h - 3500.0 * (T - 273.15)), [h], [0])
    assert lf.compose(0, 0) is None


def test_parameter_coefficients_and_nonlinear_rows_are_not_composed():
    K, x, y, z = (ca.SX.sym(n) for n in ("K", "x", "y", "z"))
    lf = LinearForms(ca.vertcat(y - K * x, z - x * x, z - y - x), [x, y, z], [0, 1, 2])
    assert lf.compose(0, 1) is None   # K is a parameter: no numeric coefficient
    assert lf.compose(1, 2) is None   # nonlinear
    assert lf.compose(2, 2) == {("u", 1): 1.0, ("u", 0): 1.0}


def test_widths_from_the_callers_incidence_select_the_same_rows():
    # a long row (width 4) is left out at MAX_FORM_TERMS = 2 whether its width is found
    # here or given by the caller, as structure gives it from its incidence
    import benchtwin.solver.linear_forms as lf_module
    a, b, c, d = (ca.SX.sym(n) for n in "abcd")
    res = ca.vertcat(a - b, a + b + c + d, c - 2 * d)
    old = lf_module.MAX_FORM_TERMS
    lf_module.MAX_FORM_TERMS = 2
    try:
        found = LinearForms(res, [a, b, c, d], [0, 1, 2])
        given = LinearForms(res, [a, b, c, d], [0, 1, 2], widths=[2, 4, 2])
        told_wide = LinearForms(res, [a, b, c, d], [0, 1, 2], widths=[2, 4, 4])
    finally:
        lf_module.MAX_FORM_TERMS = old
    assert found.coef == given.coef and set(found.coef) == {0, 2}
    assert set(told_wide.coef) == {0}  # the given widths are the ones used


def _ladder(n, one_way, forms):
    old = structure_module.LINEAR_FORMS
    structure_module.LINEAR_FORMS = forms
    try:
        return structure(flatten(ladder.cooling_ladder(n, allow_flow_reversal=not one_way)))
    finally:
        structure_module.LINEAR_FORMS = old


@pytest.mark.parametrize("one_way", [False, True])
def test_ladder_return_header_flows_follow_the_supply_header(one_way):
    n = 12
    sd = _ladder(n, one_way, True)
    before = _ladder(n, one_way, False)
    # kept as unknowns before (chains too long for the fill limit), substituted now
    assert any(p.startswith("ret") and p.endswith(".m_flow") for p in before.z_paths)
    assert not any(p.startswith("ret") and p.endswith(".m_flow") for p in sd.z_paths)
    assert len(sd.z) < len(before.z)
    assert sd.stats["solved_by_linear_forms"] > 4 * n
    # ret_i's flow is rho times sup_i's volume flow: the other flows cancelled
    for i in range(1, n - 1):
        deps = {s.name() for s in ca.symvar(sd.outputs[f"ret{i}.m_flow"])}
        assert deps == {f"sup{i}.V_flow"}, deps


@pytest.mark.parametrize("one_way", [False, True])
def test_ladder_runs_the_same_trajectory(one_way):
    grid = np.linspace(0.0, 600.0, 31)
    finals = []
    for forms in (True, False):
        csys = CompiledSystem(_ladder(12, one_way, forms))
        res = Simulator(csys).simulate(600.0, t=grid, inputs=ladder.LADDER_INPUTS,
                                       rtol=1e-9, atol=1e-9)
        finals.append({p: res.final(p) for p in csys.sdae.x_paths})
        # with forms, mass is conserved at every return node along the way to rounding
        # (symbolic solutions keep some flows as unknowns: to Newton's tolerance only)
        for i in range(11 if forms else 0):
            q = res[f"ret{i}.m_flow"] - res[f"ret{i + 1}.m_flow"] - res[f"rad{i}.m_flow"]
            assert np.max(np.abs(q)) < 1e-12
    a, b = finals
    assert max(abs(a[p] - b[p]) for p in a) < 1e-5


def test_the_numeric_probe_drops_curved_rows_only_and_the_forms_stay_the_same(monkeypatch):
    # the probe (a second difference at two points) only decides which rows the exact
    # test, the symbolic Jacobian, need not look at: it must never drop a linear row
    import benchtwin.solver.linear_forms as lf_module
    x, y, z, w = (ca.SX.sym(n) for n in "xyzw")
    p, q = ca.SX.sym("p"), ca.SX.sym("q")
    linear = [x - 2.0 * y + 1e5 * p,          # a large constant part (an elevation head)
              1e-9 * x + y - z,               # a tiny coefficient
              x + y + z + w - 3.5 * q,
              (x - y) / 1050.0 - z]
    curved = [x * ca.fabs(x) - y,             # odd: x|x|
              ca.sqrt(x * x + 1e-12) - y,     # a smooth |x|, straight away from zero
              x * y - z,
              ca.exp(x) - y,
              p * x * x + z]
    unknowns = ca.vertcat(x, y, z, w)
    marks = lf_module._curved(ca.vertcat(*linear, *curved), unknowns)
    assert marks[:len(linear)] == [False] * len(linear)
    assert all(marks[len(linear):])
    # a parameter coefficient and a kinked row both pass the probe or not, but never
    # become forms: the Jacobian judges them
    rows = linear + curved + [p * x - y, ca.fabs(x) - y]
    res = ca.vertcat(*rows)
    coefs = []
    for probe in (True, False):
        monkeypatch.setattr(lf_module, "NUMERIC_PROBE", probe)
        coefs.append(LinearForms(res, [x, y, z, w], range(len(rows))).coef)
    assert coefs[0] == coefs[1]
    assert set(coefs[0]) == {0, 1, 2, 3}
