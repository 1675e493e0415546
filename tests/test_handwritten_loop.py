"""The one-way ladder floor in loop form (benchmarks/handwritten_loop.py) is
handwritten.LadderDAE: the same right-hand side at any state, the same final states.

Both models have the same state vector, so the right-hand sides are compared
directly: at seeded random temperatures, each model's algebraic unknowns
solved by Newton from its own start, the temperature derivatives must agree
to what LadderDAE's node pressures resolve of a branch flow (rounding). A
mis-wired loop, a loss in the wrong loop or another regularization width shows
there at 1e-6 K/s or more (the perturbation tests below make sure the check
sees it); in the final states it may hide below the integration error.
"""

import os
import sys

import casadi as ca
import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "benchmarks"))

import handwritten  # noqa: E402
import handwritten_loop  # noqa: E402
import ladder  # noqa: E402

P_INPUTS = [ladder.LADDER_INPUTS[k] for k in ("heat", "pump_speed", "air_mass_flow")]
DT_MAX = 15.0  # K, the spread of the random temperatures


def _rates(model, T):
    """Temperature derivatives (K/s) of ``model`` at states ``T``, its algebraic unknowns
    solved by Newton from its own start ``z0``; also the solved unknowns."""
    d = model.dae
    g = ca.Function("g", [d["z"]], [ca.substitute(d["alg"], ca.vertcat(d["x"], d["p"]),
                                                  ca.vertcat(T, P_INPUTS))])
    # node pressures near 3e5 Pa have an ulp of 6e-11 Pa: 1e-9 is reachable, 1e-12 not
    rf = ca.rootfinder("z", "newton", g, {"abstol": 1e-9, "max_iter": 50})
    z = np.array(rf(model.z0)).ravel()
    ode = ca.Function("f", [d["x"], d["z"], d["p"]], [d["ode"]])
    return np.array(ode(T, z, P_INPUTS)).ravel(), z


def _rate_tolerance():
    """What LadderDAE's rounding leaves in a derivative (K/s): a node pressure of at most
    p_tank + rho g H0 carries a few ulps, which through a starved radiator's linearized
    loss (K EPS_Q / rho Pa s/kg) is a flow error; times DT_MAX over the smallest coolant
    mass a branch flow feeds (the return pipe, through the return header). 32 ulps:
    measured 6 on the branch flows at 999 components."""
    P, md = ladder.LADDER, ladder.LADDER["medium"]
    p_max = P["p_tank"] + md.rho0 * handwritten.G_N * P["pump"]["H0"]
    dr = 32 * np.spacing(p_max) / (P["rad"]["K"] * handwritten.EPS_Q / md.rho0)
    mass = md.rho0 * min(P["rad"]["V"], P["ret_pipe"]["V"], P["bypass"]["V"])
    return dr * DT_MAX / mass


def _worst_rate_difference(n, loop=None):
    loop = loop or handwritten_loop.LadderLoopDAE(n)
    nodes = handwritten.LadderDAE(n)
    assert loop.nx == nodes.nx and loop.nz == 2 * n + 1 and nodes.nz == 6 * n + 1
    T = ladder.T0 + np.random.default_rng(6).uniform(0.0, DT_MAX, nodes.nx)
    ode_l, z_l = _rates(loop, T)
    ode_n, _ = _rates(nodes, T)
    assert np.abs(ode_n).max() > 1.0  # K/s: the states are far from rest
    return np.abs(ode_l - ode_n).max(), z_l


@pytest.mark.parametrize("components", [299, 999])
def test_right_hand_sides_agree_at_random_states_with_starved_branches(components):
    n = ladder.branches_for(components)
    worst, z = _worst_rate_difference(n)
    r = z[:n] - z[1:n + 1]
    assert r.min() < 1e-6  # kg/s: starved far branches are part of the comparison
    tol = _rate_tolerance()
    assert tol < 1e-8  # the check stays far below a modelling mistake's 1e-6 K/s
    assert worst < tol, (worst, tol)


@pytest.mark.parametrize("change", ["return hose K +0.1 %", "regularization flow x 2"])
def test_the_right_hand_side_check_sees_a_perturbed_constant(change, monkeypatch):
    """The comparison above is able to fail: the loop form built with one constant off
    (a return hose's loss, or the radiator's regularization flow, which only the starved
    branches feel) differs from LadderDAE far beyond the tolerance."""
    n = ladder.branches_for(299)
    if change.startswith("return"):
        monkeypatch.setitem(ladder.LADDER["ret"], "K", ladder.LADDER["ret"]["K"] * 1.001)
    else:
        monkeypatch.setattr(handwritten_loop, "EPS_M", 2 * handwritten_loop.EPS_M)
    loop = handwritten_loop.LadderLoopDAE(n)
    monkeypatch.undo()
    worst, _ = _worst_rate_difference(n, loop)
    assert worst > 100 * _rate_tolerance(), worst


@pytest.mark.parametrize("components", [47, 299])
def test_final_states_agree_on_every_state(components):
    """The 600 s warm-up at rtol 1e-8, every state (at 299 components the starved
    radiators too): each model holds its local error to rtol T = 3e-6 K a step, and over
    this smooth run their global errors stay below it (measured against the loop form at
    rtol 1e-11: 1e-8 and 4e-8 K at 47 components, 1e-7 and 1e-7 K at 299). At 99
    components the bypass's global error is larger than rtol T (8e-6 and 1.2e-5 K): not
    a case for this bound."""
    n, rtol = ladder.branches_for(components), 1e-8
    grid = np.linspace(0.0, 600.0, 61)
    loop, nodes = handwritten_loop.LadderLoopDAE(n), handwritten.LadderDAE(n)
    a = loop.final(loop.simulate(grid, ladder.LADDER_INPUTS, rtol, rtol))
    b = nodes.final(nodes.simulate(grid, ladder.LADDER_INPUTS, rtol, rtol))
    assert b["jacket.T"] - ladder.T0 > 5.0  # the coolant warms: agreement is not trivial
    worst = max(abs(a[k] - b[k]) for k in b)
    assert worst < rtol * ladder.T0, worst


def test_start_is_the_network_solved_by_other_inputs_too():
    """``start`` solves the loop equations for other inputs: at half the pump speed the
    pump loop holds with the new flows, which are not the benchmark's."""
    n = ladder.branches_for(47)
    loop = handwritten_loop.LadderLoopDAE(n)
    slow = dict(ladder.LADDER_INPUTS, pump_speed=1500.0)
    z = loop.start(slow)
    d = loop.dae
    g = ca.Function("g", [d["x"], d["z"], d["p"]], [d["alg"]])
    p = [slow["heat"], slow["pump_speed"], slow["air_mass_flow"]]
    residual = np.abs(np.array(g(loop.x0, z, p)).ravel())
    assert residual.max() < 1e-8  # Pa (loops) and kg K/s (enthalpy flows at T0)
    assert z[0] < 0.6 * loop.z0[0]  # head falls with the speed squared
