"""EPANET networks in benchtwin: components from an ``.inp`` file, and their steady state.

:func:`build_network` turns the records of :func:`~benchtwin.io.epanet_parser.read_inp`
into hydraulic library parts joined by ``connect()`` (a junction, reservoir
or tank per node; a pipe, pump or valve per link), with demands, reservoir
heads and pump speeds taken at ``t`` (patterns evaluated there) and the
simple controls that act at ``t`` applied. :func:`solve_steady` runs
benchtwin's pipeline on it (flatten -> structure -> compile) and solves the
compiled system with :class:`~benchtwin.library.hydraulic.network_solver.NetworkSolver`
(Newton plus EPANET's status rules). :func:`steady_json` writes the heads
and flows, as ``benchtwin steady NET.inp --json OUT.json`` does. A junction
with a demand that closed links cut off from every reservoir and tank is
refused (EPANET solves it with a meaningless head and warns), see
:func:`_refuse_unsupplied`.

Units: SI throughout (m, m3/s); EPANET's constants are kept where its
answer depends on them (g = 32.2 ft/s2, the specific weight behind its
constant-power pumps, its flow-unit factors), see
:mod:`benchtwin.io.epanet_units`.
"""

import json
import math
import os
import re
import time as _clock
import warnings
from dataclasses import dataclass, field

from ..components import Component, connect
from ..errors import (DataFileError, HydraulicWarning, ModelDefinitionError,
                      NegativePressureWarning)
from ..library.hydraulic import (ACTIVE, CLOSED, FCV, GPV, OPEN, PBV, PRV, PSV, TCV, Emitter,
                                 Fluid, Junction, PiecewiseCurve, Pipe, PowerCurve, Pump,
                                 Reservoir, Tank)
from ..library.hydraulic.network_solver import NetworkLink, NetworkSolver
from ..solver import CompiledSystem, flatten, structure
from .epanet_parser import PipeData, PumpData, read_inp
from .epanet_units import FT, G, RHO_G

LOSS = {"H-W": "hazen-williams", "D-W": "darcy-weisbach", "C-M": "chezy-manning"}
VALVES = {"PRV": PRV, "PSV": PSV, "FCV": FCV, "PBV": PBV}
STATUS = {"OPEN": OPEN, "CLOSED": CLOSED, "ACTIVE": ACTIVE}
#: EPANET's head and flow dead bands of its status rules: 0.0005 ft and 0.0001 cfs
HTOL, QTOL = 0.0005 * FT, 1e-4 * FT ** 3


class EpanetNetwork(Component):
    """The component tree of one EPANET network; ``nodes`` and ``links`` map IDs to parts."""

    def __init__(self, name="network"):
        super().__init__(name)
        self.nodes = {}
        self.links = {}
        self.link_ends = {}
        self.emitters = {}


@dataclass
class EpanetModel:
    """A built network with what the solver needs besides the components."""

    system: EpanetNetwork
    inp: object
    t: float
    pressure_controls: list = field(default_factory=list)
    applied_controls: list = field(default_factory=list)
    first_flows: dict = field(default_factory=dict)


def _names(ids, prefix):
    """Component names for EPANET IDs: identifiers, unique, recognisable."""
    out, used = {}, set()
    for i in ids:
        base = prefix + re.sub(r"[^0-9A-Za-z_]", "_", i)  # ASCII: component names are
        name, k = base, 2
        while name in used:
            name, k = f"{base}_{k}", k + 1
        used.add(name)
        out[i] = name
    return out


def fluid_of(inp):
    """EPANET's water with the file's viscosity."""
    return Fluid(rho=RHO_G / G, g=G, nu=inp.options["VISCOSITY"])


