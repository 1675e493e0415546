"""Equations of a leaf component traced once per class and replayed per instance.

Building a component's equations runs its ``equations()`` in Python, and
every CasADi operation made from Python costs 15-30 us through the
bindings. A model of a thousand pipes repeats the same few classes a
thousand times, so the first instance of each *signature* is traced into a
CasADi ``Function`` of its own symbols (parameters, variables, discretes,
port variables, ``instream()`` placeholders, derivatives and ``time``), and
every later instance with the same signature gets its equations from one
call of that Function on its own symbols: the expression graph is copied
in C++, not rebuilt operation by operation.

The signature is the class, the declarations (names, units, ports and
their domains) and every plain attribute value of the instance (numbers,
strings, flags; other objects, such as a medium, by identity). Parameter
*values* are not part of it: equations use parameter symbols, which is
also what lets parameters change without a rebuild.

A class is traced only when replaying is safe: ``equations()`` must use no
symbol outside the component, declare no event and set no attribute (all
checked on the first instance; otherwise the class is built directly, as
before). A class can opt out with ``traceable = False``;
``BENCHTWIN_NO_TEMPLATES=1`` turns tracing off everywhere (for comparison).
"""

import os

import casadi as ca

from ..components.component import Equation, own_equations
from ..components.ports import Port, SignalPort
from ..components.variables import declares_potential, derivative_symbol, lookup, time
from .alias import alias_form

ENABLED = os.environ.get("BENCHTWIN_NO_TEMPLATES", "") in ("", "0")

#: what ``flatten(..., definitions=True)`` (a build's) does with each class's explicit
#: definitions of internal variables (:func:`_reduce`): substitute them. False keeps
#: every equation as written (for comparison, `benchmarks/ab.py`)
SUBSTITUTE_DEFINITIONS = True

#: signature -> _Template, or None when the class cannot be traced
_templates = {}
#: signature -> the objects it names by identity (kept alive, so no id is reused)
_pinned = {}
#: signatures kept before the store starts over
MAX_TEMPLATES = 4096

#: attributes of Component that are bookkeeping, not structure
_BOOKKEEPING = frozenset((
    "_ready", "name", "parent", "parameters", "variables", "discretes", "ports", "exposed",
    "children", "connections", "_events", "_instreams", "_balance_checked", "_equation_cache",
    "_template", "_revision", "_compiled", "_compiled_revision"))


class _Template:
    __slots__ = ("function", "labels", "instream_keys", "derivative_keys", "aliases",
                 "reduced")

    def __init__(self, function, labels, instream_keys, derivative_keys, aliases,
                 reduced=None):
        self.function = function
        self.labels = labels
        self.aliases = aliases  # per equation: (input i, input j, rel), False or None
        self.instream_keys = instream_keys      # (port name, variable index) per instream
        self.derivative_keys = derivative_keys  # (variable key, order) per derivative used
        #: the class's explicit definitions substituted (:class:`_Reduced`), or None
        self.reduced = reduced


class _Reduced:
    """A template with its explicit definitions of internal variables substituted.

    ``function`` gives the remaining residuals, then the definitions' expressions;
    ``defined`` names the variables defined (own variable names, in that order).
    """

    __slots__ = ("function", "labels", "aliases", "defined")

    def __init__(self, function, labels, aliases, defined):
        self.function, self.labels, self.aliases, self.defined = \
            function, labels, aliases, defined


class Pending:
    """Equations of a component still to be replayed from ``template`` (in a batch).

    Its length is the number of equations, all the balance check needs.
    """

    __slots__ = ("template",)

    def __init__(self, template):
        self.template = template

    def __len__(self):
        return len(self.template.labels)


def equations_of(comp, defer=False):
    """The leaf component's equations as :class:`Equation` objects (traced if possible).

    With ``defer=True`` a component whose class was traced already gets a
    :class:`Pending` instead; :func:`materialize` replays many in one call.
    """
    if not ENABLED or comp.children or comp.connections \
            or not getattr(type(comp), "traceable", True):
        return own_equations(comp)
    key = _signature(comp)
    if key is None:
        return own_equations(comp)
    if key in _templates:
        template = _templates[key]
        if template is None:
            return own_equations(comp)
        if defer:
            return Pending(template)
        return _replay_batch([comp], template)[0]
    equations, template = _trace(comp)
    if template is not None:
        # the traced instance keeps its equations as written; a build replays it with its
        # class's definitions substituted, as every other instance (see flatten)
        comp.__dict__["_template"] = template
    if len(_templates) >= MAX_TEMPLATES:  # a long session of ever new objects: start over
        _templates.clear()
        _pinned.clear()
        _signature(comp)  # pins this key's objects again
    _templates[key] = template
    return equations


