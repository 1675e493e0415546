"""Dimensional consistency of a system's equations, from its declared units.

Each equation of the flat model (as written, before any structural pass) is
read operation by operation, each symbol carrying the dimension of its
declaration's unit (:mod:`benchtwin.components.units`; a derivative's is the
variable's per second, time's is s). A sum, a difference, a minimum or
maximum, a comparison or the two sides of an equation must have one
dimension; the argument of ``exp``, ``log``, a trigonometric or hyperbolic
function must be dimensionless (a logarithm's need not: ``log(T)`` in a gas
property fit). Products, quotients and constant powers combine dimensions; a
product with a factor made of discrete variables only, or a branch chosen by a
condition on them, is a mode choosing an equation (``(1 - locked) (tau - f) +
locked der(w)``, a link's law by its status): each term is checked, the
choice is not.

A number written in an equation has no unit: in a sum it takes the other
term's dimension (``T - 273.15``, ``m^2 + eps^2``); in a product it may be a
constant with a unit (g = 9.81 m/s2, a table's slope of 2 K/s: no rule tells
these from a pure 1/2), so the product is not known, unless the part holds an
object that declares it (``unit_constants()``: a medium's rho and cp, and
their products such as the ``rho cp`` of an energy balance). A term not known
takes the dimension of the terms it is added to. A unit that cannot be read (``m3/s/m^gamma``) and a
power with a symbolic exponent of a dimensional base are not known either, so
the check reports only what it can show.
"""

from dataclasses import dataclass

import casadi as ca

from ..components.component import Component
from ..components.units import DIMENSIONLESS, dimension
from ..components.variables import DerivativeOf, lookup, time
from ..errors import wrong_kind
from .flatten import flatten


@dataclass
class UnitProblem:
    """One operation whose operands' dimensions do not fit."""

    equation: object      # the FlatEquation
    operation: str        # 'the two sides', 'a sum', 'exp', ...
    dimensions: tuple     # the operands' Dimensions

    def describe(self, width=200):
        """The equation (cut to ``width`` characters) and, below it, what does not fit."""
        if len(self.dimensions) == 1:
            what = f"takes {self.dimensions[0].text()}, which must be dimensionless"
        else:
            what = " against ".join(d.text() for d in self.dimensions)
        text = self.equation.describe()
        if len(text) > width:
            text = text[:width - 3] + "..."
        return f"{text}\n    {self.operation}: {what}"


@dataclass
class UnitReport:
    """What :func:`check_units` found: ``problems`` (a list of :class:`UnitProblem`), the
    number of equations, the declarations whose unit could not be read, the components
    whose equations were not read, and how many of those read were checked in full."""

    problems: list
    n_equations: int
    unreadable: dict      # unit string -> paths declared with it
    unchecked: dict       # component path -> why its equations were not read
    n_skipped: int = 0    # the equations of those components
    n_full: int = 0       # equations read whose every term's dimension was known

    @property
    def consistent(self):
        """No equation read mixes dimensions."""
        return not self.problems

    @property
    def n_checked(self):
        """Equations read (those of the components in ``unchecked`` are not)."""
        return self.n_equations - self.n_skipped

    def describe(self):
        read = f" (of {self.n_equations})" if self.n_skipped else ""
        full = (f"; {self.n_full} of them in full (in the others a number of unknown unit "
                "or a mode leaves a term unchecked)") if self.n_full < self.n_checked else ""
        if self.consistent:
            every = "all" if not self.n_skipped else "the"
            text = f"units: consistent in {every} {self.n_checked} equations read{read}{full}"
        else:
            n = len(self.problems)
            text = (f"units: {n} of the {self.n_checked} equations read{read} "
                    f"{'mixes' if n == 1 else 'mix'} dimensions{full}:\n"
                    + "\n".join("  " + p.describe() for p in self.problems))
        by_reason = {}
        for path, why in self.unchecked.items():
            by_reason.setdefault(why, []).append(path)
        for why, paths in by_reason.items():
            text += f"\n  not read: {', '.join(paths)}: {why}"
        for unit, paths in self.unreadable.items():
            text += f"\n  not known: unit {unit!r} ({', '.join(paths[:3])}" \
                    f"{' ...' if len(paths) > 3 else ''})"
        return text


#: a number written in an equation: in a sum it takes the other term's dimension
NUMBER = "number"
_S = dimension("s")

