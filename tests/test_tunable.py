"""Parameters evaluated into the equations (``tunable``): the same trajectories from
fewer operations, tunable ones still change without a rebuild, evaluated ones refuse."""

import pickle

import numpy as np
import pytest

import benchtwin as bt
from benchtwin.discovery.model import Channel, Free, Trajectory
from benchtwin.errors import InputError
from benchtwin.examples import thermal_rc
from benchtwin.solver import CompiledSystem, Simulator, flatten, structure

from bench import ladder
from test_events_inputs import BouncingBall

GRID = np.linspace(0.0, 600.0, 31)


def _ladder(tunable=None, branches=4):
    return CompiledSystem(structure(flatten(ladder.cooling_ladder(branches))), tunable=tunable)


def _final(csys, params=None):
    res = Simulator(csys).simulate(600.0, t=GRID, inputs=ladder.LADDER_INPUTS, params=params,
                                   rtol=1e-8, atol=1e-8)
    return np.array([res[p] for p in csys.info.x_paths])


def test_evaluated_parameters_give_the_same_trajectories_from_fewer_operations():
    every = _ladder()
    evaluated = _ladder(tunable=["rad0.UA", "pump.H0"])
    assert len(evaluated.info.evaluated) == every.np - 2
    # folded constants and the terms of zero-valued parameters (elevations) are gone:
    # several in every branch (its hoses and radiator; 8 a branch, less 2, on this ladder)
    assert evaluated.span_dae.n_instructions() <= every.span_dae.n_instructions() - 5 * 4
    a, b = _final(every), _final(evaluated)
    assert np.max(np.abs(a - b)) < 1e-9 * np.max(np.abs(a))


def test_terms_equal_once_evaluated_are_merged_again(monkeypatch):
    """A supply and a return hose of one K carry one flow: their losses differ only in
    their K symbols, so they are one term once K is a number. (Collecting like terms
    makes them one product before any evaluation, so it is off here, for both builds.)"""
    from benchtwin.solver import compile as compile_module
    monkeypatch.setattr(compile_module, "COLLECT_LIKE_TERMS", False)
    monkeypatch.setattr(compile_module, "MERGE_AFTER_EVALUATION", True)
    merged = _ladder(tunable=["rad0.UA"], branches=6)
    monkeypatch.setattr(compile_module, "MERGE_AFTER_EVALUATION", False)
    unmerged = _ladder(tunable=["rad0.UA"], branches=6)
    # at least one term a branch (the hose pair)
    assert merged.span_dae.n_instructions() <= unmerged.span_dae.n_instructions() - 6
    a, b = _final(merged), _final(unmerged)
    assert np.max(np.abs(a - b)) < 1e-9 * np.max(np.abs(a))


def test_a_tunable_parameter_changes_without_a_rebuild():
    every = _ladder()
    evaluated = _ladder(tunable=["rad0.UA", "pump.H0"])
    _final(evaluated)
    integrators = dict(evaluated._integrators)
    changed = {"rad0.UA": 1500.0, "pump.H0": 13.0}
    b = _final(evaluated, changed)
    assert evaluated._integrators == integrators      # the same integrator ran again
    a = _final(every, changed)
    assert np.max(np.abs(a - b)) < 1e-9 * np.max(np.abs(a))
    assert np.max(np.abs(b - _final(evaluated))) > 1e-3   # and the change did something


def test_changing_an_evaluated_parameter_names_it_and_says_how():
    sim = Simulator(_ladder(tunable=["rad0.UA"]))
    with pytest.raises(InputError) as err:
        sim.parameter_vector({"pump.H0": 13.0})
    assert "pump: H0 was evaluated" in str(err.value)
    assert "tunable" in err.value.hint and "'pump.H0'" in err.value.hint
    # its own value is no change
    h0 = sim.s.p_values[sim.s.p_paths.index("pump.H0")]
    assert sim.parameter_vector({"pump.H0": h0})[sim.s.p_paths.index("pump.H0")] == h0


def test_a_pickled_system_still_refuses():
    csys = pickle.loads(pickle.dumps(_ladder(tunable=["rad0"])))
    with pytest.raises(InputError, match="pump: H0 was evaluated"):
        Simulator(csys).parameter_vector({"pump.H0": 13.0})


def test_an_unknown_name_is_refused_with_close_paths():
    with pytest.raises(InputError) as err:
        _ladder(tunable=["rad0.UAx"])
    assert "'rad0.UAx'" in str(err.value) and "rad0.UA" in str(err.value)


def test_a_component_path_keeps_every_parameter_of_it():
    csys = _ladder(tunable=["rad0"])
    info = csys.info
    kept = {info.p_paths[k] for k in range(info.n_parameters) if k not in info.evaluated}
    assert kept and all(p.startswith("rad0.") for p in kept)
    assert kept == {p for p in info.p_paths[:info.n_parameters] if p.startswith("rad0.")}


def test_event_targets_stay_symbols_and_events_still_fire():
    s = bt.Component("ball_sys")
    s.ball = BouncingBall("ball", e=0.8, h0=1.0)
    csys = bt.build(s, tunable=())
    info = csys.info
    assert info.p_paths.index("ball.e") in info.evaluated
    assert not any(info.p_paths[k] == "ball.bounces" for k in info.evaluated)
    res = bt.simulate(csys, 1.5, dt=0.01, rtol=1e-10, atol=1e-12)
    t1 = np.sqrt(2 / 9.81)
    assert [t for t, _, _ in res.events] == pytest.approx([t1, t1 + 2 * 0.8 * 9.81 * t1 / 9.81],
                                                          abs=1e-7)
    assert res["ball.bounces"][-1] == 2


def test_build_caches_one_system_per_set_of_options():
    s = ladder.cooling_ladder(2)
    every, one = bt.build(s), bt.build(s, tunable=["rad0.UA"])
    assert every is not one and not every.info.evaluated and one.info.evaluated
    assert bt.build(s, tunable=["rad0.UA"]) is one and bt.build(s) is every
    # the default merge_common is merging: a study's explicit merge_common=True reuses it
    assert bt.build(s, merge_common=True) is every
    unmerged = bt.build(s, merge_common=False)
    assert unmerged is not every
    # another tunable set compiles the structure it has; other options analyse again
    assert one.sdae is every.sdae and unmerged.sdae is not every.sdae


def test_calibration_refuses_an_evaluated_parameter_and_fits_a_tunable_one():
    t = np.linspace(0.0, 25.0, 101)

    def trajectory(csys, free):
        return Trajectory(csys, t, np.zeros((0, len(t))), [Channel("T", "mass.T")], free,
                          rtol=1e-9, atol=1e-9)

    csys = bt.build(thermal_rc.build(), tunable=["wall.G"])
    with pytest.raises(InputError, match="mass: C was evaluated"):
        trajectory(csys, [Free("mass.C")])
    pred = trajectory(csys, [Free("wall.G")]).predict(np.ones(1), jacobian=True)
    every = trajectory(bt.build(thermal_rc.build()), [Free("wall.G")]).predict(np.ones(1),
                                                                                 jacobian=True)
    assert np.allclose(pred.jac["T"], every.jac["T"], rtol=1e-6, atol=1e-9)
    assert np.max(np.abs(pred.y["T"] - thermal_rc.analytic(t))) < 1e-5


def test_simulate_refuses_tunable_for_a_system_compiled_already():
    csys = bt.build(ladder.cooling_ladder(2))
    with pytest.raises(InputError, match="compiled already"):
        bt.simulate(csys, 10.0, tunable=["rad0.UA"])
