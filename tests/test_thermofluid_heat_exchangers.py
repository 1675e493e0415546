"""Radiator effectiveness-NTU, engine jacket and circuit heat exchanger balances."""

import math

import numpy as np
import pytest

import benchtwin
from benchtwin import Component, connect
from benchtwin.library.thermal import FixedHeatFlow
from benchtwin.library.thermofluid import (WATER_GLYCOL, Ambient, EngineJacket, MassFlowSource,
                                           Radiator, Reservoir, crossflow_unmixed_effectiveness)

CP = WATER_GLYCOL.cp


def test_ntu_formula_against_hand_computation():
    # NTU = 2, Cr = 0.5, step by step (calculator, 6 digits):
    #   2^0.22 = 1.164734, / 0.5 = 2.329467;  2^0.78 = 1.717131, * 0.5 = 0.858565
    #   exp(-0.858565) - 1 = -0.576230;  * 2.329467 = -1.342310
    #   eps = 1 - exp(-1.342310) = 1 - 0.261242 = 0.738758
    assert float(crossflow_unmixed_effectiveness(2.0, 0.5)) == pytest.approx(0.738758, abs=2e-6)


@pytest.mark.parametrize("NTU", [0.1, 1.0, 5.0])
def test_ntu_limits(NTU):
    # Cr -> 0: one fluid at constant temperature, eps = 1 - exp(-NTU), kept by expm1
    assert float(crossflow_unmixed_effectiveness(NTU, 1e-12)) == pytest.approx(
        1 - math.exp(-NTU), rel=1e-9)
    # 0 < eps < 1 and eps grows with NTU
    e = float(crossflow_unmixed_effectiveness(NTU, 0.7))
    assert 0 < e < 1 and e < float(crossflow_unmixed_effectiveness(1.1 * NTU, 0.7))


def radiator_rig(m_coolant, m_air, T_in=360.0, T_air=298.15, UA=1800.0):
    s = Component("rig")
    s.supply = Reservoir("supply", p=2e5, T=T_in)
    s.pump = MassFlowSource("pump", m_flow=m_coolant)
    s.radiator = Radiator("radiator", UA=UA, V=2e-3, K=1e10, T_start=T_in)
    s.drain = Reservoir("drain", p=1e5, T=300.0)
    s.ambient = Ambient("ambient", T=T_air)
    connect(s.supply.port, s.pump.port_a)
    connect(s.pump.port_b, s.radiator.port_a)
    connect(s.radiator.port_b, s.drain.port)
    connect(s.ambient.T_air, s.radiator.T_air)
    return s


@pytest.mark.parametrize("m_coolant,m_air", [(1.0, 0.6), (0.2, 1.4), (0.3, 1.0)])
def test_radiator_steady_state_is_the_benchmark_formula(m_coolant, m_air):
    T_in, T_air, UA = 360.0, 298.15, 1800.0
    ss = benchtwin.steady_state(radiator_rig(m_coolant, m_air), inputs={"radiator.m_flow_air": m_air})
    C_c, C_a = m_coolant * CP, m_air * 1007.0
    C_min, C_max = min(C_c, C_a), max(C_c, C_a)
    Cr, NTU = C_min / C_max, UA / C_min
    eps = 1 - math.exp(NTU ** 0.22 / Cr * (math.exp(-Cr * NTU ** 0.78) - 1))
    Q = eps * C_min * (T_in - T_air)
    assert ss["radiator.Q_flow"] == pytest.approx(Q, rel=1e-9)
    # the coolant gives up exactly that heat
    assert m_coolant * CP * (T_in - ss["radiator.T"]) == pytest.approx(Q, rel=1e-9)