def build_network(inp, t=0.0):
    """Components of the network in ``inp`` (a path or an InpNetwork) at time ``t`` (s).

    Returns
    -------
    EpanetModel
    """
    if not hasattr(inp, "junctions"):
        inp = read_inp(inp)
    fluid = fluid_of(inp)
    net = EpanetNetwork()
    node_names = _names(inp.nodes, "n_")
    link_names = _names(inp.links, "l_")
    mult = inp.options["DEMAND MULTIPLIER"]
    default_pat = inp.options["PATTERN"] if inp.options["PATTERN"] in inp.patterns else None
    z_of = {}
    for j in inp.junctions.values():
        demand = sum(base * inp.pattern_value(pat if pat is not None else default_pat, t)
                     for base, pat in j.demands) * mult
        net.nodes[j.id] = net.add(Junction(node_names[j.id], z=j.elevation, demand=demand,
                                           fluid=fluid))
        z_of[j.id] = j.elevation
    gamma = inp.options["EMITTER EXPONENT"]
    for jid, (coeff, _) in inp.emitters.items():
        em = Emitter(_names([jid], "e_")[jid], coefficient=coeff, exponent=gamma, fluid=fluid)
        net.emitters[jid] = net.add(em)
        connect(em.port, net.nodes[jid].port)
    for r in inp.reservoirs.values():
        head = r.head * inp.pattern_value(r.pattern, t)
        net.nodes[r.id] = net.add(Reservoir(node_names[r.id], head=head, z=r.head, fluid=fluid))
        z_of[r.id] = r.head
    for k in inp.tanks.values():
        net.nodes[k.id] = net.add(Tank(node_names[k.id], z=k.elevation, level=k.init_level,
                                       min_level=k.min_level, max_level=k.max_level,
                                       diameter=k.diameter, can_overflow=k.overflow,
                                       fluid=fluid))
        z_of[k.id] = k.elevation
    links = _links_at(inp, t)
    first = {lid: first_flow(inp, rec) for lid, rec in links.items()}
    applied = _apply_time_controls(inp, links, t)
    pressure_controls = [c for c in inp.controls if c.kind == "node" and c.node in inp.junctions]
    for lid, rec in links.items():
        comp = _link_component(inp, rec, link_names[lid], fluid, z_of[rec.node2] - z_of[rec.node1])
        net.links[lid] = net.add(comp)
        net.link_ends[lid] = (rec.node1, rec.node2)
        connect(comp.port_a, net.nodes[rec.node1].port)
        connect(comp.port_b, net.nodes[rec.node2].port)
        if isinstance(comp, Pump) and comp.power is not None and first[lid] <= QZERO \
                and rec.status != "CLOSED":
            first[lid] = CFS_1  # EPANET's resetpumpflow: a constant-power pump reopened
    return EpanetModel(net, inp, t, pressure_controls, applied, first)


#: m3/s: EPANET's flow of a closed link (1e-6 cfs) and a constant-power pump's first (1 cfs)
QZERO, CFS_1 = 1e-6 * FT ** 3, FT ** 3


def first_flow(inp, rec):
    """EPANET's first flow in a link (m3/s), before the controls at t act.

    1e-6 cfs in a closed link, speed times the design flow in a pump
    (1 cfs for a constant-power one), 1 ft/s elsewhere
    (``hydraul.c:initlinkflow``; controls act after it, so a link a control
    closes at t = 0 starts with its open flow).
    """
    if rec.status == "CLOSED" or (isinstance(rec, PumpData) and rec.speed <= 0):
        return QZERO
    if isinstance(rec, PumpData):
        q0 = CFS_1 if rec.power is not None else pump_curve(inp, rec).design_flow
        return rec.speed * q0
    return FT * math.pi * rec.diameter ** 2 / 4.0


def _links_at(inp, t):
    """Link records with pump speed patterns evaluated at ``t`` (copies)."""
    out = {}
    for lid, rec in inp.links.items():
        rec = type(rec)(**rec.__dict__)
        if isinstance(rec, PumpData) and rec.pattern is not None:
            rec.speed = inp.pattern_value(rec.pattern, t)
            rec.status = "OPEN" if rec.speed > 0 else "CLOSED"
        out[lid] = rec
    return out


