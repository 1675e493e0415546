"""Engine cooling loop with an electric water pump run on demand.

The reference cooling loop (``cooling_loop.py``: jacket, hot hose, radiator
and bypass, return hose, expansion tank), its pump driven by a 24 V
permanent-magnet DC motor instead of the crankshaft. A PI regulator holds the
engine-out temperature at ``T_SET`` through the motor voltage (an averaged
PWM driver: a :class:`SignalVoltage` between ``V_MIN`` and ``V_MAX``). Heat
and air flow follow the reference benchmark's schedule (20, 40, 60 kW at 0,
600, 1200 s); the benchmark's belt pump runs 1500, 2500 and 3500 rpm instead.

Four domains meet here: the circuit (motor armature), the shaft (rotor,
bearing, pump), the coolant (pump head, flows, enthalpy) and the heat
(jacket, radiator), all joined at ports and solved as one DAE.

What to look at: the engine-out temperature settles at ``T_SET`` at every
load; the pump turns slowly at part load and fast at full load; the
electrical energy drawn equals the armature's Joule heat, the bearing's
loss, the pump's shaft work and the rotor's kinetic energy
(:func:`energy_balance`); and at part load the pump on demand draws less
energy than the benchmark's belt pump takes from the crankshaft
(``main()`` prints both).
"""

import numpy as np

from benchtwin import Component, Table, connect, simulate
from benchtwin.library.control import PI
from benchtwin.library.electrical import DCMotor, Ground, SignalVoltage
from benchtwin.library.thermofluid import ShaftPump, TemperatureSensor

try:  # run as benchtwin.examples.electric_pump or as a script beside cooling_loop.py
    from . import cooling_loop
except ImportError:  # pragma: no cover - python examples/electric_pump.py
    import cooling_loop

COOLANT, T0 = cooling_loop.COOLANT, cooling_loop.T0
T_SET = 363.0               # K, engine-out temperature held by the regulator
V_MIN, V_MAX = 1.0, 24.0    # V, the driver's output range (V_MIN keeps a trickle flowing)
#: the motor: 24 V, 0.05 N.m/A (no-load speed 480 rad/s = 4580 rpm at 24 V)
MOTOR = dict(Ra=0.05, La=2e-4, k=0.05, J=2e-3, d=2e-5)
T_END = 1800.0              # s


def build(T_set=T_SET, medium=COOLANT, thermostat=False, hose_heat_loss=False, UA_hose=5.0,
          **overrides):
    """The loop with its electric pump; top-level inputs ``heat`` (W),
    ``air_mass_flow`` (kg/s) and ``T_set`` (K, the regulator's setpoint, start ``T_set``).

    ``medium``: the coolant (``cooling_loop.BOILING_COOLANT`` gives every volume a
    boiling margin). ``thermostat``, ``hose_heat_loss``, ``UA_hose``: as in
    :func:`cooling_loop.build` (the discovery catalogue's effects use them).
    ``**overrides``: parameter values by path (``"motor.armature.R"`` or
    ``motor__armature__R``), as in :func:`cooling_loop.build`.
    """
    s = Component("electric_pump")
    # the benchmark's circuit around a pump on a shaft
    cooling_loop.add_circuit(s, ShaftPump("pump", H0=14.0, n0=3000.0, kH=1.5e6, eta=0.6,
                                          medium=medium), thermostat=thermostat,
                             hose_heat_loss=hose_heat_loss, UA_hose=UA_hose, medium=medium)
    s.engine_out = TemperatureSensor("engine_out", medium=medium)
    connect(s.jacket.port_b, s.engine_out.port)
    # the drive: driver -> motor -> pump shaft
    s.driver = SignalVoltage("driver")
    s.ground = Ground("ground")
    s.motor = DCMotor("motor", **MOTOR)
    connect(s.driver.p, s.motor.p)
    connect(s.motor.n, s.driver.n, s.ground.p)
    connect(s.motor.flange, s.pump.flange)
    # the regulator: hotter than the setpoint -> more voltage (reverse acting, k < 0)
    s.regulator = PI("regulator", k=-1.0, Ti=40.0, y_min=V_MIN, y_max=V_MAX, y_start=V_MIN,
                     unit="V", u_unit="K")
    connect(s.input("T_set", unit="K", start=T_set, nominal=300.0), s.regulator.u_s)
    connect(s.engine_out.T, s.regulator.u_m)
    connect(s.regulator.y, s.driver.v)
    connect(s.input("heat", unit="W", start=0.0, nominal=1e4), s.heat_source.Q_flow)
    connect(s.input("air_mass_flow", unit="kg/s", start=1.0), s.radiator.m_flow_air)
    cooling_loop.apply_overrides(s, overrides)
    return s


def schedule(t_end=T_END, dt=1.0):
    """The benchmark's heat and air-flow steps as zero-order-hold tables, sampled every dt s."""
    df = cooling_loop.benchmark_inputs(t_end, dt)
    t = df["time_s"].to_numpy()
    return t, {"heat": Table(t, df["heat_W"].to_numpy(), "zoh"),
               "air_mass_flow": Table(t, df["air_mass_flow_kg_s"].to_numpy(), "zoh")}


