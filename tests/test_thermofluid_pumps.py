"""Pumps: affinity laws, shaft load, zero and reverse flow."""

import math

import pytest

import benchtwin
from benchtwin import Component, connect
from benchtwin.library.mechanical import ConstantSpeed
from benchtwin.library.thermofluid import (WATER_GLYCOL, ExpansionTank, Pipe, Pump, Reservoir,
                                           ShaftPump)

RHO, G = WATER_GLYCOL.rho(), 9.81
H0, N0, KH, K_SYS, ETA = 14.0, 3000.0, 1.5e6, 2e10, 0.6


def loop(pump):
    s = Component("pump_loop")
    s.tank = ExpansionTank("tank", p=1.5e5)
    s.pump = pump
    # a closed loop needs one volume: it fixes the coolant's temperature
    s.circuit = Pipe("circuit", K=K_SYS, V=1e-3, T_start=330.0)
    connect(s.tank.port, s.circuit.port_b, s.pump.port_a)
    connect(s.pump.port_b, s.circuit.port_a)
    return s


def operating_point(system, inputs=None):
    """Flows and heads of a closed loop (algebraic: set at once). A steady
    state would leave the adiabatic loop's temperature free, so simulate."""
    res = benchtwin.simulate(system, 1.0, dt=0.5, inputs=inputs or {})
    return {p: res.final(p) for p in res.paths}


def test_affinity_laws_against_quadratic_system():
    s = loop(Pump("pump", H0=H0, n0=N0, kH=KH, eta=ETA))
    pts = {n: operating_point(s, {"pump.n": n}) for n in (1000.0, 2000.0, 3000.0, 4500.0)}
    Q0 = math.sqrt(RHO * G * H0 / (K_SYS + RHO * G * KH))   # hand: curve = system at n0
    for n, ss in pts.items():
        r = n / N0
        # flow ~ n, head ~ n^2, shaft power ~ n^3 (regularization error < 1e-6)
        assert ss["pump.V_flow"] == pytest.approx(Q0 * r, rel=1e-6)
        assert ss["pump.head"] == pytest.approx((H0 - KH * Q0 ** 2) * r ** 2, rel=1e-6)
        P = RHO * G * (H0 - KH * Q0 ** 2) * Q0 / ETA
        assert ss["pump.P_shaft"] == pytest.approx(P * r ** 3, rel=2e-6)


def test_curve_with_linear_term_scales_by_affinity():
    a1 = 2000.0
    s = loop(Pump("pump", H0=H0, n0=N0, kH=KH, a1=a1))
    lo = operating_point(s, {"pump.n": 1500.0})
    hi = operating_point(s, {"pump.n": 3000.0})
    # a system curve through the origin meets every speed's curve at Q ~ n
    assert hi["pump.V_flow"] / lo["pump.V_flow"] == pytest.approx(2.0, rel=1e-6)
    assert hi["pump.head"] / lo["pump.head"] == pytest.approx(4.0, rel=1e-6)


def test_shaft_pump_loads_the_shaft_with_power_over_speed():
    s = loop(ShaftPump("pump", H0=H0, n0=N0, kH=KH, eta=ETA, ratio=1.0))
    w = N0 * 2 * math.pi / 60
    s.drive = ConstantSpeed("drive", w_fixed=w)
    connect(s.drive.flange, s.pump.flange)
    ss = operating_point(s)
    ref = operating_point(loop(Pump("pump", H0=H0, n0=N0, kH=KH, eta=ETA)), {"pump.n": N0})
    assert ss["pump.V_flow"] == pytest.approx(ref["pump.V_flow"], rel=1e-9)
    # the pump takes P_shaft from the shaft: tau w = dp Q / eta
    assert ss["pump.flange.tau"] * w == pytest.approx(-ss["pump.dp"] * ss["pump.V_flow"] / ETA,
                                                      rel=1e-9)
    assert ss["pump.flange.tau"] > 0


def test_zero_speed_is_a_resistance_and_reverse_flow_raises_head():
    s = Component("backflow")
    s.a = Reservoir("a", p=1e5, T=300.0)
    s.b = Reservoir("b", p=1e5 + RHO * G * 20.0, T=300.0)   # 20 m above the shut-off head
    s.pump = Pump("pump", H0=H0, n0=N0, kH=KH)
    connect(s.a.port, s.pump.port_a)
    connect(s.pump.port_b, s.b.port)
    for n in (0.0, N0):
        ss = benchtwin.steady_state(s, inputs={"pump.n": n})
        Q = ss["pump.V_flow"]
        assert Q < 0  # pushed backwards through the pump
        # H(Q) = H0 (n/n0)^2 - kH Q |Q| = 20 m
        assert -KH * Q * abs(Q) + H0 * (n / N0) ** 2 == pytest.approx(20.0, rel=1e-6)


def test_pump_parameter_range_names_instance():
    with pytest.raises(benchtwin.errors.ParameterRangeError, match="main_pump: eta"):
        Pump("main_pump", H0=H0, n0=N0, kH=KH, eta=1.5)
