"""Bench experiment (4): a four-cylinder engine on the cooling loop, jacket and driven pump.

Four indicator-diagram cylinders (firing order 1-3-4-2, phases from
``cylinder_phases``) turn one crankshaft with a flywheel against
Hersey-Stribeck friction, the dynamic brake of the bench (an asynchronous
machine whose synchronous-frequency regulator holds the speed set point)
and the coolant pump, a :class:`ShaftPump` on the crankshaft through a belt
(pump speed = ``BELT`` x crank speed). The feed regulator (a limited PI)
sets the feed ``g`` of all four cylinders so that the brake load meets the
demand. The engine, seen from the coolant, is a heat exchanger: a share of
the fuel power (:class:`FuelHeatRejection`, ``X_COOLANT`` of the fuel
energy at an indicated efficiency ``ETA_I``; the diagram cylinders have no
wall heat of their own) enters the block of the water jacket. The cooling
loop is that of ``cooling_loop.py`` with its wax thermostat.

Two models of the same bench, one ``build(crank_angle=...)``:

* crank-angle resolved (``crank_angle=True``): the four cylinders, for a
  short window (``T_WINDOW`` s, a few dozen cycles) in which the speed set
  point steps from 2000 to 2600 rpm at ``T_STEP``;
* cycle-averaged (``crank_angle=False``): the cylinders replaced by a
  :class:`SimplifiedEngine` with the diagram's mean effective pressure, for
  the long warm-up (``T_WARMUP`` s) through thermostat opening. Its first
  seconds are checked against the crank-angle window.

What to look at, and what ``main()`` asserts:

* torque balance over whole cycles: the mean gas torque of the four
  cylinders equals friction + brake + pump (+ the flywheel's ``J dw/dt``,
  below 1e-3 of it at the steady operating point), closing to the solver's
  tolerance;
* the pump loads the crankshaft: its torque is ``P_hydraulic / (eta w)``
  at every sample and grows as speed squared;
* affinity law: with the thermostat shut the circuit is purely quadratic,
  so the coolant flow is proportional to the crank speed at every instant,
  through the speed step too;
* the thermostat opens as the coolant warms (averaged run);
* energy balance of the cooling side, heat from the engine = radiator
  heat + heat stored in block and coolant, to 0.1 % in both runs.
"""

import math
import time as _time

import numpy as np

from benchtwin import Component, build as compile_system, connect, der, simulate
from benchtwin.library.control import PI, Constant, FirstOrder, Step
from benchtwin.library.engine import (Crankshaft, DiagramCylinder, DynamicBrake, Flywheel,
                                      GasBoundary, IndicatorDiagram, SimplifiedEngine,
                                      StribeckFriction, andrade_viscosity, cylinder_phases)
from benchtwin.library.engine.coupling import FuelHeatRejection
from benchtwin.library.thermofluid import (Ambient, EngineJacket, ExpansionTank, Pipe,
                                           Radiator, ShaftPump, Thermostat)
from benchtwin.library.thermofluid.interfaces import V_FLOW_SMALL
from benchtwin.library.thermofluid.pipes import G_N

try:  # the circuit of the cooling-loop example: as a package module, or from a script
    from .cooling_loop import COOLANT, T0, apply_overrides
except ImportError:
    from benchtwin.examples.cooling_loop import COOLANT, T0, apply_overrides

RPM = math.pi / 30.0                          # rad/s per rpm
# engine: four cylinders of 0.5 l, air-standard Otto diagram
GEOMETRY = dict(bore=0.086, stroke=0.086, conrod=0.145, compression_ratio=10.0)
N_CYL, FIRING = 4, (1, 3, 4, 2)
DIAGRAM = IndicatorDiagram.ideal_otto(GEOMETRY["compression_ratio"], p1=1.0e5,
                                      p3_over_p2=3.0, gamma=1.35)
