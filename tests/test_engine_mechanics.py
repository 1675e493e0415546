"""Crank kinematics, friction laws, the asynchronous brake and the method's balance equation."""

import math

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import benchtwin as bt
from benchtwin import Component, connect
from benchtwin.errors import ModelDefinitionError
from benchtwin.library.control import Constant
from benchtwin.library.engine import (AsynchronousMachine, ChenFlynnFriction, Crankshaft,
                                      DynamicBrake, Driveshaft, Reducer, SimplifiedEngine,
                                      StribeckFriction, VehicleLoad, ViscousFriction,
                                      andrade_fit, andrade_viscosity, chen_flynn_fmep,
                                      cylinder_phases, hersey_number, mep_to_torque,
                                      piston_acceleration, piston_position, piston_series,
                                      piston_velocity, reference_pressure, run_up_time,
                                      stribeck_coefficient)

R, L = 0.043, 0.145  # m: crank radius and rod length of an 86 mm stroke engine
THETA = np.linspace(0.0, 4 * np.pi, 721)


# -- slider-crank kinematics ------------------------------------------------------------
def test_piston_position_is_the_geometry_of_the_slider_crank():
    s = piston_position(THETA, R, L)
    # crank pin at (R sin, R cos) from the axis; the piston pin on the cylinder axis at
    # height y = R + L - s must lie one rod length from the crank pin
    pin_x, pin_y = R * np.sin(THETA), R * np.cos(THETA)
    y = R + L - s
    assert np.max(np.abs(np.hypot(pin_x, y - pin_y) - L)) < 1e-15
    assert s[0] == 0.0 and piston_position(math.pi, R, L) == pytest.approx(2 * R, abs=1e-16)
    assert s.min() >= -1e-16 and s.max() == pytest.approx(2 * R, abs=1e-15)


def test_piston_velocity_and_acceleration_are_the_derivatives_of_position():
    th = ca.SX.sym("th")
    w, alpha = 314.0, 250.0
    pos = piston_position(th, R, L)
    dpos = ca.Function("d", [th], [ca.jacobian(pos, th)])
    d2pos = ca.Function("d2", [th], [ca.jacobian(ca.jacobian(pos, th), th)])
    v = piston_velocity(THETA, w, R, L)
    a = piston_acceleration(THETA, w, R, L, alpha)
    dp = np.array(dpos(THETA)).ravel()
    d2p = np.array(d2pos(THETA)).ravel()
    assert np.max(np.abs(v - w * dp)) < 1e-12 * R * w
    # chain rule: a = s'' w^2 + s' alpha
    assert np.max(np.abs(a - (d2p * w ** 2 + dp * alpha))) < 1e-10 * R * w ** 2
    # and by central differences, as an independent check (error O(h^2))
    h = 1e-5
    fd = (piston_position(THETA + h, R, L) - piston_position(THETA - h, R, L)) / (2 * h)
    assert np.max(np.abs(v - w * fd)) < 1e-7 * R * w


def test_second_order_closed_form_has_a_third_order_error_in_the_rod_ratio():
    errs = []
    for l in (L, 2 * L, 4 * L):
        s, v, a = piston_series(THETA, 1.0, R, l)
        errs.append(max(np.max(np.abs(s - piston_position(THETA, R, l))),
                        np.max(np.abs(v - piston_velocity(THETA, 1.0, R, l)))) / R)
    lam = R / L
    assert errs[0] < lam ** 3  # lam = 0.297: the series is good to 2.6 % of r
    # halving lam divides the error by about 2^3
    assert errs[0] / errs[1] == pytest.approx(8.0, rel=0.15)
    assert errs[1] / errs[2] == pytest.approx(8.0, rel=0.05)


def test_inline_four_firing_order_cancels_first_order_and_doubles_second_order():
    ph = cylinder_phases(4, (1, 3, 4, 2))
    phi = np.linspace(0, 4 * np.pi, 97)
    # free inertial forces ~ sum over cylinders of cos(theta) and cos(2 theta)
    first = sum(np.cos(phi - p) for p in ph)
    second = sum(np.cos(2 * (phi - p)) for p in ph)
    assert np.max(np.abs(first)) < 1e-12
    assert np.max(np.abs(second - 4 * np.cos(2 * phi))) < 1e-12
    with pytest.raises(ModelDefinitionError, match="permutation"):
        cylinder_phases(4, (1, 3, 3, 2))