def _apply_time_controls(inp, links, t):
    """Simple controls that act at ``t``: timers, clock times and tank levels."""
    applied = []
    clock = (t + inp.times.get("START CLOCKTIME", 0.0)) % 86400.0
    for c in inp.controls:
        if c.kind == "time":
            act = abs(c.time - t) < 0.5
        elif c.kind == "clocktime":
            act = abs(c.time - clock) < 0.5
        elif c.node in inp.tanks:
            tank = inp.tanks[c.node]
            level = tank.init_level
            act = level >= c.level if c.above else level <= c.level
        elif c.node in inp.reservoirs:
            r = inp.reservoirs[c.node]
            head = r.head * inp.pattern_value(r.pattern, t)
            act = head >= r.head + c.level if c.above else head <= r.head + c.level
        else:
            continue  # junction pressure controls act during the solution
        if act:
            set_link(links[c.link], c.status, c.setting)
            applied.append(c)
    return applied


def set_link(rec, status, setting):
    """Apply a control's status and setting to a link record (EPANET semantics)."""
    if isinstance(rec, PipeData):
        rec.status = status
    elif isinstance(rec, PumpData):
        rec.speed = setting if setting is not None else (1.0 if status == "OPEN" else 0.0)
        rec.status = "OPEN" if rec.speed > 0 and status != "CLOSED" else "CLOSED"
    else:
        rec.status = status
        if setting is not None:
            rec.setting = setting


def _link_component(inp, rec, name, fluid, height_ab):
    where = dict(path=inp.path, line=rec.line)
    try:
        if isinstance(rec, PipeData):
            return Pipe(name, length=rec.length, diameter=rec.diameter, roughness=rec.roughness,
                        loss=LOSS[inp.headloss], minor_loss=rec.minor_loss,
                        check_valve=rec.status == "CV",
                        status=CLOSED if rec.status == "CLOSED" else OPEN,
                        height_ab=height_ab, fluid=fluid)
        if isinstance(rec, PumpData):
            closed = rec.status == "CLOSED" or rec.speed <= 0
            kw = dict(speed=rec.speed, status=CLOSED if closed else OPEN,
                      height_ab=height_ab, fluid=fluid)
            if rec.power is not None:
                return Pump(name, power=rec.power, **kw)
            return Pump(name, curve=pump_curve(inp, rec), **kw)
        status = STATUS[rec.status]
        if rec.type == "TCV":
            K = rec.setting if rec.status == "ACTIVE" else rec.minor_loss
            return TCV(name, diameter=rec.diameter, setting=K, minor_loss=rec.minor_loss,
                       status=status, height_ab=height_ab, fluid=fluid)
        if rec.type == "GPV":
            pts = [(q * inp.units.flow, h * inp.units.length) for q, h in inp.curves[rec.setting]]
            return GPV(name, diameter=rec.diameter, curve=list(zip(*pts)),
                       minor_loss=rec.minor_loss, status=status, height_ab=height_ab, fluid=fluid)
        return VALVES[rec.type](name, diameter=rec.diameter, setting=rec.setting,
                                minor_loss=rec.minor_loss, status=status,
                                fixed=rec.status != "ACTIVE", height_ab=height_ab, fluid=fluid)
    except ModelDefinitionError as exc:
        raise DataFileError(f"link {rec.id}: {_bare(exc)}", hint=exc.hint, **where) from None


def _bare(exc):
    """A benchtwin error's message without its code and fix (re-raised with the file's)."""
    return str(exc).split("] ", 1)[-1].split("\n  fix: ", 1)[0]


def pump_curve(inp, rec):
    """The head curve of a pump record, fitted as EPANET does.

    One point ``(q1, h1)``: a power curve through shutoff head ``1.33334 h1``
    and zero head at ``2 q1``. Three points starting at zero flow: a power
    curve through them. Otherwise: piecewise linear.
    """
    if rec.points is not None:
        pts = rec.points
    else:
        pts = [(q * inp.units.flow, h * inp.units.length) for q, h in inp.curves[rec.curve]]
    try:
        if len(pts) == 1:
            (q1, h1), = pts
            return PowerCurve.from_points(1.33334 * h1, h1, q1, 0.0, 2.0 * q1)
        if len(pts) == 3 and pts[0][0] == 0.0:
            return PowerCurve.from_points(pts[0][1], pts[1][1], pts[1][0], pts[2][1], pts[2][0])
        return PiecewiseCurve([q for q, _ in pts], [h for _, h in pts])
    except ModelDefinitionError as exc:
        # built by first_flow before any link part, and again by _link_component
        curve = "its inline head curve" if rec.curve is None else \
            f"head curve {rec.curve} (line {inp.curve_lines[rec.curve]})"
        raise DataFileError(f"pump {rec.id}: {curve}: {_bare(exc)} (EPANET error 227)",
                            hint=exc.hint, path=inp.path, line=rec.line) from None


