"""Flatten a component tree into one :class:`FlatModel` with provenance.

Connection sets are formed by union-find over ports (a subsystem's exposed
port *is* its inner port, so sets merge across levels). Each set yields

* potentials equal: ``n - 1`` equations,
* flows summing to zero: one equation (a lone port gets ``flow = 0``),
* stream mixing: ``instream()`` placeholders replaced by the flow-weighted
  mean of the other members' outflow values,
* signal sets: every member equals the set's single output, or, where no
  output drives the set, an external input of the system.
"""

from dataclasses import dataclass, field
from time import perf_counter

import casadi as ca

from ..components.ports import SignalPort
from ..components.variables import Variable, expression_text
from ..components.component import Component
from ..errors import ConnectionError_, wrong_kind
from ..components.gcpause import gc_paused
from .templates import Pending, equations_of, instream_streams, materialize, replay_bound
from . import templates


@dataclass
class FlatEquation:
    """One scalar residual ``0 = residual`` and where it came from."""

    residual: ca.SX
    origin: str          # component path or 'connection'
    label: str = ""      # what the equation says ('energy balance', 'p equal' ...)
    kind: str = "component"  # 'component', 'connection', 'default', 'derived'
    #: ``(a, b, rel)`` when known to read ``a = rel * b``, False when known not to,
    #: None when alias elimination must look (see ``solver.alias``)
    alias: object = None

    def describe(self):
        lab = f" ({self.label})" if self.label else ""
        return f"{self.origin}{lab}: 0 = {expression_text(self.residual)}"


@dataclass
class FlatEvent:
    """A zero-crossing event of the flat system (see ``components.Event``)."""

    condition: ca.SX
    direction: int
    update: dict
    reinit: dict
    origin: str
    label: str = ""


@dataclass
class ExternalInput:
    """A top-level input signal supplied at simulation time."""

    path: str
    sym: ca.SX
    unit: str
    start: float
    members: list = field(default_factory=list)


@dataclass
class ConnectionSet:
    ports: list
    open: bool = False  # contains an interface port of the flattened scope


@dataclass
class FlatModel:
    """The system as one list of variables and one list of residuals."""

    name: str
    variables: list          # Variable declarations (unknowns), path set
    parameters: list         # Parameter declarations
    discretes: list          # Discrete declarations
    inputs: list             # ExternalInput
    equations: list          # FlatEquation
    events: list             # FlatEvent
    sets: list               # ConnectionSet
    components: list         # every component, root first
    root: object = None
    #: (Variable, expression) of the variables an explicit equation of their own
    #: component defines, substituted away (``flatten(..., definitions=True)``); not
    #: among ``variables``, and their equations not among ``equations``
    definitions: list = field(default_factory=list)
    #: wall time :func:`flatten` took to make this model (s)
    seconds: float = 0.0

    def declared_variables(self):
        """Every variable of the model: the unknowns and the defined ones."""
        return self.variables + [v for v, _ in self.definitions]

    def variable(self, path):
        for v in self.declared_variables():
            if v.path == path:
                return v
        raise KeyError(path)


def _assign_paths(comp):
    prefix = comp.path
    for table in (comp.parameters, comp.variables, comp.discretes):
        for d in table.values():
            d.path = f"{prefix}.{d.name}" if prefix else d.name
    for port in comp.ports.values():
        for v in port.variables:
            v.path = f"{prefix}.{v.name}" if prefix else v.name


def component_equations(comp):
    """The component's own equations as :class:`Equation` objects, built once."""
    cached = comp.__dict__.get("_equation_cache")
    if cached is None:
        cached = equations_of(comp)
        comp.__dict__["_equation_cache"] = cached
    elif isinstance(cached, Pending):
        materialize([comp])
        cached = comp.__dict__["_equation_cache"]
    return cached


def _bound_templates(comps, definitions=False):
    """id(component) -> template, for the components still to be replayed whose template takes
    ``instream()`` values (see :func:`templates.replay_bound`), and with ``definitions``
    those whose class has explicit definitions to substitute."""
    out = {}
    for comp in comps:
        cached = comp.__dict__.get("_equation_cache")
        if isinstance(cached, Pending) and (
                cached.template.instream_keys or comp._instreams
                or (definitions and cached.template.reduced is not None)):
            out[id(comp)] = cached.template
        elif definitions:
            # the instance its class was traced on: replayed too, so that a build does
            # not depend on which instance came first
            template = comp.__dict__.get("_template")
            if template is not None and template.reduced is not None \
                    and cached is not None and not comp.children:
                out[id(comp)] = template
    return out