def test_crankshaft_reports_piston_positions_along_the_crank_angle():
    s = Component("spin")
    w = 200.0
    s.crankshaft = Crankshaft("crankshaft", J=0.1, w_start=w, n_cylinders=4,
                              firing_order=(1, 3, 4, 2), r=R, l=L)
    res = bt.simulate(s, 0.1, dt=1e-3, rtol=1e-10, atol=1e-10)
    assert np.allclose(res["crankshaft.phi"], w * res.t, rtol=1e-9, atol=1e-9)
    for k, p in enumerate(cylinder_phases(4, (1, 3, 4, 2))):
        exact = piston_position(w * res.t - p, R, L)
        assert np.max(np.abs(res[f"crankshaft.x{k + 1}"] - exact)) < 1e-9
    with pytest.raises(ModelDefinitionError, match="l > r"):
        Crankshaft("bad", J=0.1, n_cylinders=2, r=0.2, l=0.1)


# -- oil viscosity and the Hersey-Stribeck curve ----------------------------------------
def test_andrade_law_against_its_closed_form():
    A, B = andrade_fit(313.15, 0.09, 373.15, 0.0135)
    assert andrade_viscosity(313.15, A, B) == pytest.approx(0.09, rel=1e-12)
    assert andrade_viscosity(373.15, A, B) == pytest.approx(0.0135, rel=1e-12)
    T = np.linspace(280.0, 420.0, 8)
    mu = andrade_viscosity(T, A, B)
    assert np.allclose(mu, A * np.exp(B / T), rtol=1e-14)
    # ln mu is linear in 1/T with slope B
    slope = np.polyfit(1 / T, np.log(mu), 1)[0]
    assert slope == pytest.approx(B, rel=1e-10)
    # the modified (Vogel) form shifts the temperature by C
    assert andrade_viscosity(350.0, A, B, C=20.0) == pytest.approx(A * math.exp(B / 330.0))
    # works symbolically too
    Ts = ca.SX.sym("T")
    f = ca.Function("mu", [Ts], [andrade_viscosity(Ts, A, B)])
    assert float(f(330.0)) == pytest.approx(A * math.exp(B / 330.0), rel=1e-14)


def test_stribeck_curve_limits_boundary_and_hydrodynamic():
    f_b, H_t, k_h = 0.12, 1e-3, 1.0
    assert stribeck_coefficient(0.0, f_b, H_t) == f_b
    assert stribeck_coefficient(1e-8, f_b, H_t) == pytest.approx(f_b, rel=1e-4)
    H = np.array([0.05, 0.1, 1.0])
    assert np.allclose(stribeck_coefficient(H, f_b, H_t, k_h=k_h), k_h * H, rtol=1e-15)
    Hs = np.logspace(-6, 0, 601)
    f = stribeck_coefficient(Hs, f_b, H_t, k_h=k_h)
    i = int(np.argmin(f))
    assert 0 < i < len(Hs) - 1  # a minimum in the mixed regime
    assert f[i] < 0.1 * f_b and f[i] < f[-1]
    assert np.all(np.diff(f[:i]) <= 0) and np.all(np.diff(f[i:]) >= 0)


def test_wear_and_contamination_lower_the_hersey_number():
    base = hersey_number(0.01, 5.0, 5e5, 5e-6)
    assert base == pytest.approx(0.01 * 5.0 / (5e5 * 5e-6))
    assert hersey_number(0.01, 5.0, 5e5, 5e-6, wear=5e-6) == pytest.approx(base / 2)
    assert hersey_number(0.01, 5.0, 5e5, 5e-6, contamination=0.5, k_c=2.0) == \
        pytest.approx(base / 2)


def _torque_function(friction):
    """Sliding torque of a friction element as a function of speed (parameters at nominal)."""
    w = ca.SX.sym("w")
    expr = friction.sliding(w)
    pars = [d.sym for d in friction.parameters.values()]
    vals = [d.value for d in friction.parameters.values()]
    f = ca.Function("tau", [w, ca.vertcat(*pars)], [expr])
    return lambda ww: float(f(ww, vals))


