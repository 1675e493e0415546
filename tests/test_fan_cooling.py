"""Thermo-switch and shaft-driven fan: the hysteresis switches exactly at its thresholds,
the fan follows the affinity laws on its shaft, and the fan-cooling example cycles in
traffic, rests on the highway and closes its drive's energy balance."""

import math

import numpy as np
import pytest

import benchtwin as bt
from benchtwin.errors import ModelDefinitionError
from benchtwin.examples import fan_cooling
from benchtwin.library.control import Hysteresis, Sine
from benchtwin.library.mechanical import ConstantSpeed
from benchtwin.library.thermofluid import ShaftFan


def switched_sine(u_low, u_high, on_start=False):
    s = bt.Component("relay")
    s.src = Sine("src", amplitude=1.0, f=1.0)  # period 1 s
    s.switch = Hysteresis("switch", u_low=u_low, u_high=u_high, y_off=-2.0, y_on=3.0,
                          on_start=on_start)
    bt.connect(s.src.y, s.switch.u)
    return s


def test_hysteresis_switches_at_its_thresholds():
    res = bt.simulate(switched_sine(-0.5, 0.5), 3.0, dt=0.01, rtol=1e-10, atol=1e-10)
    t_on = [t for t, _, label in res.events if label == "switch on"]
    t_off = [t for t, _, label in res.events if label == "switch off"]
    # sin(2 pi t) rises through 0.5 at t = 1/12 + k, falls through -0.5 at t = 7/12 + k
    np.testing.assert_allclose(t_on, [1 / 12 + k for k in range(3)], atol=1e-7)
    np.testing.assert_allclose(t_off, [7 / 12 + k for k in range(3)], atol=1e-7)
    y, t = res["switch.y"], res.t
    phase = t % 1.0
    on = (phase > 1 / 12 + 1e-6) & (phase < 7 / 12 - 1e-6)
    off = (phase < 1 / 12 - 1e-6) | (phase > 7 / 12 + 1e-6)
    assert np.all(y[on] == 3.0) and np.all(y[off] == -2.0)


def test_hysteresis_started_on_keeps_its_state_until_the_low_threshold():
    res = bt.simulate(switched_sine(-0.5, 0.5, on_start=True), 1.0, dt=0.01,
                      rtol=1e-10, atol=1e-10)
    labels = [label for _, _, label in res.events]
    assert labels[0] == "switch off" and res["switch.y"][0] == 3.0
    assert res.events[0][0] == pytest.approx(7 / 12, abs=1e-7)


def test_hysteresis_refuses_crossed_thresholds():
    with pytest.raises(ModelDefinitionError, match="switch: u_low .* must be below u_high"):
        Hysteresis("switch", u_low=368.0, u_high=363.0)


def driven_fan(w):
    s = bt.Component("fan_rig")
    s.shaft = ConstantSpeed("shaft", w_fixed=w)
    s.fan = ShaftFan("fan", m_flow_nominal=1.0, n_nominal=2500.0, P_nominal=300.0,
                     m_flow_ram=0.2)
    bt.connect(s.shaft.flange, s.fan.flange)
    return s


@pytest.mark.parametrize("rpm", [1250.0, 2500.0, -1000.0])
def test_shaft_fan_follows_the_affinity_laws(rpm):
    w = rpm * 2 * math.pi / 60
    res = bt.simulate(driven_fan(w), 1.0, dt=0.5)
    r = rpm / 2500.0
    assert res.final("fan.m_flow") == pytest.approx(0.2 + r, rel=1e-9)
    # power ~ speed cubed, absorbed in either direction
    assert res.final("fan.P") == pytest.approx(300.0 * abs(r) ** 3, rel=1e-9)
    assert res.final("fan.flange.tau") * w == pytest.approx(res.final("fan.P"), rel=1e-9)


@pytest.fixture(scope="module")
def drive():
    return fan_cooling.run()


