"""The FluidHeatFlow-style examples: each checks the physics it shows."""

import numpy as np
import pytest

import benchtwin
from benchtwin.errors import NetworkReferenceError
from benchtwin.examples import indirect_cooling, parallel_cooling, pump_dropout, simple_cooling

# solver tolerances are 1e-9; steady states are reached to below 1e-7 K by the
# chosen horizons, so 1e-5 K leaves two orders of margin
TOL_K = 1e-5


def test_simple_cooling_steady_rises(tmp_path):
    res = simple_cooling.run()
    s = simple_cooling.summary(res)
    cp = simple_cooling.UNIT_MEDIUM.cp
    assert s["dTCoolant"] == pytest.approx(simple_cooling.Q / (cp * simple_cooling.M_FLOW), abs=TOL_K)
    assert s["dTtoPipe"] == pytest.approx(simple_cooling.Q / simple_cooling.G, abs=TOL_K)
    assert s["dTSource"] == pytest.approx(20.0, abs=TOL_K)
    assert abs(simple_cooling.energy_imbalance(res)) < 1e-5
    simple_cooling.plot(res, tmp_path / "simple.png")
    assert (tmp_path / "simple.png").stat().st_size > 0


def test_simple_cooling_rise_scales_with_one_over_flow():
    # Q / (cp m_flow): halving the flow doubles the rise
    res = simple_cooling.run(system=simple_cooling.build(m_flow=0.5), t_end=10.0, dt=1e-2)
    assert simple_cooling.summary(res)["dTCoolant"] == pytest.approx(20.0, abs=TOL_K)


def test_parallel_cooling_split_and_mixing(tmp_path):
    res = parallel_cooling.run()
    got, want = parallel_cooling.summary(res), parallel_cooling.expected()
    for k in want:
        assert got[k] == pytest.approx(want[k], abs=TOL_K), k
    parallel_cooling.plot(res, tmp_path / "parallel.png")


def test_pump_dropout_zero_flow_phase(tmp_path):
    res = pump_dropout.run()
    t = res.t
    off = (t > 0.4 + 1e-9) & (t < 0.6 - 1e-9)
    assert np.all(np.abs(res["pipe.m_flow"][off]) < 1e-12)
    # nothing is carried away: the stored energy grows at exactly Q; the smooth
    # upwind switch lets 2 x 5e-7 kg/s mix at zero flow, about 2e-6 of Q here
    rate = pump_dropout.zero_flow_heating_rate(res)
    assert rate == pytest.approx(pump_dropout.Q / (pump_dropout.C_SOURCE + pump_dropout.C_PIPE),
                                 rel=1e-5)
    # heat flows from the source to the stagnant coolant, never the other way
    assert np.all(res["capacitor.T"][off] > res["pipe.T"][off])
    # bounded: the coolant is heated only by the source and cooled only by
    # inflow at ambient, so it stays between the two at every instant
    assert np.all(res["pipe.T"] >= pump_dropout.T_AMB - 1e-9)
    assert np.all(res["pipe.T"] <= res["capacitor.T"] + 1e-9)
    # back to SimpleCooling's steady state after the restart
    assert res.final("pipe.T") - pump_dropout.T_AMB == pytest.approx(10.0, abs=1e-4)
    assert abs(pump_dropout.energy_imbalance(res)) < 1e-5
    pump_dropout.plot(res, tmp_path / "dropout.png")


def test_indirect_cooling_chain_of_rises(tmp_path):
    res = indirect_cooling.run()
    got, want = indirect_cooling.summary(res), indirect_cooling.expected()
    for k in want:
        assert got[k] == pytest.approx(want[k], abs=TOL_K), k
    # the tank is the inner circuit's pressure level and takes no flow
    assert abs(res.final("tank.port.m_flow")) < 1e-9
    assert res.final("tank.port.p") == pytest.approx(1e4)
    indirect_cooling.plot(res, tmp_path / "indirect.png")


def test_indirect_cooling_without_inner_reference_names_the_inner_circuit():
    with pytest.raises(NetworkReferenceError) as err:
        benchtwin.build(indirect_cooling.build(inner_reference=False))
    msg = str(err.value)
    assert "pipe1" in msg and "inner_pump" in msg and "cooler" in msg


@pytest.mark.parametrize("module", [simple_cooling, parallel_cooling, pump_dropout,
                                    indirect_cooling])
def test_example_main_asserts_pass(module, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    module.main()
