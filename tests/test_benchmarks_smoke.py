"""The benchmark systems build, and benchtwin, hand-written CasADi and scipy agree on them.

Agreement, not timing: the same equations integrated by three codes must end
in the same state to within what their tolerances allow.
"""

import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "benchmarks"))

import handwritten  # noqa: E402
import ladder  # noqa: E402
import scipy_rhs  # noqa: E402

import benchtwin as bt  # noqa: E402

RTOL = ATOL = 1e-8


def test_ladder_builds_with_the_documented_size():
    s = ladder.cooling_ladder(3)
    assert len(s.children) == ladder.ladder_components(3)
    assert ladder.branches_for(ladder.ladder_components(7)) == 7


def test_ladder_final_state_agrees_across_benchtwin_casadi_and_scipy():
    n = 10
    grid = np.linspace(0.0, 300.0, 31)
    res = bt.simulate(ladder.cooling_ladder(n), 300.0, t=grid, inputs=ladder.LADDER_INPUTS,
                      rtol=RTOL, atol=ATOL)
    hw = handwritten.LadderDAE(n)
    ref = hw.final(hw.simulate(grid, ladder.LADDER_INPUTS, RTOL, ATOL))
    sp = scipy_rhs.LadderRHS(n, ladder.LADDER_INPUTS)
    fin = sp.final(sp.simulate(grid, RTOL, ATOL))
    # the coolant warms by several kelvin, so agreement is not trivial
    assert ref["jacket.T"] - ladder.T0 > 3.0
    # temperatures near 300 K at rtol 1e-8: a few 1e-6 K of integration error each;
    # the smooth upwinding of the components differs by ~1e-10 of a flow
    for path, value in ref.items():
        assert abs(res.final(path) - value) < 1e-4, path
        assert abs(fin[path] - value) < 1e-3, path  # scipy's BDF error control is looser


def test_engine_speed_agrees_across_benchtwin_casadi_and_scipy():
    n_cyl, t_end = 4, 0.05
    grid = np.linspace(0.0, t_end, 201)
    res = bt.simulate(ladder.engine(n_cyl), t_end, t=grid, inputs={"g": 0.6}, rtol=RTOL,
                      atol=ATOL)
    w_hw = handwritten.EngineODE(n_cyl).simulate(grid, 0.6, RTOL, ATOL)[0]
    w_sp = scipy_rhs.EngineRHS(n_cyl, 0.6).simulate(grid, RTOL, ATOL)[0]
    assert abs(res["crankshaft.w"][-1] - ladder.ENGINE["w_start"]) > 0.05  # it does change
    np.testing.assert_allclose(res["crankshaft.w"][1:], w_hw, rtol=1e-5)
    np.testing.assert_allclose(w_sp[1:], w_hw, rtol=1e-4)  # solve_ivp includes t = 0