# -- solving --------------------------------------------------------------------------

@dataclass
class SteadyResult:
    """Steady state of an EPANET network: heads (m) and flows (m3/s) by ID."""

    heads: dict
    flows: dict
    statuses: dict
    timings: dict
    solution: object
    model: EpanetModel = None
    solver: object = None

    def to_json(self):
        return {"heads": self.heads, "flows": self.flows}

    @property
    def emitter_flows(self):
        """Outflow (m3/s) of each junction's emitter, by junction ID."""
        return self.solution.emitter_flows


def compile_network(model):
    """benchtwin's pipeline on the built network: flatten -> structure -> compile."""
    return CompiledSystem(structure(flatten(model.system)))


def solve_steady(inp, t=0.0):
    """Heads and flows of the network ``inp`` (path or InpNetwork) at time ``t`` (s).

    Returns
    -------
    SteadyResult
        ``timings`` gives the seconds spent reading, building, compiling and solving.

    Raises
    ------
    DataFileError
        naming the file and line: a part the file describes wrongly (a pump
        curve whose head does not fall), or junctions with a demand that
        closed links cut off at the settled statuses (naming them and the links).
    """
    clock = [_clock.perf_counter()]
    if not hasattr(inp, "junctions"):
        inp = read_inp(inp)
    clock.append(_clock.perf_counter())
    model = build_network(inp, t)
    clock.append(_clock.perf_counter())
    csys = compile_network(model)
    clock.append(_clock.perf_counter())
    net = model.system
    links = [NetworkLink(lid, comp, *net.link_ends[lid]) for lid, comp in net.links.items()]
    solver = NetworkSolver(csys, net.nodes, links, HTOL, QTOL, emitters=list(net.emitters.items()))
    rules = _pressure_switch(model, solver) if model.pressure_controls else None
    opts = inp.options
    q = [model.first_flows[lid] for lid in net.links] + \
        [em.variables["m_flow"].start / em.fluid.rho for em in net.emitters.values()]
    sol = solver.solve(q=q, extra_rules=rules,
                       accuracy=min(max(opts.get("ACCURACY", 1e-3), 1e-5), 0.1),
                       check_freq=int(opts.get("CHECKFREQ", 2)),
                       max_check=int(opts.get("MAXCHECK", 10)),
                       damp_limit=opts.get("DAMPLIMIT", 0.0))
    _refuse_unsupplied(model, solver, sol)
    _warn_negative_pressures(model, sol)
    _warn_links(model, sol)
    clock.append(_clock.perf_counter())
    names = ("read", "build", "compile", "solve")
    timings = {n: b - a for n, a, b in zip(names, clock, clock[1:])}
    return SteadyResult(sol.heads, sol.flows, sol.statuses, timings, sol, model, solver)


#: junctions named in the warning of negative pressures (the rest are counted)
NAMED_LOW = 5
#: how the file's pressure unit is printed
PRESSURE_UNIT = {"PSI": "psi", "KPA": "kPa", "METERS": "m"}


def _warn_negative_pressures(model, sol):
    """Warn of junctions with a demand whose head is below their elevation, as EPANET
    does (``writehydwarn``, warning 6: a head under the elevation and a demand above
    zero), but naming them and their pressures, lowest first."""
    inp = model.inp
    low = []
    for jid, j in inp.junctions.items():
        head = sol.heads[jid]
        if head < j.elevation and model.system.nodes[jid].parameters["demand"].value > 0.0:
            low.append((head - j.elevation, jid))
    if not low:
        return
    low.sort()
    u = inp.units
    unit = PRESSURE_UNIT[u.pressure_units]
    named = ", ".join(f"{jid} ({dh / u.pressure:.4g} {unit})"
                      for dh, jid in low[:NAMED_LOW])
    more = f" and {len(low) - NAMED_LOW} more" if len(low) > NAMED_LOW else ""
    warning = NegativePressureWarning(
        f"{inp.path}: negative pressure at {len(low)} junction{'s' if len(low) > 1 else ''} "
        f"with a demand: {named}{more}; the supply cannot lift the demand there (EPANET "
        "warns of this too): check the demands, the elevations and the pumps' heads")
    warning.junctions = [jid for _, jid in low]  # the IDs, lowest pressure first
    warnings.warn(warning, stacklevel=3)


