"""Tight tolerances on a large network, and the simulator's rebuild when the corrector fails.

A two-way cooling ladder at rtol 1e-10: with its node pressures eliminated into loop
equations (structure's linear elimination), the starved branches' flows no longer hang
on differences of large absolute pressures, and it runs; the result matches the
hand-written two-way model of the same equations. Where the corrector still stops
converging, the simulator rebuilds with the potentials kept as algebraic unknowns
(``keep_potentials``) and reruns."""

import os
import sys
import warnings

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "benchmarks"))

import handwritten_two_way  # noqa: E402
import ladder  # noqa: E402

from benchtwin.errors import RebuildWarning, SimulationError  # noqa: E402
from benchtwin.solver.compile import CompiledSystem  # noqa: E402
from benchtwin.solver.flatten import flatten  # noqa: E402
from benchtwin.solver.simulate import Simulator  # noqa: E402
from benchtwin.solver.structure import structure  # noqa: E402

RTOL = 1e-10
COMPONENTS = 199
GRID = np.linspace(0.0, 600.0, 61)


def _run(sim, rtol=RTOL):
    return sim.simulate(GRID[-1], t=GRID, inputs=ladder.LADDER_INPUTS, rtol=rtol, atol=rtol)


@pytest.fixture(scope="module")
def tight():
    n = ladder.branches_for(COMPONENTS)
    sim = Simulator(CompiledSystem(structure(flatten(ladder.cooling_ladder(n)))))
    with warnings.catch_warnings():
        warnings.simplefilter("error", RebuildWarning)
        res = _run(sim)
    return n, sim, res


def test_a_starved_two_way_ladder_runs_at_rtol_1e10_as_the_hand_written_model(tight):
    n, sim, res = tight
    assert sim.c.sdae.stats["linear_eliminated"] > 2 * n  # its node pressures
    hw = handwritten_two_way.LadderTwoWayDAE(n)
    ref = hw.final(hw.simulate(GRID, ladder.LADDER_INPUTS, RTOL, RTOL))
    # both integrate the same equations at rtol 1e-10: their global errors (about 1e-8 K
    # on a 90 K rise, two orders above rtol) are what may separate them
    worst = max(abs(res.final(k) - v) for k, v in ref.items())
    assert worst < 2e-7


def test_a_corrector_failure_rebuilds_with_the_potentials_kept(tight, monkeypatch):
    n, _, fast = tight
    sim = Simulator(CompiledSystem(structure(flatten(ladder.cooling_ladder(n)))))
    original = Simulator._simulate

    def failing_on_the_fast_build(self, *args):
        rtol = args[7]  # (t_end, t0, dt, t, inputs, params, x0, rtol, ...)
        if not self.c.sdae.stats["keep_potentials"] and rtol < 1e-8:
            raise SimulationError("the integrator failed between t = 0 s and 600 s: "
                                  'IDASolve returned "IDA_CONV_FAIL"')
        return original(self, *args)

    monkeypatch.setattr(Simulator, "_simulate", failing_on_the_fast_build)
    with pytest.warns(RebuildWarning, match="potentials kept"):
        rebuilt = _run(sim)
    assert rebuilt.stats["keep_potentials"]
    # the same equations, another structure: integration error apart
    assert max(abs(rebuilt.final(k) - fast.final(k)) for k in ("rad0.T", "bypass.T",
                                                               "jacket.T")) < 2e-7
    with warnings.catch_warnings():  # that tolerance or tighter: the rebuilt system
        warnings.simplefilter("error", RebuildWarning)
        assert _run(sim).stats["keep_potentials"]
        assert not _run(sim, rtol=1e-6).stats["keep_potentials"]


def test_other_failures_are_not_retried(tight, monkeypatch):
    n, _, _ = tight
    sim = Simulator(CompiledSystem(structure(flatten(ladder.cooling_ladder(n)))))

    def nan(self, *args):
        raise SimulationError("the solution became NaN or infinite near t = 0 s")

    monkeypatch.setattr(Simulator, "_simulate", nan)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RebuildWarning)
        with pytest.raises(SimulationError, match="NaN"):
            _run(sim)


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