#: operations whose operands and result share one dimension
_SAME = {ca.OP_ADD: "a sum", ca.OP_SUB: "a difference", ca.OP_FMIN: "fmin",
         ca.OP_FMAX: "fmax", ca.OP_FMOD: "fmod", ca.OP_HYPOT: "hypot"}
_COMPARISONS = {ca.OP_LT: "a comparison", ca.OP_LE: "a comparison", ca.OP_EQ: "a comparison",
                ca.OP_NE: "a comparison"}
#: one operand, the same dimension out
_KEEP = {ca.OP_NEG, ca.OP_FABS, ca.OP_FLOOR, ca.OP_CEIL, ca.OP_ASSIGN}
#: functions of a dimensionless argument
_TRANSCENDENTAL = {
    ca.OP_EXP: "exp", ca.OP_SIN: "sin", ca.OP_COS: "cos", ca.OP_TAN: "tan",
    ca.OP_ASIN: "asin", ca.OP_ACOS: "acos", ca.OP_ATAN: "atan", ca.OP_SINH: "sinh",
    ca.OP_COSH: "cosh", ca.OP_TANH: "tanh", ca.OP_ASINH: "asinh", ca.OP_ACOSH: "acosh",
    ca.OP_ATANH: "atanh", ca.OP_ERF: "erf", ca.OP_ERFINV: "erfinv", ca.OP_EXPM1: "expm1",
    ca.OP_LOG1P: "log1p"}
_LOGICAL = {ca.OP_NOT, ca.OP_AND, ca.OP_OR, ca.OP_SIGN, ca.OP_LOG}
#: a factor made of discrete variables and numbers only: a mode flag selecting an
#: equation, ``(1 - locked) (tau - f) + locked der(w)`` or ``if_else(status == 0, Q,
#: dp - R Q^2)``, whose terms need not agree
SELECTOR = "selector"


def check_units(system):
    """Check every equation of ``system`` (a Component, or the CompiledSystem built of
    one) for consistent dimensions.

    Returns
    -------
    UnitReport
        ``problems`` names each equation (component, label, the equation with its
        variables' paths) and the dimensions that do not fit.
    """
    root = getattr(getattr(getattr(system, "sdae", None), "flat", None), "root", system)
    if not isinstance(root, Component):
        raise wrong_kind("check_units()", "a Component or a CompiledSystem", system)
    flat = flatten(root)  # as written, not as built
    units, unreadable = _symbol_dimensions(flat)
    unchecked = _hidden_units(flat)
    # the equations of parts that hold the same constants (one medium) are read together,
    # their numbers equal to those constants with the constants' units
    groups = {}
    numbers_of = {comp.path or comp.name: _unit_numbers(comp) for comp in flat.components}
    for eq in flat.equations:
        if eq.origin not in unchecked:
            numbers = numbers_of.get(eq.origin, {})
            key = tuple(sorted(numbers.items()))
            groups.setdefault(key, (numbers, []))[1].append(eq)
    problems, n_full = [], 0
    for numbers, eqs in groups.values():
        found, full = _check_equations(eqs, units, numbers)
        problems += found
        n_full += full
    order = {id(eq): k for k, eq in enumerate(flat.equations)}
    problems.sort(key=lambda p: order[id(p.equation)])
    n_read = sum(len(eqs) for _, eqs in groups.values())
    return UnitReport(problems, len(flat.equations), unreadable, unchecked,
                      len(flat.equations) - n_read, n_full)


def _declared_constants(comp):
    """``(holder, name, value, unit, Dimension or None)`` of each constant that an object
    ``comp`` holds as an attribute (a medium; tuples unpacked) declares with its unit
    (``unit_constants()``)."""
    out = []
    for value in vars(comp).values():
        for obj in value if isinstance(value, tuple) else (value,):
            declared = getattr(obj, "unit_constants", None)
            if callable(declared):
                out += [(obj, name, float(v), unit, dimension(unit))
                        for name, (v, unit) in declared().items()]
    return out


def _unit_numbers(comp):
    """number -> Dimension: the constants with units that objects ``comp`` holds declare
    (``unit_constants()``: a medium's rho and cp), their reciprocals, and their products
    and quotients two by two (``rho cp`` is one number in an energy balance). A number
    two of them would give with different units is left out."""
    constants = [(v, d) for _, _, v, _, d in _declared_constants(comp)
                 if d is not None and v not in (0.0, 1.0, -1.0)]
    table = {}

    def put(value, dim):
        table[value] = dim if table.get(value, dim) == dim else None

    for k, (v, d) in enumerate(constants):
        put(v, d)
        put(1.0 / v, DIMENSIONLESS / d)
        for w, e in constants[k + 1:]:
            put(v * w, d * e)
            put(v / w, d / e)
            put(w / v, e / d)
    return {v: d for v, d in table.items() if d is not None}