# -- signature ------------------------------------------------------------
class _Context:
    """Own symbols of the component being fingerprinted, found by element hash."""

    def __init__(self, comp):
        self.comp = comp
        self._syms = None
        self.index = None
        self.canonical = None
        self.pinned = []

    @property
    def syms(self):
        """The own symbols, listed on first need (most components keep none but their
        declarations' own attributes, which the signature skips)."""
        if self._syms is None:
            _, syms = _own_symbols(self.comp)
            self._syms = syms + [ins.sym for ins in self.comp._instreams.values()]
            # an attribute holding a declared symbol is that very Python object: found by
            # id, without a call into CasADi
            self.by_id = {id(s): i for i, s in enumerate(self._syms)}
        return self._syms

    def pin(self, value):
        """Fingerprint an object by identity; kept alive with the template, so that
        its id cannot be reused by another object while the signature is stored."""
        self.pinned.append(value)
        return ("id", id(value))

    def expression(self, value):
        self.syms  # noqa: B018 - lists them and by_id
        i = self.by_id.get(id(value))
        if i is not None:
            return ("sym", i)
        if value.is_constant():
            return ("const",) + tuple(float(v) for v in ca.DM(value).nonzeros())
        if value.is_scalar() and value.is_symbolic():
            if self.index is None:
                self.index = {s.element_hash(): k for k, s in enumerate(self.syms)}
            i = self.index.get(value.element_hash())
            return ("sym", i) if i is not None else ("foreign", value.element_hash())
        # an expression kept by __init__ (an area from a diameter...): its structure and
        # constants, with own symbols put in canonical places
        if self.canonical is None:
            self.canonical = (ca.vertcat(*self.syms), _canonical(len(self.syms)))
        own, canon = self.canonical
        return ("expr", value.shape, ca.substitute(value, own, canon).serialize())


_CANONICAL = [ca.SX(0, 1)]


def _canonical(n):
    if _CANONICAL[0].numel() < n:
        _CANONICAL[0] = ca.SX.sym("canonical", max(n, 2 * _CANONICAL[0].numel()))
    return _CANONICAL[0][:n]


def _fingerprint(value, ctx, depth=0):
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, ca.SX):
        return ctx.expression(value)
    if isinstance(value, (Port, SignalPort)):
        return ("port", value.name) if value.owner is ctx.comp else ctx.pin(value)
    if isinstance(value, (tuple, list)) and depth < 2 and len(value) <= 16:
        return (type(value).__name__,) + tuple(_fingerprint(v, ctx, depth + 1) for v in value)
    if isinstance(value, dict) and depth < 2 and len(value) <= 16:
        try:
            items = sorted(value.items())
        except TypeError:
            return ctx.pin(value)
        return ("dict",) + tuple((k, _fingerprint(v, ctx, depth + 1)) for k, v in items)
    return ctx.pin(value)


def _signature(comp):
    ctx = _Context(comp)
    # an attribute that is still the very symbol (or port) declared under its name says
    # nothing the declarations do not: skipped (one that was reassigned is fingerprinted)
    own = _declared_attributes(comp)
    try:
        attrs = tuple((k, _fingerprint(v, ctx)) for k, v in sorted(comp.__dict__.items())
                      if k not in _BOOKKEEPING and own.get(k) is not v)
        decls = (tuple((n, d.unit) for n, d in comp.parameters.items()),
                 tuple(comp.variables), tuple(comp.discretes),
                 tuple((n, getattr(p.domain, "name", None), getattr(p, "direction", None))
                       for n, p in comp.ports.items()),
                 len(comp._events), tuple(_instream_keys(comp)))
        key = (type(comp), decls, attrs)
        hash(key)
    except TypeError:
        return None
    if key not in _pinned:
        _pinned[key] = ctx.pinned
    return key


