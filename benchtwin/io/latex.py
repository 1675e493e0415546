"""Equations as mathematics: CasADi SX to sympy, printed as LaTeX or Markdown.

:func:`to_sympy` walks the SX expression graph (``is_symbolic``,
``is_constant``, ``op()``, ``dep(i)``) and builds the sympy expression,
each shared subexpression once. A symbol becomes a sympy ``Symbol`` named
by its path (``mass.T``, ``der(mass.T)``; an external input ``u:path``;
time ``time``), and :func:`latex_name` gives its printed form
(``T_{\\mathrm{mass}}``, ``\\dot{T}_{\\mathrm{mass}}``).

:func:`latex_document` and :func:`markdown_document` print the flat
equations of a system grouped by the component (or connection set) that
wrote them, then the reduced system that is integrated.
"""

import math
import re

import casadi as ca
import sympy as sp
from sympy.core.relational import Relational
from sympy.logic.boolalg import BooleanAtom, BooleanFunction

from ..components.variables import symbol_path
from ..solver.flatten import flatten
from .models import as_model

#: sympy values that are truth values (a sympy Symbol is also a Boolean, so not that)
_LOGICAL = (Relational, BooleanFunction, BooleanAtom)

GREEK = {"alpha", "beta", "gamma", "delta", "epsilon", "zeta", "eta", "theta", "iota",
         "kappa", "lambda", "mu", "nu", "xi", "pi", "rho", "sigma", "tau", "upsilon",
         "phi", "chi", "psi", "omega", "Gamma", "Delta", "Theta", "Lambda", "Xi", "Pi",
         "Sigma", "Phi", "Psi", "Omega"}

TIME = sp.Symbol("time")


# -- SX -> sympy ------------------------------------------------------------------
def to_sympy(expr, symbol=None):
    """Convert a scalar CasADi SX expression to a sympy expression.

    Parameters
    ----------
    expr : SX (1x1) or number
    symbol : callable SX -> sympy.Symbol, optional
        How to name symbols (default ``Symbol(symbol_path(s))``).

    Returns
    -------
    sympy.Expr (or a sympy Boolean for a comparison)

    Examples
    --------
    >>> import casadi as ca
    >>> x, y = ca.SX.sym("x"), ca.SX.sym("y")
    >>> to_sympy(ca.sqrt(x) * ca.exp(-y) + ca.fmax(x, 2))
    sqrt(x)*exp(-y) + Max(2, x)
    """
    expr = ca.SX(expr)
    if expr.numel() != 1:
        raise ValueError(f"to_sympy takes a scalar expression, got {expr.shape}")
    symbol = symbol or (lambda s: sp.Symbol(symbol_path(s)))

    def leaf(e):
        if e.is_symbolic():
            return symbol(e)
        return _number(float(e)) if e.is_constant() else None

    def children(e):
        if e.op() in (ca.OP_ADD, ca.OP_SUB):
            # a chain of + and - becomes one sympy Add: adding term by term re-sorts
            # the growing sum each time (quadratic; minutes for a 3000-branch node)
            return _addends(e)
        return [(1, e.dep(i)) for i in range(e.n_dep())]

    def combine(e, kids, values):
        op = e.op()
        if op in (ca.OP_ADD, ca.OP_SUB):
            vals = _merge_if_else([(sign, v) for (sign, _), v in zip(kids, values)])
            return vals[0][1] if len(vals) == 1 and vals[0][0] == 1 else \
                sp.Add(*[sign * _num(v) for sign, v in vals])
        return _apply(op, values)

    return _postorder(expr, leaf, children, combine)


