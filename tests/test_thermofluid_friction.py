"""Friction factor and Darcy-Weisbach pipes against closed forms and Colebrook."""

import math

import numpy as np
import pytest

import benchtwin
from benchtwin import Component, connect
from benchtwin.library.thermofluid import (WATER_GLYCOL, Hose, Medium, Reservoir, colebrook,
                                           darcy_weisbach_dp, friction_factor)
from benchtwin.library.thermofluid.friction import friction_factor_times_re


@pytest.mark.parametrize("Re", [1e-3, 1.0, 10.0, 100.0, 500.0, 1500.0])
@pytest.mark.parametrize("rr", [0.0, 1e-4, 1e-2])
def test_laminar_is_64_over_re(Re, rr):
    # the transition term is below 1e-7 of the laminar one up to Re = 1500
    assert friction_factor(Re, rr) == pytest.approx(64.0 / Re, rel=1e-6)


def test_colebrook_reference_value():
    # Moody chart: smooth pipe at Re = 1e5 has f = 0.0180
    assert colebrook(1e5, 0.0) == pytest.approx(0.0180, abs=1e-4)
    f = colebrook(3e5, 1e-3)
    assert 1 / math.sqrt(f) == pytest.approx(
        -2 * math.log10(1e-3 / 3.7 + 2.51 / (3e5 * math.sqrt(f))), rel=1e-12)


@pytest.mark.parametrize("rr", [0.0, 1e-5, 1e-4, 1e-3])
def test_turbulent_matches_colebrook(rr):
    # Churchill's turbulent branch is the Swamee-Jain form, within 1 % of
    # Colebrook for 1e4 <= Re <= 1e7 at these roughnesses (measured max 0.7 %)
    for Re in np.logspace(4, 7, 13):
        assert friction_factor(Re, rr) == pytest.approx(colebrook(Re, rr), rel=1e-2), Re


def test_transition_is_continuous():
    Re = np.linspace(1500, 5000, 3501)
    f = np.array([friction_factor(r, 1e-4) for r in Re])
    # steps of 1 in Re change f by far less than 0.1 %: no jump anywhere
    assert np.max(np.abs(np.diff(f)) / f[:-1]) < 1e-3
    assert f[0] < 64 / 1500 * 1.001 and f[-1] == pytest.approx(colebrook(5000, 1e-4), rel=0.02)


def test_f_times_re_is_smooth_at_zero_flow():
    import casadi as ca
    R = ca.SX.sym("R")
    fRe = friction_factor_times_re(R, 1e-4)
    g = ca.Function("g", [R], [fRe, ca.jacobian(fRe, R)])
    val, slope = g(0.0)
    assert float(val) == pytest.approx(64.0, rel=1e-12) and abs(float(slope)) < 1e-9
    assert darcy_weisbach_dp(0.0, 0.02, 1.0, 0.0, 1000.0, 1e-3) == 0.0


def _pipe_between_reservoirs(dp, medium=WATER_GLYCOL, T=300.0, **geometry):
    s = Component("pipe_test")
    s.a = Reservoir("a", p=1e5 + dp, T=T, medium=medium)
    s.b = Reservoir("b", p=1e5, T=T, medium=medium)
    s.pipe = Hose("pipe", medium=medium, **geometry)
    connect(s.a.port, s.pipe.port_a)
    connect(s.pipe.port_b, s.b.port)
    return benchtwin.steady_state(s)


def test_laminar_pipe_is_hagen_poiseuille():
    D, L, dp = 0.004, 2.0, 50.0
    ss = _pipe_between_reservoirs(dp, L=L, D=D)
    Q = math.pi * D ** 4 * dp / (128 * WATER_GLYCOL.mu() * L)
    Re = Q / (math.pi * D ** 2 / 4) * D * WATER_GLYCOL.rho() / WATER_GLYCOL.mu()
    assert Re < 1000
    assert ss["pipe.V_flow"] == pytest.approx(Q, rel=1e-6)


def test_turbulent_pipe_matches_colebrook_drop():
    D, L, eps, dp = 0.025, 3.0, 1.5e-6, 2e4
    ss = _pipe_between_reservoirs(dp, L=L, D=D, roughness=eps)
    Q = ss["pipe.V_flow"]
    v = Q / (math.pi * D ** 2 / 4)
    rho, mu = WATER_GLYCOL.rho(), WATER_GLYCOL.mu()
    Re = v * D * rho / mu
    assert Re > 2e4
    dp_colebrook = colebrook(Re, eps / D) * L / D * rho * v * v / 2
    assert dp_colebrook == pytest.approx(dp, rel=1e-2)


def test_variable_viscosity_medium_changes_laminar_flow():
    md = Medium("oil-like", rho=900.0, cp=2000.0, mu=0.05, B_mu=2000.0, T_mu=293.15)
    cold = _pipe_between_reservoirs(100.0, medium=md, T=293.15, L=1.0, D=0.005)
    hot = _pipe_between_reservoirs(100.0, medium=md, T=353.15, L=1.0, D=0.005)
    # Hagen-Poiseuille: Q ~ 1 / mu(T)
    assert hot["pipe.V_flow"] / cold["pipe.V_flow"] == pytest.approx(
        md.mu(293.15) / md.mu(353.15), rel=1e-6)
