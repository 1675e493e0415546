"""The scalable systems of the benchmark, built from benchtwin library components.

``cooling_ladder(n)``: the cooling circuit of ``examples/cooling_loop.py``
made scalable in the style of Modelica's ScalableTestSuite. The pump drives
the coolant through the engine jacket, then ``n`` pipe segments in series
(each a thermal volume), then a manifold: a supply header of ``n`` hoses
with a radiator branch off each header node to the matching return-header
node, and a bypass at the far end; the return header (``n`` hoses) and a
return pipe lead back to the pump inlet, where the expansion tank holds the
pressure. Every header node joins three ports, so no connection set grows
with ``n`` (a single n-port junction would give a dense row and column)::

    tank
     |
    pump -> jacket -> seg_1 -> ... -> seg_n -> sup_1 -o- sup_2 -o- ... -o- sup_n -o- bypass
     ^                                              |          |            |          |
     |                                            rad_1      rad_2   ...  rad_n        |
     |                                              |          |            |          |
     +------ ret_pipe <----------------------- ret_1 -o- ret_2 -o- ... -o- ret_n -o----+

``4 n + 7`` components. Inputs (constant in the benchmark): ``heat`` (W),
``pump_speed`` (rpm), ``air_mass_flow`` (kg/s, every radiator).

``engine(n_cyl)``: ``n_cyl`` indicator-diagram cylinders on a crankshaft
with a flywheel, viscous friction and a viscous brake; each cylinder's
gas ports meet ambient boundaries and its wall a fixed block temperature.
Input ``g`` (feed factor, every cylinder).
"""

import math

from benchtwin import Component, connect
from benchtwin.library.engine import (Crankshaft, DiagramCylinder, Flywheel, GasBoundary,
                                      IndicatorDiagram, ViscousFriction, cylinder_phases)
from benchtwin.library.thermal import FixedTemperature, PrescribedHeatFlow
from benchtwin.library.thermofluid import (WATER_GLYCOL, Ambient, EngineJacket, ExpansionTank,
                                           Hose, Pipe, Pump, Radiator)

T0 = 298.15  # K, initial temperature of everything, and the air temperature

#: parameters of the ladder's parts; the hand-written and scipy versions read them too
LADDER = dict(
    medium=WATER_GLYCOL, p_tank=1.5e5,
    pump=dict(H0=14.0, n0=3000.0, kH=1.5e6, eta=0.6),
    jacket=dict(V=3e-3, K=1e10, UA=1500.0, C_block=18400.0),
    seg=dict(V=1e-4, K=1e8),           # each series segment (total K and V grow with n)
    sup=dict(K=2e8), ret=dict(K=2e8),  # header hoses between branch nodes
    rad=dict(UA=1800.0, V=2e-3, K=1.5e10),
    bypass=dict(V=0.5e-3, K=6e10),
    ret_pipe=dict(V=1.5e-3, K=0.5e10),
)

#: the ladder's inputs in the benchmark
LADDER_INPUTS = {"heat": 40000.0, "pump_speed": 3000.0, "air_mass_flow": 1.0}


def ladder_components(n):
    """Number of components of ``cooling_ladder(n)`` (the root not counted)."""
    return 4 * n + 7


def branches_for(components):
    """The ``n`` whose ladder has about ``components`` components (at least 1)."""
    return max(1, round((components - 7) / 4))


def final_states(x, n):
    """Final values by benchtwin path from a state vector laid out as the hand-written and
    scipy versions lay it out: ``[T_block, T_jacket, T_seg (n), T_rad (n), T_bypass,
    T_return_pipe]`` (K)."""
    out = {"jacket.T_block": x[0], "jacket.T": x[1], "bypass.T": x[2 + 2 * n],
           "ret_pipe.T": x[3 + 2 * n]}
    out.update({f"seg{i}.T": x[2 + i] for i in range(n)})
    out.update({f"rad{i}.T": x[2 + n + i] for i in range(n)})
    return out