def _postorder(expr, leaf, children, combine):
    """Evaluate ``expr`` bottom-up, each shared node once, without recursion.

    Deep sums (a network's node balance) exceed Python's recursion limit, so the
    walk keeps its own stack. ``leaf(e)`` gives a leaf's value or None;
    ``children(e)`` gives ``[(tag, SX)]``; ``combine(e, children, values)`` the node's value.
    """
    memo = {}
    stack = [(expr, None)]
    while stack:
        e, kids = stack.pop()
        h = e.element_hash()
        if h in memo:
            continue
        if kids is None:
            value = leaf(e)
            if value is not None:
                memo[h] = value
                continue
            kids = children(e)
            stack.append((e, kids))
            stack.extend((d, None) for _, d in kids if d.element_hash() not in memo)
            continue
        memo[h] = combine(e, kids, [memo[d.element_hash()] for _, d in kids])
    return memo[expr.element_hash()]


def _addends(e):
    """The terms ``[(sign, SX)]`` of a chain of additions and subtractions rooted at ``e``."""
    out, stack = [], [(1, e)]
    while stack:
        sign, node = stack.pop()
        if not node.is_symbolic() and not node.is_constant() \
                and node.op() in (ca.OP_ADD, ca.OP_SUB):
            second = -sign if node.op() == ca.OP_SUB else sign
            stack.append((second, node.dep(1)))  # popped after dep(0): order kept
            stack.append((sign, node.dep(0)))
        else:
            out.append((sign, node))
    return out


def _number(v):
    if math.isnan(v):
        return sp.nan
    if math.isinf(v):
        return sp.oo if v > 0 else -sp.oo
    if v == int(v) and abs(v) < 1e15:
        return sp.Integer(int(v))
    return sp.Float(v)


def _num(v):
    """A comparison used as a number is 1 where it holds, else 0."""
    return sp.Piecewise((1, v), (0, True)) if isinstance(v, _LOGICAL) else v


def _bool(v):
    """A number used as a condition is true where it is non-zero."""
    return v if isinstance(v, _LOGICAL) else sp.Ne(v, 0)


_UNARY = {
    ca.OP_NEG: lambda a: -a, ca.OP_EXP: sp.exp, ca.OP_LOG: sp.log, ca.OP_SQRT: sp.sqrt,
    ca.OP_SQ: lambda a: a ** 2, ca.OP_TWICE: lambda a: 2 * a, ca.OP_INV: lambda a: 1 / a,
    ca.OP_SIN: sp.sin, ca.OP_COS: sp.cos, ca.OP_TAN: sp.tan, ca.OP_ASIN: sp.asin,
    ca.OP_ACOS: sp.acos, ca.OP_ATAN: sp.atan, ca.OP_SINH: sp.sinh, ca.OP_COSH: sp.cosh,
    ca.OP_TANH: sp.tanh, ca.OP_ASINH: sp.asinh, ca.OP_ACOSH: sp.acosh, ca.OP_ATANH: sp.atanh,
    ca.OP_FABS: sp.Abs, ca.OP_SIGN: sp.sign, ca.OP_FLOOR: sp.floor, ca.OP_CEIL: sp.ceiling,
    ca.OP_ERF: sp.erf, ca.OP_ERFINV: sp.erfinv, ca.OP_LOG1P: lambda a: sp.log(1 + a),
    ca.OP_EXPM1: lambda a: sp.exp(a) - 1, ca.OP_ASSIGN: lambda a: a,
}
_BINARY = {
    ca.OP_SUB: lambda a, b: a - b, ca.OP_MUL: lambda a, b: a * b,
    ca.OP_DIV: lambda a, b: a / b, ca.OP_POW: lambda a, b: a ** b,
    ca.OP_CONSTPOW: lambda a, b: a ** b, ca.OP_FMIN: sp.Min, ca.OP_FMAX: sp.Max,
    ca.OP_ATAN2: sp.atan2, ca.OP_HYPOT: lambda a, b: sp.sqrt(a ** 2 + b ** 2),
    # C fmod truncates towards zero: a - b trunc(a/b)
    ca.OP_FMOD: lambda a, b: a - b * sp.sign(a / b) * sp.floor(sp.Abs(a / b)),
    ca.OP_REMAINDER: lambda a, b: a - b * sp.Function("round")(a / b),
    ca.OP_COPYSIGN: lambda a, b: sp.Abs(a) * sp.sign(b),
}
_COMPARE = {ca.OP_LT: sp.Lt, ca.OP_LE: sp.Le, ca.OP_EQ: sp.Eq, ca.OP_NE: sp.Ne}