def _declared_attributes(comp):
    """name -> the object a declaration sets as attribute of that name (a signal port's
    symbol, which ``self.u = self.input("u")`` keeps)."""
    own = {n: (p.value if isinstance(p, SignalPort) else p) for n, p in comp.ports.items()}
    for table in (comp.parameters, comp.variables, comp.discretes):
        for n, d in table.items():
            own[n] = d.sym
    return own


# -- tracing and replay -----------------------------------------------------
def _own_symbols(comp):
    """(keys, symbols) of the component's declarations, in a canonical order."""
    keys, syms = [], []
    for n, d in comp.parameters.items():
        keys.append(("p", n))
        syms.append(d.sym)
    for n, d in comp.variables.items():
        keys.append(("v", n))
        syms.append(d.sym)
    for n, d in comp.discretes.items():
        keys.append(("d", n))
        syms.append(d.sym)
    for n, p in comp.ports.items():
        for i, v in enumerate(p.variables):
            keys.append(("port", n, i))
            syms.append(v.sym)
    return keys, syms


def _own_syms(comp):
    """The symbols of :func:`_own_symbols` alone (a replay needs no keys)."""
    syms = [d.sym for d in comp.parameters.values()]
    syms += [d.sym for d in comp.variables.values()]
    syms += [d.sym for d in comp.discretes.values()]
    for p in comp.ports.values():
        syms += [v.sym for v in p.variables]
    return syms


def _instream_keys(comp):
    out = []
    for ins in comp._instreams.values():
        port = ins.of.port
        out.append((port.name, port.variables.index(ins.of)))
    return out


def _declaration(comp, key):
    kind = key[0]
    if kind == "p":
        return comp.parameters[key[1]]
    if kind == "v":
        return comp.variables[key[1]]
    if kind == "d":
        return comp.discretes[key[1]]
    return comp.ports[key[1]].variables[key[2]]


def _derivative_entries(comp, keys):
    """(key, order, symbol) of every derivative symbol created on own variables."""
    out = []
    for key in keys:
        if key[0] not in ("v", "port"):
            continue
        decl, order = _declaration(comp, key), 0
        while decl.der_sym is not None:
            order += 1
            decl = lookup(decl.der_sym)
            out.append((key, order, decl.sym))
    return out


def _trace(comp):
    """Build the equations directly; return them and the template (or None)."""
    before_attrs = dict(comp.__dict__)
    n_events = len(comp._events)
    n_instreams = len(comp._instreams)
    equations = own_equations(comp)
    after = {k: v for k, v in comp.__dict__.items() if k != "_equation_cache"}
    changed = set(after) ^ set(before_attrs) or any(
        after[k] is not before_attrs[k] for k in after if k in before_attrs)
    if changed or len(comp._events) != n_events or not equations:
        return equations, None
    keys, syms = _own_symbols(comp)
    instream_keys = _instream_keys(comp)[n_instreams:]  # made by equations(): replayed
    syms += [ins.sym for ins in comp._instreams.values()]
    derivatives = _derivative_entries(comp, keys)
    syms += [s for _, _, s in derivatives]
    syms.append(time)
    residuals = ca.vertcat(*[e.residual for e in equations])
    inputs = ca.vertcat(*syms)
    if not _uses_only(residuals, inputs):
        return equations, None
    # duplicates within a class (a positive part taken twice) merged once per class,
    # not per instance in the whole DAE
    function = ca.Function("template", [inputs], [ca.cse(residuals)])
    labels = [e.label for e in equations]
    aliases = _alias_forms(equations, syms, n_unknowns=len(keys))
    for e, form in zip(equations, aliases):
        e.alias = None if form is None else (False if form is False else
                                            (syms[form[0]], syms[form[1]], form[2]))
    reduced = _reduce(comp, equations, inputs, syms, keys)
    return equations, _Template(function, labels, instream_keys,
                                [(k, order) for k, order, _ in derivatives], aliases, reduced)


