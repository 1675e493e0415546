"""IDAS's local error test runs on the states only (``compile.SUPPRESS_ALGEBRAIC``).

Which unknowns stay algebraic is structure's choice; with them in the error test that
choice set the step size (kept enthalpies, referenced to 273.15 K, are held to a relative
tolerance five times a temperature's). On the states alone the run must take fewer steps
and be as accurate, measured against a tight reference; a DAE whose index was reduced
keeps its dummy states, states of the model, in the test. The tolerances are scaled
(``compile.STATE_RMS_TOLERANCE``) so that the test bounds the states' RMS: the number of
algebraic unknowns must not loosen it.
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
    # steps summed over three tolerances: at any one the count swings by 10-20 % with
    # the rounding of the equations (265, 236, 200 steps with the algebraics tested at
    # rtol 1e-8, 5e-9, 2e-8 before like terms were collected; 219, 241, 217 after)
    steps_tested = steps = 0
    for rtol in (5e-9, 1e-8, 2e-8):
        tested, n_tested = _ladder_run(False, rtol, monkeypatch)
        states_only, n = _ladder_run(True, rtol, monkeypatch)
        steps_tested += n_tested
        steps += n
        if rtol == 1e-8:
            err_tested = np.max(np.abs(tested - reference))
            err = np.max(np.abs(states_only - reference))
    assert steps < 0.95 * steps_tested   # 623 against 677 steps (47 components)
    assert err < 1e-4                    # K, over the whole 600 s warm-up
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


class _Cooling(Component):
    """C dT/dt = -G (T - T_a), and ``m`` unknowns y_k with y_k^3 + y_k = T / 300 + k:
    implicit, so they stay algebraic, and they do not feed back into T."""

    def __init__(self, name, m):
        super().__init__(name)
        self.T = self.variable("T", start=400.0, unit="K")
        self.y = [self.variable(f"y{k}", start=1.0) for k in range(m)]

    def equations(self):
        from benchtwin import der
        return [1000.0 * der(self.T) == -10.0 * (self.T - 300.0)] + \
            [y ** 3 + y == self.T / 300.0 + k for k, y in enumerate(self.y)]


def _cooling_run(m, monkeypatch, state_rms=True):
    monkeypatch.setattr(compile_module, "STATE_RMS_TOLERANCE", state_rms)
    s = Component("body")
    s.add(_Cooling("c", m))
    csys = CompiledSystem(structure(flatten(s)))
    assert (csys.nx, csys.nz) == (1, m)
    res = Simulator(csys).simulate(500.0, t=np.linspace(0.0, 500.0, 11), rtol=1e-6, atol=1e-6)
    exact = 300.0 + 100.0 * np.exp(-res.t / 100.0)
    return csys.last_integrator_stats["nsteps"], np.max(np.abs(res["c.T"] - exact))


def test_the_error_test_does_not_loosen_with_the_number_of_algebraic_unknowns(monkeypatch):
    # IDAS's masked norm divides by nx + nz: unscaled, 40 idle algebraic unknowns loosen
    # the test on T by sqrt(41); scaled, rtol bounds the states' RMS whatever nz is
    one, err_one = _cooling_run(1, monkeypatch)
    forty, err_forty = _cooling_run(40, monkeypatch)
    assert forty == one                               # the same run: 61 steps
    assert err_forty == pytest.approx(err_one, rel=1e-6)
    assert err_one < 5e-4                             # K, of 100 K decaying, rtol 1e-6
    loose, err_loose = _cooling_run(40, monkeypatch, state_rms=False)
    assert loose < 0.85 * forty and err_loose > 3 * err_forty   # 48 steps, 8x the error
