"""Simple cooling (after Modelica.Thermal.FluidHeatFlow.Examples.SimpleCooling).

A 10 W source with a small heat capacity gives its heat through a 1 W/K
conductance to coolant flowing at 1 kg/s from one reservoir to another.
The medium is MSL's unit medium (rho = 1 kg/m3, cp = 1 J/(kg K)), so the
numbers are MSL's documented ones.

What to look at: at steady state the coolant warms by Q / (cp m_flow) = 10 K
(MSL's documentation writes "Losses * cp * massFlow", which is dimensionally
wrong), the source sits Q / G = 10 K above the coolant, 20 K above ambient.
``main()`` asserts these and the energy balance.
"""

import numpy as np

from benchtwin import Component, connect, simulate
from benchtwin.library.thermal import FixedHeatFlow, HeatCapacitor, ThermalConductor
from benchtwin.library.thermofluid import UNIT_MEDIUM, MassFlowSource, Pipe, Reservoir

T_AMB = 293.15   # K
Q = 10.0         # W, heat of the source
G = 1.0          # W/K, source to coolant
M_FLOW = 1.0     # kg/s (1 m3/s of the unit medium)


def build(m_flow=M_FLOW):
    """Reservoir -> flow source -> heated pipe -> reservoir; source = heat flow + capacitor."""
    md = UNIT_MEDIUM
    s = Component("simple_cooling")
    s.ambient1 = Reservoir("ambient1", p=0.0, T=T_AMB, medium=md)
    s.pump = MassFlowSource("pump", m_flow=m_flow, medium=md) if m_flow is not None \
        else MassFlowSource("pump", medium=md)
    s.pipe = Pipe("pipe", V=0.1, K=1.0, heat_port=True, medium=md, T_start=T_AMB)
    s.ambient2 = Reservoir("ambient2", p=0.0, T=T_AMB, medium=md)
    s.source = FixedHeatFlow("source", Q_flow=Q)
    s.capacitor = HeatCapacitor("capacitor", C=0.1, T_start=T_AMB)
    s.convection = ThermalConductor("convection", G=G)
    connect(s.ambient1.port, s.pump.port_a)
    connect(s.pump.port_b, s.pipe.port_a)
    connect(s.pipe.port_b, s.ambient2.port)
    connect(s.source.port, s.capacitor.port, s.convection.port_a)
    connect(s.convection.port_b, s.pipe.heat_port)
    return s


def run(t_end=5.0, dt=1e-3, system=None, **kw):
    """MSL runs 1 s; 5 s lets the slowest mode (time constant 0.26 s) settle below 1e-6 K."""
    return simulate(system or build(), t_end, dt=dt, rtol=1e-9, atol=1e-9, **kw)


def summary(res):
    """MSL's three outputs at the last time point (K)."""
    return {"dTSource": res.final("capacitor.T") - T_AMB,
            "dTtoPipe": res.final("capacitor.T") - res.final("pipe.T"),
            "dTCoolant": res.final("pipe.T") - T_AMB}


def energy_imbalance(res, cp=1.0):
    """Heat in minus (heat stored + enthalpy carried out), relative to heat in."""
    t = res.t
    carried = np.trapezoid(res["pipe.m_flow"] * cp * (res["pipe.T"] - T_AMB), t)
    stored = 0.1 * (res.final("capacitor.T") - T_AMB) + \
        1.0 * 0.1 * cp * (res.final("pipe.T") - T_AMB)
    heat = Q * (t[-1] - t[0])
    return (heat - stored - carried) / heat


def plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(res.t, res["capacitor.T"] - T_AMB, label="source over ambient")
    ax.plot(res.t, res["pipe.T"] - T_AMB, label="coolant outlet over ambient")
    ax.axhline(Q / (1.0 * M_FLOW), ls=":", c="k", lw=1, label="Q / (cp m_flow)")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("temperature rise [K]")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    res = run()
    plot(res, "simple_cooling.png")
    s = summary(res)
    assert abs(s["dTCoolant"] - Q / (1.0 * M_FLOW)) < 1e-5, s
    assert abs(s["dTtoPipe"] - Q / G) < 1e-5, s
    assert abs(s["dTSource"] - 20.0) < 1e-5, s
    assert abs(energy_imbalance(res)) < 1e-5
    print(", ".join(f"{k} = {v:.6f} K" for k, v in s.items()) + "; plot in simple_cooling.png")


if __name__ == "__main__":
    main()
