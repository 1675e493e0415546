"""Bench experiment: stepwise loading under the feed (power) regulator.

The simplified engine of the method (mean effective pressure times feed
``g``) turns the crankshaft against Hersey-Stribeck friction and the dynamic
brake. The brake, an asynchronous machine in generator mode, holds the shaft
at nominal speed (3000 rpm) through the regulator of its synchronous
frequency. The load demand steps up, 0.2 -> 0.4 -> 0.6 -> 0.8 of the nominal
power N0 = 50 kW, every 5 s; the feed regulator (a limited PID with
anti-windup) raises the feed until the measured load meets the demand.

What to look at: after each step the feed rises first and the load follows
with a delay (the brake takes up the extra torque through the slip); the
speed leaves the nominal and recovers; at the end of each step traction
(indicated minus friction) power and load power are level and equal to the
demand. ``main()`` asserts all of it and writes
``engine_step_loading.png``.
"""

import math

import numpy as np

from benchtwin import Component, connect, simulate
from benchtwin.library.control import PID, Constant, TimeTable
from benchtwin.library.engine import (Crankshaft, DynamicBrake, SimplifiedEngine,
                                      StribeckFriction, andrade_viscosity, reference_pressure)

W0, N0 = 100 * math.pi, 5.0e4          # rad/s (3000 rpm), W
J, V_D, STROKE, N_CYL = 0.25, 2.0e-3, 0.086, 4
P0 = reference_pressure(N0, W0, V_D)   # Pa: pi = 1 gives N0 at W0 (about 1.0 MPa)
PI_MAX = 1.2                           # normalized indicated pressure at full feed
N_BRAKE = 20.0                         # normalized nominal load of the machine
PI_FR = 0.1                            # friction power at W0 as a fraction of N0
STEP_TIMES = [0.0, 5.0, 10.0, 15.0]
DEMAND = [0.2, 0.4, 0.6, 0.8]
T_END = 20.0


def friction_part(name="friction", locked_start=False):
    """Hersey-Stribeck piston friction worth PI_FR N0 at W0 (hydrodynamic there)."""
    h0, T_oil = 5e-6, 363.15
    b = PI_FR * N0 / W0 ** 2  # N m s/rad, the viscous limit
    area = b * math.pi ** 2 * h0 / (N_CYL * andrade_viscosity(T_oil) * STROKE ** 2)
    return StribeckFriction(name, n_cylinders=N_CYL, stroke=STROKE, area=area,
                            p_contact=5e5, h0=h0, T_oil=T_oil, locked_start=locked_start)


def build():
    """Engine, friction and speed-regulated brake; the feed PID tracks the load demand."""
    s = Component("engine_step_loading")
    # the engine and its shaft
    s.crankshaft = Crankshaft("crankshaft", J=J, w_start=W0)
    s.engine = SimplifiedEngine("engine", V_d=V_D, p_me=PI_MAX * P0)
    s.friction = friction_part()
    connect(s.engine.flange, s.crankshaft.flange_a)
    # the brake: holds W0 by its synchronous frequency, starting at the first step's slip
    s0 = 0.5 * (1 + math.sqrt(1 + 4 * DEMAND[0] / N_BRAKE))  # (s - 1) s = demand / n0
    s.brake = DynamicBrake("brake", N0=N0, k=0.5, Ti=0.1, w_sync_start=W0 / s0)
    s.speed_set = Constant("speed_set", k=W0, unit="rad/s")
    s.excitation = Constant("excitation", k=N_BRAKE)
    connect(s.crankshaft.flange_b, s.friction.flange, s.brake.flange)
    connect(s.speed_set.y, s.brake.w_set)
    connect(s.excitation.y, s.brake.load)
    # the feed (power) regulator: demand -> g, measured by the brake's load meter
    s.demand = TimeTable("demand", times=STEP_TIMES, values=DEMAND)
    g0 = (DEMAND[0] + PI_FR) / PI_MAX
    s.feed = PID("feed", k=0.5, Ti=0.15, Td=0.02, Nd=5.0, y_min=0.0, y_max=1.0, y_start=g0,
                 um_start=DEMAND[0])
    connect(s.demand.y, s.feed.u_s)
    connect(s.brake.n, s.feed.u_m)
    connect(s.feed.y, s.engine.g)
    return s