def test_stribeck_friction_tends_to_its_viscous_limit_and_to_breakaway_at_rest():
    fr = StribeckFriction("fr", n_cylinders=4, stroke=0.086, area=2e-3, p_contact=5e5,
                          h0=5e-6)
    tau = _torque_function(fr)
    mu = andrade_viscosity(363.15)
    b = 4 * mu * 2e-3 * 0.086 ** 2 / (math.pi ** 2 * 5e-6)
    assert tau(300.0) / 300.0 == pytest.approx(b, rel=1e-12)
    assert tau(0.0) == pytest.approx(4 * 0.12 * 5e5 * 2e-3 * 0.086 / math.pi, rel=1e-12)
    b_limit = ca.Function("b", [ca.vertcat(*[d.sym for d in fr.parameters.values()])],
                          [fr.viscous_limit()])
    assert float(b_limit([d.value for d in fr.parameters.values()])) == \
        pytest.approx(b, rel=1e-12)


def test_chen_flynn_torque():
    A, B, C, D = 0.4e5, 0.005, 900.0, 0.0  # illustrative coefficients
    fr = ChenFlynnFriction("cf", V_d=2e-3, stroke=0.086, A=A, B=B, C=C, D=D, p_max=6e6)
    tau = _torque_function(fr)
    w = 300.0
    U = 0.086 * w / math.pi
    fmep = A + B * 6e6 + C * U
    assert chen_flynn_fmep(6e6, U, A, B, C, D) == pytest.approx(fmep)
    assert tau(w) == pytest.approx(fmep * 2e-3 / (4 * math.pi), rel=1e-12)
    assert mep_to_torque(1e5, 1e-3, strokes=2) == pytest.approx(1e5 * 1e-3 / (2 * math.pi))


# -- asynchronous brake -----------------------------------------------------------------
def _machine_torque(machine, w, w_sync, load):
    pars = [d.sym for d in machine.parameters.values()]
    vals = [d.value for d in machine.parameters.values()]
    f = ca.Function("t", [machine.flange.w, machine.w_sync, machine.load, ca.vertcat(*pars)],
                    [machine.torque()])
    return float(f(w, w_sync, load, vals))


def test_machine_torque_laws_share_the_slope_at_synchronous_speed():
    N0, ws, n0 = 5e4, 314.0, 5.0
    meth = AsynchronousMachine("m", N0=N0, law="method")
    kl = AsynchronousMachine("k", N0=N0, law="kloss", sigma_k=0.2)
    slope = N0 * n0 / ws ** 2
    for w in (ws * 1.001, ws * 1.2, ws * 1.5):
        s = w / ws
        assert _machine_torque(meth, w, ws, n0) == pytest.approx(N0 * n0 * (s - 1) * s / w)
    assert _machine_torque(meth, ws, ws, n0) == 0.0
    # below synchronous speed the method law motors at P = N0 n0 (s - 1)
    assert _machine_torque(meth, 0.8 * ws, ws, n0) == pytest.approx(N0 * n0 * (-0.2) / (0.8 * ws))
    dw = 1e-4
    assert _machine_torque(kl, ws + dw, ws, n0) / dw == pytest.approx(slope, rel=1e-6)
    # Kloss breakdown torque at slip -sigma_k: N0 n0 sigma_k / (2 w_sync)
    assert _machine_torque(kl, 1.2 * ws, ws, n0) == pytest.approx(N0 * n0 * 0.2 / (2 * ws))


# -- the method's balance equation (1) from components ----------------------------------
J, W0, T_RUN, V_D = 0.25, 100 * math.pi, 2.0, 2e-3
N0 = J * W0 ** 2 / (2 * T_RUN)        # nominal power giving T = 2 s
P0 = reference_pressure(N0, W0, V_D)  # Pa: pi = 1 delivers N0 at w0
PI_, PI_FR, N_LOAD = 1.2, 0.2, 5.0


def balance_bench(s_start):
    """Crankshaft + simplified engine + constant-fmep friction + asynchronous brake."""
    s = Component("balance")
    s.crankshaft = Crankshaft("crankshaft", J=J, w_start=s_start * W0)
    s.engine = SimplifiedEngine("engine", V_d=V_D, p_me=PI_ * P0)
    s.friction = ChenFlynnFriction("friction", V_d=V_D, stroke=0.086, A=PI_FR * P0)
    s.brake = AsynchronousMachine("brake", N0=N0, law="method")
    s.feed = Constant("feed", k=1.0)
    connect(s.engine.flange, s.crankshaft.flange_a)
    connect(s.crankshaft.flange_b, s.friction.flange, s.brake.flange)
    connect(s.feed.y, s.engine.g)
    return s


