"""Index reduction: Pantelides' algorithm, then dummy derivatives.

A DAE whose equations cannot be matched to the derivatives of its states
and its algebraic unknowns (states counted as known) has index > 1: some
subset of equations constrains the states themselves, for example
``x^2 + y^2 = L^2`` of a pendulum or ``w_a = ratio w_b`` of a gear between
two inertias. Pantelides' algorithm finds each such subset on the
bipartite graph of equations and variables, every derivative order its own
variable, and differentiates it until every equation can be matched to a
highest derivative. The differentiated equations are built with CasADi:
``d/dt f = jtimes(f, v, v') + df/dt`` over the variables ``v`` of ``f``.

The differentiated system has more equations than the original; the dummy
derivative method (:mod:`benchtwin.solver.dummy_derivatives`) restores a
square index-1 system by turning as many derivatives into algebraic
unknowns as equations were added, choosing them so that the Jacobian of the
differentiated equations with respect to them is non-singular.

References
----------
Pantelides, C. C. (1988). The consistent initialization of
differential-algebraic systems. SIAM J. Sci. Stat. Comput. 9(2), 213-231.
https://doi.org/10.1137/0909014

Mattsson, S. E., Soederlind, G. (1993). Index reduction in
differential-algebraic equations using dummy derivatives. SIAM J. Sci.
Comput. 14(3), 677-692. https://doi.org/10.1137/0914043
"""

from collections import deque
from dataclasses import dataclass, field

import casadi as ca

from ..components.variables import (DerivativeOf, Discrete, Parameter, Variable,
                                    derivative_symbol, expression_text, lookup, symbol_path,
                                    time)
from ..errors import StructuralError
from .dummy_derivatives import select_dummies
from .flatten import FlatEquation
from .incidence import incidence
from .matching import maximum_matching

#: an equation differentiated more often than this means a model error, not a high index
MAX_DIFFERENTIATIONS = 20


@dataclass
class PantelidesResult:
    """The structure after Pantelides' algorithm.

    Attributes
    ----------
    rows : list of list of int
        Incidence of every equation, the original ones first, then the
        differentiated ones in the order they were created.
    derivative : list of (int or None)
        ``derivative[j]``: the variable that is the time derivative of
        variable ``j``, None for a highest derivative.
    eq_derivative : list of (int or None)
        ``eq_derivative[i]``: the equation that is d/dt of equation ``i``.
    eq_parent : list of (int or None)
        Inverse of ``eq_derivative``: the equation ``i`` is d/dt of.
    matching : dict {equation: variable}
        A perfect matching of the highest-differentiated equations to the
        highest derivatives.
    """

    rows: list
    derivative: list
    eq_derivative: list
    eq_parent: list
    matching: dict

    def times_differentiated(self, i):
        """How often original equation ``i`` was differentiated."""
        n = 0
        while self.eq_derivative[i] is not None:
            i = self.eq_derivative[i]
            n += 1
        return n


