"""Core pipeline against closed forms: RC decay, Kirchhoff networks, parameters."""

import numpy as np
import pytest

import benchtwin as bt
from benchtwin.library.mechanical import Damper, Fixed, Inertia
from benchtwin.library.thermal import FixedTemperature, HeatCapacitor, ThermalConductor
from models import PressureSource, QuadraticPipe, Tank


def rc_system(C=10.0, G=2.0):
    s = bt.Component("rc")
    s.mass = HeatCapacitor("mass", C=C, T_start=400.0)
    s.wall = ThermalConductor("wall", G=G)
    s.amb = FixedTemperature("amb", T=300.0)
    bt.connect(s.mass.port, s.wall.port_a)
    bt.connect(s.wall.port_b, s.amb.port)
    return s


def test_rc_decay_matches_exponential():
    res = bt.simulate(rc_system(), 25.0, dt=0.05, rtol=1e-10, atol=1e-10)
    exact = 300.0 + 100.0 * np.exp(-res.t / 5.0)
    assert np.max(np.abs(res["mass.T"] - exact)) < 1e-6 * 100.0
    # the conductor's heat flow is G (T - T_amb), an eliminated variable kept for results
    assert np.allclose(res["wall.Q_flow"], 2.0 * (res["mass.T"] - 300.0), rtol=1e-9, atol=1e-9)


def test_parameters_change_without_rebuild():
    s = rc_system()
    csys = bt.build(s)
    r1 = bt.simulate(s, 10.0, dt=0.1, rtol=1e-10, atol=1e-10)
    r2 = bt.simulate(s, 10.0, dt=0.1, rtol=1e-10, atol=1e-10, params={"wall.G": 4.0})
    assert bt.build(s) is csys
    assert np.max(np.abs(r2["mass.T"] - (300 + 100 * np.exp(-r2.t / 2.5)))) < 1e-4
    assert r1["mass.T"][-1] > r2["mass.T"][-1]
    with pytest.raises(bt.errors.ParameterRangeError, match="wall: G"):
        bt.simulate(s, 1.0, params={"wall.G": -1.0})


def kirchhoff_system(K1, K2, K3, p_hi=3e5, p_lo=1e5):
    """Source -- pipe1 -- node -- (pipe2 || pipe3) -- sink."""
    s = bt.Component("net")
    s.src = PressureSource("src", p=p_hi)
    s.sink = PressureSource("sink", p=p_lo)
    s.pipe1 = QuadraticPipe("pipe1", K=K1)
    s.pipe2 = QuadraticPipe("pipe2", K=K2)
    s.pipe3 = QuadraticPipe("pipe3", K=K3)
    bt.connect(s.src.port, s.pipe1.port_a)
    bt.connect(s.pipe1.port_b, s.pipe2.port_a, s.pipe3.port_a)
    bt.connect(s.pipe2.port_b, s.pipe3.port_b, s.sink.port)
    return s


def test_series_and_parallel_pipes_match_hand_solution():
    K1, K2, K3 = 2e4, 5e4, 1.25e4
    st = bt.steady_state(kirchhoff_system(K1, K2, K3))
    # parallel pair: K_par = 1 / (1/sqrt(K2) + 1/sqrt(K3))^2; in series with K1
    K_par = 1.0 / (1 / np.sqrt(K2) + 1 / np.sqrt(K3)) ** 2
    m = np.sqrt(2e5 / (K1 + K_par))
    assert st["pipe1.m_flow"] == pytest.approx(m, rel=1e-9)
    dp_par = K_par * m * m
    assert st["pipe2.m_flow"] == pytest.approx(np.sqrt(dp_par / K2), rel=1e-9)
    assert st["pipe3.m_flow"] == pytest.approx(np.sqrt(dp_par / K3), rel=1e-9)
    # node balance and loop pressure sum
    assert st["pipe1.m_flow"] == pytest.approx(st["pipe2.m_flow"] + st["pipe3.m_flow"], rel=1e-12)
    assert st["pipe2.port_a.p"] - st["pipe2.port_b.p"] == pytest.approx(
        st["pipe3.port_a.p"] - st["pipe3.port_b.p"], rel=1e-10)


