"""Bench experiment (1): one cylinder through its gas-exchange phases, with and without knock.

A single-cylinder spark-ignition engine held at 2000 rpm by the bench
(constant speed), part-throttled, fuelled at lambda = 1: ambient ->
throttle -> injector -> intake manifold -> cylinder -> exhaust manifold ->
tailpipe -> ambient, wall at the block temperature.

What to look at: cylinder pressure and temperature over the crank angle of
the last simulated cycle (intake 0-180 deg, compression 180-360, expansion
360-540, exhaust 540-720). With a 98-octane fuel the Livengood-Wu integral
stays below 1 until the flame has burned the charge: a normal cycle. With a
poor 60-octane fuel it reaches 1 during combustion, the end gas self-ignites
and the pressure rises steeply to a higher peak. ``main()`` checks both and
reports the wall time per simulated cycle.
"""

import math

import numpy as np

from benchtwin import Component, build as compile_system, connect, simulate
from benchtwin.library.engine import (BURNED, GasBoundary, LambdaInjector, Manifold,
                                      PhysicalCylinder, Throttle, knock_onset)
from benchtwin.library.engine.throttle import Orifice
from benchtwin.library.mechanical import ConstantSpeed
from benchtwin.library.thermal import FixedTemperature

SPEED_RPM = 2000.0
W = SPEED_RPM * 2.0 * math.pi / 60.0       # rad/s
CYCLE_S = 4.0 * math.pi / W                 # s, one four-stroke cycle
GEOMETRY = dict(bore=0.081, stroke=0.0864, conrod=0.144, compression_ratio=10.0)
VALVES = dict(lift_intake=0.009, lift_exhaust=0.008, d_intake=0.031, d_exhaust=0.027)
Z_STOICH = 1.0 / (1.0 + 14.7)               # fuel mass fraction at lambda = 1
OCTANE_NORMAL, OCTANE_POOR = 98.0, 60.0
THROTTLE = 0.2


def build(**cylinder):
    """The bench: gas path, one physical cylinder, speed held, wall at 420 K."""
    s = Component("engine_cycle")
    s.ambient = GasBoundary("ambient", p=1.0e5, T=298.15)
    s.throttle = Throttle("throttle", diameter=0.022)
    s.injector = LambdaInjector("injector", h_vap=3.5e5)
    s.intake = Manifold("intake", V=1.0e-3, p_start=0.8e5, T_start=300.0, Z_start=Z_STOICH)
    s.cyl = PhysicalCylinder("cyl", **GEOMETRY, **VALVES, **cylinder)
    s.exhaust = Manifold("exhaust", V=1.0e-3, gas=BURNED, p_start=1.05e5, T_start=900.0,
                         Z_start=Z_STOICH)
    s.tailpipe = Orifice("tailpipe", CdA=3.0e-4, gas=BURNED)
    s.outlet = GasBoundary("outlet", p=1.0e5, T=298.15, gas=BURNED)
    s.bench = ConstantSpeed("bench", w_fixed=W)
    s.block = FixedTemperature("block", T=420.0)
    connect(s.ambient.port, s.throttle.port_a)
    connect(s.throttle.port_b, s.injector.port_a)
    connect(s.injector.port_b, s.intake.port_1)
    connect(s.intake.port_2, s.cyl.intake)
    connect(s.cyl.exhaust, s.exhaust.port_1)
    connect(s.exhaust.port_2, s.tailpipe.port_a)
    connect(s.tailpipe.port_b, s.outlet.port)
    connect(s.cyl.flange, s.bench.flange)
    connect(s.cyl.wall, s.block.port)
    return s


_compiled = {}


def run(octane=OCTANE_NORMAL, cycles=4, throttle=THROTTLE, points_per_cycle=720, rtol=1e-6,
        params=None, **cylinder):
    """Simulate ``cycles`` cycles; ``cylinder`` overrides cylinder parameters by name
    (``spark=...``), ``params`` any parameter by path (``{"cyl.spark": ...}``)."""
    if "sys" not in _compiled:
        _compiled["sys"] = compile_system(build())
    p = {"cyl.octane": octane}
    p.update({f"cyl.{k}": v for k, v in cylinder.items()})
    p.update(params or {})
    return simulate(_compiled["sys"], cycles * CYCLE_S, dt=CYCLE_S / points_per_cycle,
                    rtol=rtol, atol=1e-10, params=p,
                    inputs={"throttle.position": throttle, "injector.lambda_target": 1.0})


def last_cycle(res):
    """Index slice of the last full cycle of ``res`` (phi from 0 to 720 deg)."""
    n = int(round(CYCLE_S / (res.t[1] - res.t[0])))
    return slice(len(res.t) - 1 - n, len(res.t))


