"""Event loop and input handling against closed forms."""

import numpy as np
import pytest

import benchtwin as bt
from benchtwin import Component, der
from benchtwin.errors import InputError, SimulationError
from benchtwin.library.thermal import FixedTemperature, HeatCapacitor, PrescribedHeatFlow, ThermalConductor
from models import FiniteEscape


class BouncingBall(Component):
    """Free fall with a restitution coefficient e at each impact (h = 0, falling)."""

    def __init__(self, name, e=0.8, h0=1.0):
        super().__init__(name)
        self.e = self.parameter("e", e, min=0, max=1)
        self.h = self.variable("h", start=h0, unit="m")
        self.v = self.variable("v", start=0.0, unit="m/s")
        self.bounces = self.discrete("bounces", 0.0)
        self.event(self.h, direction=-1, reinit={self.v: -self.e * self.v},
                   update={self.bounces: self.bounces + 1}, label="impact")

    def equations(self):
        return [der(self.h) == self.v, der(self.v) == -9.81]


def test_bouncing_ball_impact_times():
    s = Component("ball_sys")
    s.ball = BouncingBall("ball", e=0.8, h0=1.0)
    res = bt.simulate(s, 2.5, dt=0.01, rtol=1e-10, atol=1e-12)
    g, e = 9.81, 0.8
    t1 = np.sqrt(2 * 1.0 / g)
    v1 = g * t1
    expected = [t1]
    v = v1
    while expected[-1] + 2 * e * v / g < 2.5:
        expected.append(expected[-1] + 2 * e * v / g)
        v *= e
    times = [t for t, origin, label in res.events]
    assert len(times) == len(expected)
    assert np.allclose(times, expected, atol=1e-7)
    assert res["ball.bounces"][-1] == len(expected)
    assert np.min(res["ball.h"]) > -1e-6


