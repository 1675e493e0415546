"""The electrical library against circuit theory: RC, RL and LC solutions, Kirchhoff's
laws, the DC motor's torque-speed line and energy balance, a battery's charge count,
Joule heating through a heat port, and the errors a circuit without ground or with a
wrong value gets."""

import math

import numpy as np
import pytest

import benchtwin as bt
from benchtwin.errors import NetworkReferenceError, ParameterRangeError
from benchtwin.library.electrical import (Battery, Capacitor, ConstantCurrent, ConstantVoltage,
                                          CurrentSensor, DCMotor, Ground, Inductor, Resistor,
                                          SignalVoltage, VariableConductor, VoltageSensor)
from benchtwin.library.mechanical import ConstantSpeed, Torque
from benchtwin.library.thermal import HeatCapacitor

TIGHT = dict(rtol=1e-10, atol=1e-10)


def series(name, source, *parts):
    """source.p -> parts in series -> source.n, grounded at source.n."""
    s = bt.Component(name)
    s.src = source
    s.gnd = Ground("gnd")
    chain = [source.p]
    for part in parts:
        setattr(s, part.name, part)
        bt.connect(chain[-1], part.p)
        chain.append(part.n)
    bt.connect(chain[-1], source.n, s.gnd.p)
    return s


def test_rc_charges_as_one_minus_exp():
    V, R, C = 10.0, 100.0, 1e-3  # V, Ohm, F: tau = 0.1 s
    s = series("rc", ConstantVoltage("src", V=V), Resistor("r", R=R), Capacitor("c", C=C))
    res = bt.simulate(s, 0.5, dt=0.001, **TIGHT)
    tau = R * C
    np.testing.assert_allclose(res["c.v"], V * (1 - np.exp(-res.t / tau)), atol=1e-7)
    # the source delivers the charging current: i < 0 through it, -C dv/dt
    np.testing.assert_allclose(res["src.i"], -V / R * np.exp(-res.t / tau), atol=1e-8)
    # energy: the source's work = heat in R + energy in C (half each, for a full charge)
    drawn = np.trapezoid(-V * res["src.i"], res.t)
    heat = np.trapezoid(res["r.LossPower"], res.t)
    stored = 0.5 * C * res.final("c.v") ** 2
    assert drawn == pytest.approx(heat + stored, rel=1e-4)


def test_rl_current_rises_to_v_over_r():
    V, R, L = 12.0, 4.0, 0.2  # tau = L / R = 0.05 s
    s = series("rl", ConstantVoltage("src", V=V), Resistor("r", R=R), Inductor("l", L=L))
    res = bt.simulate(s, 0.3, dt=0.002, **TIGHT)
    np.testing.assert_allclose(res["l.i"], V / R * (1 - np.exp(-res.t * R / L)), atol=1e-7)
    assert res.final("l.v") == pytest.approx(V * math.exp(-0.3 * R / L), abs=1e-6)


def test_lc_oscillates_at_one_over_sqrt_lc_and_keeps_its_energy():
    L, C, v0 = 1e-3, 1e-6, 5.0  # omega = 31,623 rad/s
    s = bt.Component("lc")
    s.c = Capacitor("c", C=C, v_start=v0)
    s.l = Inductor("l", L=L)
    s.gnd = Ground("gnd")
    bt.connect(s.c.p, s.l.p)
    bt.connect(s.c.n, s.l.n, s.gnd.p)
    omega = 1 / math.sqrt(L * C)
    period = 2 * math.pi / omega
    res = bt.simulate(s, 3 * period, dt=period / 200, **TIGHT)
    np.testing.assert_allclose(res["c.v"], v0 * np.cos(omega * res.t), atol=1e-5 * v0)
    energy = 0.5 * C * res["c.v"] ** 2 + 0.5 * L * res["l.i"] ** 2
    np.testing.assert_allclose(energy, 0.5 * C * v0 ** 2, rtol=1e-5)


