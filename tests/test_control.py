"""Regulators and signal blocks against closed forms."""

import numpy as np
import pytest

import benchtwin as bt
from benchtwin import Component, connect
from benchtwin.errors import ModelDefinitionError
from benchtwin.library.control import (PI, PID, Add, Constant, FirstOrder, Gain, Limiter, Ramp,
                                       Step, TimeTable)

TOL = dict(rtol=1e-10, atol=1e-10)


def open_loop(regulator):
    """The regulator alone; its setpoint and measurement become external inputs."""
    s = Component("open")
    s.reg = regulator
    return s


def test_integrator_winds_up_without_and_tracks_the_limit_with_anti_windup():
    # e = 1, k = 0.5, Ti = 1: unlimited output 0.5 + x_i hits y_max = 1 at t = 1
    s = open_loop(PI("reg", k=0.5, Ti=1.0, y_min=-1.0, y_max=1.0, Tt=2.0))
    inputs = {"reg.u_s": 1.0, "reg.u_m": 0.0}
    on = bt.simulate(s, 10.0, dt=0.05, inputs=inputs, **TOL)
    off = bt.simulate(s, 10.0, dt=0.05, inputs=inputs, params={"reg.aw": 0.0}, **TOL)
    t = on.t
    # without anti-windup the integral grows as k e t / Ti for ever
    assert np.allclose(off["reg.x_i"], 0.5 * t, atol=1e-9)
    # with it: der(x) = k e / Ti + (y_max - k e - x) / Tt, so after t = 1
    # x -> 1.5 with time constant Tt = 2 s
    exact = np.where(t <= 1.0, 0.5 * t, 1.5 - np.exp(-(t - 1.0) / 2.0))
    assert np.max(np.abs(on["reg.x_i"] - exact)) < 1e-7
    assert np.all(on["reg.y"] <= 1.0) and on.final("reg.y") == 1.0


def saturating_loop():
    """PI (output in [0, 1]) on a first-order plant; the setpoint 2 is out of reach until 10 s."""
    s = Component("loop")
    s.setpoint = TimeTable("setpoint", times=[0.0, 10.0], values=[2.0, 0.5])
    s.reg = PI("reg", k=1.0, Ti=1.0, y_min=0.0, y_max=1.0)
    s.plant = FirstOrder("plant", T=1.0)
    connect(s.setpoint.y, s.reg.u_s)
    connect(s.plant.y, s.reg.u_m)
    connect(s.reg.y, s.plant.u)
    return s


def recovery_time(res, target=0.5, band=0.02, t_switch=10.0):
    """Time after the switch until the plant stays within ``band`` of ``target``."""
    outside = np.nonzero(np.abs(res["plant.y"] - target) > band * target)[0]
    return res.t[outside[-1] + 1] - t_switch


def test_anti_windup_shortens_the_recovery_after_saturation():
    s = saturating_loop()
    on = bt.simulate(s, 40.0, dt=0.01, **TOL)
    off = bt.simulate(s, 40.0, dt=0.01, params={"reg.aw": 0.0}, **TOL)
    # while out of reach the output is pinned at 1 and the plant tends to 1
    sat = (on.t > 0.5) & (on.t < 10.0)
    assert np.all(on["reg.y"][sat] == 1.0) and np.all(off["reg.y"][sat] == 1.0)
    # the wound-up integral: x_i(10) = integral of e = integral (2 - (1 - e^-t)) dt
    wound = 10.0 + (1 - np.exp(-10.0))
    assert off["reg.x_i"][on.t == 10.0][0] == pytest.approx(wound, rel=1e-6)
    assert on["reg.x_i"].max() < 1.0 + 1e-9  # stays at the limit, never beyond
    t_on, t_off = recovery_time(on), recovery_time(off)
    assert t_on < 0.5 * t_off, (t_on, t_off)
    # both settle on the reachable setpoint in the end (integral action)
    assert on.final("plant.y") == pytest.approx(0.5, rel=1e-6)
    assert off.final("plant.y") == pytest.approx(0.5, rel=1e-3)