def _reduce(comp, equations, inputs, syms, keys):
    """The class's explicit definitions of internal variables, substituted once for all
    its instances: a :class:`_Reduced`, or None when there is none.

    An equation written ``v == expression``, with ``v`` one of the component's own
    internal variables and the expression free of ``v`` (``V_flow == m_flow /
    rho``, ``head == H0 r^2 - kH Q|Q|``), defines ``v``: it is replaced by its
    expression in every other equation of the class and leaves the unknowns, an
    equivalence transformation. The passes after flattening then handle fewer
    equations and unknowns (the 999-component cooling ladder: 8,234 instead of
    10,226; its structural passes take 11 % less time, the build 4-7 %), and
    what several equations computed from ``v`` is shared by construction. Left
    to the structural passes: port variables
    (connections join them), variables whose derivative is taken, aliases
    (``m_flow == port_a.m_flow``: alias elimination keeps the better-named member
    and its start value) and expressions of port potentials (``dp == p_a - p_b``:
    the network's pressures are eliminated into loop equations there, and which
    of the two equations of ``dp`` holds exactly stays as it was).
    """
    candidates = {syms[k].element_hash(): k for k, key in enumerate(keys)
                  if key[0] == "v" and comp.variables[key[1]].der_sym is None}
    if not candidates:
        return None
    potentials = [syms[k] for k, key in enumerate(keys)
                  if key[0] == "port" and declares_potential(_declaration(comp, key))]
    potentials = ca.vertcat(*potentials) if potentials else None
    res = [e.residual for e in equations]
    rhs = [e.rhs for e in equations]
    defined, exprs, kept = [], [], []
    for i, e in enumerate(equations):
        lhs = e.lhs
        k = candidates.get(lhs.element_hash()) if lhs.is_scalar() and lhs.is_symbolic() \
            else None
        # the right-hand side as it stands now (earlier definitions substituted)
        expr = rhs[i] if k is not None else None
        if expr is not None and (ca.depends_on(expr, syms[k]) or alias_form(res[i]) is not None
                                 or (potentials is not None
                                     and ca.depends_on(expr, potentials))):
            expr = None
        if expr is None:
            kept.append(i)
            continue
        del candidates[lhs.element_hash()]
        # the later equations and the earlier definitions in terms of what remains
        res[i + 1:] = [ca.substitute(x, syms[k], expr) for x in res[i + 1:]]
        rhs[i + 1:] = [ca.substitute(x, syms[k], expr) for x in rhs[i + 1:]]
        exprs = [ca.substitute(x, syms[k], expr) for x in exprs]
        defined.append(k)
        exprs.append(expr)
    if not defined:
        return None
    own = ca.vertcat(*[syms[k] for k in defined])
    # a kept equation before a definition still holds that definition's variable
    remaining = ca.substitute(ca.vertcat(*[res[i] for i in kept]), own, ca.vertcat(*exprs))
    # free of every defined variable: each definition was checked free of its own and
    # substituted into all that follows it, the later ones into it
    out = ca.vertcat(remaining, *exprs)
    aliases = _alias_forms([_Residual(r) for r in ca.vertsplit(remaining)], syms,
                           n_unknowns=len(keys))
    return _Reduced(ca.Function("reduced", [inputs], [ca.cse(out)]),
                    [equations[i].label for i in kept], aliases,
                    [keys[k][1] for k in defined])


class _Residual:
    __slots__ = ("residual",)

    def __init__(self, residual):
        self.residual = residual


def _alias_forms(equations, syms, n_unknowns):
    """Per equation: ``(i, j, rel)`` if it reads ``sym_i = rel * sym_j`` with both own
    declarations, None if it might become one once ``instream()`` is replaced (or
    cannot be told here), False if it never is one."""
    index = {s.element_hash(): k for k, s in enumerate(syms)}
    out = []
    for e in equations:
        form = alias_form(e.residual)
        if form is None:
            out.append(False)
            continue
        a, b, rel = form
        i, j = index.get(a.element_hash()), index.get(b.element_hash())
        if i is None or j is None or i >= n_unknowns or j >= n_unknowns:
            out.append(None)  # an instream placeholder, a derivative: let alias look
            continue
        out.append((i, j, rel))
    return out


def _uses_only(expr, inputs):
    allowed = {s.element_hash() for s in ca.vertsplit(inputs)}
    return all(s.element_hash() in allowed for s in ca.symvar(expr))


