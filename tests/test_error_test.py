"""IDAS's local error test runs on the states only (``compile.SUPPRESS_ALGEBRAIC``).

Which unknowns stay algebraic is structure's choice; with them in the error test that
choice set the step size (kept enthalpies, referenced to 273.15 K, are held to a relative
tolerance five times a temperature's). On the states alone the run must take fewer steps
and be as accurate, measured against a tight reference; a DAE whose index was reduced
keeps its dummy states, states of the model, in the test.
"""

import importlib

import numpy as np
import pytest

from benchtwin import Component, connect
from benchtwin.library.mechanical import Damper, Fixed, IdealGear, Inertia
from benchtwin.solver import CompiledSystem, Simulator, flatten, structure

from bench import ladder

compile_module = importlib.import_module("benchtwin.solver.compile")

GRID = np.linspace(0.0, 600.0, 31)


def _ladder_run(suppress, rtol, monkeypatch):
    monkeypatch.setattr(compile_module, "SUPPRESS_ALGEBRAIC", suppress)
    csys = CompiledSystem(structure(flatten(ladder.cooling_ladder(10))))
    res = Simulator(csys).simulate(600.0, t=GRID, inputs=ladder.LADDER_INPUTS, rtol=rtol,
                                   atol=rtol)
    states = np.array([res[p] for p in csys.sdae.x_paths])
    return states, csys.last_integrator_stats["nsteps"]


def test_states_only_takes_fewer_steps_at_the_same_accuracy(monkeypatch):
    reference, _ = _ladder_run(False, 1e-11, monkeypatch)
    tested, steps_tested = _ladder_run(False, 1e-8, monkeypatch)
    states_only, steps = _ladder_run(True, 1e-8, monkeypatch)
    assert steps < 0.9 * steps_tested   # 198 against 265 steps (47 components)
    err_tested = np.max(np.abs(tested - reference))
    err = np.max(np.abs(states_only - reference))
    assert err < 1e-4                   # K, over the whole 600 s warm-up
    assert err < 3 * err_tested


def _geared(n=6):
    s = Component("train")
    prev = None
    for k in range(n):
        inertia = s.add(Inertia(f"i{k}", J=0.1, w_start=10.0))
        if prev is not None:
            gear = s.add(IdealGear(f"g{k}", ratio=1.0))
            connect(prev.flange_b, gear.flange_a)
            connect(gear.flange_b, inertia.flange_a)
        prev = inertia
    s.damper = Damper("damper", d=0.05)
    s.housing = Fixed("housing")
    connect(prev.flange_b, s.damper.flange_a)
    connect(s.damper.flange_b, s.housing.flange)
    return s


@pytest.mark.parametrize("reduced", [False, True])
def test_dummy_states_stay_in_the_error_test(monkeypatch, reduced):
    made = []
    original = compile_module._integrator

    def spy(solver, dae, grid, opts, prebuilt):
        made.append(opts)
        return original(solver, dae, grid, opts, prebuilt)

    monkeypatch.setattr(compile_module, "_integrator", spy)
    if reduced:
        csys = CompiledSystem(structure(flatten(_geared())))
        assert csys.index_reduced
        Simulator(csys).simulate(1.0, dt=0.1)
    else:
        csys = CompiledSystem(structure(flatten(ladder.cooling_ladder(2))))
        assert not csys.index_reduced
        Simulator(csys).simulate(10.0, dt=1.0, inputs=ladder.LADDER_INPUTS)
    assert made and made[-1]["suppress_algebraic"] is (not reduced)
