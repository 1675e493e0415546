"""Engine cooling loop with a thermo-switched electric radiator fan.

The reference cooling loop (``cooling_loop.py``), its belt pump at engine
speed, with a fan behind the radiator on a 24 V DC motor. A thermo-switch
(:class:`Hysteresis`) on the engine-out temperature puts 24 V on the motor
at ``T_ON`` and takes it off at ``T_OFF``; the fan's air adds to the ram air
of the vehicle's speed. Twenty minutes in town traffic (25 kW, little ram
air) are followed by ten on the highway (40 kW, ram air 1.6 kg/s).

The driver's off state is 0 V, which brakes the fan through its armature in
a fraction of a second; ``build(relay=True)`` opens the circuit with a relay
instead, a freewheeling diode across the motor, and the fan coasts down for
a few seconds, against cooling cycles of minutes.

What to look at: in traffic the fan cycles, switching exactly at the two
thresholds (each switch is an event located by the integrator), and the
engine-out temperature overshoots them only by what the coolant's lag
lets through; on the highway the ram air suffices and the fan stays off.
``main()`` asserts these and the fan drive's energy balance.
"""

import numpy as np

from benchtwin import Component, Table, connect, simulate
from benchtwin.library.control import Add, Hysteresis
from benchtwin.library.electrical import (ConstantVoltage, DCMotor, Diode, Ground, SignalVoltage,
                                          Switch)
from benchtwin.library.thermofluid import Pump, ShaftFan, TemperatureSensor

try:  # run as benchtwin.examples.fan_cooling or as a script beside cooling_loop.py
    from . import cooling_loop, electric_pump
except ImportError:  # pragma: no cover - python examples/fan_cooling.py
    import cooling_loop
    import electric_pump

COOLANT = cooling_loop.COOLANT
T_OFF, T_ON = 363.0, 368.0   # K, the thermo-switch's thresholds
V_FAN = 24.0                 # V on the fan motor while switched on
#: the fan: 1 kg/s of air and 300 W at 2500 rpm; its motor 0.08 N.m/A (2865 rpm no-load)
FAN = dict(m_flow_nominal=1.0, n_nominal=2500.0, P_nominal=300.0)
MOTOR = dict(Ra=0.1, La=5e-4, k=0.08, J=0.02, d=1e-4)
#: (start s, heat W, pump speed rpm, ram air kg/s): town traffic, then the highway
SCHEDULE = [(0.0, 25000.0, 2000.0, 0.15), (1200.0, 40000.0, 3000.0, 1.6)]
T_END = 1800.0  # s


def build(relay=False, thermostat=False, hose_heat_loss=False, UA_hose=5.0, **overrides):
    """The loop with its switched fan; top-level inputs ``heat`` (W), ``pump_speed``
    (rpm) and ``ram_air`` (kg/s). ``**overrides``: parameter values by path
    (``"switch.u_high"`` or ``switch__u_high``), as in :func:`cooling_loop.build`;
    ``thermostat``, ``hose_heat_loss``, ``UA_hose`` as there too (the discovery
    catalogue's effects use them).

    ``relay=True``: the thermo-switch works a relay (:class:`Switch`) between a 24 V
    supply and the motor, with a freewheeling diode across the motor, instead of the
    driver: opened, the relay lets the fan coast, and the diode takes the armature's
    current so that the contact's voltage stays near the supply's.
    """
    s = Component("fan_cooling")
    cooling_loop.add_circuit(s, Pump("pump", H0=14.0, n0=3000.0, kH=1.5e6, eta=0.6,
                                     medium=COOLANT), thermostat=thermostat,
                             hose_heat_loss=hose_heat_loss, UA_hose=UA_hose)
    s.engine_out = TemperatureSensor("engine_out", medium=COOLANT)
    connect(s.jacket.port_b, s.engine_out.port)
    # fan behind the radiator: its air adds to the ram air
    s.fan = ShaftFan("fan", **FAN)
    s.air = Add("air", weights=(1.0, 1.0), unit="kg/s")
    connect(s.input("ram_air", unit="kg/s", start=0.15), s.air.u1)
    connect(s.fan.m_flow, s.air.u2)
    connect(s.air.y, s.radiator.m_flow_air)
    s.ground = Ground("ground")
    s.motor = DCMotor("motor", **MOTOR)
    connect(s.motor.flange, s.fan.flange)
    if relay:
        # thermo-switch -> relay contact between the supply and the motor
        s.switch = Hysteresis("switch", u_low=T_OFF, u_high=T_ON, u_unit="K")
        s.supply = ConstantVoltage("supply", V=V_FAN)
        s.relay = Switch("relay")
        s.flyback = Diode("flyback")  # anode at the motor's n, cathode at its p
        connect(s.switch.y, s.relay.control)
        connect(s.supply.p, s.relay.p)
        connect(s.relay.n, s.motor.p, s.flyback.n)
        connect(s.motor.n, s.flyback.p, s.supply.n, s.ground.p)
    else:
        # thermo-switch -> driver (0 or 24 V) -> motor
        s.switch = Hysteresis("switch", u_low=T_OFF, u_high=T_ON, y_off=0.0, y_on=V_FAN,
                              unit="V", u_unit="K")
        s.driver = SignalVoltage("driver")
        connect(s.switch.y, s.driver.v)
        connect(s.driver.p, s.motor.p)
        connect(s.motor.n, s.driver.n, s.ground.p)
    connect(s.engine_out.T, s.switch.u)
    connect(s.input("heat", unit="W", start=0.0, nominal=1e4), s.heat_source.Q_flow)
    connect(s.input("pump_speed", unit="rpm", start=0.0, nominal=1e3), s.pump.n)
    cooling_loop.apply_overrides(s, overrides)
    return s