def test_pid_derivative_acts_on_the_filtered_measurement():
    k, Ti, Td, Nd, a = 2.0, 50.0, 0.5, 10.0, 3.0
    s = Component("d")
    s.reg = PID("reg", k=k, Ti=Ti, Td=Td, Nd=Nd, y_min=-1e6, y_max=1e6)
    s.sp = Constant("sp", k=0.0)
    s.meas = Ramp("meas", height=a * 10.0, duration=10.0)
    connect(s.sp.y, s.reg.u_s)
    connect(s.meas.y, s.reg.u_m)
    res = bt.simulate(s, 2.0, dt=0.01, **TOL)
    t, tf = res.t, Td / Nd
    exact = -k * a * t - k * a * t ** 2 / (2 * Ti) - k * Td * a * (1 - np.exp(-t / tf))
    assert np.max(np.abs(res["reg.y"] - exact)) < 1e-7


def test_step_switches_at_its_time_off_the_output_grid():
    s = Component("lag")
    s.step = Step("step", height=2.0, offset=0.5, start_time=0.333)
    s.lag = FirstOrder("lag", T=0.2, y_start=0.5)
    connect(s.step.y, s.lag.u)
    res = bt.simulate(s, 2.0, dt=0.1, **TOL)
    assert [e[0] for e in res.events] == [pytest.approx(0.333, abs=1e-9)]
    exact = np.where(res.t < 0.333, 0.5, 0.5 + 2.0 * (1 - np.exp(-(res.t - 0.333) / 0.2)))
    assert np.max(np.abs(res["lag.y"] - exact)) < 1e-8


def test_sources_and_static_blocks():
    s = Component("blocks")
    s.zoh = TimeTable("zoh", times=[0.0, 1.3, 2.7], values=[1.0, 5.0, -2.0])
    s.lin = TimeTable("lin", times=[0.0, 1.0, 3.0], values=[0.0, 2.0, 0.0], kind="linear")
    s.ramp = Ramp("ramp", height=3.0, duration=2.0, offset=1.0, start_time=1.0)
    s.gain = Gain("gain", k=-2.0)
    s.add = Add("add", weights=(1.0, -1.0))
    s.lim = Limiter("lim", y_min=-1.0, y_max=2.0)
    connect(s.zoh.y, s.gain.u, s.add.u1)
    connect(s.lin.y, s.add.u2)
    connect(s.add.y, s.lim.u)
    # the integrator needs a state: a lag on a constant, 1 - exp(-t)
    s.one = Constant("one", k=1.0)
    s.lag = FirstOrder("lag", T=1.0)
    connect(s.one.y, s.lag.u)
    res = bt.simulate(s, 4.0, dt=0.1, **TOL)
    t = res.t
    zoh = np.where(t < 1.3, 1.0, np.where(t < 2.7, 5.0, -2.0))
    lin = np.interp(t, [0.0, 1.0, 3.0], [0.0, 2.0, 0.0])
    ramp = 1.0 + 3.0 * np.clip((t - 1.0) / 2.0, 0.0, 1.0)
    switches = [e[0] for e in res.events]
    assert switches == [pytest.approx(1.3, abs=1e-9), pytest.approx(2.7, abs=1e-9)]
    assert np.allclose(res["zoh.y"], zoh) and np.allclose(res["lin.y"], lin, atol=1e-12)
    assert np.allclose(res["ramp.y"], ramp, atol=1e-12)
    assert np.allclose(res["gain.y"], -2.0 * zoh)
    assert np.allclose(res["lim.y"], np.clip(zoh - lin, -1.0, 2.0), atol=1e-12)
    assert np.allclose(res["lag.y"], 1 - np.exp(-t), atol=1e-9)


def test_bad_block_definitions_are_named():
    with pytest.raises(ModelDefinitionError, match="feed: y_min"):
        PID("feed", k=1.0, Ti=1.0, y_min=1.0, y_max=0.0)
    with pytest.raises(ModelDefinitionError, match="feed: the gain k"):
        PI("feed", k=0.0, Ti=1.0, y_min=0.0, y_max=1.0)
    with pytest.raises(ModelDefinitionError, match="load: times must increase"):
        TimeTable("load", times=[0.0, 2.0, 1.0], values=[0.0, 1.0, 2.0])
    with pytest.raises(bt.errors.ParameterRangeError, match="Ti"):
        PI("feed", k=1.0, Ti=-1.0, y_min=0.0, y_max=1.0)