def _apply(op, args):
    if op in _UNARY:
        return _UNARY[op](_num(args[0]))
    if op in _BINARY:
        return _BINARY[op](_num(args[0]), _num(args[1]))
    if op in _COMPARE:
        return _COMPARE[op](_num(args[0]), _num(args[1]))
    if op == ca.OP_NOT:
        return sp.Not(_bool(args[0]))
    if op == ca.OP_AND:
        return sp.And(_bool(args[0]), _bool(args[1]))
    if op == ca.OP_OR:
        return sp.Or(_bool(args[0]), _bool(args[1]))
    if op == ca.OP_IF_ELSE_ZERO:
        return sp.Piecewise((_num(args[1]), _bool(args[0])), (0, True))
    # an operation this printer does not know: keep it visible, never drop it
    return sp.Function(f"casadi_op{op}")(*[_num(a) for a in args])


def _merge_if_else(vals):
    """Join the two halves of each ``casadi.if_else`` in a list of signed terms.

    ``if_else(c, x, y)`` is stored as ``(c ? x : 0) + (!c ? y : 0)``; printed
    as it is stored it would read as two cases summed.
    """
    out = []
    for sign, v in vals:
        if out and sign == 1 and out[-1][0] == 1 and _if_else_pair(out[-1][1], v):
            a = out[-1][1]
            out[-1] = (1, sp.Piecewise((a.args[0][0], a.args[0][1]), (v.args[0][0], True)))
        else:
            out.append((sign, v))
    return out


def _if_else_pair(a, b):
    return isinstance(a, sp.Piecewise) and isinstance(b, sp.Piecewise) \
        and len(a.args) == len(b.args) == 2 and a.args[1] == (0, True) \
        and b.args[1] == (0, True) and b.args[0][1] == sp.Not(a.args[0][1])


#: largest side of an equation printed in full, in operations with every shared
#: subexpression counted at each use (the size of the printed tree); bigger sides, such
#: as a gas property polynomial substituted many times, print as a placeholder
MAX_PRINTED = 3000


def expression_size(expr):
    """Operations in ``expr`` written out as a tree (shared subexpressions counted per use).

    CasADi stores a graph; sympy and any printed formula are trees, which can be
    exponentially larger. This is the printed size, computed in time linear in the graph.

    Examples
    --------
    >>> import casadi as ca
    >>> x = ca.SX.sym("x")
    >>> y = x + 1                  # 3 operations: x, 1, +
    >>> z = ca.sin(y) * ca.cos(y)  # y used twice: a tree of 1 + 2 * (1 + 3)
    >>> expression_size(y), expression_size(z)
    (3, 9)
    """
    return _postorder(ca.SX(expr), lambda e: 1 if e.is_symbolic() or e.is_constant() else None,
                      lambda e: [(1, e.dep(i)) for i in range(e.n_dep())],
                      lambda e, kids, values: 1 + sum(values))


def _side(expr, symbol, max_size):
    if max_size is not None:
        n = expression_size(expr)
        if n > max_size:
            return sp.Symbol(f"<omitted:{n}>")
    return to_sympy(expr, symbol)


def equation_sympy(residual, symbol=None, max_size=None):
    """The equation ``0 = residual`` as ``sympy.Eq(lhs, rhs)``.

    A residual ``lhs - rhs`` (how ``lhs == rhs`` is stored) is split back
    into its two sides; any other residual gives ``residual = 0``. With
    ``max_size``, a side larger than that (see :func:`expression_size`) is
    the placeholder symbol ``<omitted:N>``.
    """
    r = ca.SX(residual)
    if r.numel() == 1 and not r.is_symbolic() and not r.is_constant() \
            and r.op() == ca.OP_SUB:
        lhs, rhs = _side(r.dep(0), symbol, max_size), _side(r.dep(1), symbol, max_size)
    else:
        lhs, rhs = _side(r, symbol, max_size), sp.Integer(0)
    return sp.Eq(lhs, rhs, evaluate=False)


