"""Declarations: parameters, variables, discrete variables, and ``der()``.

A declaration owns one CasADi ``SX`` symbol. Components write their equations
with those symbols directly; the metadata (unit, start, range...) is found
again from the symbol through a registry, so ``der(self.T)`` and
``connect(src.y, block.u)`` work on plain symbols.
"""

import math
import re

import casadi as ca

from ..errors import ModelDefinitionError, ParameterRangeError

#: the independent variable, time in s
time = ca.SX.sym("time")

_by_hash = {}  # element hash of a symbol -> its declaration
_symbol = ca.SX.sym


def lookup(symbol):
    """Return the declaration that owns ``symbol`` (or None)."""
    if not isinstance(symbol, ca.SX):
        return None
    # only declared symbols are registered, and each stays alive with its declaration, so
    # the hash of an expression or a constant is never found: no is_symbolic() call
    # (half a microsecond through the bindings; structure looks up 16,000 symbols at
    # 1,000 components)
    try:
        return _by_hash.get(symbol.element_hash())
    except RuntimeError:  # not a scalar
        return None


def symbol_path(sym, decl=None):
    """The name of a scalar symbol for people: its declaration's path (``mass.T``),
    ``der(mass.T)`` for a derivative; a symbol benchtwin did not declare keeps its name."""
    decl = decl or lookup(sym)
    if decl is None:
        return str(sym)
    if isinstance(decl, DerivativeOf):
        p = decl.of.path or decl.of.name
        return f"der({p})" if decl.order == 1 else f"der{decl.order}({p})"
    return decl.path or decl.name


def expression_text(expr):
    """Text of the scalar expression ``expr`` with its symbols named by
    :func:`symbol_path`. A symbol's own name holds the component name given at
    construction; the attribute a parent put it under may have renamed it since."""
    paths = {}
    for sym in ca.symvar(expr):
        path = symbol_path(sym)
        if paths.setdefault(sym.name(), path) != path:
            # two symbols of one name (two parts built under one default name): only a
            # substitution tells them apart (three times slower than the renaming below)
            syms = ca.symvar(expr)
            stand_ins = [ca.SX.sym(symbol_path(s)) for s in syms]
            return str(ca.substitute([ca.SX(expr)], syms, stand_ins)[0])
    return _NAME.sub(lambda m: paths.get(m.group(0), m.group(0)), str(expr))


#: a symbol's name in CasADi's printing (numbers start with a digit, shared terms with @)
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_.]*")


class Declaration:
    """Common part of parameters and variables: a name, a symbol, an owner."""

    kind = "declaration"

    def __init__(self, name, owner, unit="1", description=""):
        if not isinstance(name, str) or not name.replace("_", "a").replace(".", "a").isalnum():
            raise ModelDefinitionError(
                f"{owner_name(owner)}: '{name}' is not a valid name",
                hint="use letters, digits and underscores")
        self.name = name
        self.owner = owner
        self.unit = unit
        self.description = description
        self.sym = sym = _symbol(f"{owner_name(owner)}.{name}" if owner else name)
        self.path = None  # set by flatten
        # the symbol's element hash, kept: structure keys its tables by it, and each
        # call through the bindings costs half a microsecond (660k at 10,000 components)
        self.h = sym.element_hash()
        _by_hash[self.h] = self

    def __repr__(self):
        return f"<{self.kind} {self.path or self.name} [{self.unit}]>"


def declares_potential(decl):
    """Is ``decl`` a port's potential (a pressure, a temperature, a signal's value)?"""
    return getattr(decl, "port", None) is not None and not decl.is_flow and not decl.is_stream


def owner_name(owner):
    return getattr(owner, "name", "?") if owner is not None else "?"


class Parameter(Declaration):
    """A constant of the model, changeable between runs without a rebuild (unless a build
    evaluated it into its equations: see ``tunable`` of :class:`CompiledSystem`).

    Parameters
    ----------
    value : float
        Nominal value, in ``unit``.
    min, max : float, optional
        Valid range; a value outside raises :class:`ParameterRangeError`
        naming the component.
    """

    kind = "parameter"

    def __init__(self, name, owner, value, unit="1", min=-math.inf, max=math.inf,
                 description=""):
        super().__init__(name, owner, unit, description)
        try:
            self.min, self.max = float(min), float(max)
        except (TypeError, ValueError):
            raise ModelDefinitionError(
                f"{owner_name(owner)}: {name}: min and max must be numbers, got min={min!r}, "
                f"max={max!r}", hint=f"give the valid range in {unit}") from None
        if not self.min <= self.max:  # NaN too
            raise ModelDefinitionError(
                f"{owner_name(owner)}: {name}: the range [{min}, {max}] is empty",
                hint="give min <= max")
        self._value = self.check(value)  # not the setter: nothing is built of it yet

    @property
    def value(self):
        """The parameter's value, in ``unit``."""
        return self._value

    @value.setter
    def value(self, value):
        self._value = value
        # a build cached on the system holds the old value: it is made again
        if self.owner is not None:
            from .component import changed  # late: component imports this module
            changed(self.owner)

    def check(self, value):
        """Return ``value`` as float, or raise naming the parameter and range."""
        try:
            value = float(value)
        except (TypeError, ValueError):
            raise ParameterRangeError(
                f"{owner_name(self.owner)}: {self.name} must be a number, got {value!r}",
                hint=f"give {self.name} in {self.unit}") from None
        if not math.isfinite(value):
            # an infinite parameter fails later, as the derivative it makes infinite
            raise ParameterRangeError(
                f"{owner_name(self.owner)}: {self.name} must be a finite number, got {value}",
                hint=f"give {self.name} in {self.unit}")
        if not (self.min <= value <= self.max):
            raise ParameterRangeError(
                f"{owner_name(self.owner)}: {self.name} must be in "
                f"[{self.min}, {self.max}] {self.unit}, got {value}",
                hint=f"pass a value of {self.name} within its valid range")
        return value


