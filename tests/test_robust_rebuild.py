"""A two-way cooling ladder at rtol 1e-10: the fast structure's corrector stops converging
(its node pressures are sums of pressure drops, whose rounding outweighs the tolerance on
the starved branches' flows); the simulator rebuilds with the potentials kept and the
result matches the hand-written two-way model of the same equations."""

import os
import sys
import warnings

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "benchmarks"))

import handwritten_two_way  # noqa: E402
import ladder  # noqa: E402

from benchtwin.errors import RebuildWarning  # noqa: E402
from benchtwin.solver.compile import CompiledSystem  # noqa: E402
from benchtwin.solver.flatten import flatten  # noqa: E402
from benchtwin.solver.simulate import Simulator  # noqa: E402
from benchtwin.solver.structure import structure  # noqa: E402

RTOL = 1e-10
COMPONENTS = 199
GRID = np.linspace(0.0, 600.0, 61)


def _run(sim):
    return sim.simulate(GRID[-1], t=GRID, inputs=ladder.LADDER_INPUTS, rtol=RTOL, atol=RTOL)


@pytest.fixture(scope="module")
def rebuilt():
    n = ladder.branches_for(COMPONENTS)
    sim = Simulator(CompiledSystem(structure(flatten(ladder.cooling_ladder(n)))))
    with pytest.warns(RebuildWarning, match="potentials kept"):
        res = _run(sim)
    return n, sim, res


def test_the_rebuilt_run_is_the_hand_written_two_way_model(rebuilt):
    n, _, res = rebuilt
    assert res.stats["keep_potentials"]
    hw = handwritten_two_way.LadderTwoWayDAE(n)
    ref = hw.final(hw.simulate(GRID, ladder.LADDER_INPUTS, RTOL, RTOL))
    # both integrate the same equations at rtol 1e-10: their global errors (about 1e-8 K
    # on a 90 K rise, two orders above rtol) are what may separate them
    worst = max(abs(res.final(k) - v) for k, v in ref.items())
    assert worst < 2e-7  # measured 1.8e-8 K


def test_later_runs_at_that_tolerance_use_the_rebuilt_system(rebuilt):
    _, sim, first = rebuilt
    with warnings.catch_warnings():
        warnings.simplefilter("error", RebuildWarning)
        again = _run(sim)
    assert again.stats["keep_potentials"]
    assert again["rad0.T"] == pytest.approx(first["rad0.T"], rel=1e-12)


def test_the_fast_structure_is_kept_where_it_converges(rebuilt):
    _, sim, _ = rebuilt
    with warnings.catch_warnings():
        warnings.simplefilter("error", RebuildWarning)
        res = sim.simulate(GRID[-1], t=GRID, inputs=ladder.LADDER_INPUTS, rtol=1e-6, atol=1e-6)
    assert not res.stats["keep_potentials"]


def test_build_can_ask_for_the_robust_structure_from_the_start():
    import benchtwin as bt
    n = ladder.branches_for(99)
    fast, robust = bt.build(ladder.cooling_ladder(n)), \
        bt.build(ladder.cooling_ladder(n), keep_potentials=True)
    assert robust.sdae.stats["keep_potentials"] and not fast.sdae.stats["keep_potentials"]
    # the same system: more algebraic unknowns (the node pressures), the same trajectories
    assert robust.nz > fast.nz
    a, b = (Simulator(c).simulate(GRID[-1], t=GRID, inputs=ladder.LADDER_INPUTS, rtol=RTOL,
                                  atol=RTOL) for c in (fast, robust))
    # at rtol 1e-10 the 99-component ladder runs either way; what separates the two is
    # integration error (measured 2.5e-8 K)
    assert np.max(np.abs(a["rad0.T"] - b["rad0.T"])) < 3e-7