# -- SX -> plain text (fast, no sympy) ----------------------------------------------
_INFIX = {ca.OP_ADD: (" + ", 60), ca.OP_SUB: (" - ", 60), ca.OP_MUL: ("*", 70),
          ca.OP_DIV: ("/", 70), ca.OP_POW: ("^", 90), ca.OP_CONSTPOW: ("^", 90),
          ca.OP_LT: (" < ", 50), ca.OP_LE: (" <= ", 50), ca.OP_EQ: (" == ", 50),
          ca.OP_NE: (" != ", 50), ca.OP_AND: (" && ", 30), ca.OP_OR: (" || ", 20)}
_CALL = {ca.OP_EXP: "exp", ca.OP_LOG: "log", ca.OP_SQRT: "sqrt", ca.OP_SIN: "sin",
         ca.OP_COS: "cos", ca.OP_TAN: "tan", ca.OP_ASIN: "asin", ca.OP_ACOS: "acos",
         ca.OP_ATAN: "atan", ca.OP_SINH: "sinh", ca.OP_COSH: "cosh", ca.OP_TANH: "tanh",
         ca.OP_ASINH: "asinh", ca.OP_ACOSH: "acosh", ca.OP_ATANH: "atanh", ca.OP_FABS: "abs",
         ca.OP_SIGN: "sign", ca.OP_FLOOR: "floor", ca.OP_CEIL: "ceil", ca.OP_ERF: "erf",
         ca.OP_ERFINV: "erfinv", ca.OP_LOG1P: "log1p", ca.OP_EXPM1: "expm1",
         ca.OP_FMIN: "min", ca.OP_FMAX: "max", ca.OP_ATAN2: "atan2", ca.OP_HYPOT: "hypot",
         ca.OP_FMOD: "fmod", ca.OP_REMAINDER: "remainder", ca.OP_COPYSIGN: "copysign",
         ca.OP_IF_ELSE_ZERO: "if_else_zero"}


def to_text(expr, name=symbol_path):
    """Infix text of a scalar SX expression with variables named by path.

    Much faster than going through sympy (no simplification, CasADi's own
    term order), for graph attributes of large systems.

    Examples
    --------
    >>> import casadi as ca
    >>> x, y = ca.SX.sym("x"), ca.SX.sym("y")
    >>> to_text((x - y) * (x + 2) / ca.sqrt(y) - x ** 2)
    '(x - y)*(x + 2)/sqrt(y) - x^2'
    """
    expr = ca.SX(expr)
    if expression_size(expr) > MAX_PRINTED:
        return str(expr)  # CasADi's text names shared subexpressions (@1=...): linear size
    memo = {}  # element hash -> (text, precedence)
    stack = [(expr, False)]
    while stack:
        e, ready = stack.pop()
        h = e.element_hash()
        if h in memo:
            continue
        if e.is_symbolic():
            memo[h] = (name(e), 100)
            continue
        if e.is_constant():
            v = float(e)
            memo[h] = (f"{v:.12g}", 100 if v >= 0 else 80)
            continue
        deps = [e.dep(i) for i in range(e.n_dep())]
        if not ready:
            stack.append((e, True))
            stack.extend((d, False) for d in deps if d.element_hash() not in memo)
            continue
        memo[h] = _text_node(e.op(), [memo[d.element_hash()] for d in deps])
    return memo[expr.element_hash()][0]