def _hidden_units(flat):
    """component path -> why its equations are not checked: the component says so (a
    ``unit_check`` attribute giving the reason), or an object it holds (a medium) declares
    constants with units (``unit_constants()``) of value 1, which leave no trace in the
    equations (``cp (T - T_ref)`` is printed ``T - T_ref``)."""
    hidden = {}
    for comp in flat.components:
        reason = getattr(comp, "unit_check", None)
        if isinstance(reason, str):
            hidden[comp.path or comp.name] = reason
            continue
        ones = {}  # holder -> its constants of value 1
        for obj, name, value, unit, dim in _declared_constants(comp):
            if value == 1.0 and dim not in (None, DIMENSIONLESS):
                ones.setdefault(id(obj), (obj, []))[1].append(f"{name} = 1 {unit}")
        for obj, named in ones.values():
            hidden[comp.path or comp.name] = \
                f"{getattr(obj, 'name', type(obj).__name__)} has {', '.join(named)}, " \
                "numbers of value 1 that leave no trace in the equations"
    return hidden


def _symbol_dimensions(flat):
    """element hash -> Dimension (or None: not read) of every symbol the equations use."""
    units, unreadable = {time.element_hash(): _S}, {}

    def put(sym, unit, path):
        dim = dimension(unit)
        if dim is None:
            unreadable.setdefault(unit, []).append(path)
        units[sym.element_hash()] = dim

    for decl in flat.parameters + flat.declared_variables() + flat.discretes:
        put(decl.sym, decl.unit, decl.path or decl.name)
    for decl in flat.discretes:
        if units[decl.sym.element_hash()] == DIMENSIONLESS:
            units[decl.sym.element_hash()] = SELECTOR
    for u in flat.inputs:
        put(u.sym, u.unit, u.path)
    return units, unreadable


def _leaf(sym, units):
    """Dimension of a symbol: its declaration's; a derivative's (per second, found on
    demand like an ``instream()`` placeholder's) is its variable's per second."""
    h = sym.element_hash()
    if h in units:
        return units[h]
    decl = lookup(sym)
    if isinstance(decl, DerivativeOf):
        base = dimension(decl.of.unit)
        dim = None if base is None else base / _S ** decl.order
    else:
        dim = dimension(getattr(decl, "unit", None)) if decl is not None else None
    units[h] = dim
    return dim


def _check_equations(equations, units, numbers=None):
    """A :class:`UnitProblem` for each of ``equations`` that has one (the first found).

    One pass over the operations of all residuals together: each work slot carries its
    dimension, its value if a number, and the first problem below it, so that every
    equation using a mismatched term is named.
    """
    residuals = [e.residual for e in equations]
    if not residuals:
        return [], 0
    syms = ca.symvar(ca.vertcat(*residuals))
    f = ca.Function("residuals", [ca.vertcat(*syms)], [ca.vertcat(*residuals)])
    inputs = [_leaf(sym, units) for sym in syms]
    # per work slot: dimension, value (a number's), first problem below, the operation
    # that made it, and whether a term below it was not known (checked in part only)
    work, const, below, made_by, partial = {}, {}, {}, {}, {}
    problems, n_full = [], 0
    for k in range(f.n_instructions()):
        op, args, out = f.instruction_id(k), f.instruction_input(k), f.instruction_output(k)
        if op == ca.OP_OUTPUT:
            problem = below.get(args[0])
            if problem is not None:
                where, what, dims = problem
                if where == made_by.get(args[0]) and what == "a difference":
                    what = "the two sides"  # the residual's own lhs - rhs
                problems.append(UnitProblem(equations[out[1]], what, dims))
            n_full += not partial.get(args[0])
            continue
        slot = out[0]
        if op == ca.OP_INPUT:
            work[slot], value, problem = inputs[args[1]], None, None
            part = work[slot] is None
        elif op == ca.OP_CONST:
            value = f.instruction_constant(k)
            work[slot], problem, part = (numbers or {}).get(value, NUMBER), None, False
        else:
            dims, values = [work.get(i) for i in args], [const.get(i) for i in args]
            work[slot], what = _apply(op, dims, values)
            problem = (k, what, tuple(d for d in dims if _known(d))) if what else \
                next((below[i] for i in args if below.get(i) is not None), None)
            value = _fold(op, values)
            part = work[slot] is None or any(partial.get(i) for i in args)
        below[slot], made_by[slot], partial[slot] = problem, k, part
        if value is None:
            const.pop(slot, None)
        else:
            const[slot] = value
    return problems, n_full


