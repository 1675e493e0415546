"""Bench experiment: frequency control from rest, then load added.

The speed regulator (a limited PI with anti-windup) sets the feed ``g`` of
the simplified engine. Its setpoint is switched on at 1 s and ramps up to
the nominal 3000 rpm in 4 s; the engine starts from rest, where its
Hersey-Stribeck friction holds it until the driving torque exceeds the
breakaway torque. The brake, an asynchronous machine fed at a fixed
synchronous frequency 5 % below nominal, is at zero relative load during the
run-up; then its load (excitation ``n0``) is raised in three steps.

What to look at: the speed follows the ramp and settles at nominal; every
load step pulls the speed down briefly, the regulator raises the feed and
brings the speed back to nominal, where traction and load power level out.
``main()`` asserts this and writes ``engine_frequency_control.png``.
"""

import math

import numpy as np

from benchtwin import Component, connect, simulate
from benchtwin.library.control import PI, Constant, Ramp, TimeTable
from benchtwin.library.engine import Crankshaft, DynamicBrake, SimplifiedEngine
from benchtwin.library.mechanical import SpeedSensor

try:  # the bench of the step-loading example: as a package module, or from a script
    from .engine_step_loading import (J, N0, P0, PI_FR, PI_MAX, V_D, W0, friction_part,
                                      traction_power)
except ImportError:
    from benchtwin.examples.engine_step_loading import (J, N0, P0, PI_FR, PI_MAX, V_D, W0,
                                                        friction_part, traction_power)

W_SYNC = 0.95 * W0                       # rad/s, brake supply frequency
LOAD_TIMES = [0.0, 8.0, 14.0, 20.0]      # s
LOAD_LEVELS = [0.0, 5.0, 10.0, 15.0]     # n0 of the machine
T_END = 26.0


def load_at_nominal(n0):
    """Normalized brake load ``n0 (s - 1) s`` at the nominal speed, ``s = W0 / W_SYNC``."""
    s = W0 / W_SYNC
    return n0 * (s - 1) * s


def build():
    """Engine from rest under the speed regulator; brake at fixed synchronous frequency."""
    s = Component("engine_frequency_control")
    s.crankshaft = Crankshaft("crankshaft", J=J, w_start=0.0)
    s.engine = SimplifiedEngine("engine", V_d=V_D, p_me=PI_MAX * P0)
    s.friction = friction_part(locked_start=True)  # at rest: static friction holds
    s.brake = DynamicBrake("brake", N0=N0, regulated=False)
    s.sensor = SpeedSensor("sensor")
    connect(s.engine.flange, s.crankshaft.flange_a)
    connect(s.crankshaft.flange_b, s.friction.flange, s.brake.flange, s.sensor.flange)
    # the brake: fixed supply frequency, load raised in steps after the run-up
    s.supply = Constant("supply", k=W_SYNC, unit="rad/s")
    s.load = TimeTable("load", times=LOAD_TIMES, values=LOAD_LEVELS)
    connect(s.supply.y, s.brake.w_set)
    connect(s.load.y, s.brake.load)
    # the speed regulator: setpoint ramps 0 -> W0 over 1..5 s; its output is the feed
    s.setpoint = Ramp("setpoint", height=W0, duration=4.0, start_time=1.0, unit="rad/s")
    s.governor = PI("governor", k=0.1, Ti=0.3, y_min=0.0, y_max=1.0, u_unit="rad/s")
    connect(s.setpoint.y, s.governor.u_s)
    connect(s.sensor.w, s.governor.u_m)
    connect(s.governor.y, s.engine.g)
    return s


def run(**kw):
    return simulate(build(), T_END, dt=0.01, rtol=1e-8, atol=1e-8, **kw)


def table(res):
    import pandas as pd
    return pd.DataFrame({"time_s": res.t, "setpoint_rad_s": res["setpoint.y"],
                         "omega_rad_s": res["crankshaft.w"], "feed_1": res["governor.y"],
                         "load_1": res["brake.machine.n"],
                         "traction_power_W": traction_power(res),
                         "load_power_W": res["brake.machine.P"]})


def plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a1, a2, a3) = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    a1.plot(res.t, res["crankshaft.w"] * 30 / math.pi, label="crankshaft")
    a1.plot(res.t, res["setpoint.y"] * 30 / math.pi, "k:", label="setpoint")
    a1.set_ylabel("speed [rpm]")
    a1.legend(fontsize=8)
    a2.plot(res.t, res["governor.y"], label="feed g")
    a2.plot(res.t, res["brake.machine.n"], label="load P/N0")
    a2.set_ylabel("normalized")
    a2.legend(fontsize=8)
    a3.plot(res.t, traction_power(res) / 1e3, label="traction power")
    a3.plot(res.t, res["brake.machine.P"] / 1e3, "--", label="load power")
    a3.set_ylabel("power [kW]")
    a3.set_xlabel("time [s]")
    a3.legend(fontsize=8)
    for a in (a1, a2, a3):
        a.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def check(res):
    """Assert what the experiment shows; return (n0, feed, load, dip) per load level."""
    t, w, g = res.t, res["crankshaft.w"], res["governor.y"]
    n, P_t, P_l = res["brake.machine.n"], traction_power(res), res["brake.machine.P"]
    # the engine sticks until the feed overcomes static friction, then breaks away once
    slips = [te for te, _, label in res.events if label.startswith("breakaway")]
    assert len(slips) == 1 and 1.0 < slips[0] < 2.0, slips
    assert np.max(np.abs(w[t < slips[0]])) < 1e-12
    rows = []
    for k, n0 in enumerate(LOAD_LEVELS):
        t0 = LOAD_TIMES[k]
        t1 = LOAD_TIMES[k + 1] if k + 1 < len(LOAD_TIMES) else T_END
        end = np.searchsorted(t, t1 - 0.05)
        # at nominal frequency, with traction and load power level
        assert abs(w[end] / W0 - 1) < 1e-4, (k, w[end])
        assert abs(n[end] - load_at_nominal(n0)) < 1e-3, (k, n[end])
        if n0 > 0:
            assert abs(P_t[end] / P_l[end] - 1) < 1e-3, (k, P_t[end], P_l[end])
        # the feed covers friction and load: g = (n + pi_fr) / pi_max
        assert abs(g[end] - (load_at_nominal(n0) + PI_FR) / PI_MAX) < 2e-3, (k, g[end])
        if k:
            span = (t > t0) & (t < t1)
            dip = 1 - np.min(w[span]) / W0
            assert dip > 1e-3, (k, dip)       # the step is felt ...
            assert g[end] > g[np.searchsorted(t, t0) - 1] + 0.1  # ... and answered by feed
            rows.append((n0, g[end], n[end], dip))
    return rows


def main():
    res = run()
    plot(res, "engine_frequency_control.png")
    for n0, g, n, dip in check(res):
        print(f"n0 = {n0:4.1f}: load {n:.3f} N0, feed {g:.4f}, speed dip {100 * dip:.2f} %")
    print("plot in engine_frequency_control.png")


if __name__ == "__main__":
    main()
