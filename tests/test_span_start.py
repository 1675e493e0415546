"""What the integrators are handed: hoisted parameter expressions and the solved start.

* Expressions of parameters alone (``rho V cp``, ``rho g dz``) are computed once per run
  (``CompiledSystem.derived``) instead of at every residual call: the run must be the
  same number for number, also with new parameter values (the hoisted values follow them).
* Where initialization has solved the algebraic equations, IDAS starts from that point and
  the state derivatives it gives, without its own consistency pass: the same trajectory,
  fewer residual calls; if that integrator fails, the run falls back to the pass.
"""

import importlib
import sys

import numpy as np
import pytest

from benchtwin.solver import CompiledSystem, Simulator, flatten, structure

sys.path.insert(0, "benchmarks")
try:
    import ladder
finally:
    sys.path.remove("benchmarks")

compile_module = importlib.import_module("benchtwin.solver.compile")
simulate_module = importlib.import_module("benchtwin.solver.simulate")

GRID = np.linspace(0.0, 600.0, 31)


def _system(n=4, one_way=False):
    return CompiledSystem(structure(flatten(ladder.cooling_ladder(
        n, allow_flow_reversal=not one_way))))


def _run(csys, params=None, rtol=1e-6):
    sim = Simulator(csys)
    res = sim.simulate(600.0, t=GRID, inputs=ladder.LADDER_INPUTS, params=params,
                       rtol=rtol, atol=rtol)
    return res, dict(csys.last_integrator_stats)


@pytest.mark.parametrize("params", [None, {"rad0.V": 3e-3, "seg1.dz": 0.5, "jacket.V": 4e-3}])
def test_hoisted_parameter_expressions_give_the_same_run(monkeypatch, params):
    hoisted = _system()
    assert hoisted.nd > 0  # the ladder has volumes and heights: something to hoist
    monkeypatch.setattr(compile_module, "HOIST_PARAMETERS", False)
    plain = _system()
    assert plain.nd == 0
    a, _ = _run(hoisted, params)
    b, _ = _run(plain, params)
    # the same operations on the same numbers, only some done before the run
    assert np.array_equal(a.to_dataframe().values, b.to_dataframe().values)


def test_hoisted_values_follow_new_parameters():
    c = _system()
    base = Simulator(c).parameter_vector()
    changed = Simulator(c).parameter_vector({"rad0.V": 3e-3})
    d0, d1 = (np.asarray(c.derived(p)).ravel() for p in (base, changed))
    assert not np.array_equal(d0, d1)  # rho V cp of rad0 moved with V


def test_start_from_the_solved_point_saves_residual_calls(monkeypatch):
    c = _system(12)
    started, s_started = _run(c)
    monkeypatch.setattr(simulate_module, "START_DERIVATIVES", False)
    passed, s_passed = _run(c)
    # IDAS's consistency pass, at a start already consistent to rounding, spends residual
    # calls for nothing (230 -> 128 a run at 47 components)
    assert s_started["nfevals"] < s_passed["nfevals"]
    for path in c.info.x_paths:  # K; both runs hold rtol 1e-6 of 300 K per step
        assert abs(started.final(path) - passed.final(path)) < 1e-4, path


def test_a_failing_start_falls_back_to_the_consistency_pass(monkeypatch):
    c = _system(12, one_way=True)
    made = c.integrator

    def refuse_start(*args, init_xdot=None, **kw):
        if init_xdot is not None:
            raise RuntimeError("IDASolve returned IDA_CONV_FAIL (injected)")
        return made(*args, **kw)

    monkeypatch.setattr(c, "integrator", refuse_start)
    fallen, _ = _run(c)
    monkeypatch.setattr(simulate_module, "START_DERIVATIVES", False)
    passed, _ = _run(c)
    assert np.array_equal(fallen.to_dataframe().values, passed.to_dataframe().values)