def _warn_links(model, sol):
    """Warn of pumps and valves short of what they were set to do, as EPANET does
    (``writehydwarn``, warnings 4 and 5): a pump closed because it cannot deliver the head
    or open with a reversed flow, a pump beyond its curve's maximum flow (speed times the
    flow of zero head, or the last point's), an FCV open but below its setting."""
    u = model.inp.units
    short, links = [], []
    for lid, comp in model.system.links.items():
        before = len(short)
        status, q = sol.statuses.get(lid), sol.flows[lid]
        flow = f"{q / u.flow:.4g} {u.flow_units}"
        if isinstance(comp, Pump):
            speed = comp.parameters["speed"].value
            if status == "closed (no head)":
                a, b = model.system.link_ends[lid]
                asked = (sol.heads[b] - sol.heads[a]) / u.length
                shutoff = speed ** 2 * comp.curve.shutoff_head / u.length
                length = "m" if u.si else "ft"
                short.append(f"pump {lid} is closed: it cannot deliver the {asked:.4g} "
                             f"{length} asked of it (shutoff head {shutoff:.4g} {length})")
            elif status == "open" and q < 0.0:
                short.append(f"pump {lid} runs backwards (flow {flow})")
            elif status == "open" and comp.curve is not None and \
                    q > speed * comp.curve.max_flow:
                short.append(f"pump {lid} exceeds its maximum flow: {flow} against "
                             f"{speed * comp.curve.max_flow / u.flow:.4g} {u.flow_units}")
        elif isinstance(comp, FCV) and status == "open (below setting)":
            setting = comp.parameters["setting"].value
            short.append(f"FCV {lid} is open but cannot deliver its setting: {flow} against "
                         f"{setting / u.flow:.4g} {u.flow_units}")
        if len(short) > before:
            links.append(lid)
    if short:
        warning = HydraulicWarning(
            f"{model.inp.path}: " + "; ".join(short) + " (EPANET warns of this too): check "
            "the pumps' curves and the valves' settings against the heads they work between")
        warning.links = links  # the IDs, for programs
        warnings.warn(warning, stacklevel=3)


#: why a link the status rules closed is closed, by status name
CLOSED_BY = {"closed": "closed by the status checks", "closed (tank limit)": "closed at a tank's "
             "level limit", "closed (no head)": "closed: the pump cannot give the head"}


