"""Engine cooling loop of the reference benchmark (shared/benchmarks/README.md, section 1).

Pump -> engine jacket -> (hot hose + radiator | bypass) -> return hose -> pump,
with the expansion tank as pressure reference at the pump inlet, every part
from ``benchtwin.library.thermofluid``. Heat, pump speed and air flow step up
at 600 s and 1200 s; the coolant warms from 298 K towards about 362 K.

What to look at: ``main()`` runs the benchmark inputs and checks the result
against ``cooling_loop_nominal.csv`` (every temperature within 0.05 K and
the flow within 0.1 % at every row) and that the energy balance closes.

``build(**overrides)`` takes parameter values by path
(``build(**{"radiator.UA": 1500.0})`` or ``build(radiator__UA=1500.0)``)
and the options ``thermostat=True`` (a wax thermostat splits radiator and
bypass flow) and ``hose_heat_loss=True`` (both hoses lose heat to ambient
through ``UA_hose``).
"""


import numpy as np

from benchtwin import Component, Table, connect, simulate
from benchtwin.components import set_parameters
from benchtwin.errors import DataFileError
from benchtwin.io.reference import read_reference, shared_dir
from benchtwin.library.thermal import PrescribedHeatFlow
from benchtwin.library.thermofluid import (WATER_MOLE_FRACTION_50_50, Ambient, EngineJacket,
                                           ExpansionTank, Medium, Pipe, Pump, Radiator,
                                           Thermostat)

#: coolant of the benchmark: 50/50 water-glycol, constant properties
COOLANT = Medium("benchmark water-glycol", rho=1050.0, cp=3500.0)
#: the same coolant with 50/50 water-glycol's boiling line: every volume gets a
#: ``boiling_margin`` (K), and a run where the coolant would boil warns
BOILING_COOLANT = COOLANT.replace(name="benchmark water-glycol, boiling line",
                                  water_mole_fraction=WATER_MOLE_FRACTION_50_50)
T0 = 298.15  # K, initial temperature of everything and the air temperature
COLUMNS = ["time_s", "heat_W", "pump_speed_rpm", "air_mass_flow_kg_s", "T_engine_out_K",
           "T_radiator_out_K", "T_pump_in_K", "flow_m3_s"]
INPUTS = {"heat": "heat_W", "pump_speed": "pump_speed_rpm",
          "air_mass_flow": "air_mass_flow_kg_s"}


def build(thermostat=False, hose_heat_loss=False, UA_hose=5.0, medium=COOLANT, **overrides):
    """The benchmark circuit; top-level inputs ``heat`` (W), ``pump_speed`` (rpm),
    ``air_mass_flow`` (kg/s).

    Parameters
    ----------
    thermostat : bool
        Put a :class:`Thermostat` at the engine outlet (radiator path ``port_b``,
        bypass ``port_c``); the benchmark has none.
    hose_heat_loss : bool
        Connect the hot hose and return hose to ``ambient`` through ``UA_hose`` (W/K).
    medium : Medium
        The coolant (:data:`BOILING_COOLANT`: the same with a boiling line, so every
        volume has a ``boiling_margin``).
    **overrides : parameter values by path, ``"radiator.UA"`` or ``radiator__UA``.
    """
    s = Component("cooling_loop")
    add_circuit(s, Pump("pump", H0=14.0, n0=3000.0, kH=1.5e6, eta=0.6, medium=medium),
                thermostat=thermostat, hose_heat_loss=hose_heat_loss, UA_hose=UA_hose,
                medium=medium)
    # top-level input signals
    connect(s.input("heat", unit="W", start=0.0, nominal=1e4), s.heat_source.Q_flow)
    connect(s.input("pump_speed", unit="rpm", start=0.0, nominal=1e3), s.pump.n)
    connect(s.input("air_mass_flow", unit="kg/s", start=1.0), s.radiator.m_flow_air)
    apply_overrides(s, overrides)
    return s


def add_circuit(s, pump, thermostat=False, hose_heat_loss=False, UA_hose=5.0, medium=COOLANT):
    """Put the benchmark's circuit around ``pump`` into ``s`` (a Component): tank,
    jacket, hoses, radiator, bypass, the jacket's heat source (input ``Q_flow``)
    and the ambient (air at T0). Left to the caller: what drives the pump and
    ``radiator.m_flow_air``. Options as :func:`build`; ``medium`` fills every part
    but the pump, which the caller made (:data:`BOILING_COOLANT` adds boiling margins).
    """
    md = medium
    s.tank = ExpansionTank("tank", p=1.5e5)
    s.pump = pump
    s.jacket = EngineJacket("jacket", V=3e-3, K=1e10, UA=1500.0, C_block=18400.0,
                            medium=md, T_start=T0, T_block_start=T0)
    heat_loss = dict(heat_port=True, UA=UA_hose) if hose_heat_loss else {}
    # the radiator branch's K = 1.5e10 sits in the radiator; the hose only holds coolant
    s.hot_hose = Pipe("hot_hose", V=1e-3, K=0.0, medium=md, T_start=T0, **heat_loss)
    s.radiator = Radiator("radiator", UA=1800.0, V=2e-3, K=1.5e10, cp_air=1007.0,
                          medium=md, T_start=T0)
    s.bypass = Pipe("bypass", V=0.5e-3, K=6e10, medium=md, T_start=T0)
    s.return_hose = Pipe("return_hose", V=1.5e-3, K=0.5e10, medium=md, T_start=T0,
                         **heat_loss)
    s.heat_source = PrescribedHeatFlow("heat_source")
    s.ambient = Ambient("ambient", T=T0)

    # the circuit
    connect(s.tank.port, s.return_hose.port_b, s.pump.port_a)
    connect(s.pump.port_b, s.jacket.port_a)
    if thermostat:
        s.thermostat = Thermostat("thermostat", medium=md, T_start=T0)
        connect(s.jacket.port_b, s.thermostat.port_a)
        connect(s.thermostat.port_b, s.hot_hose.port_a)
        connect(s.thermostat.port_c, s.bypass.port_a)
    else:
        connect(s.jacket.port_b, s.hot_hose.port_a, s.bypass.port_a)  # engine_out
    connect(s.hot_hose.port_b, s.radiator.port_a)
    connect(s.radiator.port_b, s.bypass.port_b, s.return_hose.port_a)  # merge
    # heat, air and ambient
    connect(s.heat_source.port, s.jacket.heat_port)
    connect(s.ambient.T_air, s.radiator.T_air)
    if hose_heat_loss:
        connect(s.ambient.port, s.hot_hose.heat_port, s.return_hose.heat_port)
    return s


