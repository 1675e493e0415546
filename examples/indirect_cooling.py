"""Indirect cooling (after Modelica.Thermal.FluidHeatFlow.Examples.IndirectCooling).

A 10 W source heats a closed inner circuit (1 kg/s of MSL's unit medium,
cp = 1 J/(kg K)); a :class:`HeatExchanger` (UA = 1 W/K) passes the heat to
an open outer circuit (1 kg/s from one reservoir to another). The inner
circuit is hydraulically separate, so it has its own pressure reference
(an expansion tank at 1e4 Pa); without it the model is rejected with a
``NetworkReferenceError`` naming the inner circuit's parts.

What to look at: at steady state each step is 10 K — the outer coolant
warms by Q / (cp m_outer), the exchanger's two sides differ by Q / UA, the
inner coolant warms by Q / (cp m_inner) and the source sits Q / G above
it: 40 K over ambient in all. ``main()`` asserts these.
"""

from benchtwin import Component, connect, simulate
from benchtwin.library.thermal import FixedHeatFlow, HeatCapacitor, ThermalConductor
from benchtwin.library.thermofluid import (UNIT_MEDIUM, ExpansionTank, HeatExchanger,
                                           MassFlowSource, Pipe, Reservoir)

T_AMB = 293.15          # K
Q, G, UA = 10.0, 1.0, 1.0   # W, W/K, W/K
M_INNER = M_OUTER = 1.0     # kg/s


def build(inner_reference=True):
    md = UNIT_MEDIUM
    s = Component("indirect_cooling")
    # outer, open circuit
    s.ambient1 = Reservoir("ambient1", p=0.0, T=T_AMB, medium=md)
    s.outer_pump = MassFlowSource("outer_pump", m_flow=M_OUTER, medium=md)
    s.ambient2 = Reservoir("ambient2", p=0.0, T=T_AMB, medium=md)
    s.cooler = HeatExchanger("cooler", UA=UA, V_1=0.1, V_2=0.1, K_1=1.0, K_2=1.0,
                             medium_1=md, medium_2=md, T_start_1=T_AMB, T_start_2=T_AMB)
    connect(s.ambient1.port, s.outer_pump.port_a)
    connect(s.outer_pump.port_b, s.cooler.port_c)
    connect(s.cooler.port_d, s.ambient2.port)
    # inner, closed circuit: pump -> cooler side 1 -> heated pipe -> pump
    s.inner_pump = MassFlowSource("inner_pump", m_flow=M_INNER, medium=md)
    s.pipe1 = Pipe("pipe1", V=0.1, K=1000.0, heat_port=True, medium=md, T_start=T_AMB)
    connect(s.inner_pump.port_b, s.cooler.port_a)
    if inner_reference:
        s.tank = ExpansionTank("tank", p=1e4)
        connect(s.cooler.port_b, s.pipe1.port_a, s.tank.port)
    else:
        connect(s.cooler.port_b, s.pipe1.port_a)
    connect(s.pipe1.port_b, s.inner_pump.port_a)
    # the heat source
    s.source = FixedHeatFlow("source", Q_flow=Q)
    s.capacitor = HeatCapacitor("capacitor", C=0.05, T_start=T_AMB)
    s.conductor = ThermalConductor("conductor", G=G)
    connect(s.source.port, s.capacitor.port, s.conductor.port_a)
    connect(s.conductor.port_b, s.pipe1.heat_port)
    return s


def run(t_end=15.0, dt=5e-3, **kw):
    """MSL runs 1.5 s; the slowest mode needs about 15 s to settle below 1e-7 K."""
    return simulate(build(), t_end, dt=dt, rtol=1e-9, atol=1e-9, **kw)


def summary(res):
    f = res.final
    return {"dTSource": f("capacitor.T") - T_AMB,
            "dTtoPipe": f("capacitor.T") - f("pipe1.T"),
            "dTinnerCoolant": f("pipe1.T") - f("cooler.T_1"),
            "dTCooler": f("cooler.T_1") - f("cooler.T_2"),
            "dTouterCoolant": f("cooler.T_2") - T_AMB}


def expected(cp=1.0):
    return {"dTSource": Q / G + Q / (cp * M_INNER) + Q / UA + Q / (cp * M_OUTER),
            "dTtoPipe": Q / G, "dTinnerCoolant": Q / (cp * M_INNER), "dTCooler": Q / UA,
            "dTouterCoolant": Q / (cp * M_OUTER)}


def plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for name, label in (("capacitor.T", "source"), ("pipe1.T", "inner, after source"),
                        ("cooler.T_1", "inner, after cooler"), ("cooler.T_2", "outer outlet")):
        ax.plot(res.t, res[name] - T_AMB, label=label)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("over ambient [K]")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    res = run()
    plot(res, "indirect_cooling.png")
    got, want = summary(res), expected()
    for k in want:
        assert abs(got[k] - want[k]) < 1e-5, (k, got[k], want[k])
    assert abs(res.final("tank.port.m_flow")) < 1e-9
    print(", ".join(f"{k} = {v:.6f} K" for k, v in got.items()) + "; plot in indirect_cooling.png")


if __name__ == "__main__":
    main()
