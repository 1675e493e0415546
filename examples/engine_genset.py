"""A generating set: the bench engine driving a DC generator through an elastic coupling.

The simplified engine and piston friction of the bench experiments
(``engine_step_loading.py``: 50 kW at 3000 rpm) drive, through a rubber
coupling (:class:`SpringDamper`), a permanent-magnet DC generator feeding a
load bank. The speed governor (a limited PI on the crankshaft speed) sets the
feed. The set starts running steadily on its auxiliaries (1 kW); the load
bank's conductance is then switched in three steps to 10, 20 and 30 kW at
nominal voltage, as a generating set takes on consumers.

Three domains in one DAE: the engine's mean torque and friction, the shaft's
torsional mode (the two inertias on the coupling), and the circuit.

What to look at: each load step pulls the speed and the voltage down
briefly; the governor raises the feed until the speed is back at 3000 rpm,
where the voltage is ``k w - Ra i``; the coupling rings at its torsional
frequency ``sqrt(c (J1 + J2) / (J1 J2))`` after each step and settles twisted
by the generator torque over its stiffness; at every plateau the engine's
net power is what the load, the armature and the coupling take.
``main()`` asserts these.
"""

import math

import numpy as np

from benchtwin import Component, connect, simulate
from benchtwin.library.control import PI, Constant, TimeTable
from benchtwin.library.electrical import DCMotor, Ground, VariableConductor
from benchtwin.library.engine import Crankshaft, SimplifiedEngine
from benchtwin.library.mechanical import SpeedSensor, SpringDamper

try:  # the bench of the step-loading example: as a package module, or from a script
    from .engine_step_loading import J, N0, P0, PI_FR, PI_MAX, V_D, W0, friction_part
except ImportError:  # pragma: no cover
    from benchtwin.examples.engine_step_loading import (J, N0, P0, PI_FR, PI_MAX, V_D, W0,
                                                        friction_part)

#: the generator: 1.2 V.s/rad (377 V at 3000 rpm), armature 0.2 Ohm and 10 mH, rotor 0.3 kg.m2
GENERATOR = dict(Ra=0.2, La=0.01, k=1.2, J=0.3)
#: the coupling: 20 kN.m/rad and 10 N.m.s/rad (torsional mode near 61 Hz, damping ratio 0.1)
COUPLING = dict(c=2.0e4, d=10.0)
STEP_TIMES = [0.0, 4.0, 8.0, 12.0]       # s
#: kW at the nominal EMF k W0: the set's own auxiliaries, then three consumers. The bank
#: never opens fully: at G = 0 the armature's current would be held at zero by an
#: equation that no longer names the voltage, and the DAE would be singular.
LOAD_KW = [1.0, 10.0, 20.0, 30.0]
T_END = 16.0                             # s


def conductance(kw):
    """Load-bank conductance (S) that takes ``kw`` kW at the generator's nominal EMF."""
    return kw * 1e3 / (GENERATOR["k"] * W0) ** 2


def steady_start(kw=LOAD_KW[0]):
    """Armature current (A, machine-internal sign: negative while generating), coupling
    twist (rad) and feed (1) of the set running steadily at W0 on ``kw`` kW of load."""
    k, Ra, c = GENERATOR["k"], GENERATOR["Ra"], COUPLING["c"]
    i = k * W0 / (Ra + 1.0 / conductance(kw))     # A into the load
    tau = -k * i                                  # transmitted from engine to generator
    feed = (PI_FR + k * i * W0 / N0) / PI_MAX     # friction plus the generator's power
    return -i, tau / c, feed


def build():
    """Engine, friction, coupling, generator and load bank; governor on the crank speed."""
    s = Component("engine_genset")
    s.crankshaft = Crankshaft("crankshaft", J=J, w_start=W0)
    s.engine = SimplifiedEngine("engine", V_d=V_D, p_me=PI_MAX * P0)
    s.friction = friction_part()
    i0, twist0, feed0 = steady_start()
    s.coupling = SpringDamper("coupling", phi_rel_start=twist0, **COUPLING)
    s.generator = DCMotor("generator", w_start=W0, i_start=i0, **GENERATOR)
    s.sensor = SpeedSensor("sensor")
    connect(s.engine.flange, s.crankshaft.flange_a)
    connect(s.crankshaft.flange_b, s.friction.flange, s.sensor.flange, s.coupling.flange_a)
    connect(s.coupling.flange_b, s.generator.flange)
    # the circuit: generator -> load bank, grounded
    s.load = VariableConductor("load")
    s.ground = Ground("ground")
    s.bank = TimeTable("bank", times=STEP_TIMES, values=[conductance(p) for p in LOAD_KW],
                       unit="S")
    connect(s.generator.p, s.load.p)
    connect(s.generator.n, s.load.n, s.ground.p)
    connect(s.bank.y, s.load.G)
    # the governor: speed -> feed, started where it holds the auxiliaries' load
    s.speed_set = Constant("speed_set", k=W0, unit="rad/s")
    s.governor = PI("governor", k=0.1, Ti=0.3, y_min=0.0, y_max=1.0, y_start=feed0,
                    u_unit="rad/s")
    connect(s.speed_set.y, s.governor.u_s)
    connect(s.sensor.w, s.governor.u_m)
    connect(s.governor.y, s.engine.g)
    return s