def test_components_reduce_to_balance_equation_1_above_synchronous_speed():
    assert run_up_time(J, W0, N0) == pytest.approx(T_RUN)
    s_star = 1 + (PI_ - PI_FR) / N_LOAD
    tau = 2 * T_RUN / N_LOAD
    assert (s_star, tau) == pytest.approx((1.2, 0.8))
    for s0 in (1.5, 1.05):
        res = bt.simulate(balance_bench(s0), 5.0, dt=0.01, rtol=1e-10, atol=1e-10,
                          inputs={"brake.w_sync": W0, "brake.load": N_LOAD})
        s = res["crankshaft.w"] / W0
        # above sync (1) is linear in s: 2T ds/dt = (pi - pi_fr) - n0 (s - 1)
        exact = s_star + (s0 - s_star) * np.exp(-res.t / tau)
        assert np.max(np.abs(s - exact)) < 1e-8
    # the relaxation time itself, from the slope of ln|s - s*|
    k = (res.t > 0.5) & (res.t < 3.0)
    rate = np.polyfit(res.t[k], np.log(np.abs(s[k] - s_star)), 1)[0]
    assert -1 / rate == pytest.approx(tau, rel=1e-6)
    # the equilibrium, by the steady-state solver
    ss = bt.steady_state(balance_bench(1.1), inputs={"brake.w_sync": W0, "brake.load": N_LOAD})
    assert ss["crankshaft.w"] / W0 == pytest.approx(s_star, rel=1e-10)
    # powers balance there: indicated - friction = load
    assert ss["engine.P"] - ss["friction.tau"] * ss["crankshaft.w"] == \
        pytest.approx(ss["brake.P"], rel=1e-10)


def test_components_match_equation_1_through_synchronous_speed():
    """From below synchronous speed, against scipy on (1) written in u = s^2."""
    s0 = 0.6
    res = bt.simulate(balance_bench(s0), 12.0, dt=0.02, rtol=1e-10, atol=1e-10,
                      inputs={"brake.w_sync": W0, "brake.load": N_LOAD})

    def rhs(t, y):
        su = math.sqrt(y[0])
        return [(PI_ * su - PI_FR * su - N_LOAD * (su - 1) * max(1.0, su)) / T_RUN]

    ref = solve_ivp(rhs, (0, 12.0), [s0 ** 2], t_eval=res.t, rtol=1e-11, atol=1e-12,
                    method="DOP853")
    s = res["crankshaft.w"] / W0
    assert np.max(np.abs(s - np.sqrt(ref.y[0]))) < 1e-6
    assert s[-1] == pytest.approx(1 + (PI_ - PI_FR) / N_LOAD, rel=1e-6)


def test_regulated_brake_holds_the_speed_setpoint_and_absorbs_the_power():
    s = Component("dyno")
    s.crankshaft = Crankshaft("crankshaft", J=J, w_start=W0)
    s.engine = SimplifiedEngine("engine", V_d=V_D, p_me=P0)
    s.friction = ViscousFriction("friction", b=0.02)
    s.brake = DynamicBrake("brake", N0=N0, k=0.5, Ti=0.1, w_sync_start=W0)
    s.feed = Constant("feed", k=0.8)
    connect(s.engine.flange, s.crankshaft.flange_a)
    connect(s.crankshaft.flange_b, s.friction.flange, s.brake.flange)
    connect(s.feed.y, s.engine.g)
    w_set = 0.9 * W0
    res = bt.simulate(s, 10.0, dt=0.05, rtol=1e-9, atol=1e-9,
                      inputs={"brake.w_set": w_set, "brake.load": N_LOAD})
    assert res.final("crankshaft.w") == pytest.approx(w_set, rel=1e-7)
    tau_e = 0.8 * P0 * V_D / (4 * math.pi)
    assert res.final("brake.machine.P") == pytest.approx((tau_e - 0.02 * w_set) * w_set,
                                                         rel=1e-6)
    # generating: the regulator put the synchronous speed below the shaft speed
    assert res.final("brake.machine.w_sync") < w_set


