"""Merging common subexpressions changes the cost of a residual, not its value."""

import casadi as ca
import numpy as np

from benchtwin.solver import CompiledSystem, Simulator, flatten, structure
from examples import cooling_loop


def _operations(sdae):
    expr = ca.vertcat(*sdae.ode, *sdae.alg)
    return ca.Function("f", [ca.vertcat(*sdae.x, *sdae.z, *sdae.p, *sdae.u)], [expr],
                       {"allow_free": True}).n_instructions()


def test_merged_dae_is_smaller_and_simulates_the_same():
    plain = structure(flatten(cooling_loop.build()), merge_common=False)
    merged = structure(flatten(cooling_loop.build()), merge_common=True)
    assert _operations(merged) < _operations(plain)
    grid = np.linspace(0.0, 600.0, 31)
    inputs = {"heat": 40000.0, "pump_speed": 2500.0, "air_mass_flow": 1.0}
    runs = [Simulator(CompiledSystem(s)).simulate(600.0, t=grid, rtol=1e-9, atol=1e-9,
                                                  inputs=inputs)
            for s in (plain, merged)]
    for path in ("jacket.T", "radiator.T", "pump.V_flow"):
        assert np.allclose(runs[0][path], runs[1][path], rtol=1e-9, atol=1e-9), path



def test_default_merges_and_says_so():
    default = structure(flatten(cooling_loop.build()))
    assert default.stats["merged_common"]
    assert _operations(default) == _operations(structure(flatten(cooling_loop.build()),
                                                         merge_common=True))
    assert not structure(flatten(cooling_loop.build()), merge_common=False).stats["merged_common"]