def test_parallel_resistors_divide_the_current_and_meters_read_it():
    I, R1, R2 = 2.0, 30.0, 60.0
    s = bt.Component("divider")
    s.src = ConstantCurrent("src", I=-I)  # 2 A out of p into the network
    s.r1 = Resistor("r1", R=R1)
    s.r2 = Resistor("r2", R=R2)
    s.amp = CurrentSensor("amp")
    s.volt = VoltageSensor("volt")
    s.gnd = Ground("gnd")
    bt.connect(s.src.p, s.r1.p, s.amp.p, s.volt.p)
    bt.connect(s.amp.n, s.r2.p)
    bt.connect(s.src.n, s.r1.n, s.r2.n, s.volt.n, s.gnd.p)
    res = bt.simulate(s, 1.0, dt=0.5)
    v = I * R1 * R2 / (R1 + R2)
    assert res.final("volt.v") == pytest.approx(v, rel=1e-9)
    assert res.final("amp.i") == pytest.approx(I * R1 / (R1 + R2), rel=1e-9)
    # Kirchhoff's current law at the top node
    assert res.final("r1.i") + res.final("r2.i") == pytest.approx(I, rel=1e-9)


def motor_rig(load_torque=0.5, V=24.0, **motor):
    """Motor on a fixed supply against a constant braking torque (N.m)."""
    params = dict(Ra=0.1, La=1e-3, k=0.06, J=1e-3, d=1e-4)
    params.update(motor)
    s = bt.Component("rig")
    s.src = ConstantVoltage("src", V=V)
    s.gnd = Ground("gnd")
    s.motor = DCMotor("motor", **params)
    s.load = Torque("load")
    bt.connect(s.src.p, s.motor.p)
    bt.connect(s.motor.n, s.src.n, s.gnd.p)
    bt.connect(s.motor.flange, s.load.flange)
    bt.connect(s.input("tau_load", unit="N.m"), s.load.tau)
    return s, params, {"tau_load": -load_torque}


def test_dc_motor_settles_on_its_torque_speed_line():
    s, p, inputs = motor_rig(load_torque=0.5)
    res = bt.simulate(s, 2.0, dt=0.01, inputs=inputs, **TIGHT)
    # V = Ra i + k w and k i = d w + tau_load at steady state
    V, tau = 24.0, 0.5
    w = (V - p["Ra"] * tau / p["k"]) / (p["k"] + p["Ra"] * p["d"] / p["k"])
    assert res.final("motor.rotor.w") == pytest.approx(w, rel=1e-8)
    assert res.final("motor.emf.i") == pytest.approx((p["d"] * w + tau) / p["k"], rel=1e-8)
    # no-load speed V / k, to within the bearing's share
    s0, p0, in0 = motor_rig(load_torque=0.0, d=0.0)
    assert bt.simulate(s0, 2.0, dt=0.01, inputs=in0, **TIGHT).final("motor.rotor.w") == \
        pytest.approx(24.0 / 0.06, rel=1e-8)


def test_dc_motor_start_closes_its_energy_balance():
    s, p, inputs = motor_rig(load_torque=0.3)
    res = bt.simulate(s, 0.5, dt=1e-4, inputs=inputs, **TIGHT)
    t, w, i = res.t, res["motor.rotor.w"], res["motor.emf.i"]
    drawn = np.trapezoid(-24.0 * res["src.i"], t)
    joule = np.trapezoid(res["motor.armature.LossPower"], t)
    bearing = np.trapezoid(p["d"] * w * w, t)
    load = np.trapezoid(0.3 * w, t)
    kinetic = 0.5 * p["J"] * w[-1] ** 2
    magnetic = 0.5 * p["La"] * i[-1] ** 2
    assert drawn == pytest.approx(joule + bearing + load + kinetic + magnetic, rel=1e-5)
    # the start draws far more than the running current (back EMF is zero at rest)
    assert i.max() > 5 * i[-1]


def test_a_driven_motor_generates_into_a_resistor():
    k, Ra, R_load, w = 0.06, 0.1, 1.9, 300.0
    s = bt.Component("generator")
    s.shaft = ConstantSpeed("shaft", w_fixed=w)
    s.machine = DCMotor("machine", Ra=Ra, La=1e-3, k=k, J=1e-3)
    s.load = Resistor("load", R=R_load)
    s.gnd = Ground("gnd")
    bt.connect(s.shaft.flange, s.machine.flange)
    bt.connect(s.machine.p, s.load.p)
    bt.connect(s.machine.n, s.load.n, s.gnd.p)
    res = bt.simulate(s, 0.2, dt=0.01, **TIGHT)
    i = k * w / (Ra + R_load)
    # the current flows out of the machine's p into the load: negative through the machine
    assert res.final("machine.emf.i") == pytest.approx(-i, rel=1e-8)
    assert res.final("load.LossPower") == pytest.approx(R_load * i * i, rel=1e-8)
    # the shaft is braked by k i (torque into the machine is positive: it absorbs power)
    assert res.final("machine.rotor.flange_b.tau") == pytest.approx(k * i, rel=1e-8)