W_CYCLE = DIAGRAM.work(**GEOMETRY)            # J, per cylinder and cycle at g = 1
V_D = N_CYL * math.pi / 4.0 * GEOMETRY["bore"] ** 2 * GEOMETRY["stroke"]  # m3
P_ME = N_CYL * W_CYCLE / V_D                  # Pa, the diagram's indicated mep
J_CRANK, J_FLYWHEEL = 0.05, 0.20              # kg m2
# heat to the coolant: 28 % of the fuel energy at 35 % indicated efficiency
ETA_I, X_COOLANT = 0.35, 0.28
# bench: speed set point, brake and feed regulator
W1, W2 = 2000.0 * RPM, 2600.0 * RPM           # rad/s, before and after the step
N0, N_BRAKE, DEMAND = 30.0e3, 20.0, 0.6       # W nominal, machine excitation, load demand
FRICTION_W1 = 10.0                            # N m, friction torque at W1
BELT = 1.3                                    # pump speed / crank speed
AIR_FLOW = 0.3                                # kg/s of cooling air through the radiator
# runs
# crank-angle window (s): output every DT_WINDOW, and every DT_FINE (0.8 deg at 2600 rpm)
# over the T_FINE before the step and at the end, where the cycles are evaluated and
# plotted (each output point costs solver time)
T_STEP, T_WINDOW, DT_WINDOW, T_FINE, DT_FINE = 0.4, 1.4, 1.0e-3, 0.15, 5.0e-5
T_WARMUP, DT_WARMUP = 900.0, 1.0                   # s: cycle-averaged warm-up
#: integrator tolerances of the crank-angle window and of the (cheap) warm-up
RTOL, ATOL = 1e-6, 1e-6
RTOL_WARMUP = 1e-8
#: parts holding coolant (their heat content changes)
VOLUMES = ("jacket", "hot_hose", "radiator", "bypass", "return_hose")


def brake_sync(w, demand=DEMAND):
    """Synchronous speed (rad/s) at which the brake absorbs ``demand N0`` at shaft speed ``w``.

    The machine's power ``N0 n0 (s - 1) s`` with ``s = w / w_sync`` (generating).
    """
    s = 0.5 * (1.0 + math.sqrt(1.0 + 4.0 * demand / N_BRAKE))
    return w / s


def friction_part():
    """Hersey-Stribeck piston friction, hydrodynamic at speed: ``FRICTION_W1`` N m at W1."""
    h0, T_oil = 5e-6, 363.15
    b = FRICTION_W1 / W1  # N m s/rad, the viscous limit
    area = b * math.pi ** 2 * h0 / (N_CYL * andrade_viscosity(T_oil) * GEOMETRY["stroke"] ** 2)
    return StribeckFriction("friction", n_cylinders=N_CYL, stroke=GEOMETRY["stroke"], area=area,
                            p_contact=5e5, h0=h0, T_oil=T_oil)


class EngineCoolingBench(Component):
    """The bench's root: the parts, plus running integrals for the balances.

    States ``E_engine``, ``E_radiator`` (J): heat into the block and out of
    the radiator since t = 0; ``I_gas``, ``I_friction``, ``I_brake``,
    ``I_pump`` (N m s): torque impulses on the crankshaft (integrals, so the
    balances need no quadrature of the sampled output).
    """

    def __init__(self, name, crank_angle):
        super().__init__(name)
        self.crank_angle = crank_angle
        V = self.variable
        self.E_engine = V("E_engine", unit="J", nominal=1e6, description="heat into the block")
        self.E_radiator = V("E_radiator", unit="J", nominal=1e6, description="radiator heat")
        self.I_gas = V("I_gas", unit="N.m.s", nominal=100.0, description="gas torque impulse")
        self.I_friction = V("I_friction", unit="N.m.s", nominal=10.0)
        self.I_brake = V("I_brake", unit="N.m.s", nominal=100.0)
        self.I_pump = V("I_pump", unit="N.m.s", nominal=1.0)

    def gas_torque(self):
        """Indicated (gas) torque on the crankshaft, N m (an expression)."""
        if self.crank_angle:
            return sum(self.children[f"cyl{k + 1}"].tau_gas for k in range(N_CYL))
        return self.engine.tau

    def equations(self):
        return [
            der(self.E_engine) == self.heat.Q_flow,
            der(self.E_radiator) == self.radiator.Q_flow,
            der(self.I_gas) == self.gas_torque(),
            der(self.I_friction) == self.friction.tau,
            der(self.I_brake) == self.brake.machine.tau,
            der(self.I_pump) == self.pump.flange.tau,
        ]