def pantelides(rows, derivative, max_differentiations=MAX_DIFFERENTIATIONS, name=str):
    """Find the equations to differentiate so that an index-1 matching exists.

    A variable is a candidate for matching only if it is a highest
    derivative (``derivative[j] is None``); a state ``x`` with ``der(x)``
    in the system is known. The highest-differentiated equations are
    matched to the candidates (Hopcroft-Karp). From every equation left
    unmatched, the alternating paths reach a structurally singular subset
    (one equation more than the candidates it uses, Pantelides' failed
    augmenting path): each of its equations is differentiated and each of
    its candidates gets a derivative. The matching is repeated on the new
    highest equations until it is perfect. Taking all unmatched equations
    at once, rather than one augmenting path each as in Pantelides' paper,
    gives the same differentiations in a number of rounds equal to the
    index minus one, each near-linear in the size of the system.

    Parameters
    ----------
    rows : list of list of int
        ``rows[i]``: the variables equation ``i`` uses.
    derivative : list of (int or None)
        ``derivative[j]``: the variable that is ``der(variable j)``.
    max_differentiations : int
        Bound on how often one equation is differentiated.
    name : callable
        Name of a given equation (by index) for the error message.

    Returns
    -------
    PantelidesResult
        New variables (derivatives) and equations (d/dt of equations) are
        appended after the given ones. The structural incidence of
        ``d/dt f`` is the variables of ``f`` and their derivatives.

    Raises
    ------
    StructuralError
        If an equation needs more than ``max_differentiations``
        differentiations (the system is structurally singular).

    Examples
    --------
    The Cartesian pendulum: variables ``x, y, vx, vy, lam`` (0-4) and
    ``der`` of the first four (5-8); ``der(x) = vx``, ``der(y) = vy``,
    ``der(vx) = -lam x``, ``der(vy) = -lam y - g``, ``x^2 + y^2 = L^2``:

    >>> rows = [[5, 2], [6, 3], [7, 4, 0], [8, 4, 1], [0, 1]]
    >>> r = pantelides(rows, [5, 6, 7, 8, None, None, None, None, None])
    >>> [r.times_differentiated(i) for i in range(5)]
    [1, 1, 0, 0, 2]

    The constraint is differentiated twice (the pendulum has index 3), the
    two velocity equations once; ``der(der(x))`` and ``der(der(y))`` are new:

    >>> len(r.rows), len(r.derivative)
    (9, 11)
    """
    rows = [list(r) for r in rows]
    derivative = list(derivative)
    eq_derivative = [None] * len(rows)
    eq_parent = [None] * len(rows)
    level = [0] * len(rows)
    top = list(range(len(rows)))  # the highest-differentiated equations
    while True:
        cand = {i: [j for j in rows[i] if derivative[j] is None] for i in top}
        matching = _match(top, cand)
        unmatched = [i for i in top if i not in matching]
        if not unmatched:
            return PantelidesResult(rows, derivative, eq_derivative, eq_parent, matching)
        eqs, vars_ = _alternating_reach(unmatched, cand, matching)
        worst = max(eqs, key=lambda i: level[i])
        if level[worst] >= max_differentiations:
            root = worst
            while eq_parent[root] is not None:
                root = eq_parent[root]
            raise StructuralError(
                f"{name(root)} still cannot be matched after {level[worst]} "
                "differentiations", hint="the system is structurally singular; check the "
                "equations that constrain the same states")
        for j in vars_:
            derivative[j] = len(derivative)
            derivative.append(None)
        for e in eqs:
            eq_derivative[e] = len(rows)
            rows.append(sorted(set(rows[e]) | {derivative[j] for j in rows[e]
                                               if derivative[j] is not None}))
            eq_derivative.append(None)
            eq_parent.append(e)
            level.append(level[e] + 1)
        top = [eq_derivative[i] if eq_derivative[i] is not None else i for i in top]


def _match(top, cand):
    """Maximum matching {equation: variable} of the equations ``top``."""
    col = {}
    for i in top:
        for j in cand[i]:
            col.setdefault(j, len(col))
    var_of = list(col)
    m = maximum_matching([[col[j] for j in cand[i]] for i in top], len(col))
    return {top[k]: var_of[c] for k, c in m.items()}


def _alternating_reach(unmatched, cand, matching):
    """Equations and variables reachable from ``unmatched`` by alternating paths.

    With a maximum matching every candidate reached is matched (else there
    would be an augmenting path), so the set has exactly one equation more
    per unmatched equation than it has candidates.
    """
    var_eq = {j: i for i, j in matching.items()}
    eqs, seen_e, vars_, seen_v = list(unmatched), set(unmatched), [], set()
    queue = deque(unmatched)
    while queue:
        e = queue.popleft()
        for j in cand[e]:
            if j in seen_v:
                continue
            seen_v.add(j)
            vars_.append(j)
            e2 = var_eq[j]
            if e2 not in seen_e:
                seen_e.add(e2)
                eqs.append(e2)
                queue.append(e2)
    return eqs, vars_


@dataclass
class IndexReduction:
    """An index-1 system obtained from a higher-index one.

    Attributes
    ----------
    equations : list of FlatEquation
        The given equations, then the differentiated ones (``kind='derived'``,
        origin ``'d/dt <origin>'``).
    states : list of Variable or DerivativeOf
        Declarations kept as states; ``derivative_symbol(s)`` of each is an
        unknown unless it is itself a kept state (a second-order state).
    unknowns : list of SX
        Derivatives of the kept states, then the algebraic unknowns: the given
        ones, the states demoted to algebraic (dummy states) and the dummy
        derivatives.
    dummies : list of str
        Names of the derivatives demoted to algebraic unknowns.
    report : dict
        ``index`` (structural estimate), ``differentiated`` (equation and how
        often), ``states``, ``dummy_derivatives``, ``dummy_states``; see
        :func:`format_report`.
    """

    equations: list
    states: list
    unknowns: list
    dummies: list
    report: dict = field(default_factory=dict)


