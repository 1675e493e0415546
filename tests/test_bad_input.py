"""Bad input to the modelling and simulation API: a benchtwin error that names what is
wrong, never a hang, a bare CasADi or numpy error, or a silently wrong result."""

import math

import numpy as np
import pytest

import benchtwin as bt
from benchtwin.errors import InputError
from benchtwin.library.thermal import FixedTemperature, HeatCapacitor, ThermalConductor


def rc(name="rc"):
    s = bt.Component(name)
    s.mass = HeatCapacitor("mass", C=10.0, T_start=400.0)
    s.wall = ThermalConductor("wall", G=2.0)
    s.ambient = FixedTemperature("ambient", T=300.0)
    bt.connect(s.mass.port, s.wall.port_a)
    bt.connect(s.wall.port_b, s.ambient.port)
    return s


@pytest.mark.parametrize("grid, words", [
    ([0.0, 5.0, math.nan, 25.0], "t[2] is nan"),     # gave 0 K after the NaN
    ([0.0, 5.0, math.inf], "t[2] is inf"),           # hung in the integrator
    ([0.0, 5.0, 5.0, 25.0], "t[2] = 5.0 follows t[1] = 5.0"),
])
def test_an_output_grid_of_non_finite_or_repeated_times_is_refused(grid, words):
    with pytest.raises(InputError, match=words.replace("[", r"\[").replace("]", r"\]")):
        bt.simulate(rc(), 25.0, t=grid)


@pytest.mark.parametrize("kw, words", [
    ({"t_end": math.inf}, "must be finite"),         # hung without dt, overflowed with it
    ({"t_end": math.inf, "dt": 1.0}, "must be finite"),
    ({"t_end": 25.0, "dt": 1e-9}, "output points"),  # a 186 GiB allocation
    ({"t_end": 1e12, "dt": 1.0}, "give a larger dt"),
])
def test_a_horizon_without_end_or_with_too_many_points_is_refused(kw, words):
    with pytest.raises(InputError, match=words):
        bt.simulate(rc(), **kw)


def test_a_table_time_that_is_not_a_number_is_refused():
    with pytest.raises(InputError, match="row 1 is nan"):
        bt.Table([0.0, math.nan, 10.0], [300.0, 350.0, 400.0])
    with pytest.raises(InputError, match="row 2 is inf"):
        bt.Table([0.0, 5.0, math.inf], [300.0, 350.0, 400.0])


def test_a_grid_that_is_fine_still_runs():
    res = bt.simulate(rc(), 25.0, t=np.linspace(0.0, 25.0, 6))
    assert res["mass.T"][-1] == pytest.approx(300.0 + 100.0 * math.exp(-5.0), rel=1e-5)