def _text_node(op, args):
    def wrap(arg, prec, strict=False):
        text, p = arg
        return f"({text})" if p < prec or (strict and p == prec) else text
    if op in _INFIX:
        sym, prec = _INFIX[op]
        # left-associative: the right operand of - and / needs brackets at equal precedence
        right_strict = op in (ca.OP_SUB, ca.OP_DIV, ca.OP_POW, ca.OP_CONSTPOW)
        left_strict = op in (ca.OP_POW, ca.OP_CONSTPOW)
        return (wrap(args[0], prec, left_strict) + sym + wrap(args[1], prec, right_strict), prec)
    if op == ca.OP_NEG:
        return ("-" + wrap(args[0], 80), 80)
    if op == ca.OP_NOT:
        return ("!" + wrap(args[0], 80), 80)
    if op == ca.OP_SQ:
        return (wrap(args[0], 90, True) + "^2", 90)
    if op == ca.OP_TWICE:
        return ("2*" + wrap(args[0], 70), 70)
    if op == ca.OP_INV:
        return ("1/" + wrap(args[0], 70, True), 70)
    if op == ca.OP_ASSIGN:
        return args[0]
    fname = _CALL.get(op, f"casadi_op{op}")
    return (f"{fname}({', '.join(a[0] for a in args)})", 100)


def equation_text(residual):
    """``lhs = rhs`` as plain text (see :func:`to_text`) for ``0 = residual``."""
    r = ca.SX(residual)
    if r.numel() == 1 and not r.is_symbolic() and not r.is_constant() \
            and r.op() == ca.OP_SUB:
        return f"{to_text(r.dep(0))} = {to_text(r.dep(1))}"
    return f"{to_text(r)} = 0"


# -- printing names ---------------------------------------------------------------
def latex_name(path):
    """LaTeX for a variable path.

    The last name of the path is the symbol, its first ``_`` part the base
    and the rest a subscript; the component path follows in the subscript.
    ``der()`` puts a dot on the base (two for a second derivative).

    Examples
    --------
    >>> latex_name("der(mass.T)")
    '\\\\dot{T}_{\\\\mathrm{mass}}'
    >>> latex_name("wall.port_a.Q_flow")
    'Q_{\\\\mathrm{flow},\\\\,\\\\mathrm{wall.port\\\\_a}}'
    >>> latex_name("shaft.tau")
    '\\\\tau_{\\\\mathrm{shaft}}'
    >>> latex_name("pump.H0"), latex_name("pump.dp")
    ('H_{\\\\mathrm{0},\\\\,\\\\mathrm{pump}}', '\\\\Delta p_{\\\\mathrm{pump}}')
    """
    if path == "time":
        return "t"
    if path.startswith("<omitted:"):
        return r"\langle\text{" + path[9:-1] + r" operations, not printed}\rangle"
    accent, inner, is_input = None, path, False
    if path.startswith("u:"):
        inner, is_input = path[2:], True
    for prefix, acc in (("der(", r"\dot"), ("der2(", r"\ddot")):
        if inner.startswith(prefix) and inner.endswith(")"):
            accent, inner = acc, inner[len(prefix):-1]
    order = None
    if accent is None and inner.startswith("der") and "(" in inner and inner.endswith(")"):
        order, inner = inner[3:inner.index("(")], inner[inner.index("(") + 1:-1]
    comp, _, name = inner.rpartition(".")
    base, _, sub = name.partition("_")
    base_tex, digits = _base_latex(base)
    if digits:  # H0 -> H_0, the subscript before the name's own one
        sub = digits + ("," + sub if sub else "")
    if accent:
        base_tex = f"{accent}{{{base_tex}}}"
    subs = []
    if sub:
        subs.append(r"\mathrm{" + _escape(sub) + "}")
    if comp:
        subs.append(r"\mathrm{" + _escape(comp) + "}")
    out = base_tex + ("_{" + r",\,".join(subs) + "}" if subs else "")
    if order:
        out = f"{{{out}}}^{{({order})}}"
    if is_input:
        out = f"{{{out}}}^{{\\mathrm{{in}}}}"
    return out