def reduce_index(equations, states, algebraic, flat):
    """Reduce a DAE of index > 1 to index 1 (Pantelides, dummy derivatives).

    Parameters
    ----------
    equations : list of FlatEquation
        Residuals after alias elimination.
    states : list of Variable
        Variables whose ``der()`` appears.
    algebraic : list of Variable
        The other unknowns.
    flat : FlatModel
        For parameter values, inputs and start values (the point where the
        states are chosen).

    Returns
    -------
    IndexReduction

    Raises
    ------
    StructuralError
        If a differentiated equation needs the derivative of an external
        input, or no non-singular choice of states exists at the start
        values.

    Examples
    --------
    Two inertias rigidly joined through a gear, ``w_a = 3 w_b``: the
    constraint is differentiated once and ``der(w_b)`` becomes a dummy.

    >>> from benchtwin import Component, der
    >>> class Pair(Component):
    ...     def __init__(self, name):
    ...         super().__init__(name)
    ...         self.wa = self.variable("wa", start=3.0)
    ...         self.wb = self.variable("wb", start=1.0)
    ...         self.tau = self.variable("tau")
    ...     def equations(self):
    ...         return [der(self.wa) == -self.tau - self.wa,
    ...                 2 * der(self.wb) == 3 * self.tau, self.wa == 3 * self.wb]
    >>> from benchtwin.solver import flatten, structure
    >>> rep = structure(flatten(Pair("pair"))).stats["index_reduction"]
    >>> rep["index"], rep["states"], rep["dummy_derivatives"]
    (2, ['wa'], ['der(wb)'])
    """
    chains, var_syms = _variable_chains(equations, states, algebraic)
    n_vars, n_eqs = len(var_syms), len(equations)
    original_top = [len(c) - 1 for c in chains]
    derivative = [None] * n_vars
    for chain in chains:
        for a, b in zip(chain, chain[1:]):
            derivative[a] = b
    pr = pantelides(incidence([e.residual for e in equations], var_syms), derivative,
                    name=lambda i: _eq_name(equations[i]))

    # the new variables: derivatives of existing ones, created in order
    lower = {d: j for j, d in enumerate(pr.derivative) if d is not None}
    for j in range(n_vars, len(pr.derivative)):
        var_syms.append(derivative_symbol(lookup(var_syms[lower[j]])))

    # the new equations: d/dt of their parent, in creation order
    inputs = {u.sym.element_hash(): u.path for u in flat.inputs}
    eqs = list(equations)
    root, times = list(range(n_eqs)), [0] * n_eqs
    for i in range(n_eqs, len(pr.rows)):
        p = pr.eq_parent[i]
        root.append(root[p])
        times.append(times[p] + 1)
        base = equations[root[i]]
        eqs.append(FlatEquation(_time_derivative(eqs[p], inputs), _derived_origin(base, times[i]),
                                base.label, "derived"))

    # state selection over the differentiated equations
    chains = [_extend(c, pr.derivative) for c in chains]
    tiers = {}
    for c, k0 in zip(chains, original_top):
        base = lookup(var_syms[c[0]])
        for r, j in enumerate(c):
            tiers[j] = _tier(base, r, k0)
    dummies, levels = select_dummies(
        pr, [e.residual for e in eqs], var_syms, tiers, _start_point(flat),
        name=lambda j: symbol_path(var_syms[j]), eq_name=lambda i: _eq_name(eqs[i]))
    dummy_set = set(dummies)

    kept, state_ders, alg, dummy_states = [], [], [], []
    for c in chains:
        # dummies are a top segment of each chain: v^(m), ..., v^(k)
        m = next((r for r, j in enumerate(c) if j in dummy_set), len(c))
        if len(c) == 1:              # algebraic, never differentiated
            alg.append(c[0])
        elif m == len(c):            # no dummy: all but the highest derivative are states
            kept.extend(c[:-1])
            state_ders.append(c[-1])
        elif m == 1:                 # der(v) is a dummy: v itself becomes algebraic
            dummy_states.append(c[0])
            alg.extend(c)
        else:                        # v, ..., v^(m-2) stay states, v^(m-1) is their derivative
            kept.extend(c[:m - 1])
            state_ders.append(c[m - 1])
            alg.extend(c[m:])
    unknowns = [var_syms[j] for j in state_ders + alg]
    if len(unknowns) != len(eqs):
        raise StructuralError(
            f"index reduction produced {len(eqs)} equations for {len(unknowns)} unknowns",
            hint="report this model; it is a benchtwin bug")

    report = {
        "index": 1 + max(times),
        "differentiated": [{"equation": _eq_name(equations[i]), "times": n}
                           for i in range(n_eqs) if (n := pr.times_differentiated(i))],
        "states": [symbol_path(var_syms[j]) for j in kept],
        "dummy_derivatives": [symbol_path(var_syms[j]) for j in dummies],
        "dummy_states": [symbol_path(var_syms[j]) for j in dummy_states],
        "levels": levels,
        "selection_point": "start values",
    }
    return IndexReduction(eqs, [lookup(var_syms[j]) for j in kept], unknowns,
                          report["dummy_derivatives"], report)