def build(crank_angle=True, **overrides):
    """The bench; ``crank_angle`` picks four diagram cylinders or the cycle-averaged engine.

    ``overrides`` set parameters by path (``"pump.eta"`` or ``pump__eta``).
    """
    s = EngineCoolingBench("engine_cooling", crank_angle)
    # -- the engine: crankshaft, flywheel, cylinders (or their mean), friction
    s.crankshaft = Crankshaft("crankshaft", J=J_CRANK, w_start=W1)
    s.flywheel = Flywheel("flywheel", J=J_FLYWHEEL, w_start=W1)
    s.friction = friction_part()
    connect(s.crankshaft.flange_b, s.flywheel.flange_a)
    s.heat = FuelHeatRejection("heat", n_cylinders=N_CYL, W_cycle=W_CYCLE, eta_i=ETA_I,
                               x_coolant=X_COOLANT)
    drives, walls, feeds = [], [], [s.heat.g]
    if crank_angle:
        for k, phase in enumerate(cylinder_phases(N_CYL, FIRING)):
            # cylinder k fires (360 deg of its own cycle) at crank angle `phase`
            cyl = s.add(DiagramCylinder(f"cyl{k + 1}", **GEOMETRY, diagram=DIAGRAM,
                                        theta_start=360.0 - math.degrees(phase)))
            inlet = s.add(GasBoundary(f"inlet{k + 1}", p=1.0e5, T=300.0))
            outlet = s.add(GasBoundary(f"outlet{k + 1}", p=1.0e5, T=300.0))
            connect(cyl.intake, inlet.port)
            connect(cyl.exhaust, outlet.port)
            drives.append(cyl.flange)
            walls.append(cyl.wall)
            feeds.append(cyl.g)
    else:
        s.engine = SimplifiedEngine("engine", V_d=V_D, p_me=P_ME)
        drives.append(s.engine.flange)
        feeds.append(s.engine.g)
    connect(s.crankshaft.flange_a, *drives)
    # -- the bench: speed-regulated brake, feed regulator on the brake's load meter
    # a dynamometer in speed mode: a fast regulator of the synchronous frequency
    s.brake = DynamicBrake("brake", N0=N0, k=4.0, Ti=0.03, w_sync_start=brake_sync(W1))
    s.speed_set = Step("speed_set", offset=W1, height=W2 - W1, start_time=T_STEP,
                       unit="rad/s")
    s.excitation = Constant("excitation", k=N_BRAKE)
    s.demand = Constant("demand", k=DEMAND)
    # the load meter averages over several firing periods (15 ms at 2000 rpm), so that
    # the feed follows the mean load, not the torque ripple of the firing strokes
    s.load_meter = FirstOrder("load_meter", T=0.05, y_start=DEMAND)
    s.feed = PI("feed", k=1.0, Ti=0.1, y_min=0.0, y_max=1.0, y_start=start_feed())
    # the fuel system follows the regulator with a lag of a few cycles (and so does not
    # pass the rest of the ripple on to the cylinders)
    s.fuel_lag = FirstOrder("fuel_lag", T=0.05, y_start=start_feed())
    connect(s.speed_set.y, s.brake.w_set)
    connect(s.excitation.y, s.brake.load)
    connect(s.demand.y, s.feed.u_s)
    connect(s.brake.n, s.load_meter.u)
    connect(s.load_meter.y, s.feed.u_m)
    connect(s.feed.y, s.fuel_lag.u)
    connect(s.fuel_lag.y, *feeds)
    # -- the cooling loop; the pump on the crankshaft through the belt
    md = COOLANT
    s.tank = ExpansionTank("tank", p=1.5e5)
    s.pump = ShaftPump("pump", ratio=BELT, H0=14.0, n0=3000.0, kH=1.5e6, eta=0.6, medium=md)
    s.jacket = EngineJacket("jacket", V=3e-3, K=1e10, UA=1500.0, C_block=18400.0,
                            medium=md, T_start=T0, T_block_start=T0)
    s.thermostat = Thermostat("thermostat", medium=md, T_start=T0)
    s.hot_hose = Pipe("hot_hose", V=1e-3, K=0.0, medium=md, T_start=T0)
    s.radiator = Radiator("radiator", UA=1800.0, V=2e-3, K=1.5e10, medium=md, T_start=T0)
    s.bypass = Pipe("bypass", V=0.5e-3, K=6e10, medium=md, T_start=T0)
    s.return_hose = Pipe("return_hose", V=1.5e-3, K=0.5e10, medium=md, T_start=T0)
    s.ambient = Ambient("ambient", T=T0)
    s.air = Constant("air", k=AIR_FLOW, unit="kg/s")
    connect(s.tank.port, s.return_hose.port_b, s.pump.port_a)
    connect(s.pump.port_b, s.jacket.port_a)
    connect(s.jacket.port_b, s.thermostat.port_a)
    connect(s.thermostat.port_b, s.hot_hose.port_a)
    connect(s.thermostat.port_c, s.bypass.port_a)
    connect(s.hot_hose.port_b, s.radiator.port_a)
    connect(s.radiator.port_b, s.bypass.port_b, s.return_hose.port_a)
    connect(s.ambient.T_air, s.radiator.T_air)
    connect(s.air.y, s.radiator.m_flow_air)
    # -- couplings: shaft to brake, friction, pump and heat source; heat into the block
    connect(s.flywheel.flange_b, s.friction.flange, s.brake.flange, s.pump.flange,
            s.heat.flange)
    connect(s.jacket.heat_port, s.heat.heat_port, *walls)
    apply_overrides(s, overrides)
    return s