class Variable(Declaration):
    """An unknown of the model: a state if ``der()`` of it appears, else algebraic.

    Parameters
    ----------
    start : float
        Initial value (fixed for states unless ``fixed=False``) or guess
        (for algebraics), in ``unit``.
    nominal : float
        Typical magnitude, used to scale tolerances and Newton steps.
    fixed : bool or None
        Whether ``start`` is an initial condition. None: fixed for states,
        a guess for algebraics. Where index reduction chooses the states, True
        asks to keep this variable one and False offers it first as a dummy.
        A start can only be held where the variable is a state: ``fixed=True``
        on a variable an equation determines, and ``fixed=False`` on one that
        stays a state, warn (:class:`~benchtwin.errors.InitialValueWarning`).
    """

    kind = "variable"

    def __init__(self, name, owner, start=0.0, unit="1", nominal=1.0, fixed=None,
                 description="", min=-math.inf, max=math.inf):
        Declaration.__init__(self, name, owner, unit, description)
        try:
            self.start = float(start)
            self.nominal = float(nominal) if nominal else 1.0
        except (TypeError, ValueError):
            raise ModelDefinitionError(
                f"{owner_name(owner)}: {name}: start and nominal must be numbers, got "
                f"start={start!r}, nominal={nominal!r}",
                hint=f"give them in {unit}") from None
        if self.start != self.start:
            raise ModelDefinitionError(f"{owner_name(owner)}: {name}: start is NaN",
                                       hint=f"give a start value in {unit}")
        self.fixed = fixed
        self.min = min
        self.max = max
        self.port = None  # the port this variable belongs to, if any
        self.is_flow = False
        self.is_stream = False
        self.der_sym = None  # created on first der()


class Discrete(Declaration):
    """A piecewise-constant variable changed only at events (valve open, mode)."""

    kind = "discrete"

    def __init__(self, name, owner, start=0.0, unit="1", description=""):
        super().__init__(name, owner, unit, description)
        self.start = float(start)


class InStream(Declaration):
    """Placeholder for ``inStream(port.h_outflow)``, replaced when flattening."""

    kind = "instream"

    def __init__(self, variable):
        super().__init__("inStream_" + variable.name, variable.owner, variable.unit)
        self.of = variable


def der(expr):
    """Time derivative of ``expr``.

    ``expr`` may be a variable symbol or any expression of variables,
    parameters and ``time``: the chain rule is applied symbolically, so
    ``der(m * h)`` is ``m der(h) + h der(m)``. A derivative of a variable is
    its own symbol, ``der(path)``.
    """
    if isinstance(expr, (list, tuple)):
        return ca.vertcat(*[der(e) for e in expr])
    try:
        expr = ca.SX(expr)
    except (NotImplementedError, TypeError):
        raise ModelDefinitionError(f"der() of {expr!r}, which is not an expression",
                                   hint="take der() of a variable or an expression of them") \
            from None
    if expr.numel() != 1:
        return ca.vertcat(*[der(expr[i]) for i in range(expr.numel())])
    decl = lookup(expr)
    if isinstance(decl, (Variable, DerivativeOf)):
        return derivative_symbol(decl)
    if isinstance(decl, (Parameter, Discrete)):
        return ca.SX(0)
    if expr.is_symbolic() and ca.is_equal(expr, time):
        return ca.SX(1)
    total = ca.SX(0)
    for s in ca.symvar(expr):
        d = lookup(s)
        if d is None and ca.is_equal(s, time):
            total += ca.jacobian(expr, s)
        elif isinstance(d, (Variable, DerivativeOf)):
            total += ca.jacobian(expr, s) * der(s)
        elif d is None or isinstance(d, InStream):
            raise ModelDefinitionError(
                f"der() of an expression with an unknown symbol {s}",
                hint="build equations only from declared variables, parameters and time")
    return total


class DerivativeOf(Declaration):
    """The symbol standing for der(variable) (or a higher derivative)."""

    kind = "derivative"

    def __init__(self, of):
        base = of.of if isinstance(of, DerivativeOf) else of
        order = of.order + 1 if isinstance(of, DerivativeOf) else 1
        name = f"der({base.name})" if order == 1 else f"der{order}({base.name})"
        Declaration.__init__(self, "d" * order + "_" + base.name, base.owner, base.unit)
        self.display = name
        self.of = base
        self.order = order
        self.prev = of
        self.der_sym = None
        self.start = 0.0
        self.nominal = getattr(base, "nominal", 1.0)


def derivative_symbol(decl):
    """Symbol of der(decl), created once per declaration."""
    if decl.der_sym is None:
        d = DerivativeOf(decl)
        decl.der_sym = d.sym
    return decl.der_sym