def equation_count(comp):
    """How many equations the component declares; replayed ones are built later, in bulk."""
    cached = comp.__dict__.get("_equation_cache")
    if cached is None:
        cached = equations_of(comp, defer=True)
        comp.__dict__["_equation_cache"] = cached
    return len(cached)


@gc_paused
def flatten(root, interface=None, definitions=False):
    """Flatten ``root`` and everything below it.

    Parameters
    ----------
    root : Component
    interface : set of ports, optional
        Ports left open (those of a subsystem being balance-checked): their
        sets emit no flow sum and no input binding. None for a whole system.
    definitions : bool
        Substitute the explicit definitions of internal variables that each
        traced component class has (``V_flow = m_flow / rho``, a pressure drop
        from its friction law; see :func:`templates._reduce`): those variables
        and equations leave the DAE and come back as
        :attr:`FlatModel.definitions`. What :func:`benchtwin.solver.build` does;
        False (the default) keeps the equations as written, for checks, exports
        and diagnoses.

    Returns
    -------
    FlatModel
    """
    if not isinstance(root, Component):
        raise wrong_kind("flatten()", "a Component", root)
    started = perf_counter()
    interface = interface or set()
    definitions = bool(definitions) and templates.SUBSTITUTE_DEFINITIONS
    comps = list(root.walk())
    bound = _bound_templates(comps, definitions)
    # equations replayed from traced templates, one call per class; those taking instream()
    # values are replayed below, once the values are known
    materialize([c for c in comps if id(c) not in bound])
    variables, parameters, discretes, events = [], [], [], []
    blocks = []              # per component: its FlatEquations (a bound one's filled later)
    streams = []             # stream variables whose inStream() value is wanted, in order
    placeholders = []        # (instream() symbol, index in streams) to substitute
    substituted = []         # equations that may hold instream() symbols
    bound_members = {}       # id(template) -> (template, [(comp, origin, block, indices)])
    all_ports = []
    for comp in comps:
        _assign_paths(comp)
        parameters.extend(comp.parameters.values())
        discretes.extend(comp.discretes.values())
        template = bound.get(id(comp))
        if definitions and template is not None and template.reduced is not None:
            defined = template.reduced.defined
            variables.extend(v for n, v in comp.variables.items() if n not in defined)
        else:
            variables.extend(comp.variables.values())
        for port in comp.ports.values():
            variables.extend(port.variables)
            all_ports.append(port)
        origin = comp.label
        block = []
        blocks.append(block)
        if template is None:
            for e in component_equations(comp):
                block.append(FlatEquation(e.residual, origin, e.label or "", "component",
                                          e.alias))
            substituted.extend(block)
        for ev in comp.events():
            events.append(FlatEvent(ca.SX(ev.condition), ev.direction, dict(ev.update),
                                    dict(ev.reinit), origin, ev.label or ""))
        for ins in comp._instreams.values():
            placeholders.append((ins.sym, len(streams)))
            streams.append(ins.of)
        if template is not None:
            own = instream_streams(comp, template)[len(comp._instreams):]
            indices = list(range(len(streams) - len(comp._instreams), len(streams) + len(own)))
            streams.extend(own)
            bound_members.setdefault(id(template), (template, []))[1].append(
                (comp, origin, block, indices))

    sets = _connection_sets(comps, all_ports, interface)
    inputs, connection_equations = [], []
    stream_of = {}
    connection_residuals = _ConnectionResiduals()
    for cs in sets:
        first = cs.ports[0]
        if isinstance(first, SignalPort):
            inputs.extend(_signal_equations(cs, connection_equations, interface,
                                            connection_residuals))
            continue
        _physical_equations(cs, connection_equations, connection_residuals)
        for port in cs.ports:
            for k, sv in enumerate(port.stream_vars):
                stream_of[id(sv)] = (cs, port, k)  # by declaration: no binding call
    connection_residuals.build()

    values, cache, exact = [], {}, []
    for sv in streams:
        cs, port, k = stream_of[id(sv)]
        value = _mixing(cs, port, k, cache)
        if isinstance(value, _ExactMix):
            exact.append((len(values), value))
        values.append(value)
    for index, value in _exact_mixes(exact):
        values[index] = value
    defined = []  # (variable, expression, origin)
    for template, members in bound_members.values():
        reduce = definitions and template.reduced is not None
        replayed = replay_bound([m[0] for m in members], template,
                                [[values[i] for i in m[3]] for m in members], reduce)
        for (_, origin, block, _), eqs in zip(members, replayed):
            if reduce:
                eqs, defs = eqs
                defined.extend((v, expr, origin) for v, expr in defs)
            block.extend(FlatEquation(e.residual, origin, e.label or "", "component", e.alias)
                         for e in eqs)
    equations = [e for block in blocks for e in block] + connection_equations
    for v, e in cache.get("_new", []):
        variables.append(v)
        equations.append(e)

    if placeholders:
        old = ca.vertcat(*[sym for sym, _ in placeholders])
        new = ca.vertcat(*[values[i] for _, i in placeholders])
        res = ca.substitute([e.residual for e in substituted], [old], [new]) \
            if substituted else []
        for e, r in zip(substituted, res):
            e.residual = r
        for ev in events:
            ev.condition = ca.substitute(ev.condition, old, new)
            ev.update = {k: ca.substitute(v, old, new) for k, v in ev.update.items()}
            ev.reinit = {k: ca.substitute(v, old, new) for k, v in ev.reinit.items()}

    kept_definitions = []
    if defined:
        kept_definitions = _definitions_used_elsewhere(defined, substituted, events,
                                                       variables, equations)
    return FlatModel(root.name, variables, parameters, discretes, inputs, equations,
                     events, sets, comps, root, kept_definitions, perf_counter() - started)


