"""``Component``: the unit of modelling, and ``connect()``.

A component is a plain class. Its ``__init__`` declares parameters,
variables, ports and subcomponents (as attributes) and joins ports with
``connect``; ``equations()`` returns its equations as a list, in the order
of the physics. An equation is written ``lhs == rhs`` with CasADi
expressions (or as a bare residual expression, meaning ``expr == 0``).

A subsystem exposes an inner port as its own by assigning it:
``self.port_a = self.pipe1.port_a``.

Every non-partial component is checked for balance (equations equal
unknowns, as Modelica's balanced-model rule counts them) the first time it
is placed in a parent or flattened; a mismatch raises
:class:`UnbalancedComponentError` naming the component.
"""

import math

import casadi as ca

from ..errors import ConnectionError_, InputError, ModelDefinitionError
from .gcpause import gc_paused
from .ports import Port, SignalPort
from .variables import Discrete, InStream, Parameter, Variable, lookup


class Equation:
    """A residual ``lhs - rhs = 0`` with an optional label for reports."""

    __slots__ = ("residual", "label", "lhs", "rhs", "alias")

    def __init__(self, lhs, rhs=0, label=None):
        self.alias = None  # unknown whether it is ``a = +-b`` (see solver.alias)
        self.lhs = lhs if isinstance(lhs, ca.SX) else ca.SX(lhs)
        self.rhs = rhs if isinstance(rhs, ca.SX) else ca.SX(rhs)
        self.residual = self.lhs - self.rhs if not (isinstance(rhs, (int, float)) and rhs == 0) \
            else self.lhs
        self.label = label


def eq(lhs, rhs=0, label=None):
    """Build an equation ``lhs == rhs`` carrying a label (e.g. 'energy balance')."""
    return Equation(lhs, rhs, label)


def as_equations(items, where):
    """Normalize what ``equations()`` returned into scalar :class:`Equation` objects."""
    if items is None:
        raise ModelDefinitionError(f"{where}: equations() returned None",
                                   hint="end equations() with `return [...]`, the list of "
                                        "its equations")
    if isinstance(items, (ca.SX, Equation)):
        raise ModelDefinitionError(f"{where}: equations() returned one expression, not a list",
                                   hint="return a list: `return [lhs == rhs]`")
    try:
        items = list(items)
    except TypeError:
        raise ModelDefinitionError(
            f"{where}: equations() returned {type(items).__name__}, not a list",
            hint="return a list of `lhs == rhs` CasADi expressions") from None
    out = []
    for item in items:
        if isinstance(item, Equation):
            e = item
        elif isinstance(item, bool):
            raise ModelDefinitionError(
                f"{where}: an equation evaluated to the Python bool {item}",
                hint="write equations with CasADi symbols; a comparison of two numbers is not an equation")
        elif isinstance(item, (ca.SX, float, int)):
            if not isinstance(item, ca.SX):
                item = ca.SX(item)
            if item.is_scalar():
                e = Equation(item.dep(0), item.dep(1)) if item.is_op(ca.OP_EQ) else Equation(item)
            else:
                out.extend(as_equations([item[i] for i in range(item.numel())], where))
                continue
        else:
            raise ModelDefinitionError(
                f"{where}: equations() returned {type(item).__name__}, not an equation",
                hint="return a list of `lhs == rhs` CasADi expressions")
        if not e.residual.is_scalar():
            for i in range(e.residual.numel()):
                out.append(Equation(e.lhs[i] if e.lhs.numel() > 1 else e.lhs,
                                    e.rhs[i] if e.rhs.numel() > 1 else e.rhs, e.label))
        else:
            out.append(e)
    return out


def own_equations(comp):
    """``comp.equations()`` as :class:`Equation` objects; CasADi's size mismatch inside it
    (``a == b`` of a 2- and a 3-vector) and a symbol used as a Python bool (an ``if`` on a
    variable) named by the component."""
    try:
        items = comp.equations()
    except RuntimeError as exc:
        if "truth value" in str(exc):
            # an ``if``, ``and``/``or``, ``min``/``max`` or a chained comparison on a symbol:
            # Python asks CasADi for a bool it cannot have before the run
            raise ModelDefinitionError(
                f"{comp.label}: equations() used a symbolic expression where Python needs "
                f"True or False (an `if`, `and`, `or`, `min()`/`max()` or `a < b < c` on a "
                f"variable or parameter): its value is known only during the run",
                hint="write the choice into the equation: ca.if_else(T > 300, 1.0, 0.0), "
                     "ca.fmax(a, b), ca.fmin(a, b); a switch that should happen at an "
                     "instant is an event (self.event(...))") from None
        if "mismatch" not in str(exc):
            raise
        detail = str(exc).strip().splitlines()[-1].split(": ", 1)[-1]
        raise ModelDefinitionError(f"{comp.label}: equations(): {detail}",
                                   hint="write both sides of a vector equation with the "
                                        "same size") from None
    return as_equations(items, comp.label)