def cooling_ladder(n, allow_flow_reversal=True):
    """The cooling manifold with ``n`` series segments and ``n`` radiator branches.

    ``allow_flow_reversal=False`` declares every two-port one-way (port_a to port_b,
    the direction the pump drives): exact upwinding, as the hand-written model has.
    """
    P, md = LADDER, LADDER["medium"]
    s = Component("ladder")
    s.tank = ExpansionTank("tank", p=P["p_tank"])
    kw = dict(medium=md, allow_flow_reversal=allow_flow_reversal)
    s.pump = Pump("pump", **kw, **P["pump"])
    s.jacket = EngineJacket("jacket", T_start=T0, T_block_start=T0, **kw, **P["jacket"])
    s.heat_source = PrescribedHeatFlow("heat_source")
    s.ambient = Ambient("ambient", T=T0)
    s.bypass = Pipe("bypass", T_start=T0, **kw, **P["bypass"])
    s.ret_pipe = Pipe("ret_pipe", T_start=T0, **kw, **P["ret_pipe"])
    segs = [s.add(Pipe(f"seg{i}", T_start=T0, **kw, **P["seg"])) for i in range(n)]
    sups = [s.add(Hose(f"sup{i}", **kw, **P["sup"])) for i in range(n)]
    rets = [s.add(Hose(f"ret{i}", **kw, **P["ret"])) for i in range(n)]
    rads = [s.add(Radiator(f"rad{i}", T_start=T0, **kw, **P["rad"])) for i in range(n)]

    connect(s.tank.port, s.ret_pipe.port_b, s.pump.port_a)
    connect(s.pump.port_b, s.jacket.port_a)
    connect(s.jacket.port_b, segs[0].port_a)
    for a, b in zip(segs, segs[1:]):
        connect(a.port_b, b.port_a)
    connect(segs[-1].port_b, sups[0].port_a)
    for i in range(n):
        # supply node i: header in, branch off, header on (or the bypass at the end)
        nxt = sups[i + 1].port_a if i + 1 < n else s.bypass.port_a
        connect(sups[i].port_b, rads[i].port_a, nxt)
        # return node i: branch in, header towards the pump, header from further out
        far = rets[i + 1].port_b if i + 1 < n else s.bypass.port_b
        connect(rads[i].port_b, rets[i].port_a, far)
    connect(rets[0].port_b, s.ret_pipe.port_a)

    connect(s.heat_source.port, s.jacket.heat_port)
    connect(s.ambient.T_air, *[r.T_air for r in rads])
    connect(s.input("heat", unit="W", start=0.0, nominal=1e4), s.heat_source.Q_flow)
    connect(s.input("pump_speed", unit="rpm", start=0.0, nominal=1e3), s.pump.n)
    connect(s.input("air_mass_flow", unit="kg/s", start=1.0), *[r.m_flow_air for r in rads])
    return s


# -- engine ------------------------------------------------------------------------------

#: a 0.5-litre-per-cylinder four-stroke at about 1500 rpm
ENGINE = dict(bore=0.086, stroke=0.086, conrod=0.145, compression_ratio=10.0,
              J_crank=0.05, J_flywheel=0.2, b_friction=0.01, b_brake=0.11,
              w_start=1500.0 * math.pi / 30.0, g=0.6, T_block=400.0)


def engine_diagram():
    """Air-standard Otto diagram of the benchmark engine (80 points a stroke)."""
    return IndicatorDiagram.ideal_otto(ENGINE["compression_ratio"], p1=1.0e5, p3_over_p2=3.0,
                                       gamma=1.35)


def engine_components(n_cyl):
    """Number of components of ``engine(n_cyl)``."""
    return 4 * n_cyl + 5


def engine(n_cyl):
    """``n_cyl`` diagram cylinders (firing evenly) on a crankshaft, flywheel, friction, brake."""
    E = ENGINE
    geo = {k: E[k] for k in ("bore", "stroke", "conrod", "compression_ratio")}
    s = Component(f"engine{n_cyl}")
    s.crankshaft = Crankshaft("crankshaft", J=E["J_crank"], w_start=E["w_start"])
    s.flywheel = Flywheel("flywheel", J=E["J_flywheel"], w_start=E["w_start"])
    # friction and brake per cylinder: the engine settles near 1500 rpm at g = 0.6
    s.friction = ViscousFriction("friction", b=E["b_friction"] * n_cyl)
    s.brake = ViscousFriction("brake", b=E["b_brake"] * n_cyl)
    s.block = FixedTemperature("block", T=E["T_block"])
    diagram = engine_diagram()
    g = s.input("g", unit="1", start=E["g"])
    flanges, walls = [], []
    for k, phase in enumerate(cylinder_phases(n_cyl)):
        # cylinder k fires (360 deg of its own cycle) at shaft angle `phase`
        cyl = s.add(DiagramCylinder(f"cyl{k + 1}", **geo, diagram=diagram,
                                    theta_start=360.0 - math.degrees(phase)))
        s.add(GasBoundary(f"inlet{k + 1}", p=1.0e5, T=300.0))
        s.add(GasBoundary(f"outlet{k + 1}", p=1.0e5, T=300.0))
        connect(cyl.intake, getattr(s, f"inlet{k + 1}").port)
        connect(cyl.exhaust, getattr(s, f"outlet{k + 1}").port)
        connect(g, cyl.g)
        flanges.append(cyl.flange)
        walls.append(cyl.wall)
    connect(s.crankshaft.flange_a, *flanges)
    connect(s.crankshaft.flange_b, s.flywheel.flange_a)
    connect(s.flywheel.flange_b, s.friction.flange, s.brake.flange)
    connect(s.block.port, *walls)
    return s