def test_fan_cycles_between_the_thresholds_in_traffic(drive):
    res = drive
    highway = fan_cooling.SCHEDULE[1][0]
    on = [t for t, label in fan_cooling.switches(res) if label == "switch on"]
    off = [t for t, label in fan_cooling.switches(res) if label == "switch off"]
    assert len(on) >= 10 and len(off) >= len(on) - 1
    # on and off alternate, starting on
    assert all(a < b for a, b in zip(on, off)) and all(b < a for b, a in zip(off, on[1:]))
    T = res["engine_out.T"]
    cycling = (res.t > on[0]) & (res.t < highway)
    # the coolant's lag carries the temperature a little past each threshold, not far
    assert fan_cooling.T_OFF - 1.5 < T[cycling].min() < fan_cooling.T_OFF
    assert fan_cooling.T_ON < T[cycling].max() < fan_cooling.T_ON + 1.5
    # on the highway the ram air holds the engine below the switch-off level: no switching
    assert all(t < highway + 60 for t in on + off)
    assert res.final("engine_out.T") < fan_cooling.T_OFF and res.final("switch.on") == 0


def test_a_running_fan_sits_on_the_motor_and_fan_torque_balance(drive):
    res = drive
    p = res.parameters
    Ra, k, d = p["motor.armature.R"], p["motor.emf.k"], p["motor.bearing.d"]
    w_nom = p["fan.n_nominal"] * 2 * math.pi / 60
    c = p["fan.P_nominal"] / w_nom ** 3  # fan torque c w^2
    # V = Ra i + k w and k i = d w + c w^2: (Ra c / k) w^2 + (k + Ra d / k) w - V = 0
    a, b = Ra * c / k, k + Ra * d / k
    w = (-b + math.sqrt(b * b + 4 * a * fan_cooling.V_FAN)) / (2 * a)
    on = [t for t, label in fan_cooling.switches(res) if label == "switch on"]
    off = [t for t, label in fan_cooling.switches(res) if label == "switch off"]
    # sample each on phase 3 s in (ten mechanical time constants), when it lasts that long
    samples = [np.interp(t0 + 3.0, res.t, res["motor.rotor.w"])
               for t0, t1 in zip(on, off) if t1 - t0 > 3.5]
    assert samples
    np.testing.assert_allclose(samples, w, rtol=1e-4)


def test_fan_drive_energy_balance_closes_on_a_dense_grid():
    bal = fan_cooling.energy_balance(fan_cooling.run(t_end=300.0, dt=0.01))
    assert abs(bal["imbalance"]) < 1e-4, bal
    # starting a fan from a stiff supply costs about its kinetic energy in the armature
    assert bal["joule"] > 0.2 * bal["electric"]


def test_a_relay_lets_the_fan_coast_and_its_diode_keeps_the_contact_voltage_low():
    res = fan_cooling.run(system=fan_cooling.build(relay=True), t_end=400.0, dt=0.01)
    p = res.parameters
    t_off = [t for t, label in fan_cooling.switches(res) if label == "switch off"][0]
    # opened, the armature's current dies within a millisecond (the freewheeling diode
    # against the back EMF), and the contact holds the supply less the back EMF, never
    # the i / G_off a bare inductive load would put on it
    assert np.abs(res["relay.v"]).max() < fan_cooling.V_FAN + 1.0
    k0 = int(np.searchsorted(res.t, t_off + 0.01))
    t0 = res.t[k0]
    assert abs(res["motor.emf.i"][k0]) < 1e-3
    np.testing.assert_allclose(res["relay.v"][k0], fan_cooling.V_FAN
                               - p["motor.emf.k"] * res["motor.rotor.w"][k0], rtol=1e-4)
    # then the fan coasts: J dw/dt = -c w^2 - d w, c the fan's torque coefficient
    J, d = p["motor.rotor.J"], p["motor.bearing.d"]
    w_nom = p["fan.n_nominal"] * 2 * math.pi / 60
    c = p["fan.P_nominal"] / w_nom ** 3
    w0, t = res["motor.rotor.w"][k0], 3.0
    a = d / c
    w_exact = a / ((1 + a / w0) * math.exp(d * t / J) - 1)
    assert np.interp(t0 + t, res.t, res["motor.rotor.w"]) == pytest.approx(w_exact, rel=1e-4)
    # the 0 V driver brakes the fan instead: far slower 3 s after its switch-off
    braked = fan_cooling.run(t_end=400.0, dt=0.01)
    t_off0 = [t for t, label in fan_cooling.switches(braked) if label == "switch off"][0]
    assert np.interp(t_off0 + 3.0, braked.t, braked["motor.rotor.w"]) < 0.05 * w_exact


