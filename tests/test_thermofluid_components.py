"""Pipes, valves, thermostat, boundaries: reversal, inertia, events, errors."""

import math

import numpy as np
import pytest

import benchtwin
from benchtwin import Component, Table, connect
from benchtwin.errors import ModelDefinitionError, ParameterRangeError
from benchtwin.library.thermofluid import (WATER_GLYCOL, CheckValve, Fan, Hose, MassFlowSource,
                                           Medium, MixingVolume, Pipe, Pump, Reservoir,
                                           TemperatureSensor, Thermostat, Valve)

RHO, CP, G = WATER_GLYCOL.rho(), WATER_GLYCOL.cp, 9.81


def test_medium_enthalpy_and_properties():
    md = WATER_GLYCOL
    assert md.T(md.h(351.3)) == pytest.approx(351.3, abs=1e-12)
    assert md.h(300.0) - md.h(290.0) == pytest.approx(10 * CP)
    var = Medium("v", rho=1000.0, cp=4000.0, mu=1e-3, beta=5e-4, T_rho=293.15, B_mu=1800.0)
    assert var.rho(313.15) == pytest.approx(1000.0 * (1 - 5e-4 * 20))
    assert var.mu(293.15) == pytest.approx(1e-3)
    with pytest.raises(ModelDefinitionError, match="medium bad: cp"):
        Medium("bad", rho=1000.0, cp=-1.0)


def test_flow_reversal_switches_the_upwind_side():
    # flow source a -> pipe -> b, forward then backward; the pipe's coolant
    # takes the temperature of whichever reservoir feeds it
    s = Component("reversal")
    s.a = Reservoir("a", p=1e5, T=300.0)
    s.b = Reservoir("b", p=1e5, T=350.0)
    s.pump = MassFlowSource("pump")
    s.pipe = Pipe("pipe", V=1e-3, K=1e9, T_start=320.0)
    connect(s.a.port, s.pump.port_a)
    connect(s.pump.port_b, s.pipe.port_a)
    connect(s.pipe.port_b, s.b.port)
    flow = Table([0.0, 10.0, 12.0, 60.0], [0.5, 0.5, -0.5, -0.5], kind="linear")
    res = benchtwin.simulate(s, 60.0, dt=0.01, inputs={"pump.m_flow_set": flow},
                             rtol=1e-9, atol=1e-9)
    T, t = res["pipe.T"], res.t
    tau = RHO * 1e-3 / 0.5  # s, coolant mass / flow (2.1 s; 48 s of backflow settle it)
    assert T[np.searchsorted(t, 10.0)] == pytest.approx(300.0 + 20.0 * math.exp(-10 / tau), abs=1e-6)
    assert res.final("pipe.T") == pytest.approx(350.0, abs=1e-6)
    # no overshoot through the reversal: the mix stays between its sources
    # (to the integrator's rtol = 1e-9 of 350 K, 3.5e-7 K)
    assert np.all((T > 300.0 - 1e-6) & (T < 350.0 + 1e-6))
    # what leaves at port_a during backflow is the pipe's coolant
    assert res.final("a.T_port") == pytest.approx(350.0, abs=1e-6)


def test_fluid_inertia_gives_tanh_start_up():
    L, D, K, dp = 5.0, 0.02, 2e10, 2e4
    A = math.pi * D ** 2 / 4
    s = Component("surge")
    s.a = Reservoir("a", p=1e5 + dp, T=300.0)
    s.b = Reservoir("b", p=1e5, T=300.0)
    s.pipe = Hose("pipe", K=K, L=L, D=D, inertia=True)
    connect(s.a.port, s.pipe.port_a)
    connect(s.pipe.port_b, s.b.port)
    res = benchtwin.simulate(s, 2.0, dt=0.01, rtol=1e-10, atol=1e-12)
    # (L/A) dm/dt = dp - (K/rho^2) m^2  ->  m = m_ss tanh(t / tau)
    k = K / RHO ** 2
    m_ss, tau = math.sqrt(dp / k), (L / A) / math.sqrt(dp * k)
    np.testing.assert_allclose(res["pipe.m_flow"], m_ss * np.tanh(res.t / tau), atol=1e-6 * m_ss)


def test_elevation_drives_flow_downhill():
    s = Component("downhill")
    s.a = Reservoir("a", p=1e5, T=300.0)
    s.b = Reservoir("b", p=1e5, T=300.0)
    s.pipe = Hose("pipe", K=1e9, dz=-2.0)  # port_b 2 m below port_a
    connect(s.a.port, s.pipe.port_a)
    connect(s.pipe.port_b, s.b.port)
    ss = benchtwin.steady_state(s)
    assert ss["pipe.V_flow"] == pytest.approx(math.sqrt(RHO * G * 2.0 / 1e9), rel=1e-6)