def start_feed(w=W1):
    """Feed at the operating point: brake + friction + pump (about 0.8 N m cold) over full torque."""
    torque = DEMAND * N0 / w + FRICTION_W1 * w / W1 + 0.8
    return torque / (N_CYL * W_CYCLE / (4.0 * math.pi))


_compiled = {}


def compiled(crank_angle):
    """The compiled bench (cached per model)."""
    if crank_angle not in _compiled:
        _compiled[crank_angle] = compile_system(build(crank_angle))
    return _compiled[crank_angle]


def window_grid(t_end=T_WINDOW):
    """Output times of the crank-angle window: every DT_WINDOW; every DT_FINE over the
    T_FINE before the step and before the end."""
    n = int(round(T_FINE / DT_FINE)) + 1
    fine = [np.linspace(t - T_FINE, t, n) for t in (T_STEP, t_end) if t - T_FINE > 0]
    return np.unique(np.concatenate([np.arange(0.0, t_end, DT_WINDOW), *fine, [t_end]]))


def warmup_grid(t_end=T_WARMUP):
    """Output times of the warm-up: 10 ms over the crank-angle window, then DT_WARMUP."""
    return np.concatenate([np.arange(0.0, T_WINDOW, 0.01), np.arange(T_WINDOW, t_end + 1e-9,
                                                                     DT_WARMUP)])


def run(crank_angle=True, t_end=None, t=None, rtol=None, atol=None, **kw):
    """Crank-angle window (default) or cycle-averaged warm-up (``crank_angle=False``).

    ``t`` (output times) defaults to :func:`window_grid` or :func:`warmup_grid`;
    ``rtol``/``atol`` to RTOL (window) or RTOL_WARMUP.
    """
    if t is None:
        if t_end is None:
            t_end = T_WINDOW if crank_angle else T_WARMUP
        t = window_grid(t_end) if crank_angle else warmup_grid(t_end)
    tol = RTOL if crank_angle else RTOL_WARMUP
    rtol = tol if rtol is None else rtol
    atol = rtol if atol is None else atol
    return simulate(compiled(crank_angle), float(t[-1]), t=t, rtol=rtol, atol=atol, **kw)


