"""Parallel cooling (after Modelica.Thermal.FluidHeatFlow.Examples.ParallelCooling).

1 kg/s of MSL's unit medium (cp = 1 J/(kg K)) splits into two equal pipes,
one cooling a 5 W source and one a 10 W source (each through 1 W/K), then
merges in an ideal junction and flows through a third pipe.

What to look at: the split is even (equal pipes), so the branches warm by
Q_i / (cp m_flow / 2) = 10 K and 20 K, the sources sit Q_i / G = 5 K and
10 K above their coolant, and the mixed coolant warms by
(Q_1 + Q_2) / (cp m_flow) = 15 K. ``main()`` asserts these.
"""

from benchtwin import Component, connect, simulate
from benchtwin.library.thermal import FixedHeatFlow, HeatCapacitor, ThermalConductor
from benchtwin.library.thermofluid import UNIT_MEDIUM, MassFlowSource, Pipe, Reservoir

T_AMB = 293.15   # K
Q1, Q2 = 5.0, 10.0  # W
G = 1.0          # W/K
M_FLOW = 1.0     # kg/s


def _heated_branch(s, i, Q):
    setattr(s, f"source{i}", FixedHeatFlow(f"source{i}", Q_flow=Q))
    setattr(s, f"capacitor{i}", HeatCapacitor(f"capacitor{i}", C=0.1, T_start=T_AMB))
    setattr(s, f"convection{i}", ThermalConductor(f"convection{i}", G=G))
    pipe = Pipe(f"pipe{i}", V=0.1, K=1.0, heat_port=True, medium=UNIT_MEDIUM, T_start=T_AMB)
    setattr(s, f"pipe{i}", pipe)
    connect(getattr(s, f"source{i}").port, getattr(s, f"capacitor{i}").port,
            getattr(s, f"convection{i}").port_a)
    connect(getattr(s, f"convection{i}").port_b, pipe.heat_port)
    return pipe


def build():
    md = UNIT_MEDIUM
    s = Component("parallel_cooling")
    s.ambient1 = Reservoir("ambient1", p=0.0, T=T_AMB, medium=md)
    s.pump = MassFlowSource("pump", m_flow=M_FLOW, medium=md)
    p1, p2 = _heated_branch(s, 1, Q1), _heated_branch(s, 2, Q2)
    s.pipe3 = Pipe("pipe3", V=0.1, K=1.0, medium=md, T_start=T_AMB)
    s.ambient2 = Reservoir("ambient2", p=0.0, T=T_AMB, medium=md)
    connect(s.ambient1.port, s.pump.port_a)
    connect(s.pump.port_b, p1.port_a, p2.port_a)        # split: an ideal junction
    connect(p1.port_b, p2.port_b, s.pipe3.port_a)       # merge: ideal mixing
    connect(s.pipe3.port_b, s.ambient2.port)
    return s


def run(t_end=10.0, dt=5e-3, **kw):
    """MSL runs 1 s; the slowest mode (0.46 s) needs about 10 s to settle below 1e-8 K."""
    return simulate(build(), t_end, dt=dt, rtol=1e-9, atol=1e-9, **kw)


def summary(res):
    f = res.final
    return {"m_flow1": f("pipe1.m_flow"), "m_flow2": f("pipe2.m_flow"),
            "dTCoolant1": f("pipe1.T") - T_AMB, "dTCoolant2": f("pipe2.T") - T_AMB,
            "dTtoPipe1": f("capacitor1.T") - f("pipe1.T"),
            "dTtoPipe2": f("capacitor2.T") - f("pipe2.T"),
            "dTmixedCoolant": f("pipe3.T") - T_AMB}


def expected(cp=1.0):
    return {"m_flow1": M_FLOW / 2, "m_flow2": M_FLOW / 2,
            "dTCoolant1": Q1 / (cp * M_FLOW / 2), "dTCoolant2": Q2 / (cp * M_FLOW / 2),
            "dTtoPipe1": Q1 / G, "dTtoPipe2": Q2 / G,
            "dTmixedCoolant": (Q1 + Q2) / (cp * M_FLOW)}


def plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for name, label in (("pipe1.T", "branch 1 (5 W)"), ("pipe2.T", "branch 2 (10 W)"),
                        ("pipe3.T", "after the merge")):
        ax.plot(res.t, res[name] - T_AMB, label=label)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("coolant over ambient [K]")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    res = run()
    plot(res, "parallel_cooling.png")
    got, want = summary(res), expected()
    for k in want:
        assert abs(got[k] - want[k]) < 1e-5, (k, got[k], want[k])
    print(", ".join(f"{k} = {v:.6f}" for k, v in got.items()) + "; plot in parallel_cooling.png")


if __name__ == "__main__":
    main()