def summary(res):
    """Peak pressure and temperature, knock onset, work and efficiency of the last cycle."""
    sl = last_cycle(res)
    phi = np.linspace(0.0, 720.0, sl.stop - sl.start)  # the grid holds whole cycles from 0 deg
    dW = res["cyl.W_ind"][sl][-1] - res["cyl.W_ind"][sl][0]
    dE = res["cyl.E_comb"][sl][-1] - res["cyl.E_comb"][sl][0]
    burned = 1.0 - res["cyl.m_fuel"][sl] / max(res["cyl.m_fuel"][sl].max(), 1e-30)
    onset = knock_onset(phi, res["cyl.knock_integral"][sl])
    k = int(np.argmax(res["cyl.p"][sl]))
    return {
        "p_max_bar": float(res["cyl.p"][sl][k] / 1e5), "phi_p_max_deg": float(phi[k]),
        "T_max_K": float(res["cyl.T"][sl].max()),
        "knock_integral_max": float(res["cyl.knock_integral"][sl].max()),
        "knock_onset_deg": onset,
        "burned_at_onset": None if onset is None else float(np.interp(onset, phi, burned)),
        "W_ind_J": float(dW), "heat_released_J": float(dE),
        "efficiency": float(dW / dE) if dE > 0 else float("nan"),
        "p_intake_bar": float(res["intake.p"][sl].mean() / 1e5),
        "residual_fraction": float(np.interp(220.0, phi, res["cyl.xb"][sl])),
        "wall_s_per_cycle": res.stats["wall_s"] / (res.t[-1] / CYCLE_S),
    }


def table(res):
    import pandas as pd
    return pd.DataFrame({"time_s": res.t, "phi_deg": res["cyl.phi"], "p_cyl_Pa": res["cyl.p"],
                         "T_cyl_K": res["cyl.T"], "V_cyl_m3": res["cyl.V"],
                         "knock_integral": res["cyl.knock_integral"],
                         "m_flow_intake_kg_s": res["cyl.intake.m_flow"],
                         "m_flow_exhaust_kg_s": res["cyl.exhaust.m_flow"]})


def plot(results, path):
    """Pressure, temperature and Livengood-Wu integral over the last cycle, per case:
    ``results`` maps labels to Results, or is one Result (as `benchtwin simulate` gives)."""
    if not isinstance(results, dict):
        results = {f"ON {results.parameters['cyl.octane']:.0f}": results}
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(3, 1, figsize=(7.5, 8), sharex=True)
    for label, res in results.items():
        sl = last_cycle(res)
        phi = np.linspace(0.0, 720.0, sl.stop - sl.start)
        axes[0].semilogy(phi, res["cyl.p"][sl] / 1e5, label=label)
        axes[1].plot(phi, res["cyl.T"][sl], label=label)
        axes[2].plot(phi, res["cyl.knock_integral"][sl], label=label)
    for ax in axes:
        for edge in (180, 360, 540):
            ax.axvline(edge, color="0.8", lw=0.8)
        ax.grid(True, alpha=0.3)
    axes[2].axhline(1.0, color="k", ls="--", lw=0.8)
    axes[0].set_ylabel("cylinder pressure [bar]\n(log scale: gas exchange visible)")
    axes[1].set_ylabel("gas temperature [K]")
    axes[2].set_ylabel("Livengood-Wu integral")
    axes[2].set_xlabel("crank angle [deg]  (intake | compression | expansion | exhaust)")
    axes[0].legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    normal = run(OCTANE_NORMAL)
    poor = run(OCTANE_POOR)
    plot({f"ON {OCTANE_NORMAL:.0f}: normal cycle": normal,
          f"ON {OCTANE_POOR:.0f}: self-ignition": poor}, "engine_cycle.png")
    a, b = summary(normal), summary(poor)
    for name, s in (("normal", a), ("self-ignition", b)):
        print(f"{name:>14}: p_max {s['p_max_bar']:.1f} bar at {s['phi_p_max_deg']:.0f} deg, "
              f"T_max {s['T_max_K']:.0f} K, LW integral max {s['knock_integral_max']:.2f}, "
              f"onset {s['knock_onset_deg']}, W_ind {s['W_ind_J']:.1f} J, "
              f"eta_i {s['efficiency']:.3f}, p_intake {s['p_intake_bar']:.2f} bar, "
              f"residual {s['residual_fraction']:.3f}, {1e3 * s['wall_s_per_cycle']:.1f} ms/cycle")
    # normal cycle: the end gas is burned by the flame before it can self-ignite
    assert a["knock_onset_deg"] is None, a
    # poor fuel: self-ignition during combustion, with unburned charge left, and a higher peak
    assert b["knock_onset_deg"] is not None and 360.0 < b["knock_onset_deg"] < 420.0, b
    assert b["burned_at_onset"] < 0.95, b
    assert b["p_max_bar"] > 1.1 * a["p_max_bar"], (a, b)
    # gas exchange: throttled intake below ambient, residual gas trapped at IVC
    assert a["p_intake_bar"] < 0.95 and 0.02 < a["residual_fraction"] < 0.3, a
    # plausible part-load indicated efficiency of an r_c = 10 engine (Otto limit 0.60)
    assert 0.25 < a["efficiency"] < 0.45, a
    print("plot in engine_cycle.png")
    return a, b


if __name__ == "__main__":
    main()