def _definitions_used_elsewhere(defined, direct, events, variables, equations):
    """The definitions to keep substituted, as ``[(variable, expression)]``.

    A defined variable that something else refers to (an equation written outside
    its component, such as a parent's ``V_flow`` set point, an event, a derivative
    taken after its class was traced) goes back among the unknowns with its
    defining equation, ``v = expression``: the other references stay valid. So
    does one given a start value, which guides Newton where it stays unknown. Only
    the equations built directly can refer to it (replayed ones use their own
    symbols, connections port variables), so one symbol scan over those suffices.
    """
    exprs = [e.residual for e in direct]
    for ev in events:
        exprs.append(ev.condition)
        exprs.extend(ev.update.values())
        exprs.extend(ev.reinit.values())
    used = {s.element_hash() for s in ca.symvar(ca.vertcat(*exprs))} if exprs else set()
    used.update(ca.SX(k).element_hash() for ev in events for k in ev.reinit)
    kept = []
    for v, expr, origin in defined:
        # a start value is a guess for Newton where the variable is kept unknown: kept
        if v.h in used or v.der_sym is not None or v.start != 0.0:
            variables.append(v)
            equations.append(FlatEquation(v.sym - expr, origin, f"definition of {v.name}",
                                          "component"))
        else:
            kept.append((v, expr))
    return kept


def _connection_sets(comps, all_ports, interface):
    index = {id(p): i for i, p in enumerate(all_ports)}
    parent = list(range(len(all_ports)))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for comp in comps:
        for group in comp.connections:
            for p in group:
                if id(p) not in index:
                    raise ConnectionError_(
                        f"{comp.label}: connect() names port {p.path}, which is not part of this system",
                        hint="add the port's component to the system before connecting it")
            a = find(index[id(group[0])])
            for p in group[1:]:
                b = find(index[id(p)])
                if a != b:
                    parent[b] = a
    groups = {}
    for i, p in enumerate(all_ports):
        groups.setdefault(find(i), []).append(p)
    sets = []
    for members in groups.values():
        outs = [p for p in members if isinstance(p, SignalPort) and p.direction == "output"]
        if len(outs) > 1:
            raise ConnectionError_(
                f"signal outputs {outs[0].path} and {outs[1].path} are joined in one connection set",
                hint="an input may be driven by one output only")
        sets.append(ConnectionSet(members, any(p in interface for p in members)))
    return sets