class Event:
    """A zero crossing of ``condition`` and what happens there.

    Parameters
    ----------
    condition : SX
        Expression whose sign change triggers the event.
    direction : int
        +1 rising only, -1 falling only, 0 both.
    update : dict {discrete symbol: SX}
        New values of discrete variables, computed from the values just
        before the event.
    reinit : dict {state symbol: SX}
        New values of states.

    A condition on time and parameters only (a switch at a given time) is caught up
    at the start of a run from a later ``t0``: with direction +1 where it is at or
    above zero there, -1 at or below, 0 where it has crossed between t = 0 and t0;
    once per condition (a table's next switch is a new one), in the order they crossed.
    Conditions on states are not: the states' start values are taken as given.
    """

    def __init__(self, condition, direction=0, update=None, reinit=None, label=None):
        where = f"event {label!r}" if label else "event"
        try:
            self.condition = ca.SX(condition)
        except (NotImplementedError, TypeError):
            raise ModelDefinitionError(
                f"{where}: the condition {condition!r} is not an expression",
                hint="give an expression whose sign change is the event, e.g. x - 0.5") from None
        if not self.condition.is_scalar():
            raise ModelDefinitionError(
                f"{where}: the condition {condition} has {self.condition.numel()} entries",
                hint="declare one event per condition")
        if self.condition.op() in _TRUTH_OPS:
            # a comparison is 0 or 1: it has no zero to cross, so the event never fires
            raise ModelDefinitionError(
                f"{where}: the condition {self.condition} is a comparison (0 or 1), which has "
                "no zero crossing",
                hint="give the difference whose sign changes, e.g. x - 0.5 for x < 0.5, with "
                     "direction=-1 for a falling crossing")
        if direction not in (-1, 0, 1):
            raise ModelDefinitionError(
                f"{where}: direction must be +1 (rising), -1 (falling) or 0 (both), "
                f"got {direction!r}")
        self.direction = direction
        self.update = _event_targets(update, (Discrete,), where, "update",
                                     "a discrete variable (declared with discrete())")
        self.reinit = _event_targets(reinit, (Variable,), where, "reinit",
                                     "a variable (a state: one whose der() is taken)")
        self.label = label
        self.owner = None


#: CasADi operations whose value is a truth value: no event condition
_TRUTH_OPS = frozenset((ca.OP_LT, ca.OP_LE, ca.OP_EQ, ca.OP_NE, ca.OP_AND, ca.OP_OR,
                        ca.OP_NOT))


def _event_targets(targets, kinds, where, what, expected):
    """``targets`` ({symbol: value}) checked: every key the symbol of ``expected``."""
    out = {}
    for key, value in dict(targets or {}).items():
        decl = lookup(key) if isinstance(key, ca.SX) else None
        if not isinstance(decl, kinds):
            raise ModelDefinitionError(
                f"{where}: {what} names {key!r}, which is not {expected}",
                hint=f"key {what} by the symbol itself, e.g. {{self.x: 0.0}}")
        out[key] = value
    return out


