"""What the integrators are handed: hoisted parameter expressions, and the time scale of
IDAS's consistency pass.

* Expressions of parameters alone (``rho V cp``, ``rho g dz``) are computed once per run
  (``CompiledSystem.derived``) instead of at every residual call: the run must be the
  same number for number, also with new parameter values (the hoisted values follow them).
* IDAS's consistency pass scales its fictitious step by the first time a solution is
  asked for; given a millionth of the span (not the span's end, CasADi's default) it
  converges in a few residual calls where it took a hundred: the same trajectory, and
  the same steps on any output grid.
"""

import importlib

import numpy as np
import pytest

from benchtwin.solver import CompiledSystem, Simulator, flatten, structure

from bench import ladder

compile_module = importlib.import_module("benchtwin.solver.compile")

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


def test_consistency_pass_on_a_small_time_scale_saves_residual_calls(monkeypatch):
    c = _system(12)
    scaled, s_scaled = _run(c)
    monkeypatch.setattr(compile_module, "consistency_pass_scale", lambda grid: {})
    c._integrators.clear()
    default, s_default = _run(c)
    # at a start consistent to rounding, the pass on the span's scale spends residual
    # calls for nothing (230 -> 132 a run at 47 components); same steps otherwise
    assert s_scaled["nfevals"] + 30 < s_default["nfevals"]
    assert abs(s_scaled["nsteps"] - s_default["nsteps"]) <= 0.1 * s_default["nsteps"]
    for path in c.info.x_paths:  # K; both runs hold rtol 1e-6 of 300 K per step
        assert abs(scaled.final(path) - default.final(path)) < 1e-4, path


def test_consistency_pass_scale_is_small_on_every_grid():
    limit = compile_module.CONSISTENCY_PASS_TIME
    assert compile_module.consistency_pass_scale(np.linspace(0.0, 1.0, 61)) == \
        {"first_time": limit}
    assert compile_module.consistency_pass_scale(np.array([0.0, 1e-6, 1.0])) == \
        {"first_time": 1e-6}                    # an earlier first output is kept
    assert compile_module.consistency_pass_scale(np.array([0.0])) == {}


def test_the_output_grid_no_longer_changes_the_run():
    """With the pass on the span's scale, a run asking only for its end point spent 50
    residual calls more than one with 61 points; now both take the same steps."""
    c = _system(12)
    counts = []
    for t in (np.array([0.0, 600.0]), np.linspace(0.0, 600.0, 7), GRID):
        Simulator(c).simulate(600.0, t=t, inputs=ladder.LADDER_INPUTS, rtol=1e-6, atol=1e-6)
        counts.append((c.last_integrator_stats["nsteps"], c.last_integrator_stats["nfevals"]))
    assert len(set(counts)) == 1, counts