def _base_latex(base):
    """LaTeX of a name's base and any trailing digits: ``tau``, ``H0``, ``dp``, ``Re``."""
    m = re.fullmatch(r"([A-Za-z]+?)(\d+)", base)
    digits = ""
    if m and (len(m.group(1)) == 1 or m.group(1) in GREEK):
        base, digits = m.group(1), m.group(2)
    if base in GREEK:
        return "\\" + base, digits
    if len(base) == 1:
        return base, digits
    if len(base) == 2 and base[0] == "d" and base[1].isalpha():
        return r"\Delta " + base[1], digits  # dp, dz, dT: a difference
    return r"\mathit{" + _escape(base) + "}", digits


def _escape(text):
    for ch, rep in (("\\", r"\textbackslash{}"), ("_", r"\_"), ("&", r"\&"), ("%", r"\%"),
                    ("#", r"\#"), ("$", r"\$"), ("{", r"\{"), ("}", r"\}")):
        text = text.replace(ch, rep)
    return text


def to_latex(expr):
    """LaTeX of a sympy expression or equation, with readable variable names."""
    names = {s: latex_name(s.name) for s in expr.free_symbols}
    return sp.latex(expr, symbol_names=names)


def equation_sides(residual):
    """LaTeX of the two sides ``(lhs, rhs)`` of the residual ``0 = lhs - rhs``."""
    e = equation_sympy(residual, max_size=MAX_PRINTED)
    return to_latex(e.lhs), to_latex(e.rhs)


#: visible characters after which a long sum continues on the next line
LINE_WIDTH = 80


#: widest single term printed (visible characters): TeX stops at a line of about
#: 5.7 m (16384 pt), so an unbreakable product longer than this prints as a placeholder
MAX_TERM = 1200


def aligned_rows(residual, width=LINE_WIDTH):
    """The equation as rows for ``align``: ``lhs &= t1 + t2``, then ``&\\quad + t3``...

    A side that is a long sum is broken between its terms (a ``0`` right
    side is moved left, ``0 = a + b + ...``), so a node balance of many
    branches stays on the page. A single long term is not broken; one
    wider than :data:`MAX_TERM` prints as a placeholder.
    """
    e = equation_sympy(residual, max_size=MAX_PRINTED)
    lhs, rhs = e.lhs, e.rhs
    if rhs == 0 and isinstance(lhs, sp.Add) and _visible(to_latex(lhs)) > width:
        lhs, rhs = sp.Integer(0), lhs
    left = _capped(to_latex(lhs), lhs)
    if not isinstance(rhs, sp.Add) or _visible(left) + _visible(to_latex(rhs)) <= width:
        return [f"{left} &= {_capped(to_latex(rhs), rhs)}"]
    rows, line = [], ""
    for k, term in enumerate(rhs.as_ordered_terms()):
        if k == 0:
            piece = _capped(to_latex(term), term)
        elif term.could_extract_minus_sign():
            piece = "- " + _capped(to_latex(-term), term)
        else:
            piece = "+ " + _capped(to_latex(term), term)
        if line and _visible(line) + _visible(piece) > width - (_visible(left) if not rows else 0):
            rows.append(line)
            line = piece
        else:
            line = f"{line} {piece}" if line else piece
    rows.append(line)
    return [f"{left} &= {rows[0]}"] + [rf"&\quad {r}" for r in rows[1:]]


def _capped(tex, expr):
    """``tex``, or a placeholder naming the size of ``expr`` if too wide to typeset."""
    if _visible(tex) <= MAX_TERM:
        return tex
    return latex_name(f"<omitted:{sp.count_ops(expr) + 1}>")


def _visible(tex):
    """Rough printed width of LaTeX: commands, braces and sub/superscript marks dropped."""
    return len(re.sub(r"\\[a-zA-Z]+|[{}_^\\ ]", "", tex))