def run(**kw):
    return simulate(build(), T_END, dt=0.01, rtol=1e-8, atol=1e-8, **kw)


def traction_power(res):
    """Indicated minus friction power (W)."""
    return res["engine.P"] - res["friction.tau"] * res["crankshaft.w"]


def table(res):
    import pandas as pd
    return pd.DataFrame({"time_s": res.t, "demand_1": res["demand.y"], "feed_1": res["feed.y"],
                         "load_1": res["brake.machine.n"],
                         "traction_power_W": traction_power(res),
                         "load_power_W": res["brake.machine.P"],
                         "omega_rad_s": res["crankshaft.w"]})


def plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a1, a2, a3) = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    a1.plot(res.t, res["feed.y"], label="feed g")
    a1.plot(res.t, res["brake.machine.n"], label="load P/N0")
    a1.plot(res.t, res["demand.y"], "k:", label="load demand")
    a1.set_ylabel("normalized")
    a1.legend(fontsize=8)
    a2.plot(res.t, traction_power(res) / 1e3, label="traction power")
    a2.plot(res.t, res["brake.machine.P"] / 1e3, "--", label="load power")
    a2.set_ylabel("power [kW]")
    a2.legend(fontsize=8)
    a3.plot(res.t, res["crankshaft.w"] * 30 / math.pi, label="crankshaft")
    a3.plot(res.t, res["brake.machine.w_sync"] * 30 / math.pi, label="brake synchronous")
    a3.set_ylabel("speed [rpm]")
    a3.set_xlabel("time [s]")
    a3.legend(fontsize=8)
    for a in (a1, a2, a3):
        a.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def progress(t, x, t0, t_at, x_end):
    """Fraction of the rise from just before ``t0`` to ``x_end`` done at ``t_at``."""
    before = x[np.searchsorted(t, t0) - 1]
    return (np.interp(t_at, t, x) - before) / (x_end - before)


def check(res):
    """Assert what the experiment shows; return a summary per step."""
    t, w = res.t, res["crankshaft.w"]
    g, n = res["feed.y"], res["brake.machine.n"]
    rows = []
    for k, (t0, demand) in enumerate(zip(STEP_TIMES, DEMAND)):
        t1 = STEP_TIMES[k + 1] if k + 1 < len(STEP_TIMES) else T_END
        end = np.searchsorted(t, t1 - 0.05)
        span = (t > t0) & (t < t1)
        # level: the load meets the demand, traction and load power are equal, speed nominal
        assert abs(n[end] - demand) < 1e-3 * demand, (k, n[end])
        assert abs(traction_power(res)[end] / res["brake.machine.P"][end] - 1) < 1e-3
        assert abs(w[end] / W0 - 1) < 1e-4, (k, w[end])
        # the feed covers load and friction: g = (n + pi_fr) / pi_max
        assert abs(g[end] - (demand + PI_FR) / PI_MAX) < 2e-3, (k, g[end])
        dev = np.max(np.abs(w[span] / W0 - 1))
        if k:
            assert dev > 1e-3, (k, dev)  # the step is felt in the speed ...
            # ... the feed leads and the load follows: half of each rise, feed first
            # ... the feed leads and the load follows: just after the step the feed has
            # done more of its rise than the load
            lead = [progress(t, g, t0, t0 + d, g[end]) - progress(t, n, t0, t0 + d, n[end])
                    for d in (0.01, 0.02, 0.03)]
            assert min(lead) > 0.0, (k, lead)
            rows.append((demand, g[end], dev, lead[0]))
    return rows


def main():
    res = run()
    plot(res, "engine_step_loading.png")
    for demand, g, dev, lead in check(res):
        print(f"demand {demand:.1f}: feed {g:.4f}, peak speed deviation {100 * dev:.2f} %, "
              f"10 ms after the step the feed is {100 * lead:.0f} % of its rise ahead of the load")
    print("plot in engine_step_loading.png")


if __name__ == "__main__":
    main()