class Component:
    """Base class of every model part.

    Parameters
    ----------
    name : str
        Instance name, used in variable paths (``pump.port_a.p``) and errors.

    Class attributes
    ----------------
    partial : bool
        True for bases that only hold port bookkeeping; they are not
        balance-checked. Not inherited: a subclass is checked unless it
        declares ``partial = True`` itself.
    """

    partial = False

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        # a constructor allocates symbols and declarations that all stay alive: with the
        # collector running, its collections walked the whole model again and again
        # (a third of the construction time of the 999-component ladder)
        if "__init__" in cls.__dict__:
            cls.__init__ = gc_paused(cls.__dict__["__init__"])

    def __init__(self, name):
        object.__setattr__(self, "_ready", False)
        if not (isinstance(name, str) and name.isidentifier() and name.isascii()):
            raise ModelDefinitionError(f"component name {name!r} is not a valid identifier",
                                       hint="use letters, digits and underscores, not "
                                            "starting with a digit")
        # straight into the instance dict: none of these is a part to register, and a
        # thousand-component model makes twelve thousand __setattr__ calls fewer
        self.__dict__.update(
            name=name, parent=None, parameters={}, variables={}, discretes={}, ports={},
            exposed={}, children={},
            connections=[],  # list of lists of ports, as given to connect()
            _events=[], _instreams={}, _balance_checked=False, _revision=0, _ready=True)

    def __getattr__(self, name):
        # only for names not found: the bookkeeping of a component whose __init__ skipped
        # Component.__init__ (a subclass without super().__init__(name))
        if name in _MADE_BY_INIT and "_ready" not in self.__dict__:
            raise ModelDefinitionError(
                f"{type(self).__name__}: a declaration before Component.__init__ ran",
                hint="call super().__init__(name) first in __init__")
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    # -- declarations -----------------------------------------------------
    def parameter(self, name, value, unit="1", min=-math.inf, max=math.inf, description=""):
        """Declare a parameter; returns its symbol. Range is checked now."""
        p = Parameter(name, self, value, unit, min, max, description)
        self._declare(name, p, self.parameters)
        return p.sym

    def variable(self, name, start=0.0, unit="1", nominal=1.0, fixed=None, description="",
                 min=-math.inf, max=math.inf):
        """Declare an unknown; returns its symbol. ``start`` in ``unit``."""
        v = Variable(name, self, start, unit, nominal, fixed, description, min, max)
        self._declare(name, v, self.variables)
        return v.sym

    def discrete(self, name, start=0.0, unit="1", description=""):
        """Declare a variable that changes only at events; returns its symbol."""
        d = Discrete(name, self, start, unit, description)
        self._declare(name, d, self.discretes)
        return d.sym

    def port(self, name, domain, reference=False, description=""):
        """Declare a physical port of ``domain``; returns the :class:`Port`.

        ``reference=True`` marks the port as fixing the potential level of
        its network (a pressure reference).
        """
        if not hasattr(domain, "potential"):
            from .ports import DOMAINS
            if not (isinstance(domain, str) and domain in DOMAINS):
                raise ModelDefinitionError(
                    f"{self.label}: port {name!r}: {domain!r} is not a port domain",
                    hint="give one of benchtwin's domains, e.g. benchtwin.THERMAL, or its "
                         "name: " + ", ".join(sorted(DOMAINS)))
            domain = DOMAINS[domain]
        self._check_free(name)
        p = Port(name, self, domain, reference, description)
        self.ports[name] = p
        object.__setattr__(self, name, p)
        return p

    def input(self, name, unit="1", start=0.0, nominal=1.0, description=""):
        """Declare a causal input signal; returns its symbol."""
        return self._signal(name, "input", unit, start, nominal, description)

    def output(self, name, unit="1", start=0.0, nominal=1.0, description=""):
        """Declare a causal output signal; returns its symbol (define it by an equation)."""
        return self._signal(name, "output", unit, start, nominal, description)

    def _signal(self, name, direction, unit, start, nominal, description):
        p = SignalPort(name, self, direction, unit, start, nominal, description)
        self._check_free(name)
        self.ports[name] = p
        return p.value

    def event(self, condition, direction=0, update=None, reinit=None, label=None):
        """Declare a zero-crossing event (see :class:`Event`)."""
        ev = Event(condition, direction, update, reinit, label)
        ev.owner = self
        self._events.append(ev)
        return ev

    def instream(self, stream_symbol):
        """The stream value arriving at a port: Modelica's ``inStream()``."""
        decl = lookup(stream_symbol)
        if not isinstance(decl, Variable) or not decl.is_stream:
            raise ModelDefinitionError(
                f"{self.label}: instream() takes a port's stream variable, got {stream_symbol}",
                hint="write instream(self.port_a.h_outflow)")
        key = decl.sym.element_hash()
        if key not in self._instreams:
            self._instreams[key] = InStream(decl)
        return self._instreams[key].sym

    def _declare(self, name, decl, table):
        self._check_free(name)
        table[name] = decl
        object.__setattr__(self, name, decl.sym)

    def _check_free(self, name):
        # (before Component.__init__ ran, __getattr__ refuses the tables read here)
        if not (isinstance(name, str) and name.isidentifier() and name.isascii()):
            # a dot would pass for a path ("port.T" read as the port's temperature)
            raise ModelDefinitionError(f"{self.label}: {name!r} is not a valid name",
                                       hint="use letters, digits and underscores, not "
                                            "starting with a digit")
        if self._declares(name) or name in self.children:
            raise ModelDefinitionError(f"{self.label}: '{name}' is declared twice",
                                       hint="give each parameter, variable and port its own name")

    def _declares(self, name):
        """Is ``name`` one of this component's parameters, variables, discretes or ports?"""
        return name in self.parameters or name in self.variables or name in self.ports \
            or name in self.discretes

    def __setattr__(self, name, value):
        # one isinstance for the common case (a number, a symbol, a medium...)
        if isinstance(value, _PARTS) and self.__dict__.get("_ready", False):
            if isinstance(value, Component) and name != "parent":
                if value.parent is not None and value.parent is not self:
                    raise ModelDefinitionError(
                        f"{value.label} is already part of {value.parent.label}",
                        hint="create a new instance for each place it is used")
                if value.parent is self and value.name != name:
                    raise ModelDefinitionError(
                        f"{self.label}: {value.label} is placed once already, under the "
                        f"name {value.name!r}; it cannot also be {name!r}",
                        hint="create a new instance for each place it is used")
                held = self.children.get(name)
                if held is not None and held is not value:
                    # the first would drop out with its connections
                    raise ModelDefinitionError(
                        f"{self.label}: a subcomponent named {name!r} is placed already",
                        hint="give each subcomponent its own name")
                if self._declares(name):
                    raise ModelDefinitionError(
                        f"{self.label}: {name!r} is a declared parameter, variable or port; "
                        "a subcomponent cannot take its name",
                        hint="give the subcomponent another name")
                if value.name != name:
                    value.name = name  # the attribute name is the instance name
                value.check_balance()
                value.parent = self
                self.children[name] = value
                changed(self)
            elif isinstance(value, (Port, SignalPort)) and value.owner is not self:
                self.exposed[name] = value
                changed(self)
        object.__setattr__(self, name, value)

    def add(self, component):
        """Add a subcomponent under its own name (for generated layouts); returns it."""
        setattr(self, component.name, component)
        return component

    # -- structure --------------------------------------------------------
    def equations(self):
        """Return this component's own equations (not those of children)."""
        return []

    def events(self):
        """Return this component's events (declared with :meth:`event`)."""
        return list(self._events)

    @property
    def path(self):
        """Dotted path below the root ('' for the root itself)."""
        if self.parent is None:
            return ""
        up = self.parent.path
        return f"{up}.{self.name}" if up else self.name

    @property
    def label(self):
        """How errors name this component: its path, or its name at the root."""
        return self.path or self.name

    def walk(self):
        """Yield this component and all below it, depth first."""
        yield self
        for c in self.children.values():
            yield from c.walk()

    def connect(self, *ports):
        """Join ports of one domain (see module :func:`connect`)."""
        ports = [resolve_port(p) for p in ports]
        if len(ports) < 2:
            raise ConnectionError_("connect() needs at least two ports")
        if len({id(p) for p in ports}) < len(ports):
            twice = next(p for k, p in enumerate(ports) if any(p is q for q in ports[:k]))
            raise ConnectionError_(f"connect(): port {port_label(twice)} is given twice",
                                   hint="join a port to another component's port")
        first = ports[0]
        for other in ports[1:]:
            check_compatible(first, other)
        outputs = [p for p in ports if isinstance(p, SignalPort) and p.direction == "output"]
        if len(outputs) > 1:
            raise ConnectionError_(
                f"cannot connect two signal outputs: {outputs[0].path} and {outputs[1].path}",
                hint="an input may be driven by one output only; connect an output to inputs")
        self.connections.append(ports)
        changed(self)

    @gc_paused
    def check_balance(self):
        """Raise :class:`UnbalancedComponentError` unless equations match unknowns."""
        # ``partial`` marks the class that declares it, not its subclasses: a leaf
        # extending a partial base is a full component and must balance
        if type(self).__dict__.get("partial", False) or self._balance_checked:
            return
        from ..solver.balance import check_component_balance  # late: solver pass
        check_component_balance(self)
        self._balance_checked = True

    def __repr__(self):
        return f"<{type(self).__name__} {self.label}>"