def equation_latex(residual):
    """``lhs = rhs`` in LaTeX for the residual ``0 = lhs - rhs``.

    Examples
    --------
    >>> import casadi as ca
    >>> x, y = ca.SX.sym("x"), ca.SX.sym("y")
    >>> equation_latex(2 * x - ca.sin(y))
    '2 x = \\\\sin{\\\\left(y \\\\right)}'
    """
    lhs, rhs = equation_sides(residual)
    return f"{lhs} = {rhs}"


# -- documents --------------------------------------------------------------------
def equation_groups(flat):
    """Flat equations grouped for printing.

    Returns
    -------
    list of (heading, component or None, list of FlatEquation)
        One group per component that writes equations (with the equations
        of its unconnected ports), in tree order, then one per connection
        set (and external input).
    """
    by_comp = {c.label: (c, []) for c in flat.components}
    port_owner = {p.path: p.owner.label for cs in flat.sets for p in cs.ports}
    connections = {}
    for e in flat.equations:
        if e.kind == "component" and e.origin in by_comp:
            by_comp[e.origin][1].append(e)
        elif e.kind == "default" and port_owner.get(e.origin) in by_comp:
            by_comp[port_owner[e.origin]][1].append(e)
        else:
            connections.setdefault(e.origin, []).append(e)
    groups = [(f"{label} ({type(c).__name__})", c, eqs)
              for label, (c, eqs) in by_comp.items() if eqs]
    groups += [(origin, None, eqs) for origin, eqs in connections.items()]
    return groups


def _reduced(sdae):
    """(lhs LaTeX, rhs LaTeX) of the integrated system: x' = f, 0 = g."""
    rows = []
    for path, f in zip(sdae.x_paths, sdae.ode):
        rows.append((latex_name(f"der({path})"), _capped_side(f)))
    for g in sdae.alg:
        rows.append(("0", _capped_side(g)))
    return rows


def _capped_side(expr):
    e = _side(expr, None, MAX_PRINTED)
    return _capped(to_latex(e), e)


def _symbols_table(flat, sdae):
    rows = []
    states = set(sdae.x_paths) if sdae is not None else set()
    for v in flat.variables:
        role = "state" if v.path in states else "variable"
        rows.append((latex_name(v.path), v.path, v.unit, role, v.description or ""))
    for p in flat.parameters:
        rows.append((latex_name(p.path), p.path, p.unit, f"parameter = {p.value:g}",
                     p.description or ""))
    for d in flat.discretes:
        rows.append((latex_name(d.path), d.path, d.unit, "discrete", d.description or ""))
    for i in flat.inputs:
        rows.append((latex_name("u:" + i.path), i.path, i.unit, "input", ""))
    return rows


def _split(model, what):
    """``(flat model to print, StructuredDAE or None)``. A build flattened with each
    class's definitions substituted; the document prints the equations as written."""
    model = as_model(model, what)
    flat = getattr(model, "flat", None)
    if flat is None:
        return model, None
    if flat.definitions and flat.root is not None:
        flat = flatten(flat.root)
    return flat, model


def _display(residual):
    """Display math of one equation: one line, or an ``aligned`` block if long."""
    rows = aligned_rows(residual)
    if len(rows) == 1:
        return rows[0].replace(" &= ", " = ", 1)
    return "\\begin{aligned}\n" + " \\\\\n".join(rows) + "\n\\end{aligned}"