def _refuse_unsupplied(model, solver, sol):
    """Refuse junctions with a demand that closed links cut off from every fixed head.

    No open link joins such a junction to a reservoir or tank, so its demand
    has no source and there is no steady state. EPANET solves it all the
    same, drawing the demand through the 1e8 ft/cfs it keeps for a closed
    link (a head millions of metres below the rest, which the BRIDGE law of
    ``solution.isolated`` reproduces), and only warns: "Node J2
    disconnected", "System disconnected because of Link P2"
    (``report.c:disconnected``, run by ``writehydwarn`` after the solution).
    It marks what is joined to a tank at the statuses its trials settled
    on, not the file's: check valves, pumps short of head, tanks at a level
    limit and pressure controls close and open links on the way. So the
    check is here, on the final statuses ``sol.p``; the file's could both
    miss a cut (a check valve that closes) and see a false one (a closed
    pipe a pressure control opens).

    Like EPANET, any nonzero demand counts (an inflow too), and cut-off
    junctions without demand keep EPANET's heads. Unlike it, an emitter
    joins its junction to a fixed head (the atmosphere at its elevation, a
    solvable network: the emitter draws the demand in), and an open check
    valve, PRV or PSV joins both its ends (EPANET's ``marknodes`` crosses
    them downstream only, good enough for a warning; the open link's law
    still fixes the head upstream).
    """
    net, inp = model.system, model.inp
    parent = {n: n for n in net.nodes}

    def find(n):
        while parent[n] != n:
            parent[n] = parent[parent[n]]
            n = parent[n]
        return n

    closed = []  # (link, closed from the start)
    for k, ln in enumerate(solver.links):
        i = solver.status_p[k]
        if i >= 0 and sol.p[i] <= CLOSED:
            closed.append((ln, solver.p0[i] <= CLOSED))
        else:
            parent[find(ln.node_a)] = find(ln.node_b)
    supplied = {find(n) for n in net.nodes if n not in inp.junctions or n in net.emitters}
    groups = {}
    for jid in inp.junctions:
        demand = net.nodes[jid].parameters["demand"].value
        if demand != 0.0 and find(jid) not in supplied:
            groups.setdefault(find(jid), []).append((jid, demand))
    if not groups:
        return
    u = inp.units
    parts, shut, self_closed = [], [], []
    for root, members in groups.items():
        around = [(ln, at_start) for ln, at_start in closed
                  if (find(ln.node_a) == root) != (find(ln.node_b) == root)]
        for ln, at_start in around:
            names = shut if at_start else self_closed
            if ln.id not in names:
                names.append(ln.id)
        plural = len(members) > 1
        demands = ", ".join(f"{j} (demand {d / u.flow:g} {u.flow_units})" for j, d in members)
        # (never none: a node no link joins at all is refused by structure())
        by = ", ".join(ln.id if at_start else f"{ln.id} ({CLOSED_BY[sol.statuses[ln.id]]})"
                       for ln, at_start in around)
        parts.append(f"junction{'s' if plural else ''} {demands} {'are' if plural else 'is'} "
                     f"cut off from every reservoir and tank by closed "
                     f"link{'s' if len(around) > 1 else ''} {by}")
    cut = [j for m in groups.values() for j, _ in m]
    fixes = [f"open {', '.join(shut)}"] if shut else []
    if self_closed:
        fixes.append(f"feed {', '.join(cut)} by another path ({', '.join(self_closed)} "
                     f"close{'s' if len(self_closed) == 1 else ''} in the solution)")
    fixes.append(f"remove the demand at {', '.join(cut)}")
    raise DataFileError("; ".join(parts) + ": no open link supplies the demand, so the network "
                        "has no steady state (EPANET reports the node as disconnected)",
                        path=inp.path, line=inp.junctions[cut[0]].line, hint=", or ".join(fixes))


def _pressure_switch(model, solver):
    """EPANET's pressure controls, checked after each converged solution."""
    index = {ln.id: k for k, ln in enumerate(solver.links)}
    junctions = model.inp.junctions

    def rule(s, heads, flows, p):
        changed = False
        for c in model.pressure_controls:
            h = heads[s.node_pos[c.node]]
            grade = junctions[c.node].elevation + c.level
            if not ((c.above and h >= grade - s.htol) or (not c.above and h <= grade + s.htol)):
                continue
            k = index[c.link]
            new = STATUS[c.status]
            comp = solver.links[k].component
            if hasattr(comp, "fixed_status"):  # EPANET: OPEN / CLOSED fixes a valve's status
                comp.fixed_status = c.status != "ACTIVE"
            if c.setting is not None and s.setting_p[k] >= 0 and p[s.setting_p[k]] != c.setting:
                p[s.setting_p[k]] = c.setting
                changed = True
            if isinstance(solver.links[k].component, Pump):
                new = OPEN if (c.setting or 0) > 0 else CLOSED
            if s.status_p[k] >= 0 and int(p[s.status_p[k]]) != new:
                p[s.status_p[k]] = new
                changed = True
        return changed
    return rule


def steady_json(inp_path, json_path):
    """Solve ``inp_path`` at t = 0 and write ``{"heads": {id: m}, "flows": {id: m3/s}}``.

    Returns the :class:`SteadyResult`.
    """
    result = solve_steady(inp_path)
    directory = os.path.dirname(os.fspath(json_path))
    if directory:
        os.makedirs(directory, exist_ok=True)
    with open(json_path, "w", encoding="utf-8") as fh:
        json.dump(result.to_json(), fh, indent=1)
    return result