def test_radiator_reversed_flow_takes_inlet_from_port_b():
    s = Component("reverse")
    s.hot = Reservoir("hot", p=1e5, T=370.0)
    s.other = Reservoir("other", p=1e5, T=300.0)
    s.pump = MassFlowSource("pump", m_flow=0.5)
    s.radiator = Radiator("radiator", UA=1000.0, V=2e-3, K=1e10, T_start=300.0)
    s.ambient = Ambient("ambient", T=290.0)
    # the flow source pushes from `hot` into port_b: the radiator runs backwards
    connect(s.hot.port, s.pump.port_a)
    connect(s.pump.port_b, s.radiator.port_b)
    connect(s.radiator.port_a, s.other.port)
    connect(s.ambient.T_air, s.radiator.T_air)
    ss = benchtwin.steady_state(s, inputs={"radiator.m_flow_air": 1.0})
    assert ss["radiator.m_flow"] == pytest.approx(-0.5)
    Q = ss["radiator.Q_flow"]
    assert Q > 0 and 0.5 * CP * (370.0 - ss["radiator.T"]) == pytest.approx(Q, rel=1e-9)


def test_radiator_heat_vanishes_smoothly_at_zero_flow():
    res = benchtwin.simulate(radiator_rig(0.0, 1.0), 1.0, dt=0.5,
                             inputs={"radiator.m_flow_air": 1.0})
    # C_c is rounded at 1e-6 kg/s: Q <= cp * 1e-6 * dT
    assert 0 <= res.final("radiator.Q_flow") <= CP * 1e-6 * (360.0 - 298.15) * 1.001


def test_engine_jacket_steady_state():
    s = Component("jacket_rig")
    s.supply = Reservoir("supply", p=2e5, T=330.0)
    s.pump = MassFlowSource("pump", m_flow=0.8)
    s.jacket = EngineJacket("jacket", V=3e-3, K=1e10, UA=1500.0, C_block=18400.0, T_start=330.0)
    s.drain = Reservoir("drain", p=1e5, T=300.0)
    s.heat = FixedHeatFlow("heat", Q_flow=30e3)
    connect(s.supply.port, s.pump.port_a)
    connect(s.pump.port_b, s.jacket.port_a)
    connect(s.jacket.port_b, s.drain.port)
    connect(s.heat.port, s.jacket.heat_port)
    ss = benchtwin.steady_state(s)
    assert ss["jacket.T"] - 330.0 == pytest.approx(30e3 / (0.8 * CP), rel=1e-9)
    assert ss["jacket.T_block"] - ss["jacket.T"] == pytest.approx(30e3 / 1500.0, rel=1e-9)
    assert ss["jacket.dp"] == pytest.approx(1e10 * (0.8 / 1050.0) ** 2, rel=1e-6)


def test_engine_jacket_block_time_constant():
    # no flow: block and coolant share the heat, C_total dT/dt = Q
    s = Component("still")
    s.tank = Reservoir("tank", p=1e5, T=300.0)
    s.jacket = EngineJacket("jacket", V=3e-3, K=1e10, UA=1500.0, C_block=18400.0, T_start=300.0)
    s.heat = FixedHeatFlow("heat", Q_flow=10e3)
    connect(s.tank.port, s.jacket.port_a)
    connect(s.heat.port, s.jacket.heat_port)
    res = benchtwin.simulate(s, 100.0, dt=1.0, rtol=1e-10, atol=1e-10)
    E = 18400.0 * (res["jacket.T_block"] - 300) + 1050.0 * 3e-3 * CP * (res["jacket.T"] - 300)
    # at exactly zero flow the smooth upwind switch still exchanges
    # M_FLOW_SMALL / 2 = 5e-7 kg/s with the tank: that, and only that, is lost
    leak = np.concatenate([[0.0], np.cumsum(0.5e-6 * CP * 0.5 * (
        (res["jacket.T"][1:] - 300) + (res["jacket.T"][:-1] - 300)) * np.diff(res.t))])
    np.testing.assert_allclose(E, 10e3 * res.t - leak, rtol=1e-7, atol=1e-6)
    assert np.max(leak[1:] / (10e3 * res.t[1:])) < 5e-6