def _set_name(cs):
    return "connect(" + ", ".join(p.path for p in cs.ports) + ")"


def _physical_equations(cs, equations, residuals):
    ports = cs.ports
    name = _set_name(cs)
    pot0 = ports[0].potential_var
    label = f"{pot0.name.split('.')[-1]} equal"
    for p in ports[1:]:
        e = FlatEquation(None, name, label, "connection", (p.potential_var.sym, pot0.sym, 1.0))
        residuals.difference(e, p.potential_var.sym, pot0.sym)
        equations.append(e)
    if cs.open:
        return
    kind = "connection" if len(ports) > 1 else "default"
    label = "flows sum to zero" if len(ports) > 1 else "unconnected port: no flow"
    alias = (ports[0].flow_var.sym, ports[1].flow_var.sym, -1.0) if len(ports) == 2 else False
    e = FlatEquation(None, name if len(ports) > 1 else ports[0].path, label, kind, alias)
    residuals.total(e, [p.flow_var.sym for p in ports])
    equations.append(e)


class _ConnectionResiduals:
    """Residuals of connection equations, built in a few vector operations.

    One scalar CasADi operation from Python costs 12-30 us through the
    bindings, about ten times what its share of one vector operation does.
    The equations are created (in their order) with no residual and filled in
    by :meth:`build`; every residual is the very expression the scalar
    operation gives (``a - b``; ``sum1`` of the set's flows).
    """

    def __init__(self):
        self.differences = []  # (equation, a, b): a - b
        self.totals = {}       # set size -> [(equation, flows)]: sum of the flows

    def difference(self, equation, a, b):
        self.differences.append((equation, a, b))

    def total(self, equation, flows):
        self.totals.setdefault(len(flows), []).append((equation, flows))

    def build(self):
        if self.differences:
            a = ca.vertcat(*[d[1] for d in self.differences])
            b = ca.vertcat(*[d[2] for d in self.differences])
            for (e, _, _), r in zip(self.differences, ca.vertsplit(a - b)):
                e.residual = r
        for n, items in self.totals.items():
            flows = ca.vertcat(*[f for _, fs in items for f in fs])
            sums = ca.vertsplit(ca.sum1(ca.reshape(flows, n, len(items))).T)
            for (e, _), r in zip(items, sums):
                e.residual = r


def _signal_equations(cs, equations, interface, residuals):
    name = _set_name(cs)
    outs = [p for p in cs.ports if p.direction == "output"]
    opened = [p for p in cs.ports if p in interface] if not outs else []
    if outs or opened:
        src = outs[0] if outs else opened[0]
        for p in cs.ports:
            if p is not src:
                e = FlatEquation(None, name, "signal", "connection", (p.var.sym, src.var.sym, 1.0))
                residuals.difference(e, p.var.sym, src.var.sym)
                equations.append(e)
        return []
    # an input nobody drives: an external input of the system
    best = min(cs.ports, key=lambda p: (p.path.count("."), p.path))
    v = best.var
    u = ExternalInput(best.path, ca.SX.sym("u:" + best.path), v.unit, v.start, cs.ports)
    for p in cs.ports:
        e = FlatEquation(None, best.path, "external input", "connection", False)
        residuals.difference(e, p.var.sym, u.sym)
        equations.append(e)
    return [u]


#: width of the smooth upwind switch of stream mixing, relative to the flow's nominal
#: value (1e-4 kg/s for a coolant port). A narrower switch makes the mixed value of a
#: nearly stagnant node respond as dh/dm ~ (h_a - h_b) / width to flow noise set by the
#: rounding of the pressures (1e-11 kg/s in a starved branch): with 1e-6 that noise
#: exceeded rtol 1e-8 on the enthalpies of a 500-component ladder, and IDAS's Newton
#: could not converge. Flows above the width mix as exact upwinding to eps^2 / (4 m^2).
MIXING_FLOW_SMALL = 1e-4

#: connection sets up to this size mix exactly as Modelica's inStream (excluding the
#: receiving port); larger ones share one mixed value, so a junction of n ports costs O(n)
EXACT_MIXING_PORTS = 3