#: what assigning to a component attribute registers: a subcomponent or an exposed port
_PARTS = (Component, Port, SignalPort)
#: what Component.__init__ makes, which every declaration uses
_MADE_BY_INIT = frozenset(("parameters", "variables", "discretes", "ports", "children",
                           "exposed", "connections", "_events", "_instreams", "name",
                           "parent"))


def changed(component):
    """Count a change of ``component`` (a part added, a connection, a parameter value) in it
    and every component above it: a build cached on a system is made again when the
    system's count has moved since (see ``benchtwin.solver.build``)."""
    while component is not None:
        component.__dict__["_revision"] = component.__dict__.get("_revision", 0) + 1
        component = component.__dict__.get("parent")


def component_at(system, path):
    """The component at dotted ``path`` below ``system`` ('' is the system), or None."""
    comp = system
    for name in path.split(".") if path else ():
        comp = comp.children.get(name)
        if comp is None:
            return None
    return comp


def set_parameters(system, values, where=None):
    """Set parameter values by path below ``system``, range-checked.

    ``values`` maps ``"radiator.UA"`` (or ``radiator__UA``, usable as a Python
    keyword) to a value in the parameter's unit. An unknown path raises
    :class:`InputError` naming ``where`` (default: the system).
    """
    for key, value in values.items():
        path = key.replace("__", ".")
        owner, _, pname = path.rpartition(".")
        comp = component_at(system, owner)
        decl = comp.parameters.get(pname) if comp is not None else None
        if decl is None:
            params = [d.path or d.name for c in system.walk() for d in c.parameters.values()][:8]
            raise InputError(
                f"{where or system.label}: no parameter {path!r}",
                hint="name it as component.parameter, e.g. " + ", ".join(params))
        decl.value = decl.check(value)