def materialize(comps):
    """Replace every :class:`Pending` equation cache among ``comps`` by its equations.

    Instances of one template are replayed by a single call of the template
    Function mapped over all of them.
    """
    groups = {}
    for comp in comps:
        cached = comp.__dict__.get("_equation_cache")
        if isinstance(cached, Pending):
            groups.setdefault(id(cached.template), (cached.template, []))[1].append(comp)
    for template, members in groups.values():
        for comp, equations in zip(members, _replay_batch(members, template)):
            comp.__dict__["_equation_cache"] = equations
            # a build still replays it with its class's definitions substituted, as the
            # instance the class was traced on: a subsystem's balance check materializes
            # its parts as written, and a second build would otherwise differ from the
            # first (which had traced them)
            comp.__dict__["_template"] = template


def instream_streams(comp, template):
    """Stream variables whose ``instream()`` values a replay of ``template`` on ``comp`` takes,
    in the order of the template's inputs: those ``__init__`` asked for, then the template's."""
    streams = [ins.of for ins in comp._instreams.values()]
    seen = {id(v) for v in streams}
    for port_name, index in template.instream_keys:
        v = comp.ports[port_name].variables[index]
        if id(v) not in seen:
            seen.add(id(v))
            streams.append(v)
    return streams


def replay_bound(comps, template, instream_values, reduced=False):
    """Equations of ``comps`` (instances of ``template``) with every ``instream()`` input
    bound to its value (one list per component, ordered as :func:`instream_streams`).

    Flattening knows the mixed stream values before it replays: binding them
    here saves a placeholder symbol per ``instream()`` and a substitution
    pass over every equation (the same expressions result: both evaluate the
    template on the same operands). The equations are not cached, since the
    values belong to one flattening (a subsystem checked alone mixes its
    interface ports differently).

    ``reduced=True`` (for a template whose class has explicit definitions, see
    :func:`_reduce`) returns ``(equations, definitions)`` per component instead:
    the remaining equations, and ``[(variable, expression)]`` of the variables
    defined.
    """
    return _replay_batch(comps, template, instream_values, reduced)


def _replay_symbols(comp, template, instream_values=None):
    if instream_values is None:
        for port_name, index in template.instream_keys:
            comp.instream(comp.ports[port_name].variables[index].sym)
        instream_values = [ins.sym for ins in comp._instreams.values()]
    syms = _own_syms(comp)
    syms += instream_values
    for key, order in template.derivative_keys:
        decl = _declaration(comp, key)
        for _ in range(order):
            decl = lookup(derivative_symbol(decl))
        syms.append(decl.sym)
    syms.append(time)
    return syms


def _replay_batch(comps, template, instream_values=None, reduced=False):
    """Equations of every component in ``comps`` from one mapped template call
    (with ``reduced``, ``(equations, definitions)`` of each: see :func:`replay_bound`)."""
    columns = [_replay_symbols(comp, template, None if instream_values is None
                               else instream_values[c]) for c, comp in enumerate(comps)]
    red = template.reduced if reduced else None
    function, labels, aliases = (template.function, template.labels, template.aliases) \
        if red is None else (red.function, red.labels, red.aliases)
    n_eq = len(labels)
    n_out = n_eq + (len(red.defined) if red is not None else 0)
    n_in = len(columns[0])
    flat = ca.vertcat(*[s for column in columns for s in column])
    if len(columns) == 1:
        values = ca.vertsplit(function(flat))
    else:
        out = function.map(len(columns))(ca.reshape(flat, n_in, len(columns)))
        values = ca.vertsplit(ca.vec(out))  # column-major: instance after instance
    result = []
    for c, syms in enumerate(columns):
        equations = []
        mine = values[c * n_out:(c + 1) * n_out]
        for r, label, form in zip(mine, labels, aliases):
            e = Equation.__new__(Equation)
            e.residual = e.lhs = r
            e.rhs = _ZERO
            e.label = label
            e.alias = form if not form else (syms[form[0]], syms[form[1]], form[2])
            equations.append(e)
        if red is None:
            result.append(equations)
        else:
            variables = comps[c].variables
            result.append((equations, [(variables[name], expr) for name, expr
                                       in zip(red.defined, mine[n_eq:])]))
    return result


_ZERO = ca.SX(0)

__all__ = ["equations_of", "materialize", "Pending", "instream_streams", "replay_bound"]