def test_draining_tank_torricelli_like():
    """Tank emptying through a quadratic pipe into a fixed pressure: analytic level."""
    A, K, h0 = 2.0, 1e3, 4.0
    s = bt.Component("drain")
    s.tank = Tank("tank", A=A, h0=h0)
    s.pipe = QuadraticPipe("pipe", K=K)
    s.out = PressureSource("out", p=1e5)
    bt.connect(s.tank.port, s.pipe.port_a)
    bt.connect(s.pipe.port_b, s.out.port)
    res = bt.simulate(s, 20.0, dt=0.5, rtol=1e-10, atol=1e-12)
    # rho A dh/dt = -sqrt(rho g h / K)  =>  sqrt(h) = sqrt(h0) - c t / 2
    c = np.sqrt(1000 * 9.81 / K) / (1000 * A)
    exact = (np.sqrt(h0) - 0.5 * c * res.t) ** 2
    assert np.max(np.abs(res["tank.h"] - exact)) < 1e-6
    assert bt.build(s).solver == "idas"


def test_rigid_inertias_join_without_rewrite():
    s = bt.Component("shaft")
    s.j1 = Inertia("j1", J=0.1, w_start=100.0)
    s.j2 = Inertia("j2", J=0.15, w_start=100.0)
    s.d = Damper("d", d=0.02)
    s.ground = Fixed("ground")
    bt.connect(s.j1.flange_b, s.j2.flange_a)
    bt.connect(s.j2.flange_b, s.d.flange_a)
    bt.connect(s.d.flange_b, s.ground.flange)
    res = bt.simulate(s, 10.0, dt=0.1, rtol=1e-10, atol=1e-10)
    exact = 100.0 * np.exp(-0.02 / 0.25 * res.t)
    assert np.max(np.abs(res["j2.w"] - exact)) < 1e-6
    assert np.allclose(res["j1.w"], res["j2.w"])
    # the joint torque accelerates j2 against the damper: tau = J2 dw/dt + d w
    dw_dt = -0.02 / 0.25 * res["j2.w"]
    assert np.allclose(res["j2.flange_a.tau"], 0.15 * dw_dt + 0.02 * res["j2.w"], atol=1e-6)


def test_init_report_names_fixed_and_solved():
    s = kirchhoff_system(2e4, 5e4, 1.25e4)
    s.tank = Tank("tank", A=1.0, h0=1.0, reference=False)
    bt.connect(s.tank.port, s.pipe1.port_b)
    res = bt.simulate(s, 1.0, dt=0.5)
    assert "tank.h" in res.init.fixed and res.init.fixed["tank.h"] == 1.0
    assert any(k.endswith("m_flow") for k in res.init.solved)
    assert res.init.residual < 1e-8
    assert "fixed (1 states" in str(res.init)


def test_system_without_states_is_solved_quasi_statically():
    """A pressure-driven network with a ramped source: flows follow sqrt(dp / K) in time."""
    from models import QuadraticPipe
    from benchtwin import HYDRAULIC

    class RampSource(bt.Component):
        def __init__(self, name):
            super().__init__(name)
            self.port = self.port("port", HYDRAULIC, reference=True)
            self.p_set = self.input("p_set", unit="Pa", start=1e5)

        def equations(self):
            return [self.port.p == self.p_set]

    s = bt.Component("quasi")
    s.src = RampSource("src")
    s.sink = PressureSource("sink", p=1e5)
    s.pipe = QuadraticPipe("pipe", K=1e4)
    bt.connect(s.src.port, s.pipe.port_a)
    bt.connect(s.pipe.port_b, s.sink.port)
    ramp = bt.Table([0.0, 10.0], [1.1e5, 2e5], kind="linear")
    res = bt.simulate(s, 10.0, dt=1.0, inputs={"src.p_set": ramp})
    dp = np.interp(res.t, [0, 10], [1e4, 1e5])
    assert np.allclose(res["pipe.m_flow"], np.sqrt(dp / 1e4), rtol=1e-9)