def run(system=None, t_end=T_END, dt=1.0, T_set=T_SET, rtol=1e-7, atol=1e-7, **kw):
    """The benchmark's schedule with the pump on demand, holding ``T_set`` (K)."""
    t, inputs = schedule(t_end, dt)
    inputs["T_set"] = T_set
    return simulate(system if system is not None else build(), t_end, t=t, inputs=inputs,
                    rtol=rtol, atol=atol, **kw)


def table(res):
    """Engine-out temperature, pump speed and flow, and the drive's electrical figures."""
    import pandas as pd
    return pd.DataFrame({
        "time_s": res.t, "heat_W": res["heat"], "air_mass_flow_kg_s": res["air_mass_flow"],
        "T_engine_out_K": res["engine_out.T"], "T_radiator_out_K": res["radiator.T"],
        "pump_speed_rpm": res["motor.rotor.w"] * 60.0 / (2.0 * np.pi),
        "flow_m3_s": res["pump.V_flow"], "voltage_V": res["driver.v"],
        "current_A": res["motor.emf.i"], "electric_power_W": electric_power(res),
        "shaft_power_W": res["pump.P_shaft"]})


def electric_power(res):
    """Power the driver delivers to the motor (W): ``-v i`` of the source."""
    return -res["driver.v"] * res["driver.i"]


def energy_balance(res):
    """Terms of the drive's energy balance over the run (J): see :func:`drive_energy`,
    the load being the pump's shaft work (``shaft``)."""
    w = res["motor.rotor.w"]
    return drive_energy(res, "motor", "driver", "shaft", res["pump.flange.tau"] * w)


def drive_energy(res, motor, driver, load, load_power):
    """Energy balance of a DC motor drive over the run (J).

    ``electric`` (what the source ``driver`` delivered) should equal ``joule``
    (armature) + ``bearing`` + the ``load``'s work (``load_power`` in W over
    ``res.t``) + ``kinetic`` (the rotor's) + ``magnetic`` (the armature
    inductance's), for the :class:`DCMotor` at path ``motor``; returns every
    term and ``imbalance``, electric minus the rest, relative to electric. The
    integrals are trapezoids over the output grid, so it must resolve the
    drive's transients.
    """
    t, p = res.t, res.parameters
    w, i = res[f"{motor}.rotor.w"], res[f"{motor}.emf.i"]
    terms = {
        "electric": np.trapezoid(-res[f"{driver}.v"] * res[f"{driver}.i"], t),
        "joule": np.trapezoid(res[f"{motor}.armature.LossPower"], t),
        "bearing": np.trapezoid(p[f"{motor}.bearing.d"] * w * w, t),
        load: np.trapezoid(load_power, t),
        "kinetic": 0.5 * p[f"{motor}.rotor.J"] * (w[-1] ** 2 - w[0] ** 2),
        "magnetic": 0.5 * p[f"{motor}.inductance.L"] * (i[-1] ** 2 - i[0] ** 2),
    }
    rest = sum(v for k, v in terms.items() if k != "electric")
    terms["imbalance"] = (terms["electric"] - rest) / terms["electric"]
    return terms


def window_mean(res, path_or_values, t0, t1):
    """Time average of a result path (or an array over ``res.t``) over [t0, t1] s."""
    y = res[path_or_values] if isinstance(path_or_values, str) else path_or_values
    k = (res.t >= t0) & (res.t <= t1)
    return float(np.trapezoid(y[k], res.t[k]) / (res.t[k][-1] - res.t[k][0]))


def plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax1, ax2, ax3) = plt.subplots(3, 1, figsize=(7, 7.5), sharex=True)
    ax1.plot(res.t, res["engine_out.T"], label="engine out")
    ax1.plot(res.t, res["radiator.T"], label="radiator out")
    ax1.axhline(T_SET, ls=":", c="k", lw=1, label="setpoint")
    ax1.set_ylabel("temperature [K]")
    ax1.legend(fontsize=8)
    ax2.plot(res.t, res["motor.rotor.w"] * 60.0 / (2.0 * np.pi), label="pump speed [rpm]")
    ax2.set_ylabel("speed [rpm]")
    ax2b = ax2.twinx()
    ax2b.plot(res.t, res["pump.V_flow"] * 1e3, c="C1", ls="--", label="flow [l/s]")
    ax2b.set_ylabel("flow [l/s]")
    ax3.plot(res.t, electric_power(res), label="electric (driver)")
    ax3.plot(res.t, res["pump.P_shaft"], label="pump shaft")
    ax3.plot(res.t, res["motor.armature.LossPower"], label="armature heat")
    ax3.set_ylabel("power [W]")
    ax3.set_xlabel("time [s]")
    ax3.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    res = run()
    plot(res, "electric_pump.png")
    bal = energy_balance(res)
    assert abs(bal["imbalance"]) < 1e-3, bal
    for t1 in (600.0, 1200.0, 1800.0):
        T = window_mean(res, "engine_out.T", t1 - 100.0, t1)
        assert abs(T - T_SET) < 0.5, (t1, T)
    belt = cooling_loop.run()
    E_belt = np.trapezoid(belt["pump.P_shaft"], belt.t)
    print(f"engine out held at {T_SET} K; electric energy {bal['electric'] / 1e3:.0f} kJ "
          f"(imbalance {bal['imbalance']:.1e}), the benchmark's belt pump "
          f"{E_belt / 1e3:.0f} kJ of shaft work; plot in electric_pump.png")


if __name__ == "__main__":
    main()