def test_event_conditions_are_scanned_in_one_call_per_span_not_per_output_point(monkeypatch):
    from benchtwin.solver.simulate import SCAN_POINTS, Simulator
    calls = {"point": 0, "mapped": 0}
    point, mapped = Simulator._g, Simulator._g_columns

    def counted_point(self, *a):
        calls["point"] += 1
        return point(self, *a)

    def counted_mapped(self, *a):
        calls["mapped"] += 1
        return mapped(self, *a)

    monkeypatch.setattr(Simulator, "_g", counted_point)
    monkeypatch.setattr(Simulator, "_g_columns", counted_mapped)
    s = Component("ball_sys")
    s.ball = BouncingBall("ball", e=0.8, h0=1.0)
    res = bt.simulate(s, 2.5, dt=1e-3, rtol=1e-10, atol=1e-12)
    n_events = len(res.events)
    assert n_events == 4 and len(res.t) == 2501  # impacts at 0.45, 1.17, 1.75 and 2.21 s
    # each span between events (and the last) scanned by mapped calls of SCAN_POINTS
    # points, up to its first crossing; the point-wise calls are the root finder's, a few
    # dozen per impact, not one per point
    per_span = -(-len(res.t) // SCAN_POINTS)
    assert n_events + 1 <= calls["mapped"] <= (n_events + 1) * per_span
    assert calls["point"] < 60 * n_events < len(res.t)
    t1 = np.sqrt(2 * 1.0 / 9.81)
    assert res.events[0][0] == pytest.approx(t1, abs=1e-7)


@pytest.mark.parametrize("chunk", [1, 2, 3])
def test_event_scan_in_small_chunks_finds_the_same_events(monkeypatch, chunk):
    import sys
    simulate_module = sys.modules["benchtwin.solver.simulate"]  # the name is a function too

    def impacts():
        s = Component("ball_sys")
        s.ball = BouncingBall("ball", e=0.8, h0=1.0)
        res = bt.simulate(s, 2.5, dt=1e-2, rtol=1e-10, atol=1e-12)
        return [t for t, _, _ in res.events], res["ball.h"]

    whole, h_whole = impacts()
    # a few points a call: crossings fall on every position within a chunk and across
    # chunk boundaries, and the last chunk is padded
    monkeypatch.setattr(simulate_module, "SCAN_POINTS", chunk)
    chunked, h_chunked = impacts()
    assert len(whole) == 4
    assert chunked == whole
    assert np.array_equal(h_chunked, h_whole)


class Sawtooth(Component):
    """``x' = 1/T`` from 0, reset to 0 when it reaches 1: an event every ``T`` s."""

    def __init__(self, name, period=0.1):
        super().__init__(name)
        self.T = self.parameter("T", period, unit="s", min=1e-6)
        self.x = self.variable("x", start=0.0)
        self.event(self.x - 1.0, direction=1, reinit={self.x: 0.0}, label="reset")

    def equations(self):
        return [der(self.x) == 1.0 / self.T]


def test_periodic_events_cost_a_run_linear_in_its_length(monkeypatch):
    from benchtwin.solver.simulate import Simulator
    integrated = []
    real = Simulator._integrate

    def counted(self, pts, *a, **kw):
        integrated.append(len(pts) - 1)
        return real(self, pts, *a, **kw)

    monkeypatch.setattr(Simulator, "_integrate", counted)
    s = Component("saw_sys")
    s.saw = Sawtooth("saw", period=0.1)
    res = bt.simulate(s, 10.0, dt=1e-3, rtol=1e-10, atol=1e-12)
    times = np.array([t for t, _, _ in res.events])
    assert len(times) == 99  # every 0.1 s; the 100th falls on t_end, past the last interval
    assert np.allclose(times, 0.1 * np.arange(1, 100), atol=1e-8)
    assert np.max(res["saw.x"]) <= 1.0 + 1e-6
    # the points integrated, the root finder's short spans included: a few times the grid.
    # With every piece running to the end of the span, each reset integrated the rest of
    # the run again: about 50 times the grid here
    assert sum(integrated) < 5 * len(res.t)


class Heater(Component):
    """Thermostat with hysteresis: heating on below 340 K, off above 350 K."""

    def __init__(self, name):
        super().__init__(name)
        self.port = self.port("port", bt.THERMAL)
        self.on = self.discrete("on", 1.0)
        self.P = self.parameter("P", 500.0, unit="W")
        self.event(self.port.T - 350.0, direction=+1, update={self.on: 0.0}, label="off")
        self.event(340.0 - self.port.T, direction=+1, update={self.on: 1.0}, label="on")

    def equations(self):
        return [self.port.Q_flow == -self.on * self.P]


def thermostat_run():
    """A 1000 J/K mass heated by 500 W between 340 and 350 K, losing 5 W/K to 300 K,
    over 2000 s."""
    s = Component("room")
    s.mass = HeatCapacitor("mass", C=1000.0, T_start=300.0)
    s.loss = ThermalConductor("loss", G=5.0)
    s.amb = FixedTemperature("amb", T=300.0)
    s.heater = Heater("heater")
    bt.connect(s.mass.port, s.loss.port_a, s.heater.port)
    bt.connect(s.loss.port_b, s.amb.port)
    return bt.simulate(s, 2000.0, dt=5.0, rtol=1e-10, atol=1e-10)


def test_thermostat_hysteresis_switches_at_thresholds():
    res = thermostat_run()
    labels = [lab for _, _, lab in res.events]
    assert labels[:4] == ["off", "on", "off", "on"]
    # first switch-off: T(t) = 300 + 100 (1 - exp(-t G/C)) reaches 350 K at t = ln(2) C/G
    assert res.events[0][0] == pytest.approx(np.log(2) * 1000 / 5, rel=1e-7)
    # cooling from 350 to 340 with heater off: t = C/G ln(50/40)
    assert res.events[1][0] - res.events[0][0] == pytest.approx(200 * np.log(50 / 40), rel=1e-7)
    T = res["mass.T"]
    assert T.max() < 350 + 1e-6 and T[res.t > 200].min() > 340 - 1e-6


def test_events_are_located_in_about_five_integrations_each(monkeypatch):
    """The locator closes its bracket on the 1e-10 s tolerance once the secant puts the
    crossing inside it, and reuses the state it integrated last: 5.0 integrations an
    event on the thermostat, 6.4 before (a thousandth of the bracket a step, then the
    state at the crossing integrated once more)."""
    from benchtwin.solver.simulate import Simulator
    counts = {"locating": False, "integrations": 0}
    integrate, locate = Simulator._integrate, Simulator._locate

    def counted_integrate(self, *a, **k):
        counts["integrations"] += counts["locating"]
        return integrate(self, *a, **k)

    def counted_locate(self, *a, **k):
        counts["locating"] = True
        try:
            return locate(self, *a, **k)
        finally:
            counts["locating"] = False

    monkeypatch.setattr(Simulator, "_integrate", counted_integrate)
    monkeypatch.setattr(Simulator, "_locate", counted_locate)
    res = thermostat_run()
    assert len(res.events) > 40
    assert counts["integrations"] / len(res.events) < 5.5
    # the first switch to 1e-8 of its closed form, as the thermostat test has it to 1e-7
    assert res.events[0][0] == pytest.approx(np.log(2) * 1000 / 5, rel=1e-8)


def heated_mass():
    s = Component("heated")
    s.mass = HeatCapacitor("mass", C=100.0, T_start=300.0)
    s.loss = ThermalConductor("loss", G=10.0)
    s.amb = FixedTemperature("amb", T=300.0)
    s.heat = PrescribedHeatFlow("heat")
    bt.connect(s.mass.port, s.loss.port_a, s.heat.port)
    bt.connect(s.loss.port_b, s.amb.port)
    return s


def test_an_event_at_the_last_output_point_leaves_it_right_continuous():
    # a table switching exactly at t_end: the last row once held zeros
    from benchtwin.library.control import TimeTable
    s = heated_mass()
    s.table = TimeTable("table", times=[0.0, 20.0], values=[1000.0, 3000.0], unit="W")
    bt.connect(s.table.y, s.heat.Q_flow)
    short = bt.simulate(s, 20.0, dt=5.0, rtol=1e-10, atol=1e-10)
    longer = bt.simulate(s, 30.0, dt=5.0, rtol=1e-10, atol=1e-10)
    assert [label for _, _, label in short.events] == ["table switch"]
    # the state is continuous; the heat flow is the one after the switch, as inside a run
    assert short.final("mass.T") == pytest.approx(300 + 100 * (1 - np.exp(-2.0)), rel=1e-9)
    assert short.final("mass.T") == pytest.approx(longer["mass.T"][4], rel=1e-12)
    assert short.final("heat.port.Q_flow") == pytest.approx(-3000.0)
    assert short.final("loss.Q_flow") == pytest.approx(longer["loss.Q_flow"][4], rel=1e-9)


@pytest.mark.parametrize("t_switch", [2.0, 2.3])  # on an output point and between two
def test_two_tables_switching_at_one_time_both_switch(t_switch):
    # the second event's condition was already at zero when the first had been applied,
    # so it was never seen to cross: its table kept its old value for the rest of the run
    from benchtwin.library.control import Add, TimeTable
    s = heated_mass()
    s.base = TimeTable("base", times=[0.0, t_switch], values=[1000.0, 2000.0], unit="W")
    s.extra = TimeTable("extra", times=[0.0, t_switch], values=[0.0, 500.0], unit="W")
    s.sum = Add("sum", unit="W")
    bt.connect(s.base.y, s.sum.u1)
    bt.connect(s.extra.y, s.sum.u2)
    bt.connect(s.sum.y, s.heat.Q_flow)
    res = bt.simulate(s, 5.0, dt=0.5, rtol=1e-10, atol=1e-10)
    assert sorted(origin for _, origin, _ in res.events) == ["base", "extra"]
    assert all(t == pytest.approx(t_switch) for t, _, _ in res.events)
    # C dT/dt = Q - G (T - 300): 1000 W, then 2500 W from the switch
    tau = 100.0 / 10.0
    T_switch = 300 + 100 * (1 - np.exp(-t_switch / tau))
    T_end = 300 + 250 + (T_switch - 550) * np.exp(-(5.0 - t_switch) / tau)
    assert res.final("mass.T") == pytest.approx(T_end, rel=1e-9)


@pytest.mark.parametrize("t0", [2.0, 3.5, 7.0])
def test_a_run_from_a_later_start_sees_the_switches_already_due(t0):
    # a table switching at 2 and 6 s and a step at 2 s, run from t0 (bench data with their
    # own clock): the switches before t0 once never happened, as nothing crossed
    from benchtwin.library.control import Add, Step, TimeTable
    s = heated_mass()
    s.schedule = TimeTable("schedule", times=[0.0, 2.0, 6.0], values=[100.0, 200.0, 400.0],
                           unit="W")
    s.step = Step("step", height=1000.0, start_time=2.0, unit="W")
    s.sum = Add("sum", unit="W")
    bt.connect(s.schedule.y, s.sum.u1)
    bt.connect(s.step.y, s.sum.u2)
    bt.connect(s.sum.y, s.heat.Q_flow)
    res = bt.simulate(s, t0 + 4.0, t0=t0, dt=0.5, rtol=1e-10, atol=1e-10)
    expected = np.where(res.t < 6.0, 200.0, 400.0) + 1000.0
    np.testing.assert_allclose(res["sum.y"], expected)
    # the switches due at t0 are recorded at t0; the one at 6 s, if ahead, at 6 s
    times = [t for t, _, _ in res.events]
    assert times == [t0] * (2 + (t0 >= 6.0)) + ([6.0] if t0 < 6.0 <= t0 + 4.0 else [])



class SwitchAt(Component):
    """A heater switched by a time event of either direction (``event()``'s default):
    ``on`` goes to 1 at ``t_on`` (from below) and back to 0 at ``t_off``."""

    def __init__(self, name, t_on, t_off):
        super().__init__(name)
        self.y = self.output("y", unit="W")
        self.on = self.discrete("on", 0.0)
        self.event(bt.time - t_on, update={self.on: 1.0}, label="on")
        self.event(t_off - bt.time, update={self.on: 0.0}, label="off")

    def equations(self):
        return [self.y == 1000.0 * self.on]


@pytest.mark.parametrize("t0, on_at_start", [(0.0, False), (3.0, True), (8.0, False)])
def test_a_later_start_catches_up_time_events_of_either_direction(t0, on_at_start):
    # on at 2 s, off at 6 s, both declared without a direction: a run from t0 = 3 once
    # started with the heater off and never switched it on
    s = heated_mass()
    s.switch = SwitchAt("switch", t_on=2.0, t_off=6.0)
    bt.connect(s.switch.y, s.heat.Q_flow)
    res = bt.simulate(s, t0 + 6.0, t0=t0, dt=0.5, rtol=1e-10, atol=1e-10)
    expected = np.where((res.t >= 2.0) & (res.t < 6.0), 1000.0, 0.0)
    np.testing.assert_allclose(res["switch.y"], expected)
    assert (res["switch.y"][0] > 0) == on_at_start
    labels = [label for _, _, label in res.events]
    if t0 == 0.0:
        assert [t for t, _, _ in res.events] == [2.0, 6.0] and labels == ["on", "off"]
    elif t0 == 3.0:
        assert res.events[0][0] == 3.0 and labels == ["on", "off"]
    else:  # both past at 8 s: caught up at t0, off again
        assert all(t == 8.0 for t, _, _ in res.events) and labels[-1] == "off"

def test_a_step_at_t0_zero_is_in_effect_without_an_event():
    from benchtwin.library.control import Step
    s = heated_mass()
    s.step = Step("step", height=500.0, start_time=0.0, unit="W")
    bt.connect(s.step.y, s.heat.Q_flow)
    res = bt.simulate(s, 1.0, dt=0.5)
    assert res.events == [] and np.all(res["step.y"] == 500.0)


def test_table_breakpoint_off_the_output_grid_is_honoured():
    s = heated_mass()
    t_step = 1.2345
    table = bt.Table([0.0, t_step], [0.0, 1000.0], kind="zoh")
    res = bt.simulate(s, 20.0, dt=1.0, inputs={"heat.Q_flow": table}, rtol=1e-11, atol=1e-11)
    tau = 10.0
    exact = np.where(res.t < t_step, 300.0, 300.0 + 100.0 * (1 - np.exp(-(res.t - t_step) / tau)))
    assert np.max(np.abs(res["mass.T"] - exact)) < 1e-6


def test_linear_table_and_callable_agree_with_ramp_solution():
    s = heated_mass()
    ramp = bt.Table([0.0, 10.0, 20.0], [0.0, 100.0, 200.0], kind="linear")
    r1 = bt.simulate(s, 20.0, dt=0.5, inputs={"heat.Q_flow": ramp}, rtol=1e-11, atol=1e-11)
    r2 = bt.simulate(s, 20.0, dt=0.5, inputs={"heat.Q_flow": lambda t: 10.0 * t},
                     rtol=1e-11, atol=1e-11)
    # C dT/dt = a t - G (T - 300): T - 300 = (a/G) (t - tau (1 - exp(-t/tau)))
    a, G, tau = 10.0, 10.0, 10.0
    exact = 300 + a / G * (r1.t - tau * (1 - np.exp(-r1.t / tau)))
    assert np.max(np.abs(r1["mass.T"] - exact)) < 1e-7
    assert np.max(np.abs(r2["mass.T"] - exact)) < 1e-7


def test_bad_inputs_are_named():
    s = heated_mass()
    with pytest.raises(InputError, match="no input named 'heat.Q'"):
        bt.simulate(s, 1.0, inputs={"heat.Q": 1.0})
    with pytest.raises(InputError, match="increase strictly"):
        bt.Table([0.0, 2.0, 1.0], [1.0, 2.0, 3.0])
    with pytest.raises(InputError, match="input 'heat.Q_flow' is nan"):
        bt.simulate(s, 1.0, inputs={"heat.Q_flow": float("nan")})
    with pytest.raises(InputError, match="input 'heat.Q_flow' must be a number"):
        bt.simulate(s, 1.0, inputs={"heat.Q_flow": "hot"})


def test_constant_inputs_of_any_numeric_type_are_the_same_run():
    # a constant needs no table (its own signal class): ints, numpy scalars and 0-d arrays
    # give the run a float gives; C dT/dt = Q - G (T - 300) settles at 300 + Q / G
    s = heated_mass()
    runs = [bt.simulate(s, 50.0, dt=5.0, inputs={"heat.Q_flow": q}, rtol=1e-10, atol=1e-10)
            for q in (500.0, 500, np.float32(500.0), np.array(500.0))]
    exact = 300.0 + 50.0 * (1 - np.exp(-runs[0].t / 10.0))
    for res in runs:
        assert np.max(np.abs(res["mass.T"] - exact)) < 1e-6
        assert np.all(res["heat.Q_flow"] == 500.0)


def test_integrator_failure_is_a_simulation_error_with_the_span():
    from benchtwin.errors import SimulationError
    s = Component("escape_sys")
    s.body = FiniteEscape("body")
    with pytest.raises(SimulationError) as info:
        bt.simulate(s, 2.0, dt=0.5)
    assert "between t = 0 s and 2 s" in str(info.value)
    # before the escape time the solution is the closed form
    res = bt.simulate(s, 0.9, dt=0.3, rtol=1e-10, atol=1e-12)
    assert np.allclose(res["body.x"], 1.0 / (1.0 - res.t), rtol=1e-7)



def test_a_failure_no_event_explains_is_reported_after_a_bounded_retry(monkeypatch):
    """A failed piece of a model with events is integrated again in shorter pieces (it
    may have run past an event into states the model cannot follow); where those fail
    again before any event, the model itself fails, and the run ends there."""
    from benchtwin.errors import SimulationError
    from benchtwin.library.control import Step
    from benchtwin.solver.simulate import Simulator
    calls = {"n": 0}
    integrate = Simulator._integrate

    def counted(self, *a, **k):
        calls["n"] += 1
        return integrate(self, *a, **k)

    monkeypatch.setattr(Simulator, "_integrate", counted)
    s = Component("escape_sys")
    s.body = FiniteEscape("body")
    s.step = Step("step", height=1.0, start_time=5.0)  # an event, never reached
    with pytest.raises(SimulationError) as info:
        bt.simulate(s, 2.0, dt=0.001)  # 2,000 output points
    # the escape at t = 1 s, in the last piece tried: an eighth of the first
    assert "between t = 0.75 s and 1 s" in str(info.value)
    assert calls["n"] == 5  # the whole run, then four eighths of it

def test_adams_method_integrates_an_ode_to_its_closed_form_and_refuses_a_dae():
    from benchtwin.solver import Simulator, build
    s = Component("escape_sys")
    s.body = FiniteEscape("body")
    sim = Simulator(build(s))
    bdf = sim.simulate(0.9, dt=0.3, rtol=1e-10, atol=1e-12)
    adams = sim.simulate(0.9, dt=0.3, rtol=1e-10, atol=1e-12, method="adams")
    assert np.allclose(adams["body.x"], 1.0 / (1.0 - adams.t), rtol=1e-7)
    assert adams.stats["wall_s"] > 0 and not np.array_equal(adams["body.x"], bdf["body.x"])
    with pytest.raises(InputError, match="bdf' or 'adams"):
        sim.simulate(0.9, method="rk4")
    # a DAE (a coolant circuit: flows and pressures are algebraic) goes to IDAS, BDF only
    from benchtwin.library.thermofluid import WATER_GLYCOL, ExpansionTank, Pipe, Pump
    d = Component("circuit")
    d.tank = ExpansionTank("tank", p=1.5e5)
    d.pump = Pump("pump", H0=10.0, n0=3000.0, kH=1e6, medium=WATER_GLYCOL)
    d.pipe = Pipe("pipe", V=1e-3, K=1e9, medium=WATER_GLYCOL)
    bt.connect(d.tank.port, d.pipe.port_b, d.pump.port_a)
    bt.connect(d.pump.port_b, d.pipe.port_a)
    c = build(d)
    assert c.nz > 0
    with pytest.raises(InputError, match="needs an ODE"):
        Simulator(c).simulate(10.0, inputs={"pump.n": 3000.0}, method="adams")


class ResetAt(Component):
    """``x' = 1`` from 0, reset to ``x_new`` at ``t_reset``: a time event with a reinit."""

    def __init__(self, name, t_reset, x_new):
        super().__init__(name)
        self.t_reset = self.parameter("t_reset", t_reset, unit="s")
        self.done = self.discrete("done", 0.0)
        self.x = self.variable("x", start=0.0)
        self.event((1 - self.done) * (bt.time - self.t_reset), direction=1,
                   update={self.done: 1.0}, reinit={self.x: x_new}, label="reset")

    def equations(self):
        return [der(self.x) == 1.0]


def test_a_time_event_due_before_t0_applies_its_reinit_too():
    s = Component("reset_sys")
    s.r = ResetAt("r", t_reset=1.0, x_new=10.0)
    res = bt.simulate(s, 4.0, t0=2.0, dt=0.5)
    # due at t0 = 2: x is reset to 10 there, then grows at 1 per second
    np.testing.assert_allclose(res["r.x"], 10.0 + (res.t - 2.0), atol=1e-9)
    assert [t for t, _, _ in res.events] == [2.0]


def _cascade(second_branch):
    """An RC charge whose voltage closes a relay (``h1``, at 5 V: t = RC ln 2) onto a
    branch built by ``second_branch(s)``, which adds the relay ``h1``."""
    from benchtwin import connect
    from benchtwin.library.electrical import (Capacitor, ConstantVoltage, Ground, Resistor,
                                              VoltageSensor)
    s = Component("cascade")
    s.g = Ground("g")
    s.src = ConstantVoltage("src", V=10.0)
    s.rc_r = Resistor("rc_r", R=1.0)
    s.c = Capacitor("c", C=1.0)
    connect(s.src.p, s.rc_r.p)
    connect(s.rc_r.n, s.c.p)
    connect(s.c.n, s.src.n, s.g.p)
    s.vs = VoltageSensor("vs")
    connect(s.vs.p, s.c.p)
    connect(s.vs.n, s.g.p)
    second_branch(s)
    connect(s.vs.v, s.h1.u)
    return s


def _diode_branch(s):
    from benchtwin import connect
    from benchtwin.library.control import Hysteresis
    from benchtwin.library.electrical import CurrentSensor, Diode, Resistor, Switch
    s.h1 = Hysteresis("h1", u_low=1.0, u_high=5.0, u_unit="V")
    s.sw, s.d, s.load, s.cs = Switch("sw"), Diode("d"), Resistor("load", R=1.0), CurrentSensor("cs")
    connect(s.h1.y, s.sw.control)
    connect(s.src.p, s.sw.p)
    connect(s.sw.n, s.cs.p)
    connect(s.cs.n, s.d.p)
    connect(s.d.n, s.load.p)
    connect(s.load.n, s.g.p)
    # a second relay on the branch's current, which jumps from 0 to 9.3 A when h1 closes
    s.h2 = Hysteresis("h2", u_low=1.0, u_high=4.0, u_unit="A")
    connect(s.cs.i, s.h2.u)


def test_an_event_whose_update_makes_an_algebraic_jump_fires_the_event_it_arms():
    """The algebraic unknowns are solved after each update: before, the conditions of the
    events due at the same instant were tested on the values from before the jump, and
    IDAS's consistency pass, started from them, failed (IDA_CONV_FAIL)."""
    res = bt.simulate(_cascade(_diode_branch), 2.0, t=[0.0, 0.5, 1.0, 1.5, 2.0])
    (t1, who1, _), (t2, who2, _) = res.events
    assert (who1, who2) == ("h1", "h2")
    assert t1 == t2 == pytest.approx(np.log(2.0), abs=1e-7)
    i = res["cs.i"]
    assert np.all(i[:2] < 1e-3) and np.all(res["h2.y"][2:] == 1.0)
    # the closed branch's voltages add up to the source's, right from the event
    kvl = i * 1.0 + i / 1e5 + res["d.v"]
    assert kvl[2:] == pytest.approx(10.0, rel=1e-9)
    assert i[2] == pytest.approx(9.33, abs=0.01)


def _breaker_branch(s):
    from benchtwin import connect
    from benchtwin.library.control import Hysteresis
    from benchtwin.library.electrical import Inductor, Resistor, Switch
    s.h1 = Hysteresis("h1", u_low=1.0, u_high=5.0, y_on=0.0, y_off=1.0, u_unit="V")
    s.sw, s.l, s.load = Switch("sw", G_off=0.0), Inductor("l", L=1e-3), Resistor("load", R=1.0)
    connect(s.h1.y, s.sw.control)
    connect(s.src.p, s.sw.p)
    connect(s.sw.n, s.l.p)
    connect(s.l.n, s.load.p)
    connect(s.load.n, s.g.p)


def test_an_update_with_no_consistent_point_names_the_event_and_the_equation():
    """An ideal breaker opened on an inductor's current: no algebraic point exists."""
    with pytest.raises(SimulationError) as err:
        bt.simulate(_cascade(_breaker_branch), 2.0, t=[0.0, 1.0, 2.0])
    text = str(err.value)
    assert "after the event 'switch on' of h1 at t = 0.693147 s" in text
    assert "sw:" in text and "inductance" in text