def _mixing(cs, port, k, cache):
    """Stream value arriving at ``port``: Modelica's inStream for set ``cs``.

    ``cache`` maps a large set to its mixed-value variable; it collects the new
    variables and equations that :func:`flatten` adds.
    """
    others = [p for p in cs.ports if p is not port]
    if not others:
        return port.stream_vars[k].sym
    if len(others) == 1:
        return others[0].stream_vars[k].sym
    if len(cs.ports) > EXACT_MIXING_PORTS:
        # one mixed value per set, an unknown of its own, so a junction of n ports
        # adds O(n) incidence instead of n^2; the receiving port's own weight is ~0
        # whenever it receives (it draws from the node), so this equals inStream there
        key = (id(cs), k)
        if key not in cache:
            sv = port.stream_vars[k]
            root_owner = cs.ports[0].owner
            v = Variable(f"mix_{sv.name.split('.')[-1]}", root_owner, start=sv.start,
                         unit=sv.unit, nominal=sv.nominal)
            v.path = f"{_set_name(cs)}.{sv.name.split('.')[-1]}_mix"
            num, den = _weighted_sums(cs.ports, k, port.flow_var.nominal)
            cache[key] = v
            cache.setdefault("_new", []).append(
                (v, FlatEquation(den * v.sym - num, _set_name(cs), "stream mixing", "connection",
                                 False)))
        return cache[key].sym
    return _ExactMix(cs, port, k, MIXING_FLOW_SMALL * port.flow_var.nominal)


class _ExactMix:
    """inStream at ``port`` of a small set: the inflow-weighted mean over the others."""

    __slots__ = ("cs", "port", "k", "eps")

    def __init__(self, cs, port, k, eps):
        self.cs, self.port, self.k, self.eps = cs, port, k, eps


def _exact_mixes(requests):
    """``(index, value)`` of every exact mix, one mapped CasADi call per set size.

    Building each mean from Python costs a dozen binding calls per port; a
    Function mapped over all sets of one size builds them in C++. It gives
    every port's mean from one set of inflow weights, so a weight is computed
    once per port, not once per other port.
    """
    by_set = {}
    for index, req in requests:
        by_set.setdefault((id(req.cs), req.k, req.eps), []).append((index, req))
    by_size = {}
    for members in by_set.values():
        ports = members[0][1].cs.ports
        by_size.setdefault((len(ports), _supply_kinds(ports)), []).append(members)
    out = []
    for (n, supplies), sets in by_size.items():
        column = []
        for members in sets:
            req = members[0][1]
            column.extend(p.flow_var.sym for p in req.cs.ports)
            column.extend(p.stream_vars[req.k].sym for p in req.cs.ports)
            column.append(req.eps)
        args = ca.reshape(ca.vertcat(*column), 2 * n + 1, len(sets))
        values = ca.vertsplit(ca.vec(_means_function(n, supplies).map(len(sets))(args)))
        for s, members in enumerate(sets):
            ports = members[0][1].cs.ports
            for index, req in members:
                out.append((index, values[s * n + ports.index(req.port)]))
    return out


_MEANS = {}


#: how a port's flow may cross its junction, from its bounds (``allow_flow_reversal``)
NO_SUPPLY, EITHER_WAY, SUPPLY_ONLY = 0, 1, 2


def _supply_kinds(ports):
    """Per port: can fluid enter the junction from it? Not if its flow is bounded
    ``m_flow >= 0`` (into its component only, e.g. ``allow_flow_reversal=False``); only
    that way if ``m_flow <= 0``."""
    return tuple(NO_SUPPLY if p.flow_var.min >= 0.0 else
                 SUPPLY_ONLY if p.flow_var.max <= 0.0 else EITHER_WAY for p in ports)