def markdown_document(model):
    """Markdown (with ``$$`` math) of a system's equations, one section per component.

    Parameters
    ----------
    model : Component, CompiledSystem, StructuredDAE or FlatModel
        A StructuredDAE (or a CompiledSystem) also prints the reduced system that is
        integrated.

    Returns
    -------
    str
    """
    flat, sdae = _split(model, "markdown_document")
    out = [f"# {flat.name}: equations", ""]
    n_eq, n_var = len(flat.equations), len(flat.variables)
    out.append(f"{n_eq} flat equations in {n_var} unknowns, {len(flat.parameters)} parameters, "
               f"{len(flat.inputs)} inputs.")
    out.append("")
    for heading, _comp, eqs in equation_groups(flat):
        out += [f"## {heading}", ""]
        for e in eqs:
            if e.label:
                out.append(f"*{e.label}*")
                out.append("")
            out += ["$$", _display(e.residual), "$$", ""]
    derived = [e for e in (sdae.equations if sdae is not None else []) if e.kind == "derived"]
    if derived:
        out += ["## Differentiated equations (index reduction)", "",
                "Time derivatives of constraints, added so the system has index 1 "
                "(after alias elimination).", ""]
        for e in derived:
            out += [f"*{e.origin}*", "", "$$", _display(e.residual), "$$", ""]
    if sdae is not None:
        st = sdae.stats
        out += ["## Reduced system (integrated)", "",
                f"{st.get('aliases', 0)} aliases eliminated, "
                f"{st.get('solved_symbolically', 0)} unknowns solved symbolically; "
                f"{len(sdae.x)} states, {len(sdae.z)} algebraic unknowns.", ""]
        for lhs, rhs in _reduced(sdae):
            out += ["$$", f"{lhs} = {rhs}", "$$", ""]
    out += ["## Symbols", "", "| symbol | path | unit | role | description |",
            "| --- | --- | --- | --- | --- |"]
    for tex, path, unit, role, desc in _symbols_table(flat, sdae):
        out.append(f"| ${tex}$ | `{path}` | {unit} | {role} | {desc.replace('|', '/')} |")
    return "\n".join(out) + "\n"


def latex_document(model, standalone=True):
    """A LaTeX document (or, with ``standalone=False``, a body) of the equations.

    Parameters
    ----------
    model : Component, CompiledSystem, StructuredDAE or FlatModel
    standalone : bool
        Wrap in ``\\documentclass{article}`` with amsmath.

    Returns
    -------
    str
    """
    flat, sdae = _split(model, "latex_document")
    out = [r"\section*{" + _escape(flat.name) + ": equations}"]
    for heading, _comp, eqs in equation_groups(flat):
        out.append(r"\subsection*{" + _escape(heading) + "}")
        out.append(r"\begin{align*}")
        lines = []
        for e in eqs:
            rows = aligned_rows(e.residual)
            if e.label:
                rows[0] += r" \tag*{" + _escape(e.label) + "}"
            # a tag belongs to one row: the continuation rows of a broken sum get none
            lines.extend(rows[:1] + [r + r" \notag" for r in rows[1:]])
        out.append(" \\\\\n".join(lines))
        out.append(r"\end{align*}")
    derived = [e for e in (sdae.equations if sdae is not None else []) if e.kind == "derived"]
    if derived:
        out.append(r"\subsection*{Differentiated equations (index reduction)}")
        out.append(r"\begin{align*}")
        lines = []
        for e in derived:
            rows = aligned_rows(e.residual)
            rows[0] += r" \tag*{" + _escape(e.origin) + "}"
            lines.extend(rows[:1] + [r + r" \notag" for r in rows[1:]])
        out.append(" \\\\\n".join(lines))
        out.append(r"\end{align*}")
    if sdae is not None and (sdae.x or sdae.alg):
        out.append(r"\subsection*{Reduced system (integrated)}")
        out.append(r"\begin{align*}")
        out.append(" \\\\\n".join(f"{lhs} &= {rhs}" for lhs, rhs in _reduced(sdae)))
        out.append(r"\end{align*}")
    body = "\n".join(out) + "\n"
    if not standalone:
        return body
    # landscape: flat equations of mixing nodes are long single terms that cannot break
    return ("\\documentclass{article}\n\\usepackage{amsmath}\n"
            "\\usepackage[a4paper,landscape,margin=1.5cm]{geometry}\n"
            "\\allowdisplaybreaks\n\\begin{document}\n" + body + "\\end{document}\n")