def test_valve_opening_scales_flow():
    s = Component("throttle")
    s.a = Reservoir("a", p=1.5e5, T=300.0)
    s.b = Reservoir("b", p=1e5, T=300.0)
    s.valve = Valve("valve", K=1e10, leakage=1e-4)
    connect(s.a.port, s.valve.port_a)
    connect(s.valve.port_b, s.b.port)
    full = benchtwin.steady_state(s, inputs={"valve.y": 1.0})["valve.V_flow"]
    half = benchtwin.steady_state(s, inputs={"valve.y": 0.5})["valve.V_flow"]
    shut = benchtwin.steady_state(s, inputs={"valve.y": 0.0})["valve.V_flow"]
    assert full == pytest.approx(math.sqrt(0.5e5 / 1e10), rel=1e-6)
    y_eff = 1e-4 + (1 - 1e-4) * 0.5
    assert half / full == pytest.approx(y_eff, rel=1e-6)
    assert 0 < shut < 2e-4 * full


def test_check_valve_blocks_backflow_and_opens_forward():
    # a pump lifts against 5 m while its speed falls to zero and comes back
    s = Component("nonreturn")
    s.low = Reservoir("low", p=1e5, T=300.0)
    s.high = Reservoir("high", p=1e5 + RHO * G * 5.0, T=300.0)
    s.pump = Pump("pump", H0=10.0, n0=3000.0, kH=1e6)
    s.valve = CheckValve("valve", K=1e9, dp_crack=1e3, G_leak=1e-12)
    s.line = Pipe("line", V=1e-3, K=1e8, T_start=300.0)  # a state for the integrator
    connect(s.low.port, s.pump.port_a)
    connect(s.pump.port_b, s.valve.port_a)
    connect(s.valve.port_b, s.line.port_a)
    connect(s.line.port_b, s.high.port)
    speed = Table([0.0, 1.0, 3.0, 4.0, 6.0, 8.0], [3000.0, 3000.0, 0.0, 0.0, 3000.0, 3000.0],
                  kind="linear")
    res = benchtwin.simulate(s, 8.0, dt=0.01, inputs={"pump.n": speed})
    Q, dp = res["valve.V_flow"], res["valve.dp"]
    # backflow is the leakage only: at most G_leak * (5 m of lift)
    assert np.min(Q) >= -1e-12 * RHO * G * 5.0 * 1.001
    assert np.all(Q[dp < 0] <= 0)
    # fully open at full speed: pump curve = lift + K_valve Q^2 + K_line Q^2
    Q_open = math.sqrt((10.0 - 5.0) / (1e6 + (1e9 + 1e8) / (RHO * G)))
    assert Q[0] == pytest.approx(Q_open, rel=1e-6) and res.final("valve.V_flow") == pytest.approx(
        Q_open, rel=1e-6)
    # shut while the pump head is below the lift: H0 (n/n0)^2 < 5 m
    r = res["pump.n"] / 3000.0
    below = 10.0 * r ** 2 < 5.0 - 1e-3
    assert np.all(np.abs(res["valve.opening"][below]) < 1e-12)


def test_thermostat_wax_lag_and_opening_curve():
    T_hot = 372.0
    s = Component("stat")
    s.supply = Reservoir("supply", p=2e5, T=T_hot)
    s.pump = MassFlowSource("pump", m_flow=0.5)
    s.thermostat = Thermostat("thermostat", T_open=355.0, T_full=368.0, tau=10.0, T_start=300.0)
    s.rad = Reservoir("rad", p=1e5, T=300.0)
    s.byp = Reservoir("byp", p=1e5, T=300.0)
    connect(s.supply.port, s.pump.port_a)
    connect(s.pump.port_b, s.thermostat.port_a)
    connect(s.thermostat.port_b, s.rad.port)
    connect(s.thermostat.port_c, s.byp.port)
    res = benchtwin.simulate(s, 60.0, dt=0.1, rtol=1e-10, atol=1e-10)
    T_wax = T_hot + (300.0 - T_hot) * np.exp(-res.t / 10.0)
    np.testing.assert_allclose(res["thermostat.T_wax"], T_wax, atol=1e-6)
    x = np.clip((T_wax - 355.0) / 13.0, 0, 1)
    np.testing.assert_allclose(res["thermostat.y"], x * x * (3 - 2 * x), atol=1e-6)
    # cold: (almost) everything through the bypass; hot: through the radiator
    assert res["rad.port.m_flow"][0] < 1e-2 * 0.5
    assert res.final("byp.port.m_flow") < 1e-2 * 0.5
    assert res.final("rad.port.m_flow") + res.final("byp.port.m_flow") == pytest.approx(0.5)
    # the fluid leaving keeps its temperature (ideal junction); the smooth
    # upwind weight of the tiny bypass outflow (eps^2 / 4|m|, 1e-9 of the flow)
    # admits 1e-7 K of its reservoir's temperature
    assert res.final("rad.T_port") == pytest.approx(T_hot, abs=1e-6)