# -- what the runs show -------------------------------------------------------------------

def stored_heat(res):
    """Heat stored in block and coolant since t = 0 (J), over ``res.t``."""
    rho_cp = COOLANT.rho() * COOLANT.cp
    E = res.parameters["jacket.C_block"] * (res["jacket.T_block"] - res["jacket.T_block"][0])
    for name in VOLUMES:
        T = res[f"{name}.T"]
        E = E + rho_cp * res.parameters[f"{name}.V"] * (T - T[0])
    return E


def energy_balance(res):
    """``(heat in, radiator heat, stored, relative closure)`` over the run, J."""
    E_in, E_out, E_st = res["E_engine"][-1], res["E_radiator"][-1], stored_heat(res)[-1]
    return E_in, E_out, E_st, (E_in - E_out - E_st) / E_in


def cycle_times(res):
    """Times (s) at which cylinder 1 passes its intake TDC: whole cycles lie between them."""
    theta = res["cyl1.theta"]
    k = np.floor(theta / (4.0 * math.pi))
    idx = np.nonzero(np.diff(k) > 0)[0]
    n = k[idx + 1] * 4.0 * math.pi
    # linear interpolation of the crossing between samples
    return res.t[idx] + (n - theta[idx]) / (theta[idx + 1] - theta[idx]) * (
        res.t[idx + 1] - res.t[idx])


def torque_balance(res, t1, t2):
    """Mean torques (N m) on the crankshaft over [t1, t2] and the balance's closure.

    Returns a dict with ``gas``, ``friction``, ``brake``, ``pump``,
    ``inertia`` (``J_total (w2 - w1) / (t2 - t1)``), ``w`` (mean speed), and
    ``closure``: gas - friction - brake - pump - inertia, which the angular
    momentum balance makes zero.
    """
    at = lambda path: np.interp([t1, t2], res.t, res[path])  # noqa: E731
    dt = t2 - t1
    out = {k: float(np.diff(at(f"I_{k}"))[0] / dt) for k in ("gas", "friction", "brake", "pump")}
    w1, w2 = at("crankshaft.w")
    J = res.parameters["crankshaft.J"] + res.parameters["flywheel.J"]
    out["inertia"] = float(J * (w2 - w1) / dt)
    out["closure"] = out["gas"] - out["friction"] - out["brake"] - out["pump"] - out["inertia"]
    # mean speed: whole cycles between t1 and t2 turn 4 pi each
    out["w"] = float(np.diff(np.interp([t1, t2], res.t, res["cyl1.theta"]))[0] / dt) \
        if "cyl1.theta" in res else float(np.mean(at("crankshaft.w")))
    return out


def balance_tolerance(tb, rtol=RTOL):
    """Allowed closure of :func:`torque_balance`, N m.

    The balance is an identity between integrated states (the impulses and
    the speed); the integrator holds each one's local error to ``rtol`` of
    its size, so the closure may reach ``rtol`` times the sum of the
    magnitudes of the terms; a factor 10 covers accumulation over the
    window. (A linear multistep method keeps such a linear invariant to
    round-off, so the closure found is far smaller: about 1e-12 N m.)
    The interpolation of the impulses at the cycle ends enters every term
    alike and cancels from the identity.
    """
    size = sum(abs(tb[k]) for k in ("gas", "friction", "brake", "pump", "inertia"))
    return 10.0 * rtol * size


def pump_hydraulic_torque(res):
    """``rho g H Q / (eta w)`` (N m) from the pump's head and flow at every sample."""
    rho = COOLANT.rho()
    return rho * G_N * res["pump.head"] * res["pump.V_flow"] / (
        res.parameters["pump.eta"] * res["crankshaft.w"])


def flow_per_speed(res):
    """Coolant flow per crank speed (m3/rad) at every sample."""
    return res["pump.V_flow"] / res["crankshaft.w"]