def schedule(t_end=T_END, dt=1.0):
    """:data:`SCHEDULE` as zero-order-hold tables sampled every ``dt`` s."""
    t = np.arange(0.0, t_end + dt / 2, dt)
    k = np.searchsorted([row[0] for row in SCHEDULE], t, side="right") - 1
    rows = np.array(SCHEDULE)[k]
    return t, {name: Table(t, rows[:, col], "zoh")
               for col, name in ((1, "heat"), (2, "pump_speed"), (3, "ram_air"))}


def run(system=None, t_end=T_END, dt=1.0, rtol=1e-7, atol=1e-7, **kw):
    """Traffic then highway (:data:`SCHEDULE`), output every ``dt`` s; ``system`` default
    :func:`build` ()."""
    t, inputs = schedule(t_end, dt)
    return simulate(system if system is not None else build(), t_end, t=t, inputs=inputs,
                    rtol=rtol, atol=atol, **kw)


def switches(res):
    """``[(time s, 'switch on' or 'switch off')]`` of the thermo-switch's events."""
    return [(t, label) for t, origin, label in res.events if label.startswith("switch")]


#: power the driver delivers to the fan motor (W): the pump drive's, same paths
electric_power = electric_pump.electric_power


def energy_balance(res):
    """The fan drive's energy terms over the run (J) and their relative ``imbalance``
    (:func:`electric_pump.drive_energy`, the load being the fan's work ``fan``).

    The integrals are trapezoids over the output grid, so the grid must resolve a
    start's inrush current (``run(dt=0.01)``; on 1 s the imbalance is about 1 %).
    """
    return electric_pump.drive_energy(res, "motor", "driver", "fan", res["fan.P"])


def table(res):
    """Temperatures, the fan's state, speed and air, and its electrical power."""
    import pandas as pd
    return pd.DataFrame({
        "time_s": res.t, "heat_W": res["heat"], "ram_air_kg_s": res["ram_air"],
        "T_engine_out_K": res["engine_out.T"], "T_radiator_out_K": res["radiator.T"],
        "fan_on": res["switch.on"], "fan_speed_rpm": res["motor.rotor.w"] * 60 / (2 * np.pi),
        "air_kg_s": res["air.y"], "fan_power_W": electric_power(res)})


def plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    ax1.plot(res.t, res["engine_out.T"], label="engine out")
    ax1.plot(res.t, res["radiator.T"], label="radiator out")
    for level, name in ((T_ON, "fan on"), (T_OFF, "fan off")):
        ax1.axhline(level, ls=":", c="k", lw=1)
        ax1.text(res.t[0], level, " " + name, fontsize=7, va="bottom")
    ax1.set_ylabel("temperature [K]")
    ax1.legend(fontsize=8, loc="lower right")
    ax2.plot(res.t, res["air.y"], label="air through the radiator [kg/s]")
    ax2.plot(res.t, res["ram_air"], ls="--", label="ram air [kg/s]")
    # the fan's shaft power: the motor's own includes start currents of a few ms,
    # which a 1 s grid samples at random
    ax2.plot(res.t, res["fan.P"] / 1e3, label="fan shaft power [kW]")
    ax2.set_xlabel("time [s]")
    ax2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    res = run()
    plot(res, "fan_cooling.png")
    events = switches(res)
    T = res["engine_out.T"]
    traffic = res.t < SCHEDULE[1][0]
    on = [t for t, label in events if label == "switch on"]
    assert len(on) >= 3 and all(t < SCHEDULE[1][0] + 60 for t, _ in events), events
    first = np.searchsorted(res.t, on[0])
    assert T_OFF - 1.5 < T[first:][traffic[first:]].min() and T[traffic].max() < T_ON + 1.5
    # the balance needs the starts resolved (5 ms inrush): a short run, densely sampled
    bal = energy_balance(run(t_end=400.0, dt=0.01))
    assert abs(bal["imbalance"]) < 1e-4, bal
    duty = float(np.mean(res["switch.on"][first:][traffic[first:]]))
    print(f"{len(on)} fan starts in traffic (on {duty:.0%} of the time), engine out within "
          f"[{T[first:][traffic[first:]].min():.2f}, {T[traffic].max():.2f}] K; the fan "
          f"drive's energy over 400 s: {bal['electric'] / 1e3:.1f} kJ drawn, imbalance "
          f"{bal['imbalance']:.1e}; plot in fan_cooling.png")


if __name__ == "__main__":
    main()