def test_mixing_volume_and_sensor():
    s = Component("mix")
    s.hot = Reservoir("hot", p=1e5, T=360.0)
    s.cold = Reservoir("cold", p=1e5, T=300.0)
    s.out = Reservoir("out", p=1e5, T=330.0)
    s.p1 = MassFlowSource("p1", m_flow=0.3)
    s.p2 = MassFlowSource("p2", m_flow=0.1)
    s.vol = MixingVolume("vol", n=3, V=1e-3, T_start=330.0)
    s.sensor = TemperatureSensor("sensor")
    connect(s.hot.port, s.p1.port_a)
    connect(s.cold.port, s.p2.port_a)
    connect(s.p1.port_b, s.vol.port_1)
    connect(s.p2.port_b, s.vol.port_2)
    connect(s.vol.port_3, s.out.port, s.sensor.port)
    ss = benchtwin.steady_state(s)
    assert ss["vol.T"] == pytest.approx((0.3 * 360 + 0.1 * 300) / 0.4, rel=1e-9)
    assert ss["sensor.T"] == pytest.approx(ss["vol.T"], abs=1e-6)


def test_fan_affinity():
    s = Component("fan_only")
    s.fan = Fan("fan", m_flow_nominal=1.2, n_nominal=2400.0, m_flow_ram=0.2, P_nominal=300.0)
    ss = benchtwin.steady_state(s, inputs={"fan.n": 1200.0})
    assert ss["fan.m_flow"] == pytest.approx(0.2 + 0.6)
    assert ss["fan.P"] == pytest.approx(300.0 / 8)


def test_errors_name_the_instance():
    with pytest.raises(ModelDefinitionError, match="hose1: give either K"):
        Hose("hose1")
    with pytest.raises(ParameterRangeError, match="hose2: K"):
        Hose("hose2", K=-1.5e10)
    with pytest.raises(ModelDefinitionError, match="surge: fluid inertia needs"):
        Hose("surge", K=1e9, inertia=True)
    with pytest.raises(ModelDefinitionError, match="wax: T_full"):
        Thermostat("wax", T_open=360.0, T_full=350.0)
    with pytest.raises(ModelDefinitionError, match="p9: UA is given"):
        Pipe("p9", V=1e-3, K=1e9, UA=3.0)
    with pytest.raises(ParameterRangeError, match="rad_pipe: V"):
        Pipe("rad_pipe", V=0.0, K=1e9)


def test_smooth_upwind_weights_keep_full_precision_for_reverse_flow():
    # (m + sqrt(m^2 + eps^2)) / 2 at m = -0.6, eps = 1e-6 keeps ~4 digits; noise in this
    # weight made reverse-flow enthalpies jump between sources and IDAS fail at rtol 1e-8
    import casadi as ca
    from benchtwin.library.thermofluid.interfaces import positive_part
    from benchtwin.solver.flatten import inflow_weight
    eps = 1e-6
    for m in (-0.6, -3.0, -1e-3):
        exact = eps * eps / (2.0 * (abs(m) + (m * m + eps * eps) ** 0.5))
        assert float(positive_part(ca.DM(m), eps)) == pytest.approx(exact, rel=1e-13)
        assert float(inflow_weight(ca.DM(-m), eps)) == pytest.approx(exact, rel=1e-13)
    for m in (0.6, 1e-9, 0.0):  # the other branch: the plain formula, continuous at 0
        plain = 0.5 * (m + (m * m + eps * eps) ** 0.5)
        assert float(positive_part(ca.DM(m), eps)) == pytest.approx(plain, rel=1e-13)
        assert float(inflow_weight(ca.DM(-m), eps)) == pytest.approx(plain, rel=1e-13)