def format_report(report):
    """The index-reduction report as text (for ``benchtwin check``).

    Examples
    --------
    >>> print(format_report({"index": 2, "differentiated": [{"equation": "gear: 0 = wa-3*wb",
    ...     "times": 1}], "states": ["a.w"], "dummy_derivatives": ["der(b.w)"],
    ...     "dummy_states": ["b.w"]}))
    index reduction (structural index 2):
      differentiated 1x: gear: 0 = wa-3*wb
      states: a.w
      dummy derivatives: der(b.w)
      dummy states (now algebraic, start values are guesses): b.w
    """
    lines = [f"index reduction (structural index {report['index']}):"]
    lines += [f"  differentiated {d['times']}x: {d['equation']}" for d in report["differentiated"]]
    lines.append("  states: " + (", ".join(report["states"]) or "none"))
    lines.append("  dummy derivatives: " + ", ".join(report["dummy_derivatives"]))
    if report["dummy_states"]:
        lines.append("  dummy states (now algebraic, start values are guesses): "
                     + ", ".join(report["dummy_states"]))
    return "\n".join(lines)


# -- helpers ------------------------------------------------------------------
def _variable_chains(equations, states, algebraic):
    """Every unknown with its derivatives up to the highest order used.

    Returns ``(chains, symbols)``: ``chains[k]`` lists indices into
    ``symbols``, the variable first, then ``der()``, ``der2()``...
    """
    top = {}
    if equations:
        for s in ca.symvar(ca.vertcat(*[e.residual for e in equations])):
            d = lookup(s)
            if isinstance(d, DerivativeOf):
                h = d.of.sym.element_hash()
                top[h] = max(top.get(h, 0), d.order)
    chains, syms = [], []
    for v, is_state in [(s, True) for s in states] + [(a, False) for a in algebraic]:
        k = max(top.get(v.sym.element_hash(), 0), 1 if is_state else 0)
        chain, decl = [], v
        for r in range(k + 1):
            chain.append(len(syms))
            syms.append(decl.sym)
            if r < k:
                decl = lookup(derivative_symbol(decl))
        chains.append(chain)
    return chains, syms


def _extend(chain, derivative):
    chain = list(chain)
    while derivative[chain[-1]] is not None:
        chain.append(derivative[chain[-1]])
    return chain


def _tier(base, r, k0):
    """Preference for making ``base^(r)`` a dummy: lower is preferred.

    Derivatives created by the differentiation come first, so the user's
    own variables stay states where the Jacobian allows; then variables
    whose start is a guess (``fixed=False``); ``fixed=True`` last.
    """
    if r > k0:
        return 0
    fixed = getattr(base, "fixed", None)
    return {False: 1, None: 2, True: 3}[fixed]


def _time_derivative(eq, inputs):
    """``d/dt`` of a residual: ``jtimes(f, v, der(v)) + df/dt``."""
    f = eq.residual
    vs, dvs = [], []
    for s in ca.symvar(f):
        d = lookup(s)
        if isinstance(d, (Variable, DerivativeOf)):
            vs.append(s)
            dvs.append(derivative_symbol(d))
        elif isinstance(d, (Parameter, Discrete)) or ca.is_equal(s, time):
            continue  # parameters and discretes are constant between events
        elif s.element_hash() in inputs:
            raise StructuralError(
                f"index reduction must differentiate {_eq_name(eq)}, which uses the external "
                f"input {inputs[s.element_hash()]}; its time derivative is not known",
                hint="drive that input through a state (a first-order filter) or give the "
                     "constrained quantity as a state of its own")
        else:
            raise StructuralError(f"cannot differentiate {_eq_name(eq)}: unknown symbol {s}",
                                  hint="report this model; it is a benchtwin bug")
    df = ca.jtimes(f, ca.vertcat(*vs), ca.vertcat(*dvs)) if vs else ca.SX(0)
    if ca.depends_on(f, time):
        df = df + ca.jacobian(f, time)
    return df


def _derived_origin(base, n):
    return f"d/dt {base.origin}" if n == 1 else f"d{n}/dt{n} {base.origin}"


def _eq_name(e, width=70):
    text = expression_text(e.residual)
    if len(text) > width:
        text = text[:width - 3] + "..."
    lab = f" ({e.label})" if e.label else ""
    return f"{e.origin}{lab}: 0 = {text}"


def _start_point(flat):
    """Value of a symbol at the start: start values, parameter values, t = 0."""
    inputs = {u.sym.element_hash(): u.start for u in flat.inputs}

    def value(sym):
        d = lookup(sym)
        if isinstance(d, Parameter):
            return d.value
        if d is not None:
            return float(getattr(d, "start", 0.0))
        return float(inputs.get(sym.element_hash(), 0.0))
    return value