def pump_torque_per_speed2(res):
    """Pump torque on the crankshaft per crank speed squared (N m s2/rad2) at every sample."""
    return res["pump.flange.tau"] / res["crankshaft.w"] ** 2


#: quadratic loss elements in each path of the shut-thermostat circuit
LOSS_ELEMENTS = {"pump.V_flow": 3,      # pump curve, jacket, return hose
                 "radiator.V_flow": 2,  # thermostat radiator path, radiator
                 "bypass.V_flow": 2}    # thermostat bypass path, bypass


def affinity_tolerance(res, rtol=RTOL):
    """Allowed relative spread of flow / speed over a run with a fixed thermostat opening.

    A quadratic circuit makes the flow exactly proportional to the pump
    speed. The losses are regularized, ``K Q sqrt(Q^2 + Q_s^2)`` with
    ``Q_s = V_FLOW_SMALL``: at a given pressure drop each such element lets a
    branch flow ``Q_b`` pass smaller by the relative ``Q_s^2 / (4 Q_b^2)``,
    at most ``Q_s^2 / (4 Q_b Q)`` of the total flow ``Q``. Summed over the
    elements at the smallest flows of the run, twice that bounds the spread
    of the ratio; the algebraic flows carry the solver's relative error
    (``10 rtol``).
    """
    Q = np.min(np.abs(res["pump.V_flow"]))
    bound = sum(n * V_FLOW_SMALL ** 2 / (4.0 * np.min(np.abs(res[path])) * Q)
                for path, n in LOSS_ELEMENTS.items())
    return 2.0 * bound + 10.0 * rtol


def spread(x):
    """Largest relative deviation of ``x`` from its first value."""
    return float(np.max(np.abs(x / x[0] - 1.0)))


def window_summary(res):
    """Torque balances over the last cycles before the step and at the end of the window."""
    ct = cycle_times(res)
    before = ct[ct < T_STEP]
    pre = torque_balance(res, before[-3], before[-1])     # two cycles before the step
    post = torque_balance(res, ct[-3], ct[-1])             # the last two whole cycles
    return pre, post


def table(res):
    import pandas as pd
    cols = {"time_s": res.t, "omega_rad_s": res["crankshaft.w"], "feed_1": res["feed.y"],
            "brake_torque_Nm": res["brake.machine.tau"], "friction_torque_Nm": res["friction.tau"],
            "pump_torque_Nm": res["pump.flange.tau"], "coolant_flow_m3_s": res["pump.V_flow"],
            "heat_to_block_W": res["heat.Q_flow"], "T_block_K": res["jacket.T_block"],
            "T_engine_out_K": res["jacket.T"], "T_radiator_out_K": res["radiator.T"],
            "thermostat_1": res["thermostat.y"], "radiator_heat_W": res["radiator.Q_flow"]}
    if "cyl1.tau_gas" in res:
        cols["gas_torque_Nm"] = sum(res[f"cyl{k + 1}.tau_gas"] for k in range(N_CYL))
        for k in range(N_CYL):
            cols[f"p_cyl{k + 1}_Pa"] = res[f"cyl{k + 1}.p"]
    else:
        cols["gas_torque_Nm"] = res["engine.tau"]
    return pd.DataFrame(cols)


