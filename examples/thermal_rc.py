"""Thermal RC decay: a hot mass cooling through a wall to a fixed ambient.

What to look at: ``mass.T`` falls from 400 K towards 300 K as
``300 + 100 exp(-t / (C / G))``, time constant C/G = 5 s; ``main()`` checks it.
"""

import numpy as np

from benchtwin import Component, connect, simulate
from benchtwin.library.thermal import FixedTemperature, HeatCapacitor, ThermalConductor

C, G, T0, T_AMB = 10.0, 2.0, 400.0, 300.0  # J/K, W/K, K, K


def build():
    """Mass -- wall -- ambient."""
    system = Component("thermal_rc")
    system.mass = HeatCapacitor("mass", C=C, T_start=T0)
    system.wall = ThermalConductor("wall", G=G)
    system.ambient = FixedTemperature("ambient", T=T_AMB)
    connect(system.mass.port, system.wall.port_a)
    connect(system.wall.port_b, system.ambient.port)
    return system


def run(t_end=25.0, dt=0.05, **kw):
    return simulate(build(), t_end, dt=dt, rtol=1e-10, atol=1e-10, **kw)


def analytic(t):
    return T_AMB + (T0 - T_AMB) * np.exp(-np.asarray(t) * G / C)


def table(res):
    import pandas as pd
    return pd.DataFrame({"time_s": res.t, "T_mass_K": res["mass.T"],
                         "Q_wall_W": res["wall.Q_flow"]})


def plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(res.t, res["mass.T"], label="benchtwin")
    ax.plot(res.t, analytic(res.t), "--", label="300 + 100 exp(-t/5)")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("mass temperature [K]")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    res = run()
    plot(res, "thermal_rc.png")
    err = np.max(np.abs(res["mass.T"] - analytic(res.t)))
    assert err < 1e-6 * (T0 - T_AMB), err
    print(f"max deviation from exp(-t/RC): {err:.2e} K; plot in thermal_rc.png")


if __name__ == "__main__":
    main()