def _means_function(n, supplies=None):
    """Function of [m_flow(n); h(n); eps] -> for each port i, the inflow-weighted mean of
    h over the other ports (Modelica's inStream at port i), built once per n.

    ``supplies`` (per port, :func:`_supply_kinds`, default all EITHER_WAY): ports that
    cannot supply the junction are left out of the means, unless no other port could
    (then every other port counts, as without bounds); a mean over a single supplier is
    its value, exactly; a port that only supplies is weighted by its inflow without the
    two-sided switch (:func:`one_way_inflow_weight`).
    """
    supplies = tuple(supplies) if supplies is not None else (EITHER_WAY,) * n
    key = (n, supplies)
    if key not in _MEANS:
        v = ca.SX.sym("v", 2 * n + 1)
        m, h, eps = v[:n], v[n:2 * n], v[2 * n]
        w = ca.vertcat(*[one_way_inflow_weight(m[j], eps) if supplies[j] == SUPPLY_ONLY
                         else inflow_weight(m[j], eps) for j in range(n)])
        wh = w * h
        means = []
        for i in range(n):
            others = [j for j in range(n) if j != i]
            sources = [j for j in others if supplies[j] != NO_SUPPLY] or others
            if len(sources) == 1:
                means.append(h[sources[0]])
                continue
            # explicit sums over the others: (total - own) would cancel when port i
            # supplies nearly everything
            num = ca.sum1(ca.vertcat(*[wh[j] for j in sources]))
            den = ca.sum1(ca.vertcat(*[w[j] for j in sources]))
            means.append(num / den)
        _MEANS[key] = ca.Function("stream_means", [v], [ca.vertcat(*means)])
    return _MEANS[key]


def _weighted_sums(ports, k, nominal):
    """(sum w h, sum w) over ``ports`` that may supply the node (all if none may),
    w the smooth inflow into the node."""
    ports = [p for p, kind in zip(ports, _supply_kinds(ports)) if kind != NO_SUPPLY] or ports
    f = _weighting_function(len(ports))
    num, den = f(ca.vertcat(*[p.flow_var.sym for p in ports]),
                 ca.vertcat(*[p.stream_vars[k].sym for p in ports]),
                 MIXING_FLOW_SMALL * nominal)
    return num, den


_WEIGHTING = {}


def inflow_weight(m, eps):
    """Smooth ``max(-m, 0)``, the flow a port supplies to its node (kg/s).

    ``(sqrt(m^2 + eps^2) - m) / 2``, evaluated as ``eps^2 / (2 (sqrt(m^2 + eps^2) +
    |m|)) + (|m| - m) / 2``: the same number, without the cancellation that leaves the
    plain form a few significant digits for a port drawing from the node (m > 0), and
    without a branch. Noise in these tiny weights made a reverse-flow enthalpy jump
    between its sources from one Newton iteration to the next, and IDAS fail at tight
    tolerances.
    """
    a = ca.fabs(m)
    # = (sqrt(m^2 + eps^2) - |m|)/2 + (|m| - m)/2, the first term as eps^2/(2 (sqrt + |m|))
    return 0.5 * eps * eps / (ca.sqrt(m * m + eps * eps) + a) + 0.5 * (a - m)


def one_way_inflow_weight(m, eps):
    """Inflow weight of a port that only supplies its node (``m <= 0``, kg/s):
    ``sqrt(m^2 + eps^2)``, the inflow ``-m`` itself within ``eps^2 / (2 |m|)`` above
    ``eps``, and ``eps`` when the flow stops, so a mean over such ports stays defined;
    smooth everywhere. Three operations, the square often shared with the part's own
    laws (it was ``s + eps^2 / (s + eps)``, ``s = max(-m, 0)``: five; the one-way ladder
    at 999 and 2,999 components then took 3 % more operations and 6-13 % more time, the
    same steps, final states within 2e-7 K). A reversed flow, which the simulator reports
    (``BoundWarning``), weighs its magnitude here instead of ``eps``."""
    return ca.sqrt(m * m + eps * eps)


def _weighting_function(n):
    """CasADi Function of (m_flow[n], h[n], eps) -> (sum w h, sum w), built once per n.

    One call per port on symbols copies the expression in C++, where n
    Python-level operations per port would cost far more.
    """
    if n not in _WEIGHTING:
        m, h, eps = ca.SX.sym("m", n), ca.SX.sym("h", n), ca.SX.sym("eps")
        w = inflow_weight(m, eps)
        _WEIGHTING[n] = ca.Function("stream_weights", [m, h, eps],
                                    [ca.dot(w, h), ca.sum1(w)])
    return _WEIGHTING[n]