def plot(res, path, warmup=None):
    """Crank-angle window (pressures, torques, speed and flow); warm-up if given."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = 4 if warmup is None else 6
    fig, ax = plt.subplots(rows, 1, figsize=(8, 2.2 * rows))
    t = res.t
    # a few cycles around the end of the window, by crank angle of cylinder 1
    sl = t > t[-1] - 0.1
    for k in range(N_CYL):
        ax[0].plot(t[sl], res[f"cyl{k + 1}.p"][sl] / 1e5, lw=0.8, label=f"cylinder {k + 1}")
    ax[0].set_ylabel("pressure [bar]")
    ax[0].legend(fontsize=7, ncol=4)
    gas = sum(res[f"cyl{k + 1}.tau_gas"] for k in range(N_CYL))
    ax[1].plot(t[sl], gas[sl], lw=0.8, label="gas (4 cylinders)")
    ax[1].plot(t[sl], res["brake.machine.tau"][sl], label="brake")
    ax[1].plot(t[sl], res["friction.tau"][sl], label="friction")
    ax[1].plot(t[sl], 10 * res["pump.flange.tau"][sl], "--", label="pump x 10")
    ax[1].set_ylabel("torque [N m]")
    ax[1].legend(fontsize=7, ncol=4)
    ax[2].plot(t, res["crankshaft.w"] / RPM, lw=0.8, label="crank")
    ax[2].plot(t, res["speed_set.y"] / RPM, "k:", label="set point")
    ax[2].set_ylabel("speed [rpm]")
    ax[2].legend(fontsize=7)
    c = flow_per_speed(res)
    ax[3].plot(t, res["pump.V_flow"] * 1e3, lw=0.8, label="coolant flow")
    ax[3].plot(t, c[0] * res["crankshaft.w"] * 1e3, "k:",
               label=f"affinity law: flow(0) x speed / speed(0) (spread {spread(c):.0e})")
    ax[3].set_ylabel("flow [l/s]")
    ax[3].legend(fontsize=7)
    ax[3].set_xlabel("time [s] (crank-angle window)")
    if warmup is not None:
        w = warmup
        for p_, lab in (("jacket.T_block", "block"), ("jacket.T", "engine out"),
                        ("radiator.T", "radiator out"), ("thermostat.T_wax", "wax")):
            ax[4].plot(w.t, w[p_], label=lab)
        ax[4].set_ylabel("temperature [K]")
        ax[4].legend(fontsize=7)
        ax4 = ax[4].twinx()
        ax4.plot(w.t, w["thermostat.y"], "k--", lw=0.8)
        ax4.set_ylabel("thermostat opening")
        ax[5].plot(w.t, w["heat.Q_flow"] / 1e3, label="heat to block")
        ax[5].plot(w.t, w["radiator.Q_flow"] / 1e3, label="radiator")
        ax[5].set_ylabel("heat [kW]")
        ax[5].set_xlabel("time [s] (cycle-averaged warm-up)")
        ax[5].legend(fontsize=7)
    for a in ax:
        a.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def check_window(res, rtol=RTOL):
    """Assert what the crank-angle window shows; return its numbers."""
    pre, post = window_summary(res)
    for tb in (pre, post):
        # angular momentum over whole cycles: gas = friction + brake + pump + J dw/dt
        assert abs(tb["closure"]) < balance_tolerance(tb, rtol), tb
        # steady operating point: the flywheel term is negligible
        assert abs(tb["inertia"]) < 1e-3 * tb["gas"], tb
        # the pump's torque is a visible part of it: without it the balance would not close
        assert tb["pump"] > 10 * balance_tolerance(tb, rtol), tb
        # the brake holds the set point, the feed regulator the demanded load
    assert abs(pre["w"] / W1 - 1.0) < 1e-3 and abs(post["w"] / W2 - 1.0) < 1e-3, (pre, post)
    # the pump's shaft torque is its hydraulic power over eta (and over the crank speed)
    tp = res["pump.flange.tau"]
    assert np.max(np.abs(tp / pump_hydraulic_torque(res) - 1.0)) < 1e-9
    # affinity law: thermostat shut (circuit purely quadratic) -> flow / speed is constant,
    # at every instant and through the step, and the pump torque grows as speed squared
    assert np.max(res["thermostat.y"]) == 0.0
    tol = affinity_tolerance(res, rtol)
    assert spread(flow_per_speed(res)) < tol, (spread(flow_per_speed(res)), tol)
    # torque = rho g H Q / (eta w): H and Q each carry the flow's error
    assert spread(pump_torque_per_speed2(res)) < 3 * tol, spread(pump_torque_per_speed2(res))
    assert post["w"] / pre["w"] > 1.25  # ... and the speed did change
    # cooling side: heat in = radiator + stored
    E_in, E_out, E_st, closure = energy_balance(res)
    assert abs(closure) < 1e-3, (E_in, E_out, E_st)
    return pre, post, closure


def check_warmup(warm, window=None):
    """Assert what the warm-up shows: the thermostat opens, the energy balance closes."""
    y = warm["thermostat.y"]
    share = warm["radiator.V_flow"] / warm["pump.V_flow"]
    # shut, the radiator path only leaks (relative opening 1e-3); open, it takes a good part
    assert y[0] == 0.0 and share[0] < 0.01 and share[-1] > 0.2, (share[0], share[-1])
    t_open = float(warm.t[np.argmax(y > 0.0)])
    assert warm["thermostat.T_wax"][-1] > warm.parameters["thermostat.T_open"]
    # the radiator takes heat once the thermostat is open, not before
    assert warm["radiator.Q_flow"][-1] > 10 * abs(np.interp(t_open / 2, warm.t,
                                                            warm["radiator.Q_flow"]))
    E_in, E_out, E_st, closure = energy_balance(warm)
    assert abs(closure) < 1e-3, (E_in, E_out, E_st)
    agree = None
    if window is not None:
        agree = model_agreement(window, warm)
        # the averaged engine stands for the crank-angle one: same mean heat and gas torque
        # (what is left comes from the feed's residual ripple, correlated with the firing)
        assert max(abs(v) for v in agree.values()) < 5e-3, agree
    return t_open, closure, agree


def model_agreement(window, averaged):
    """Relative difference, averaged minus crank-angle, of the mean heat into the block and
    the mean gas torque over the window's last two whole cycles."""
    ct = cycle_times(window)
    t1, t2 = ct[-3], ct[-1]
    out = {}
    for key, path in (("heat", "E_engine"), ("gas_torque", "I_gas")):
        a, w = (np.diff(np.interp([t1, t2], r.t, r[path]))[0] for r in (averaged, window))
        out[key] = float(a / w - 1.0)
    return out