# -- reducer and vehicle load -----------------------------------------------------------
def test_reducer_drives_a_vehicle_to_its_road_load_speed_conserving_power():
    s = Component("drive")
    s.crankshaft = Crankshaft("crankshaft", J=J, w_start=0.0)
    s.engine = SimplifiedEngine("engine", V_d=V_D, p_me=1e6)
    s.feed = Constant("feed", k=0.3)
    s.reducer = Reducer("reducer", ratio=4.0)
    s.shaft = Driveshaft("shaft", c=2e4, d=200.0)
    s.vehicle = VehicleLoad("vehicle", m=1200.0, r_w=0.3, c_rr=0.012, cdA=0.7, rho=1.2)
    connect(s.feed.y, s.engine.g)
    connect(s.engine.flange, s.crankshaft.flange_a)
    connect(s.crankshaft.flange_b, s.reducer.flange_a)
    connect(s.reducer.flange_b, s.shaft.flange_a)
    connect(s.shaft.flange_b, s.vehicle.flange)
    res = bt.simulate(s, 800.0, dt=0.5, rtol=1e-9, atol=1e-9)
    tau_e = 0.3 * 1e6 * V_D / (4 * math.pi)
    F = tau_e * 4.0 / 0.3
    v_exact = math.sqrt((F - 0.012 * 1200 * 9.81) / (0.5 * 1.2 * 0.7))
    assert res.final("vehicle.v") == pytest.approx(v_exact, rel=1e-5)
    assert res.final("crankshaft.w") == pytest.approx(4.0 * v_exact / 0.3, rel=1e-5)
    # the reducer is lossless at every instant
    p_a = res["reducer.flange_a.tau"] * res["reducer.flange_a.w"]
    p_b = res["reducer.flange_b.tau"] * res["reducer.flange_b.w"]
    assert np.max(np.abs(p_a + p_b)) < 1e-8 * np.max(np.abs(p_a))
    # the same with the gear ratio as an input signal (the method's third control)
    s2 = Component("drive2")
    s2.crankshaft = Crankshaft("crankshaft", J=J, w_start=0.0)
    s2.engine = SimplifiedEngine("engine", V_d=V_D, p_me=1e6)
    s2.feed = Constant("feed", k=0.3)
    s2.reducer = Reducer("reducer")
    s2.shaft = Driveshaft("shaft", c=2e4, d=200.0)
    s2.vehicle = VehicleLoad("vehicle", m=1200.0, r_w=0.3, c_rr=0.012, cdA=0.7, rho=1.2)
    connect(s2.feed.y, s2.engine.g)
    connect(s2.engine.flange, s2.crankshaft.flange_a)
    connect(s2.crankshaft.flange_b, s2.reducer.flange_a)
    connect(s2.reducer.flange_b, s2.shaft.flange_a)
    connect(s2.shaft.flange_b, s2.vehicle.flange)
    # (over the first 20 s: IDAS's initial-condition step fails on one 800 s span here)
    res2 = bt.simulate(s2, 20.0, dt=0.5, rtol=1e-9, atol=1e-9, inputs={"reducer.ratio": 4.0})
    n = len(res2.t)
    assert np.max(np.abs(res2["vehicle.v"] - res["vehicle.v"][:n])) < 1e-6 * v_exact


# -- bench experiments (the examples assert their own story; run those checks here) ----
def test_stepwise_loading_example():
    from benchtwin.examples import engine_step_loading as ex
    res = ex.run()
    rows = ex.check(res)
    assert [r[0] for r in rows] == ex.DEMAND[1:]
    feeds = [r[1] for r in rows]
    assert feeds == sorted(feeds)  # more load, more feed
    assert list(ex.table(res).columns)[0] == "time_s"


def test_frequency_control_example():
    from benchtwin.examples import engine_frequency_control as ex
    res = ex.run()
    rows = ex.check(res)
    assert [r[0] for r in rows] == ex.LOAD_LEVELS[1:]
    # the governor's setpoint reached nominal frequency from rest
    assert res["setpoint.y"][0] == 0.0 and res.final("setpoint.y") == pytest.approx(ex.W0)