def test_battery_counts_its_charge_and_drops_over_its_resistance():
    I, capacity, R_i = 10.0, 2.0, 0.05  # A, A.h, Ohm
    s = bt.Component("discharge")
    s.bat = Battery("bat", V_full=12.6, V_empty=11.0, R_i=R_i, capacity=capacity,
                    SOC_start=0.9)
    s.load = ConstantCurrent("load", I=I)  # 10 A from p through the load to n
    s.gnd = Ground("gnd")
    bt.connect(s.bat.p, s.load.p)
    bt.connect(s.bat.n, s.load.n, s.gnd.p)
    t_end = 360.0  # s: 1 A.h drawn, half the capacity
    res = bt.simulate(s, t_end, dt=10.0, **TIGHT)
    soc = 0.9 - I * res.t / (3600.0 * capacity)
    np.testing.assert_allclose(res["bat.SOC"], soc, atol=1e-9)
    v_oc = 11.0 + 1.6 * soc
    np.testing.assert_allclose(res["bat.v"], v_oc - R_i * I, atol=1e-8)
    assert res.final("bat.LossPower") == pytest.approx(R_i * I * I, rel=1e-9)


def test_battery_refuses_a_state_of_charge_outside_zero_to_one():
    with pytest.raises(bt.errors.ModelDefinitionError, match="bat: SOC_start"):
        Battery("bat", V_full=12.6, V_empty=11.0, R_i=0.05, capacity=2.0, SOC_start=1.2)


def test_resistor_heat_port_warms_its_mass_with_copper_coefficient():
    I, R, alpha, C, T0 = 5.0, 2.0, 3.9e-3, 500.0, 300.15
    s = bt.Component("winding")
    s.src = ConstantCurrent("src", I=-I)
    s.r = Resistor("r", R=R, alpha=alpha, T_ref=T0, heat_port=True)
    s.mass = HeatCapacitor("mass", C=C, T_start=T0)
    s.gnd = Ground("gnd")
    bt.connect(s.src.p, s.r.p)
    bt.connect(s.src.n, s.r.n, s.gnd.p)
    bt.connect(s.r.heat_port, s.mass.port)
    res = bt.simulate(s, 200.0, dt=5.0, **TIGHT)
    # C dT/dt = I^2 R (1 + alpha (T - T0)): exponential growth of T - T0 + 1/alpha
    rate = alpha * I * I * R / C
    T = T0 + (np.exp(rate * res.t) - 1) / alpha
    np.testing.assert_allclose(res["mass.T"], T, rtol=1e-9)
    assert res.final("r.R_actual") == pytest.approx(R * (1 + alpha * (T[-1] - T0)), rel=1e-9)


def test_a_circuit_without_ground_names_its_parts_and_the_fix():
    s = bt.Component("floating")
    s.src = ConstantVoltage("src", V=10.0)
    s.r = Resistor("r", R=100.0)
    bt.connect(s.src.p, s.r.p)
    bt.connect(s.src.n, s.r.n)
    with pytest.raises(NetworkReferenceError) as err:
        bt.build(s)
    msg = str(err.value)
    assert "has no ground" in msg and "{r, src}" in msg and "Ground" in msg


def test_a_second_circuit_without_its_own_ground_is_named():
    s = series("two", ConstantVoltage("src", V=10.0), Resistor("r", R=100.0))
    s.src2 = ConstantVoltage("src2", V=5.0)
    s.r2 = Resistor("r2", R=50.0)
    bt.connect(s.src2.p, s.r2.p)
    bt.connect(s.src2.n, s.r2.n)
    with pytest.raises(NetworkReferenceError, match=r"floating electrical.*r2, src2.*gnd\.p"):
        bt.build(s)


