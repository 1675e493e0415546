"""Pump drop-out (after Modelica.Thermal.FluidHeatFlow.Examples.PumpDropOut).

SimpleCooling's circuit with a pump that runs for 0.2 s, ramps down to zero
flow over 0.2 s, stays off for 0.2 s and ramps back up over 0.2 s.

What to look at: while the flow is zero the coolant carries nothing away,
so source and pipe together warm at exactly Q / (C_source + C_pipe) =
50 K/s; temperatures stay finite and smooth through the zero-flow phase and
return to SimpleCooling's steady state (coolant 10 K over ambient) after
the restart. ``main()`` asserts these and the energy balance of the run.
"""

import numpy as np

from benchtwin import Table, simulate
from benchtwin.examples.simple_cooling import M_FLOW, Q, T_AMB, build as build_simple

#: the pump's flow (kg/s): MSL's DoubleRamp
RAMP = Table([0.0, 0.2, 0.4, 0.6, 0.8, 2.0], [M_FLOW, M_FLOW, 0.0, 0.0, M_FLOW, M_FLOW],
             kind="linear")
C_SOURCE, C_PIPE = 0.1, 0.1  # J/K (pipe: rho V cp = 1 * 0.1 * 1)


def build():
    return build_simple(m_flow=None)


def run(t_end=5.0, dt=1e-3, **kw):
    """MSL runs 2 s; 5 s lets the restarted circuit settle below 1e-5 K."""
    return simulate(build(), t_end, dt=dt, inputs={"pump.m_flow_set": RAMP}, rtol=1e-9,
                    atol=1e-9, **kw)


def stored(res):
    """Heat stored in source and pipe coolant since t = 0 (J)."""
    return C_SOURCE * (res["capacitor.T"] - T_AMB) + C_PIPE * (res["pipe.T"] - T_AMB)


def energy_imbalance(res, cp=1.0):
    """(heat in - stored - carried out) / heat in over the run; carried by trapezoid."""
    carried = np.trapezoid(res["pipe.m_flow"] * cp * (res["pipe.T"] - T_AMB), res.t)
    heat = Q * (res.t[-1] - res.t[0])
    return (heat - stored(res)[-1] - carried) / heat


def plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(6, 5), sharex=True)
    ax1.plot(res.t, res["pipe.m_flow"])
    ax1.set_ylabel("coolant flow [kg/s]")
    ax2.plot(res.t, res["capacitor.T"] - T_AMB, label="source over ambient")
    ax2.plot(res.t, res["pipe.T"] - T_AMB, label="coolant over ambient")
    ax2.set_ylabel("temperature rise [K]")
    ax2.set_xlabel("time [s]")
    ax2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def zero_flow_heating_rate(res):
    """Slope (K/s) of the heat-capacity-weighted mean temperature over [0.4, 0.6] s."""
    t = res.t
    k0, k1 = np.searchsorted(t, 0.4 - 1e-12), np.searchsorted(t, 0.6 - 1e-12)
    E = stored(res)
    return (E[k1] - E[k0]) / (t[k1] - t[k0]) / (C_SOURCE + C_PIPE)


def main():
    res = run()
    plot(res, "pump_dropout.png")
    rate = zero_flow_heating_rate(res)
    assert abs(rate - Q / (C_SOURCE + C_PIPE)) < 1e-4 * Q / (C_SOURCE + C_PIPE), rate
    # bounded: never above the adiabatic heating of the whole run
    bound = T_AMB + Q * res.t[-1] / (C_SOURCE + C_PIPE)
    assert np.all(np.isfinite(res["pipe.T"])) and np.max(res["capacitor.T"]) < bound
    assert np.all(res["pipe.T"] >= T_AMB - 1e-9)
    assert abs(res.final("pipe.T") - T_AMB - Q / M_FLOW) < 1e-4
    assert abs(energy_imbalance(res)) < 1e-5
    print(f"zero-flow heating {rate:.6f} K/s (expected {Q / (C_SOURCE + C_PIPE)}), peak "
          f"source {np.max(res['capacitor.T']) - T_AMB:.3f} K over ambient; plot in pump_dropout.png")


if __name__ == "__main__":
    main()
