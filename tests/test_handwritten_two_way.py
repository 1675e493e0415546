"""The hand-written two-way ladder (benchmarks/handwritten_two_way.py) is benchtwin's
two-way ladder: the same right-hand side at any state, the same final states after a run.

The right-hand-side check is the strict one: at seeded random temperatures
(every junction mixing different streams, the far branches of a
299-component ladder starved) both DAEs, their algebraic unknowns solved by
Newton, give the same temperature derivatives to rounding. A different
regularization width or a mis-wired junction shows there at 1e-6 K/s or
more; in the final states it may hide below the integration error.
"""

import os
import sys

import casadi as ca
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "benchmarks"))

import handwritten_two_way  # noqa: E402
import ladder  # noqa: E402

import benchtwin as bt  # noqa: E402
from benchtwin.solver import CompiledSystem, Simulator, flatten, structure  # noqa: E402

RTOL = 1e-8


#: Pa: the rounding floor of the loop and node equations, sums of 1.5e5 Pa terms (an ulp
#: 3e-11 Pa); Newton is asked for less and stops there (1.3e-11 Pa measured)
ROUNDING_FLOOR = 1e-10


def _solve(residual, z_guess, abstol):
    """Algebraic unknowns by Newton on ``residual(z)`` (a CasADi Function of z alone), to
    ``abstol`` or as far as rounding lets it (then within :data:`ROUNDING_FLOOR`)."""
    rf = ca.rootfinder("z", "newton", residual,
                       {"abstol": abstol, "max_iter": 50, "error_on_fail": False})
    z = np.array(rf(z_guess)).ravel()
    left = np.max(np.abs(np.array(residual(z)).ravel()))
    assert left < max(abstol, ROUNDING_FLOOR), left
    return z


def test_right_hand_sides_agree_at_random_states_with_starved_branches():
    n = ladder.branches_for(299)
    inputs = ladder.LADDER_INPUTS
    rng = np.random.default_rng(6)
    hw = handwritten_two_way.LadderTwoWayDAE(n)
    T = ladder.T0 + rng.uniform(0.0, 15.0, hw.nx)          # K, every state different
    by_path = ladder.final_states(T, n)
    # benchtwin: its own initialization at that state gives the algebraic guess
    c = CompiledSystem(structure(flatten(ladder.cooling_ladder(n))))
    sim = Simulator(c)
    res = sim.simulate(1e-3, t=[0.0, 1e-3], inputs=inputs, x0=by_path, rtol=RTOL, atol=RTOL)
    sd = c.sdae
    assert min(res[f"rad{i}.m_flow"][0] for i in range(n)) < 1e-6  # starved far branches
    xb = np.array([by_path[p] for p in sd.x_paths])
    pb, ub = sim.parameter_vector(), np.array([inputs[k] for k in sd.u_paths])
    zs = ca.SX.sym("z", c.nz)
    zb = _solve(ca.Function("g", [zs], [c.dae(xb, zs, pb, ub, 0.0)[1]]),
                np.array([res[p][0] for p in sd.z_paths]), 1e-9)  # its 1.5e5 Pa: ulp 3e-11
    ode_b = np.array(c.dae(xb, zb, pb, ub, 0.0)[0]).ravel()
    # hand-written: header flows from benchtwin's pumps and hoses, mixes from its start
    d = hw.dae
    p = [inputs["heat"], inputs["pump_speed"], inputs["air_mass_flow"]]
    guess = hw.z0.copy()
    guess[:n + 1] = [res["pump.m_flow"][0]] + [res[f"sup{i}.m_flow"][0] for i in range(1, n)] \
        + [res["bypass.m_flow"][0]]
    zh = _solve(ca.Function("g", [d["z"]], [ca.substitute(d["alg"], ca.vertcat(d["x"], d["p"]),
                                                          ca.vertcat(T, p))]), guess, 1e-12)
    ode_h = np.array(ca.Function("f", [d["x"], d["z"], d["p"]], [d["ode"]])(T, zh, p)).ravel()
    index = ladder.final_states(np.arange(hw.nx), n)
    rates = {path: (ode_b[sd.x_paths.index(path)], ode_h[int(i)]) for path, i in index.items()}
    assert max(abs(h) for _, h in rates.values()) > 1.0  # K/s: the states are far from rest
    # rounding: temperature differences of 300 K values (6e-14 K) times flow / mass
    # (up to 20 1/s) give 1e-12 K/s; 1e-10 leaves a margin of 100
    worst = max(rates, key=lambda k: abs(rates[k][0] - rates[k][1]))
    assert abs(rates[worst][0] - rates[worst][1]) < 1e-10, (worst, rates[worst])


def test_final_states_agree_on_every_state():
    """47 components, the 600 s warm-up at rtol 1e-8: each code holds its local error to
    rtol T = 3e-6 K a step, and over this smooth run the global errors stay below it
    (measured 8e-9 K and 3e-9 K against the hand-written model at rtol 1e-11)."""
    n, t_end = ladder.branches_for(47), 600.0
    grid = np.linspace(0.0, t_end, 61)
    hw = handwritten_two_way.LadderTwoWayDAE(n)
    ref = hw.final(hw.simulate(grid, ladder.LADDER_INPUTS, RTOL, RTOL))
    res = bt.simulate(ladder.cooling_ladder(n), t_end, t=grid, inputs=ladder.LADDER_INPUTS,
                      rtol=RTOL, atol=RTOL)
    assert ref["jacket.T"] - ladder.T0 > 5.0  # the coolant warms: agreement is not trivial
    worst = max(abs(res.final(k) - v) for k, v in ref.items())
    assert worst < RTOL * ladder.T0, worst