def pumped_loop(tank, ground):
    """A DC motor driving a pump round a pipe loop; with or without tank and ground."""
    from benchtwin.library.thermofluid import ExpansionTank, Pipe, ShaftPump
    s = bt.Component("pumped")
    s.pump = ShaftPump("pump", H0=10.0, n0=3000.0, kH=1e6)
    s.pipe = Pipe("pipe", V=1e-3, K=1e10)
    s.motor = DCMotor("motor", Ra=0.1, La=1e-3, k=0.05, J=1e-3)
    s.src = ConstantVoltage("src", V=12.0)
    bt.connect(s.pump.port_b, s.pipe.port_a)
    bt.connect(s.motor.flange, s.pump.flange)
    bt.connect(s.src.p, s.motor.p)
    if tank:
        s.tank = ExpansionTank("tank", p=1.5e5)
        bt.connect(s.pipe.port_b, s.pump.port_a, s.tank.port)
    else:
        bt.connect(s.pipe.port_b, s.pump.port_a)
    if ground:
        s.gnd = Ground("gnd")
        bt.connect(s.src.n, s.motor.n, s.gnd.p)
    else:
        bt.connect(s.src.n, s.motor.n)
    return s


def test_a_ground_does_not_stand_in_for_a_tank_nor_a_tank_for_a_ground():
    assert bt.build(pumped_loop(tank=True, ground=True)).nx > 0
    with pytest.raises(NetworkReferenceError, match=r"thermofluid network .* has no pressure "
                                                    r"reference"):
        bt.build(pumped_loop(tank=False, ground=True))
    with pytest.raises(NetworkReferenceError, match=r"electrical network .*motor.*src.* has "
                                                    r"no ground"):
        bt.build(pumped_loop(tank=True, ground=False))


def test_a_negative_resistance_is_refused_by_name():
    with pytest.raises(ParameterRangeError, match=r"r: R must be in \[0.0, inf\] Ohm"):
        Resistor("r", R=-1.0)


def test_electric_pump_example_holds_its_setpoint_on_demand():
    from benchtwin.examples import cooling_loop, electric_pump
    res = electric_pump.run()
    T_set = electric_pump.T_SET
    rpm = res["motor.rotor.w"] * 60 / (2 * math.pi)
    speeds = []
    for t1 in (600.0, 1200.0, 1800.0):  # the end of each load step: 20, 40, 60 kW
        assert electric_pump.window_mean(res, "engine_out.T", t1 - 100, t1) == \
            pytest.approx(T_set, abs=0.1)
        speeds.append(electric_pump.window_mean(res, rpm, t1 - 100, t1))
    # more heat needs more flow: the regulator speeds the pump up with the load
    assert speeds[0] < speeds[1] < speeds[2] < 4580  # below the no-load speed at 24 V
    # the drive's energy balance closes: driver = armature + bearing + pump + rotor + coil
    balance = electric_pump.energy_balance(res)
    assert abs(balance["imbalance"]) < 1e-4, balance
    assert balance["shaft"] > 0.9 * balance["electric"]
    # the table the CLI writes carries the same electrical power
    table = electric_pump.table(res)
    np.testing.assert_allclose(table["electric_power_W"],
                               table["voltage_V"] * table["current_A"], rtol=1e-6, atol=1e-9)
    # on demand the pump needs less than the benchmark's belt pump's fixed schedule
    belt = cooling_loop.run()
    assert balance["electric"] < 0.5 * np.trapezoid(belt["pump.P_shaft"], belt.t)


def test_a_variable_conductor_follows_its_input_down_to_an_open_circuit():
    s = bt.Component("bank")
    s.src = ConstantVoltage("src", V=400.0)
    s.load = VariableConductor("load")
    s.gnd = Ground("gnd")
    bt.connect(s.src.p, s.load.p)
    bt.connect(s.src.n, s.load.n, s.gnd.p)
    bt.connect(s.input("G", unit="S"), s.load.G)
    for G in (0.0, 0.0625):
        res = bt.simulate(s, 1.0, dt=0.5, inputs={"G": G})
        assert res.final("load.i") == pytest.approx(G * 400.0, abs=1e-12)
        assert res.final("load.LossPower") == pytest.approx(G * 400.0 ** 2, abs=1e-9)