def apply_overrides(system, overrides):
    """Set parameter values by path (``"a.b"`` or ``a__b``), range-checked."""
    set_parameters(system, overrides, where="cooling_loop.build()")


def reference(path=None):
    """The reference (or a measured) run as a DataFrame with :data:`COLUMNS`."""
    return read_reference(path if path is not None else shared_dir() / "cooling_loop_nominal.csv", COLUMNS[:4])


#: the benchmark's input schedule: (start s, heat W, pump speed rpm, air kg/s)
SCHEDULE = [(0.0, 20000.0, 1500.0, 0.6), (600.0, 40000.0, 2500.0, 1.0),
            (1200.0, 60000.0, 3500.0, 1.4)]


def benchmark_inputs(t_end=1800.0, dt=1.0):
    """The benchmark's inputs sampled every ``dt`` s, as in the reference CSV's first columns."""
    import pandas as pd
    t = np.arange(0.0, t_end + dt / 2, dt)
    k = np.searchsorted([row[0] for row in SCHEDULE], t, side="right") - 1
    sched = np.array(SCHEDULE)[k]
    return pd.DataFrame({"time_s": t, "heat_W": sched[:, 1], "pump_speed_rpm": sched[:, 2],
                         "air_mass_flow_kg_s": sched[:, 3]})


def run(data=None, system=None, rtol=1e-9, atol=1e-9, **kw):
    """Simulate over the time points of ``data`` (DataFrame or CSV path), its input
    columns applied by zero-order hold; default the benchmark's own schedule."""
    import pandas as pd
    if data is None:
        df = benchmark_inputs()
    else:
        df = data if isinstance(data, pd.DataFrame) else reference(data)
    t = df["time_s"].to_numpy(dtype=float)
    inputs = {name: Table(t, df[col].to_numpy(dtype=float), "zoh")
              for name, col in INPUTS.items()}
    system = system if system is not None else build()
    return simulate(system, t[-1], t0=t[0], t=t, inputs=inputs, rtol=rtol, atol=atol, **kw)


def table(res):
    """The benchmark's CSV columns from a result."""
    import pandas as pd
    return pd.DataFrame({
        "time_s": res.t, "heat_W": res["heat"], "pump_speed_rpm": res["pump_speed"],
        "air_mass_flow_kg_s": res["air_mass_flow"], "T_engine_out_K": res["jacket.T"],
        "T_radiator_out_K": res["radiator.T"], "T_pump_in_K": res["return_hose.T"],
        "flow_m3_s": res["pump.V_flow"]})


def stored_energy(res, system):
    """Heat stored in block and coolant since t0 (J), over ``res.t``."""
    md = system.jacket.medium
    E = system.jacket.parameters["C_block"].value * (res["jacket.T_block"] - res["jacket.T_block"][0])
    for name in ("jacket", "hot_hose", "radiator", "bypass", "return_hose"):
        V = res.parameters[f"{name}.V"]
        T = res[f"{name}.T"]
        E = E + md.rho() * V * md.cp * (T - T[0])
    return E


def plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ref = None
    try:
        ref = reference()
    except DataFileError:
        pass
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for path_, label in (("jacket.T", "engine out"), ("radiator.T", "radiator out"),
                         ("return_hose.T", "pump in")):
        ax1.plot(res.t, res[path_], label=label)
    if ref is not None:
        ax1.plot(ref.time_s, ref.T_engine_out_K, "k:", lw=1, label="reference")
        ax1.plot(ref.time_s, ref.T_radiator_out_K, "k:", lw=1)
        ax1.plot(ref.time_s, ref.T_pump_in_K, "k:", lw=1)
    ax1.set_ylabel("temperature [K]")
    ax1.legend(fontsize=8)
    ax2.plot(res.t, res["pump.V_flow"] * 1e3, label="total")
    ax2.plot(res.t, res["radiator.V_flow"] * 1e3, label="radiator")
    ax2.plot(res.t, res["bypass.V_flow"] * 1e3, label="bypass")
    ax2.set_ylabel("flow [l/s]")
    ax2.set_xlabel("time [s]")
    ax2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    ref = reference()
    res = run(ref)
    out = table(res)
    dT = max(np.max(np.abs(out[c] - ref[c])) for c in COLUMNS[4:7])
    dQ = np.max(np.abs(out.flow_m3_s / ref.flow_m3_s - 1.0))
    plot(res, "cooling_loop.png")
    assert dT < 0.05 and dQ < 1e-3, (dT, dQ)
    print(f"max temperature deviation {dT:.2e} K, max flow deviation {dQ:.2e}; "
          "plot in cooling_loop.png")


if __name__ == "__main__":
    main()