def resolve_port(item):
    """A Port/SignalPort, or the symbol of a signal port's variable."""
    if isinstance(item, (Port, SignalPort)):
        return item
    decl = lookup(item) if isinstance(item, ca.SX) else None
    if decl is not None and getattr(decl, "port", None) is not None \
            and isinstance(decl.port, SignalPort):
        return decl.port
    raise ConnectionError_(f"connect() takes ports, got {item!r}",
                           hint="pass ports (pipe.port_a) or signal symbols (source.y)")


def check_compatible(a, b):
    """Raise naming both ports when ``a`` and ``b`` cannot be joined."""
    if isinstance(a, SignalPort) != isinstance(b, SignalPort):
        sig, phys = (a, b) if isinstance(a, SignalPort) else (b, a)
        raise ConnectionError_(
            f"cannot connect signal port {sig.path} to {phys.domain.name} port {phys.path}",
            hint="use a sensor or source component between causal signals and physical ports")
    if isinstance(a, Port) and a.domain is not b.domain:
        raise ConnectionError_(
            f"cannot connect {a.domain.name} port {a.path} to {b.domain.name} port {b.path}",
            hint="ports of one connection must share a domain")


@gc_paused
def connect(*ports):
    """Join ports of one domain: potentials become equal, flows sum to zero.

    The connection is recorded in the nearest component that contains all
    the ports' owners. Connecting ports of different domains, or two signal
    outputs, raises :class:`ConnectionError_` naming both ports.
    """
    resolved = [resolve_port(p) for p in ports]
    scope = common_ancestor([p.owner for p in resolved])
    if scope is None:
        raise ConnectionError_(
            "connect(): the ports " + ", ".join(port_label(p) for p in resolved)
            + " belong to components with no common parent",
            hint="assign the components as attributes of one system before connecting them")
    scope.connect(*resolved)


def port_label(port):
    """How errors name ``port``: with its component's label, placed or not."""
    return f"{port.owner.label}.{port.name}" if port.owner is not None else port.name


def common_ancestor(components):
    """Deepest component containing all of ``components``.

    Ports of a single component joined together are recorded in its parent.
    """
    chains = []
    for c in components:
        chain = []
        while c is not None:
            chain.append(c)
            c = c.parent
        chains.append(chain[::-1])
    scope = None
    for level in zip(*chains):
        if all(x is level[0] for x in level):
            scope = level[0]
        else:
            break
    if scope is not None and all(c is scope for c in components) and scope.parent is not None:
        return scope.parent
    return scope