def test_genset_holds_speed_and_voltage_follows_the_armature_drop():
    from benchtwin.examples import engine_genset as genset
    res = genset.run()
    rows = genset.check(res)  # speed, k w - Ra i, coupling torque and twist, power balance
    delivered = [P for _, _, _, P in rows]
    volts = [v for _, _, v, _ in rows]
    # more load: more power, lower terminal voltage at the same speed (the armature drop)
    # the auxiliaries' conductance takes 1 kW at the EMF k W0, so G v^2 at the terminals
    emf = genset.GENERATOR["k"] * genset.W0
    assert delivered[0] == pytest.approx(1e3 * (volts[0] / emf) ** 2, rel=1e-9)
    # started in its steady state: nothing moves before the first step
    before = res.t < genset.STEP_TIMES[1]
    assert np.ptp(res["crankshaft.w"][before]) < 1e-9 and np.ptp(res["load.v"][before]) < 1e-9
    assert all(a < b for a, b in zip(delivered, delivered[1:]))
    assert all(a > b for a, b in zip(volts, volts[1:]))
    # the coupling rings at the two-inertia torsional mode after a load step
    dense = genset.run(dt=1e-4, t_end=genset.STEP_TIMES[1] + 0.2)
    assert genset.ringing_frequency(dense, genset.STEP_TIMES[1]) == \
        pytest.approx(genset.torsional_frequency(), rel=0.05)


def test_steady_state_from_a_simulation_guess_is_the_long_run_end():
    # cold and at rest, the electric-pump loop's steady state (hot, running, the PI at its
    # operating voltage) is out of the solver's reach; from a short run towards it, not
    from benchtwin.examples import electric_pump
    inputs = {"heat": 40e3, "air_mass_flow": 1.0, "T_set": electric_pump.T_SET}
    with pytest.raises(bt.errors.InitializationError, match="guess=res"):
        bt.steady_state(electric_pump.build(), inputs=inputs)
    short = bt.simulate(electric_pump.build(), 300.0, dt=10.0, inputs=inputs)
    ss = bt.steady_state(electric_pump.build(), inputs=inputs, guess=short)
    long = bt.simulate(electric_pump.build(), 3000.0, dt=100.0, inputs=inputs, rtol=1e-9,
                       atol=1e-9)
    assert ss["engine_out.T"] == pytest.approx(electric_pump.T_SET, abs=1e-9)
    for path in ("driver.v", "motor.rotor.w", "pump.V_flow", "jacket.T_block"):
        assert ss[path] == pytest.approx(long.final(path), rel=1e-6), path
    # a guess by path works the same; a path that is no unknown is refused by name
    states = {p: short.final(p) for p in ("jacket.T", "jacket.T_block", "radiator.T",
                                          "motor.rotor.w", "regulator.x_i")}
    assert bt.steady_state(electric_pump.build(), inputs=inputs, guess=states)[
        "driver.v"] == pytest.approx(ss["driver.v"], rel=1e-9)
    with pytest.raises(bt.errors.InputError, match="'motor.rotor.omega'.*did you mean"):
        bt.steady_state(electric_pump.build(), inputs=inputs, guess={"motor.rotor.omega": 70})


def test_an_unconnected_heat_port_is_named_when_nothing_can_be_solved():
    # the Joule heat has nowhere to go: no consistent start exists, and the message says
    # which port was left open
    s = series("hot", ConstantVoltage("src", V=12.0), Resistor("r", R=10.0, heat_port=True))
    with pytest.raises(bt.errors.InitializationError,
                       match=r"r\.heat_port is connected to nothing") as err:
        bt.simulate(s, 1.0)
    assert "connect the open port" in str(err.value)
    with pytest.raises(bt.errors.InitializationError, match=r"r\.heat_port is connected"):
        bt.steady_state(s)


def diode_current(v, Ids=1e-6, Vt=0.04, M=15.0, R=1e8):
    x = v / Vt
    e = math.exp(min(x, M)) * (1 + max(x - M, 0.0))
    return Ids * (e - 1) + v / R