def run(dt=1e-3, t_end=T_END, **kw):
    """The three load steps, output every ``dt`` s (1 ms resolves the 61 Hz mode)."""
    return simulate(build(), t_end, dt=dt, rtol=1e-8, atol=1e-8, **kw)


def net_power(res):
    """Indicated minus friction power of the engine (W)."""
    return res["engine.P"] - res["friction.tau"] * res["crankshaft.w"]


def table(res):
    import pandas as pd
    return pd.DataFrame({
        "time_s": res.t, "speed_rpm": res["crankshaft.w"] * 30 / math.pi,
        "feed_1": res["governor.y"], "voltage_V": res["load.v"], "current_A": res["load.i"],
        "load_power_W": res["load.LossPower"], "engine_net_power_W": net_power(res),
        "coupling_twist_rad": res["coupling.phi_rel"]})


def torsional_frequency():
    """The coupling's undamped mode, rad/s: two inertias on one spring."""
    J1, J2, c = J, GENERATOR["J"], COUPLING["c"]
    return math.sqrt(c * (J1 + J2) / (J1 * J2))


def plateaus(res, before=0.2):
    """Indices of the last sample ``before`` s ahead of each next step (and the end)."""
    ends = STEP_TIMES[1:] + [T_END]
    return [int(np.searchsorted(res.t, t1 - before)) for t1 in ends]


def check(res):
    """Assert what the example shows; return one row of plateau figures per load level."""
    p = res.parameters
    Ra, k = p["generator.armature.R"], p["generator.emf.k"]
    rows = []
    for level, end in zip(LOAD_KW, plateaus(res)):
        w, v, i = res["crankshaft.w"][end], res["load.v"][end], res["load.i"][end]
        assert abs(w / W0 - 1) < 1e-4, (level, w)
        # the generator's terminal voltage: EMF less the armature drop
        assert abs(v - (k * w - Ra * i)) < 1e-3, (level, v, i)
        assert abs(res["load.LossPower"][end] - v * i) < 1e-6 * max(1.0, v * i)
        # the coupling, at rest relative, carries the generator's torque k i
        tau = res["coupling.tau"][end]
        assert abs(abs(tau) - k * i) < 1e-3 * max(1.0, k * i), (level, tau, k * i)
        assert abs(res["coupling.phi_rel"][end] - tau / COUPLING["c"]) < 1e-9
        # the engine's net power feeds the load, the armature's heat and nothing else
        losses = Ra * i * i
        assert abs(net_power(res)[end] - (res["load.LossPower"][end] + losses)) < \
            1e-3 * max(1.0, net_power(res)[end]), level
        rows.append((level, res["governor.y"][end], v, res["load.LossPower"][end]))
    # each step is felt as a dip in speed, and the feed rises to answer it
    for k_step, t0 in enumerate(STEP_TIMES[1:], start=1):
        span = (res.t > t0) & (res.t < t0 + 1.0)
        assert np.min(res["crankshaft.w"][span]) < W0 * (1 - 1e-3), t0
        assert rows[k_step][1] > rows[k_step - 1][1] + 0.05
    return rows


def ringing_frequency(res, t0, window=0.06):
    """Frequency (rad/s) of the coupling's oscillation after the step at ``t0``: from the
    zero crossings of its relative speed, which the common slow-down leaves at zero."""
    span = (res.t > t0) & (res.t < t0 + window)
    t, w_rel = res.t[span], res["coupling.w_rel"][span]
    crossings = t[:-1][np.diff(np.sign(w_rel)) != 0]
    # every other crossing is one period: a slowly drifting offset moves the crossings
    # of a half period but not those of a whole one
    return 2 * math.pi / float(np.mean(crossings[2::2] - crossings[:-2:2]))


def plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a1, a2, a3) = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    a1.plot(res.t, res["crankshaft.w"] * 30 / math.pi, label="crankshaft")
    a1.plot(res.t, res["generator.rotor.w"] * 30 / math.pi, "--", lw=0.8, label="generator")
    a1.set_ylabel("speed [rpm]")
    a1.legend(fontsize=8)
    a2.plot(res.t, res["load.v"], label="terminal voltage [V]")
    a2.plot(res.t, res["governor.y"] * 100, label="feed [%]")
    a2.legend(fontsize=8)
    a3.plot(res.t, net_power(res) / 1e3, label="engine net power")
    a3.plot(res.t, res["load.LossPower"] / 1e3, "--", label="load bank")
    a3.set_ylabel("power [kW]")
    a3.set_xlabel("time [s]")
    a3.legend(fontsize=8)
    for a in (a1, a2, a3):
        a.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    res = run()
    plot(res, "engine_genset.png")
    for level, g, v, P in check(res):
        print(f"{level:4.0f} kW asked: feed {g:.3f}, {v:.1f} V, {P / 1e3:.2f} kW delivered")
    omega = ringing_frequency(res, STEP_TIMES[1])
    print(f"coupling rings at {omega:.0f} rad/s (two-inertia mode {torsional_frequency():.0f}"
          " rad/s); plot in engine_genset.png")


if __name__ == "__main__":
    main()