def test_a_steady_state_past_a_switch_threshold_is_warned_of():
    """In traffic the thermo-switch cycles: with the fan off the steady engine is above
    T_on, with it on below T_off, so neither is a steady state a run could reach. On the
    highway the fan stays off below T_on: a steady state, and no warning."""
    import warnings

    from benchtwin.errors import EventWarning
    csys = bt.build(fan_cooling.build())
    traffic = {"ram_air": 0.2, "heat": 25e3, "pump_speed": 2000.0}
    with pytest.warns(EventWarning, match=r"'switch on' of switch .*switch\.on = 0") as off:
        hot = bt.steady_state(csys, inputs=traffic)
    assert hot["engine_out.T"] > fan_cooling.T_ON
    assert "params={'switch.on': ...}" in str(off[0].message)
    with pytest.warns(EventWarning, match=r"'switch off' of switch .*switch\.on = 1"):
        cool = bt.steady_state(csys, inputs=traffic, params={"switch.on": 1.0})
    assert cool["engine_out.T"] < fan_cooling.T_OFF
    with warnings.catch_warnings():
        warnings.simplefilter("error", EventWarning)
        highway = bt.steady_state(csys, inputs=dict(traffic, ram_air=1.6))
    assert highway["engine_out.T"] < fan_cooling.T_ON


def test_a_run_started_past_a_switch_threshold_is_warned_of():
    """Started hot with the fan off, the switch-on condition never crosses: the fan stays
    off until the coolant has cooled below T_on and warmed again. Said at the start; not
    for a start on the near side, nor for the switch already on."""
    import warnings

    from benchtwin.errors import EventWarning
    csys = bt.build(fan_cooling.build())
    traffic = {"ram_air": 0.2, "heat": 25e3, "pump_speed": 2000.0}
    hot = {"jacket.T": 380.0, "hot_hose.T": 380.0}
    with pytest.warns(EventWarning, match=r"t0 = 0 s the run starts past the condition of "
                                          r"'switch on' of switch .*params=\{'switch\.on'"):
        res = bt.simulate(csys, 60.0, dt=1.0, inputs=traffic, x0=hot)
    assert res.events == [] and res["engine_out.T"][0] > fan_cooling.T_ON
    with warnings.catch_warnings():
        warnings.simplefilter("error", EventWarning)
        bt.simulate(csys, 60.0, dt=1.0, inputs=traffic)
        on = bt.simulate(csys, 60.0, dt=1.0, inputs=traffic, x0=hot, params={"switch.on": 1.0})
    assert on["switch.y"][0] == fan_cooling.V_FAN  # the switch puts 24 V on the motor


@pytest.mark.parametrize("rtol", [1e-6, 1e-7])
def test_the_fan_loop_with_a_thermostat_runs_at_every_tolerance(rtol):
    """A piece of integration runs past the next event and is cut back to it once the
    event is found. With a thermostat, the loop 10 s past a missed fan switch-on is
    beyond what the solver follows: IDA_CONV_FAIL at rtol 1e-6 and 1e-7, where 1e-8
    ran (whether a piece got that far hung on where the switch before it was located:
    the locator of 8d0b145 failed here, the one before it on a discovery candidate's
    parameters). A failed piece is now integrated again in shorter ones,
    which meet the event first. The run agrees with one at rtol 1e-9, every switch
    included."""
    system = fan_cooling.build(thermostat=True)
    t, inputs = fan_cooling.schedule(400.0, 1.0)
    reference = bt.simulate(system, 400.0, t=t, inputs=inputs, rtol=1e-9, atol=1e-11)
    res = bt.simulate(system, 400.0, t=t, inputs=inputs, rtol=rtol, atol=rtol * 1e-2)
    assert [label for _, _, label in res.events] == \
        [label for _, _, label in reference.events]
    assert len(res.events) > 10
    np.testing.assert_allclose([e[0] for e in res.events], [e[0] for e in reference.events],
                               atol=1e4 * rtol)
    assert np.max(np.abs(res["engine_out.T"] - reference["engine_out.T"])) < 1e4 * rtol