def main():
    wall = _time.perf_counter()
    win = run(crank_angle=True)
    wall_window = _time.perf_counter() - wall
    pre, post, closure_w = check_window(win)
    warm = run(crank_angle=False)
    t_open, closure_a, agree = check_warmup(warm, win)
    plot(win, "engine_cooling.png", warmup=warm)
    for name, tb in (("before the step", pre), ("after the step", post)):
        print(f"{name}: {tb['w'] / RPM:.1f} rpm, mean torques gas {tb['gas']:.3f} = friction "
              f"{tb['friction']:.3f} + brake {tb['brake']:.3f} + pump {tb['pump']:.4f} + "
              f"J dw/dt {tb['inertia']:.2e} N m (closure {tb['closure']:.1e})")
    c = flow_per_speed(win)
    print(f"flow / crank speed {c[0] * 1e6:.4f} ml/rad through the step, spread "
          f"{spread(c):.1e} (allowed {affinity_tolerance(win):.1e}); pump torque / speed^2 "
          f"spread {spread(pump_torque_per_speed2(win)):.1e}")
    print(f"cooling energy balance: crank-angle window {closure_w:.1e}, warm-up {closure_a:.1e}")
    share = warm["radiator.V_flow"] / warm["pump.V_flow"]
    print(f"thermostat starts opening at {t_open:.0f} s; at {T_WARMUP:.0f} s opening "
          f"{warm['thermostat.y'][-1]:.3f}, radiator share of the flow {share[0]:.3f} -> "
          f"{share[-1]:.3f}, radiator heat {warm['radiator.Q_flow'][-1] / 1e3:.1f} kW of "
          f"{warm['heat.Q_flow'][-1] / 1e3:.1f} kW")
    print(f"averaged vs crank-angle engine over the window's last cycles: heat "
          f"{agree['heat']:+.1e}, gas torque {agree['gas_torque']:+.1e}")
    print(f"crank-angle model: {win.stats['wall_s'] / T_WINDOW:.2f} s wall per simulated s "
          f"(run incl. compile {wall_window:.1f} s); plot in engine_cooling.png")
    return pre, post


if __name__ == "__main__":
    main()