def _known(d):
    return d is not None and d is not NUMBER and d is not SELECTOR


def _differ(a, b):
    return _known(a) and _known(b) and a != b


def _apply(op, dims, values):
    """``(dimension of the result, problem or None)`` of operation ``op``."""
    if SELECTOR in dims:
        if op == ca.OP_MUL or op == ca.OP_DIV or (op == ca.OP_IF_ELSE_ZERO and
                                                 dims[0] is SELECTOR):
            return None, None  # an equation chosen by a mode, (c ? law_a : 0) + ...
        if all(d is SELECTOR or d is NUMBER for d in dims):
            return SELECTOR, None  # 1 - locked
        dims = [DIMENSIONLESS if d is SELECTOR else d for d in dims]
    if op in _SAME or op in _COMPARISONS:
        a, b = dims
        if _differ(a, b):
            return a, _SAME.get(op) or _COMPARISONS[op]
        out = a if _known(a) else b if _known(b) else (NUMBER if a is NUMBER and b is NUMBER
                                                       else None)
        if op in _COMPARISONS:
            return DIMENSIONLESS, None
        return out, None
    if op in _KEEP or op == ca.OP_COPYSIGN:  # copysign(x, y): the sign of y only
        return dims[0], None
    if op == ca.OP_MUL or op == ca.OP_DIV:
        a, b = (_factor(d, v) for d, v in zip(dims, values))
        if a is None or b is None:
            return None, None
        if a is NUMBER and b is NUMBER:
            return NUMBER, None
        a = DIMENSIONLESS if a is NUMBER else a
        b = DIMENSIONLESS if b is NUMBER else b
        return (a * b if op == ca.OP_MUL else a / b), None
    if op == ca.OP_INV:
        a = dims[0]
        return (a if not _known(a) else DIMENSIONLESS / a), None
    if op == ca.OP_TWICE:
        return dims[0], None
    if op == ca.OP_SQ:
        return (dims[0] ** 2 if _known(dims[0]) else dims[0]), None
    if op == ca.OP_SQRT:
        return (dims[0] ** 0.5 if _known(dims[0]) else dims[0]), None
    if op in (ca.OP_POW, ca.OP_CONSTPOW):
        base, exponent = dims
        if _known(exponent) and not exponent.dimensionless:
            return None, "an exponent"
        if not _known(base):
            return base, None
        if values[1] is None:  # a symbolic exponent: defined only for a pure number
            return (DIMENSIONLESS if base.dimensionless else None), None
        return base ** values[1], None
    if op in _TRANSCENDENTAL:
        a = dims[0]
        if _known(a) and not a.dimensionless:
            return DIMENSIONLESS, _TRANSCENDENTAL[op]
        return DIMENSIONLESS, None
    if op == ca.OP_ATAN2:
        a, b = dims
        if _differ(a, b):
            return DIMENSIONLESS, "atan2"
        return DIMENSIONLESS, None
    if op in _LOGICAL:
        return DIMENSIONLESS, None
    if op == ca.OP_IF_ELSE_ZERO:
        return dims[1], None
    return None, None  # an operation not read: its result is left unchecked


def _factor(dim, value):
    """A factor's dimension: a number other than 1 or -1 may carry a unit, so the
    product's is not known."""
    if dim is not NUMBER or value is None or abs(value) == 1.0:
        return dim
    return None


def _fold(op, values):
    """The number an operation on numbers gives (for constant exponents), or None."""
    if any(v is None for v in values):
        return None
    try:
        if op == ca.OP_NEG:
            return -values[0]
        if op == ca.OP_ADD:
            return values[0] + values[1]
        if op == ca.OP_SUB:
            return values[0] - values[1]
        if op == ca.OP_MUL:
            return values[0] * values[1]
        if op == ca.OP_DIV:
            return values[0] / values[1]
        if op == ca.OP_INV:
            return 1.0 / values[0]
        if op == ca.OP_TWICE:
            return 2.0 * values[0]
        if op == ca.OP_SQ:
            return values[0] ** 2
    except ZeroDivisionError:
        return None
    return None