@pytest.mark.parametrize("V", [5.0, -5.0])
def test_a_diode_and_resistor_settle_where_shockley_and_ohm_agree(V):
    from scipy.optimize import brentq
    from benchtwin.library.electrical import Diode
    R = 100.0
    s = series("d", ConstantVoltage("src", V=V), Resistor("r", R=R), Diode("d"))
    res = bt.simulate(s, 1.0, dt=0.5, rtol=1e-10, atol=1e-12)
    # V = R i(v_d) + v_d
    v_d = brentq(lambda v: V - R * diode_current(v) - v, -abs(V), abs(V), xtol=1e-14)
    assert res.final("d.v") == pytest.approx(v_d, abs=1e-9)
    assert res.final("d.i") == pytest.approx(diode_current(v_d), rel=1e-8, abs=1e-15)
    if V > 0:  # conducting, about 46 mA: v = Vt ln(1 + i / Ids), below the linear part
        i = (V - v_d) / R
        assert res.final("d.i") == pytest.approx(i, rel=1e-9)
        assert v_d == pytest.approx(0.04 * math.log(1 + i / 1e-6), rel=1e-6) and v_d < 0.6
    else:      # blocking: only the saturation current and the leakage flow
        assert res.final("d.i") == pytest.approx(-1e-6 - 5.0 / 1e8, rel=1e-6)


def test_a_half_wave_rectifier_charges_to_the_peak_less_the_forward_drop():
    from benchtwin.library.control import Sine
    from benchtwin.library.electrical import Diode
    s = bt.Component("rectifier")
    s.wave = Sine("wave", amplitude=12.0, f=50.0, unit="V")
    s.src = SignalVoltage("src")
    s.d = Diode("d")
    s.c = Capacitor("c", C=1e-3)
    s.load = Resistor("load", R=1e3)   # RC = 1 s, fifty periods: ripple about 2 %
    s.gnd = Ground("gnd")
    bt.connect(s.wave.y, s.src.v)
    bt.connect(s.src.p, s.d.p)
    bt.connect(s.d.n, s.c.p, s.load.p)
    bt.connect(s.src.n, s.c.n, s.load.n, s.gnd.p)
    res = bt.simulate(s, 0.5, dt=1e-4, rtol=1e-8, atol=1e-10)
    late = res.t > 0.3
    v = res["c.v"][late]
    # the capacitor follows the peaks less the diode's drop, and sags between them by
    # about the load's share of a period, T / (R C)
    assert 10.8 < v.max() < 11.6
    assert (v.max() - v.min()) / v.max() == pytest.approx(0.02 * (1 - 0.25), rel=0.35)
    # no current ever flows back through the diode beyond its leakage
    assert res["d.i"].min() > -1e-5


def test_a_diode_driven_hard_follows_the_linear_continuation_without_overflow():
    from benchtwin.library.electrical import Diode
    s = bt.Component("hard")
    s.src = ConstantCurrent("src", I=-10.0)  # 10 A pushed through the diode from p to n
    s.d = Diode("d")
    s.gnd = Ground("gnd")
    bt.connect(s.src.p, s.d.p)
    bt.connect(s.src.n, s.d.n, s.gnd.p)
    res = bt.simulate(s, 1.0, dt=0.5)
    # i = Ids (exp(M) (1 + x - M) - 1) + v / R, solved for x = v / Vt (leakage is 1e-8 A)
    x = 15.0 + (10.0 / 1e-6 + 1) / math.exp(15.0) - 1
    assert res.final("d.v") == pytest.approx(0.04 * x, rel=1e-6)
    assert np.isfinite(res["d.LossPower"]).all()


def test_sine_source_follows_its_formula_and_holds_its_offset_before_the_start():
    from benchtwin.library.control import Sine
    sine = Sine("sine", amplitude=2.0, f=5.0, phase=0.3, offset=1.0, start_time=0.1)
    res = bt.simulate(_signal_probe(sine), 0.5, dt=0.01)
    t = res.t
    expected = 1.0 + np.where(t >= 0.1, 2.0 * np.sin(2 * np.pi * 5.0 * (t - 0.1) + 0.3), 0.0)
    np.testing.assert_allclose(res["sine.y"], expected, atol=1e-12)


def _signal_probe(source):
    """A system that holds ``source`` and integrates its output (a state to simulate)."""
    from benchtwin.library.thermal import HeatCapacitor, PrescribedHeatFlow
    s = bt.Component("probe")
    s.add(source)
    s.q = PrescribedHeatFlow("q")
    s.m = HeatCapacitor("m", C=1.0)
    bt.connect(s.q.port, s.m.port)
    bt.connect(source.y, s.q.Q_flow)
    return s
