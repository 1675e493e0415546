"""From a :class:`FlatModel` to a :class:`StructuredDAE` (index 1, semi-explicit).

The passes, in order:

1. domain checks (a reference in every hydraulic network);
2. alias elimination (``a = +-b``), aliases kept for results;
3. structural well-posedness: a matching of equations to variables with
   every derivative order counted as its variable; a failure names the
   over- and under-determined sets (Dulmage-Mendelsohn);
4. matching with states known; where it fails the system has index > 1 and
   Pantelides' algorithm with dummy derivatives reduces it; where it succeeds,
   the potentials only constant-coefficient linear equations use (a network's
   node pressures) are eliminated by row operations, leaving loop equations
   (:mod:`.linear_elimination`), and the matching is redone;
5. BLT ordering; scalar blocks linear in their unknown with a
   parameter-only coefficient are solved symbolically (``der(T)`` of a
   volume, a flow from a balance), the rest stays as algebraic equations;
6. the semi-explicit form ``x' = f(x, z, p, u, t)``, ``0 = g(x, z, p, u, t)``,
   with every original variable expressed in ``x, z, p, u, t`` for results.
"""

import time
import warnings
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..components.variables import (DerivativeOf, declares_potential, derivative_symbol,
                                    lookup, symbol_path)
from ..errors import InitialValueWarning, StructuralError, wrong_kind
from .alias import find_aliases
from ..components.gcpause import gc_paused
from .blt import Block, blt
from .dulmage_mendelsohn import dulmage_mendelsohn
from .flatten import FlatEquation, FlatModel
from .incidence import incidence
from .linear_elimination import eliminate_linear_only
from .linear_forms import LinearForms
from .matching import maximum_matching
from .sx import column as _vec
from .network import check_references


@dataclass
class StructuredDAE:
    """The index-1 DAE ready for compilation.

    Attributes
    ----------
    x, z, p, u : list of SX
        States, algebraic unknowns, parameters (then discretes), inputs.
    ode : list of SX
        ``der(x_i)`` expressed in ``x, z, p, u, t``.
    alg : list of SX
        Residuals ``0 = g``, one per ``z``.
    outputs : dict path -> SX
        Every variable of the flat model (and ``der(state)``), for results.
    z_init : list of SX
        Start guess of each ``z`` in ``x, z, p, u, t``: ``z`` itself, or for an
        unknown kept algebraic only to keep the Jacobian sparse, its solution.
    unknowns : list of SX
        The unknowns ``blocks`` index (``Block.unknowns``), in matching order.
    """

    name: str
    x: list
    x_paths: list
    x_start: np.ndarray
    x_nominal: np.ndarray
    z: list
    z_paths: list
    z_start: np.ndarray
    z_nominal: np.ndarray
    p: list
    p_paths: list
    p_values: np.ndarray
    n_parameters: int
    u: list
    u_paths: list
    u_start: np.ndarray
    ode: list
    alg: list
    alg_origins: list
    outputs: dict
    events: list
    units: dict
    stats: dict = field(default_factory=dict)
    blocks: list = field(default_factory=list)
    equations: list = field(default_factory=list)
    flat: object = None
    parameter_decls: list = field(default_factory=list)
    unknowns: list = field(default_factory=list)  # what ``blocks`` index: der(x), then the rest
    z_init: list = field(default_factory=list)  # start guess of each z in x, z, p, u, t
    #: the values of ``outputs`` as one SX column, in their order (what the compiler's
    #: ``out`` takes: 1.3 us an element to make again from the dict)
    output_vector: object = None


#: eliminate the potentials only constant-coefficient linear equations use, which turns
#: a network's node pressures into loop equations (see :mod:`.linear_elimination`).
#: Cooling ladder, alternating runs: 9-13 % faster to simulate at 47-999 components (one
#: case 8 % slower, more steps; z 805 -> 576 one-way, 1,172 -> 903 two-way at 999), and
#: two-way ladders run at rtol 1e-10 without the keep_potentials rebuild
ELIMINATE_LINEAR = True

#: solve constant-coefficient linear equations by numeric composition of linear forms
#: (see :mod:`.linear_forms`): telescoping flow sums cancel exactly
LINEAR_FORMS = True

#: largest algebraic loop solved symbolically when it is linear with parameter coefficients
MAX_LINEAR_BLOCK = 6


class _Laps:
    """Wall time of each pass of :func:`structure` (s), for ``stats["seconds"]``: where a
    build goes, without a profiler."""

    def __init__(self):
        self.seconds = {}
        self._last = time.perf_counter()

    def __call__(self, name):
        now = time.perf_counter()
        self.seconds[name] = self.seconds.get(name, 0.0) + now - self._last
        self._last = now


@gc_paused
def structure(flat, merge_common=None, keep_potentials=False):
    """Run the structural passes on ``flat``; return a :class:`StructuredDAE`.

    ``keep_potentials`` keeps every port potential (a pressure, a temperature) that
    another potential's solution would be substituted into as an algebraic unknown
    (:data:`POTENTIAL_FILL`): slower (10-30 % on the cooling ladder at rtol 1e-6), but a
    potential is then never a long sum of differences, whose rounding can swamp the
    pressure drop that drives a nearly starved branch; the potentials are then not
    eliminated into loop equations either (:data:`ELIMINATE_LINEAR`). The simulator
    rebuilds with it where an integration fails (see :meth:`Simulator.simulate`).

    ``merge_common`` merges common subexpressions of the final DAE: every
    residual evaluation gets cheaper (30 % on the four-cylinder engine, whose
    cylinders 360 degrees apart share their piston positions) for a longer
    build (0.22 s of the 999-component ladder's 1.5 s; its simulation 25 %
    faster). ``None`` means :data:`USE_CSE` (on); ``False`` builds fastest.
    """
    if not isinstance(flat, FlatModel):
        raise wrong_kind("structure()", "the FlatModel of flatten(system)", flat,
                         hint="call structure(flatten(system)), or build(system)")
    if merge_common is None:
        merge_common = USE_CSE
    lap = _Laps()
    check_references(flat)
    stats = {"equations": len(flat.equations), "variables": len(flat.variables),
             "definitions": len(flat.definitions)}
    lap("references")
    decls = {v.h: v for v in flat.variables}
    param_syms = [p.sym for p in flat.parameters] + [d.sym for d in flat.discretes]

    # the variables whose derivative was taken (der() makes its symbol): alias elimination
    # keeps one of them as an alias set's canonical member. Which derivatives the
    # equations really use is read from their sparsity after elimination.
    derivative_decls = _derivative_candidates(decls.values())
    state_h = {d.of.h for d in derivative_decls if d.order == 1}
    # every variable's symbol and every derivative's in one column, made once: the passes
    # below pick their vectors from it in C++ (a vertcat of Python SX objects costs
    # 1.3-1.8 us an element, and they made five of about this size)
    symbols = _SymbolColumn(list(decls.values()) + derivative_decls)

    # -- alias elimination
    equations, aliases = find_aliases(flat.equations, set(decls), state_h,
                                      lambda h: decls[h], {})
    stats["aliases"] = len(aliases)
    if aliases:
        old, old_h, canons, signs = [], [], [], []
        for h, (canon, sign) in aliases.items():
            d = decls[h]
            old.append(d.sym)
            old_h.append(h)
            canons.append(canon)
            signs.append(sign)
            if d.der_sym is not None:
                old.append(d.der_sym)
                old_h.append(lookup(d.der_sym).h)
                canons.append(derivative_symbol(lookup(canon)))
                signs.append(sign)
        # one vector product instead of one Python-level CasADi operation per alias
        old_vec = symbols.pick(old_h)
        if old_vec is None:
            old_vec = ca.vertcat(*old)
        new_vec = ca.vertcat(*canons) * ca.DM(signs)
        # one vector in and out: the sparsity pattern below takes it as it is
        res_vec = ca.substitute(_vec([e.residual for e in equations]), old_vec, new_vec)
        res = ca.vertsplit(res_vec)
        equations = [FlatEquation(r, e.origin, e.label, e.kind) for e, r in zip(equations, res)]
        alias_sub = (old_vec, new_vec)
    else:
        alias_sub = None
        res = [e.residual for e in equations]
        res_vec = _vec(res)

    lap("aliases")
    remaining = [v for h, v in decls.items() if h not in aliases]
    pattern, der_decls, states, algebraic, unknowns, rows, matching, unknown_h = \
        _match(res_vec, remaining, symbols=symbols)
    lap("matching")

    # -- potentials only constant-coefficient linear equations use (a network's node
    # pressures): eliminated by row operations, which leaves loop equations. Only in a
    # well-posed index-1 system, so that a diagnosis names the equations as written.
    linear_syms, linear_exprs = [], []
    if ELIMINATE_LINEAR and not keep_potentials and len(matching) == len(res) == len(unknowns):
        lin = [(len(states) + k, v) for k, v in enumerate(algebraic)
               if v.der_sym is None and declares_potential(v)]
        columns = {j for j, _ in lin}
        reduced = eliminate_linear_only(
            equations, res_vec, [v for _, v in lin],
            rows_using=[i for i, r in enumerate(rows) if not columns.isdisjoint(r)],
            syms=symbols.pick([v.h for _, v in lin]))
        if reduced[2]:
            linear_h = {sym.element_hash() for sym in reduced[2]}
            kept = [v for v in remaining if v.h not in linear_h]
            again = _match(reduced[1], kept, wide=reduced[4], symbols=symbols)
            if len(again[6]) == reduced[1].numel() == len(again[4]):
                equations, res_vec, linear_syms, linear_exprs, _ = reduced
                res = ca.vertsplit(res_vec)
                remaining = kept
                pattern, der_decls, states, algebraic, unknowns, rows, matching, unknown_h = again
    stats["linear_eliminated"] = len(linear_syms)
    lap("loop_equations")
    if len(matching) < len(res) or len(res) != len(unknowns):
        # a perfect matching here implies one with der(x) counted as x, so the
        # well-posedness check (and its diagnosis) only runs when this one fails
        _check_well_posed(equations, remaining, der_decls, flat)
    dummies = []
    if len(matching) < len(res):
        from .pantelides import reduce_index  # index > 1
        red = reduce_index(equations, states, algebraic, flat)
        equations, res = red.equations, [e.residual for e in red.equations]
        res_vec = _vec(res)
        states, unknowns, dummies = red.states, red.unknowns, red.dummies
        stats["index_reduction"] = red.report
        rows = incidence(res, unknowns)
        matching = maximum_matching(rows, len(unknowns))
        if len(matching) < len(res) or len(res) != len(unknowns):
            raise StructuralError(
                f"index reduction left {len(res)} equations for {len(unknowns)} unknowns "
                f"with {len(matching)} matched",
                hint="report this model; it is a benchtwin bug")

    lap("checks_and_index_reduction")
    blocks = blt(rows, matching)
    lap("blt")
    stats["blocks"] = len(blocks)
    stats["largest_block"] = max((len(b.equations) for b in blocks), default=0)

    # -- symbolic solution of scalar linear blocks
    param_h = {p.element_hash() for p in param_syms}
    solved_syms, solved_exprs = [], []
    keep_eq, keep_var = [], []
    chain_syms, chain_exprs, fill_kept = [], [], []  # every solvable block, in BLT order
    # which unknowns carry a stream value; the declarations say it without a lookup
    # unless index reduction renumbered the unknowns
    streams = [False] * len(states) + [bool(v.is_stream) for v in algebraic] \
        if not dummies else [_is_stream(u) for u in unknowns]
    state_rows = incidence(res, [s.sym for s in states]) if dummies else \
        pattern.rows([s.h for s in states])
    potentials = None
    if keep_potentials:
        potentials = [False] * len(states) + [declares_potential(v) for v in algebraic] \
            if not dummies else [_is_potential(u) for u in unknowns]
    derivative_rows = {i for i, j in matching.items() if j < len(states)}
    fill = _FillTracker(rows, state_rows, streams, potentials, len(states), derivative_rows)
    solved = {}  # unknown index -> (symbol, expression), in BLT order
    # one vector for both passes (renumbered by index reduction: made anew then)
    unknown_vec = symbols.pick(unknown_h) if not dummies else None
    if unknown_vec is None:
        unknown_vec = _vec(unknowns)
    pivots = _scalar_solutions(blocks, rows, res_vec, unknowns, param_h, unknown_vec)
    # the rows' widths are their incidence's, known here: no second sparsity call (its
    # propagation grew to 0.5 s at 9,999 components, over a loop row of 2,504 drops)
    forms = LinearForms(res_vec, unknowns, [i for (i, _), (_, kind) in pivots.items()
                                            if kind == "constant"],
                        unknown_vec, [len(r) for r in rows]) if LINEAR_FORMS else None
    n_forms = 0
    for b in _torn(blocks, rows, res, unknowns, param_h, pivots):
        sol = b.solution if isinstance(b, _Pair) else \
            _solve_block(b, res, unknowns, param_h, pivots)
        if sol is not None:
            form = forms.compose(b.equations[0], b.unknowns[0]) \
                if forms is not None and len(b.unknowns) == 1 else None
            if form is not None:
                ok = fill.may_solve(b, forms.dependencies(form, fill.deps, state_rows))
                if ok:
                    # the numeric composition, with its cancellations, in place of
                    # the symbolic solution
                    sol = (sol[0], [forms.expression(form)])
                    forms.forms[b.unknowns[0]] = form
                    n_forms += 1
            else:
                ok = fill.may_solve(b)
            chain_syms.extend(sol[0])
            chain_exprs.extend(sol[1])
            if ok:
                for j, sym, e in zip(b.unknowns, sol[0], sol[1]):
                    solved[j] = (sym, e)
                fill.solve(b)
                continue
            # substituting this block would make the final expressions depend on many
            # unknowns (a flow along a long header is the sum of every branch before
            # it), so the Jacobian would fill in: it stays an algebraic equation, and its
            # solution only gives the start guess of its unknown
            fill_kept.extend(sol[0])
        keep_eq.extend(b.equations)
        keep_var.extend(b.unknowns)
    lap("solving_and_tearing")
    solved_syms = [sym for sym, _ in solved.values()]
    solved_exprs = [e for _, e in solved.values()]
    stats["solved_symbolically"] = len(solved_syms)
    stats["solved_by_linear_forms"] = n_forms
    stats["kept_for_sparsity"] = len(fill_kept)

    z = [unknowns[j] for j in keep_var]
    alg = [res[i] for i in keep_eq]
    alg_origins = [equations[i] for i in keep_eq]

    x = [s.sym for s in states]
    state_der = [derivative_symbol(s) for s in states]
    # expressions of every original symbol in terms of x, z, p, u, t
    # one vector each for the solved unknowns, their solutions and the targets: every
    # pass below takes them as they are (a list is converted element by element, 1 us each)
    targets_vec = _vec(list(alg) + list(state_der))
    # the solved unknowns in the order of ``solved``, which is keyed by unknown index
    solved_vec = unknown_vec[list(solved)] if solved else _vec([])
    solved_def = _vec(solved_exprs)
    if solved_syms:
        (solved_def,), (targets_vec,) = ca.substitute_inplace(
            [solved_vec], [solved_def], [targets_vec], False)
    lap("substitution")
    n_targets = targets_vec.numel()
    stats["merged_common"] = bool(n_targets) and bool(merge_common)
    stats["keep_potentials"] = bool(keep_potentials)
    if n_targets and merge_common:
        # substitution copies every subexpression it passes through, so terms shared
        # between equations (a pipe's friction law in its flow and its heat balance)
        # end up computed several times: merged again here (ladder: 51k -> 37k
        # operations, which every residual and Jacobian evaluation pays)
        targets_vec = ca.cse(targets_vec)
    lap("common_subexpressions")
    targets = ca.vertsplit(targets_vec) if n_targets else []
    alg = targets[:len(alg)]
    ode = targets[len(alg):]

    z_init = list(z)
    if fill_kept:
        # start guesses of the unknowns kept for sparsity: their solutions evaluated in
        # BLT order, i.e. fully substituted (dense, but only evaluated, never differentiated):
        # the solved unknowns by their final expressions, then the kept ones among
        # themselves (a pass over the whole chain cost 5 % of the build)
        kept_h = {sym.element_hash() for sym in fill_kept}
        kept_exprs = [e for sym, e in zip(chain_syms, chain_exprs) if sym.element_hash() in kept_h]
        if solved_syms:
            kept_exprs = ca.substitute(kept_exprs, [solved_vec], [solved_def])
        full, _ = ca.substitute_inplace(fill_kept, kept_exprs, [], False)
        guess = {sym.element_hash(): e for sym, e in zip(fill_kept, full)}
        z_init = [guess.get(v.element_hash(), v) for v in z]

    # every original symbol in one substitution: aliases go straight to their canonical
    # symbol's solution (solutions hold no alias, they were found after elimination)
    old_syms, new_exprs = [], []
    if solved_syms:
        old_syms.append(solved_vec)
        new_exprs.append(solved_def)
    if linear_syms:
        # eliminated by row operations: in the remaining unknowns, then their solutions
        linear_vec = _vec(linear_syms)
        linear_def = _vec(linear_exprs)
        if solved_syms:
            linear_def = ca.substitute(linear_def, solved_vec, solved_def)
    if alias_sub is not None:
        canon = alias_sub[1]
        if linear_syms:
            canon = ca.substitute(canon, linear_vec, linear_def)
        old_syms.append(alias_sub[0])
        new_exprs.append(ca.substitute(canon, solved_vec, solved_def) if solved_syms else canon)
    if linear_syms:
        old_syms.append(linear_vec)
        new_exprs.append(linear_def)

    def express(exprs):
        return ca.substitute(exprs, old_syms, new_exprs) if old_syms else exprs

    paths, exprs, units, hashes = [], [], {}, []
    for v in flat.variables:
        paths.append(v.path)
        exprs.append(v.sym)
        hashes.append(v.h)
        units[v.path] = v.unit
    for s in states:
        ds = derivative_symbol(s)
        name = f"der({symbol_path(s.sym, s)})"
        paths.append(name)
        exprs.append(ds)
        hashes.append(lookup(ds).h)
        units[name] = f"{getattr(s, 'unit', '1')}/s"
    # one vector in and out, kept for the compiler's ``out``
    out_vec = symbols.pick(hashes)
    if out_vec is None:
        out_vec = _vec(exprs)
    definitions = flat.definitions
    if definitions:
        # variables their component's explicit equation defined: their expressions
        for v, _ in definitions:
            paths.append(v.path)
            units[v.path] = v.unit
        out_vec = ca.vertcat(out_vec, _vec([e for _, e in definitions]))
    if old_syms:
        out_vec = ca.substitute([out_vec], old_syms, new_exprs)[0]
    outputs = dict(zip(paths, ca.vertsplit(out_vec)))
    events = []
    for ev in flat.events:
        cond = express([ev.condition])[0]
        upd = {k: express([ca.SX(val)])[0] for k, val in ev.update.items()}
        rei = {}
        for k, val in ev.reinit.items():
            # a reinit may name an alias of a state (a flange speed joined to an
            # inertia): re-initialize the canonical state, member = sign * canonical
            canon, sgn = aliases.get(ca.SX(k).element_hash(), (k, 1.0))
            rei[canon] = express([ca.SX(val) / sgn])[0]
        events.append(type(ev)(cond, ev.direction, upd, rei, ev.origin, ev.label))

    def start_of(sym):
        d = lookup(sym)
        return getattr(d, "start", 0.0), getattr(d, "nominal", 1.0) or 1.0

    x_start = np.array([start_of(s)[0] for s in x], dtype=float)
    x_nom = np.array([start_of(s)[1] for s in x], dtype=float)
    z_start = np.array([start_of(s)[0] for s in z], dtype=float)
    z_nom = np.array([start_of(s)[1] for s in z], dtype=float)
    for k, s in enumerate(z):
        d = lookup(s)
        if isinstance(d, DerivativeOf):
            z_nom[k] = max(abs(d.nominal), 1e-12)
    stats.update(states=len(x), algebraic=len(z), dummy_derivatives=len(dummies))
    _warn_unheld_fixed(flat, x, aliases)
    lap("outputs_and_starts")
    stats["seconds"] = lap.seconds

    p_values = np.array([p.value for p in flat.parameters] + [d.start for d in flat.discretes])
    return StructuredDAE(
        name=flat.name, x=x, x_paths=[symbol_path(s) for s in x], x_start=x_start,
        x_nominal=np.abs(x_nom), z=z, z_paths=[symbol_path(s) for s in z],
        z_start=z_start, z_nominal=np.abs(z_nom),
        p=param_syms, p_paths=[p.path for p in flat.parameters] + [d.path for d in flat.discretes],
        p_values=p_values, n_parameters=len(flat.parameters),
        u=[i.sym for i in flat.inputs], u_paths=[i.path for i in flat.inputs],
        u_start=np.array([i.start for i in flat.inputs], dtype=float),
        ode=list(ode), alg=list(alg), alg_origins=alg_origins, outputs=outputs,
        events=events, units=units, stats=stats, blocks=blocks, equations=equations,
        flat=flat, parameter_decls=list(flat.parameters), unknowns=list(unknowns),
        z_init=z_init, output_vector=out_vec)


#: merge common subexpressions of the final DAE by default (see :func:`structure`).
#: Measured side by side (5 runs, alternating): the ladder simulates 25 % faster with it
#: at 999 components and 15 % at 2,999, the engines 30 %; it costs about 3.5 us a node
#: to build (0.22 s at 999 components, 3.7 s at 9,999), paid back after ten runs
USE_CSE = True

#: algebraic loops at least this large are torn (explicit equations substituted).
#: 32, not 64 as first chosen: since each class's definitions are substituted before the
#: structural passes, a loop holds fewer equations (the 47-component ladder's network loop
#: 33 instead of 120), and at 64 it went whole to Newton: 49 algebraic unknowns instead of
#: 21, simulations 1.08x (one-way) to 1.48x slower (``ab.py ... MIN_TORN_BLOCK 64 32
#: --components 47 --processes 6``). No example has a loop of 32-63 equations
MIN_TORN_BLOCK = 32

#: most unknowns and states an expression may depend on after symbolic substitution;
#: wider ones stay algebraic, so every row of the DAE Jacobian stays short (few colours).
#: 4 rather than 16: the ladder's Jacobian falls from 24.9k to 15.6k nonzeros at 999
#: components and a simulation gets 10-20 % faster (more algebraic unknowns, but each
#: Newton step and factorization cheaper); the engines do not change
MAX_FILL = 4
#: the same for a stream value (an enthalpy carried by a flow): the smooth upwinding makes
#: every mixed enthalpy depend on its neighbours both ways, so substituting them along a
#: header fills the radiator rows with the whole neighbourhood; kept algebraic instead
#: (ladder: Jacobian rows of 3-10 entries, simulate 15-25 % faster at 299-999 components).
#: This needs the cancellation-free upwind weights: with noisy weights a kept enthalpy
#: jumped between its sources and IDAS failed at rtol 1e-8.
MAX_STREAM_FILL = 4
#: most states such an expression may depend on
MAX_STATE_FILL = 256
#: most unknowns a state's derivative, or an unknown only a state's derivative uses, may
#: depend on (substituting it fills nothing in; bounded so the bookkeeping stays linear).
#: Two-way ladder: the radiators' der(T) and heat flows leave the algebraic unknowns
#: (1,670 -> about 1,000 at 999 components). Not for chains of single-use unknowns in
#: general: a one-way return header's mixed enthalpies then nest into one row of 61
#: entries, and the simulation took 45 instead of 31 ms
MAX_SINGLE_USE_FILL = 32
#: with ``keep_potentials``: most unknowns a potential's expression may depend on. With
#: 2 or more, a ladder's node pressures become sums of pressure drops along the header,
#: and at rtol 1e-10 their rounding (1e-16 of 1.5 bar) outweighs the tolerance on the
#: flows of the starved branches that those pressures drive: IDAS's corrector stops
#: converging (two-way ladders of 199 to 999 components); with 1 they run
POTENTIAL_FILL = 1


class _FillTracker:
    """What each unknown's final expression will depend on, as blocks are solved in BLT order.

    A block solved symbolically is substituted into everything after it, so an
    equation's final dependencies are the union of those of the solved unknowns
    it uses (a chain ``m_k = m_(k-1) - r_k`` ends up depending on every ``r``).
    A block that would exceed :data:`MAX_FILL` stays algebraic. Sets stay
    capped, so the bookkeeping is linear in the number of incidences.
    """

    def __init__(self, rows, state_rows, stream, potential=None, n_derivatives=0,
                 derivative_rows=()):
        self.rows, self.state_rows = rows, state_rows
        self.stream = stream  # per unknown: is it a stream value (MAX_STREAM_FILL applies)
        self.potential = potential  # per unknown: a potential kept (POTENTIAL_FILL), or None
        self.deps = {}  # solved unknown -> set of kept unknowns j and states (-1 - k)
        # unknowns 0 .. n_derivatives - 1 are der(states); derivative_rows their equations
        self.n_derivatives, self.derivative_rows = n_derivatives, set(derivative_rows)
        self.users = {}  # unknown -> equations that use it
        for i, r in enumerate(rows):
            for j in r:
                self.users.setdefault(j, []).append(i)

    def _feeds_only_a_derivative(self, b):
        """True when each unknown of ``b`` is a state's derivative no other equation
        uses, or is used by one other equation only, which gives a state's derivative
        (a radiator's heat flow that only its energy balance reads)."""
        own_eqs = set(b.equations)
        for j in b.unknowns:
            others = [i for i in self.users.get(j, ()) if i not in own_eqs]
            if others and not (len(others) == 1 and others[0] in self.derivative_rows):
                return False
            if not others and j >= self.n_derivatives:
                return False
        return True

    def may_solve(self, b, dependencies=None):
        """May block ``b`` be substituted? ``dependencies``: what its solution depends
        on, where known exactly (a linear form's atoms), instead of the union over
        the unknowns its equations use."""
        own = set(b.unknowns)
        cap = MAX_STREAM_FILL if any(self.stream[j] for j in own) else MAX_FILL
        if self.potential is not None and any(self.potential[j] for j in own):
            cap = min(cap, POTENTIAL_FILL)
        elif self._feeds_only_a_derivative(b):
            # substituted, it fills nothing in: the state's derivative takes its
            # dependencies in place of itself, and the Jacobian loses a row and a column
            # (kept algebraic, it would carry the same dependencies in its own row)
            cap = max(cap, MAX_SINGLE_USE_FILL)
        if dependencies is not None:
            if _too_wide(dependencies, cap):
                return False
            self._pending = dependencies
            return True
        out = set()
        for i in b.equations:
            for j in self.rows[i]:
                if j not in own:
                    d = self.deps.get(j)
                    if d is None:
                        out.add(j)
                    else:
                        out |= d
            out.update(-1 - k for k in self.state_rows[i])
            if _too_wide(out, cap):
                return False
        self._pending = out
        return True

    def solve(self, b):
        for j in b.unknowns:
            self.deps[j] = self._pending


def _too_wide(dependencies, cap):
    """Would an expression with these ``dependencies`` (kept unknowns, and states as
    ``-1 - k``) fill the Jacobian in? Chains of algebraic unknowns are what fills it; a
    sum over many states (the torques of 16 cylinders on one crankshaft) is one dense
    row, allowed up to :data:`MAX_STATE_FILL`."""
    n_states = sum(1 for j in dependencies if j < 0)
    return len(dependencies) - n_states > cap or n_states > MAX_STATE_FILL


class _Pair(Block):
    """One equation of an algebraic loop and the unknown it is explicit in."""

    def __init__(self, i, j, solution):
        super().__init__([i], [j])
        self.solution = solution  # (unknowns, expressions), or None: a residual (tear)


def _torn(blocks, rows, res, unknowns, param_h, pivots):
    """Blocks in BLT order, each algebraic loop split into residuals and explicit pairs.

    Inside a loop, an equation linear in its matched unknown (with a
    parameter coefficient) can be solved for it and substituted, as long as
    the substitutions can be ordered. A depth-first search over those
    explicit pairs (an edge where one pair's equation uses another's
    unknown) makes them a residual wherever it meets a cycle (the target of
    a back edge): what remains is acyclic, and its DFS postorder is an
    evaluation order. Linear in the size of the loop; the residuals are the
    tearing variables left to the Newton solver of IDAS.
    """
    for b in blocks:
        if len(b.equations) < MIN_TORN_BLOCK:
            # a small loop goes whole to Newton: cheap, and its pieces keep their exact
            # solutions (a stopped pump's flow is exactly zero, not zero to tolerance)
            yield b
            continue
        pairs = {}
        for i, j in zip(b.equations, b.unknowns):
            # inside a loop only a constant pivot is trusted: a parameter may be set to
            # zero at run time (a closed link's status), and the torn loop would divide by it
            sol, kind = pivots.get((i, j), (None, None))
            pairs[j] = (i, sol if kind == "constant" else None)
        torn, done, order = set(), set(), []
        on_stack = set()
        for root in pairs:
            if root in done or pairs[root][1] is None:
                continue
            stack = [(root, iter(rows[pairs[root][0]]))]
            on_stack.add(root)
            while stack:
                j, it = stack[-1]
                for k in it:
                    if k == j or k not in pairs or pairs[k][1] is None or k in torn \
                            or k in done:
                        continue
                    if k in on_stack:
                        torn.add(k)  # back edge: k closes a cycle, so k stays a residual
                        continue
                    on_stack.add(k)
                    stack.append((k, iter(rows[pairs[k][0]])))
                    break
                else:
                    stack.pop()
                    on_stack.discard(j)
                    done.add(j)
                    if j not in torn:
                        order.append(j)
        for j, (i, sol) in pairs.items():
            if sol is None or j in torn:
                yield _Pair(i, j, None)
        for j in order:
            if j not in torn:
                yield _Pair(pairs[j][0], j, pairs[j][1])


def _warn_unheld_fixed(flat, x, aliases):
    """Warn (:class:`InitialValueWarning`) of the variables whose ``fixed`` the build does
    not honour: ``fixed=True`` on one that is no state (nor an alias of one), whose start
    is then only a guess, and ``fixed=False`` on a state."""
    asked = [v for v in flat.declared_variables() if v.fixed is not None]
    if not asked:
        return
    state_h = {s.element_hash() for s in x}

    def is_state(v):
        canon = aliases.get(v.h)
        return v.h in state_h or (canon is not None
                                  and ca.SX(canon[0]).element_hash() in state_h)

    guesses = [v for v in asked if v.fixed is True and not is_state(v)]
    held = [v for v in asked if v.fixed is False and is_state(v)]
    for found, says in ((guesses, "fixed=True, but an equation determines {}: the start "
                                  "value is only a guess"),
                        (held, "fixed=False on the state(s) {}: the start value is the "
                               "initial value all the same (benchtwin has no initial "
                               "equations to determine it otherwise)")):
        if found:
            names = ", ".join(v.path or v.name for v in found[:8]) + \
                (" ..." if len(found) > 8 else "")
            warnings.warn(says.format(names), InitialValueWarning, stacklevel=3)


def _scalar_solutions(blocks, rows, res_vec, unknowns, param_h, unknown_vec):
    """Explicit solutions of every scalar pair (equation i, unknown j) the passes may use.

    Returns ``{(i, j): (([v], [expr]), kind)}`` with kind 'constant' or 'parameter' for
    the pivot ``df/dv``, for pairs linear in their unknown with a non-zero pivot.
    The pairs are solved in batches in which no equation uses another pair's
    unknown, so one Jacobian and one substitution serve a whole batch instead of
    one CasADi call per block.
    """
    pairs = []
    for b in blocks:
        if b.is_scalar or len(b.equations) >= MIN_TORN_BLOCK:
            pairs.extend(zip(b.equations, b.unknowns))
    batches = []  # [pairs, unknowns in batch, unknowns used by its equations]
    for i, j in pairs:
        used = set(rows[i])
        for batch in batches[-32:]:
            if j not in batch[2] and not (used & batch[1]):
                break
        else:
            batch = [[], set(), set()]
            batches.append(batch)
        batch[0].append((i, j))
        batch[1].add(j)
        batch[2].update(used - {j})
    out = {}
    for members, _, _ in batches:
        # rows picked from the residual and unknown vectors in C++, not rebuilt from lists
        fs = res_vec[[i for i, _ in members]]
        vs = unknown_vec[[j for _, j in members]]
        # no equation of a batch uses another member's unknown, so the Jacobian is
        # diagonal and one forward sweep (J times ones) is its diagonal: no sparsity
        # pattern to compute (the full Jacobian cost 0.6 s at 9,999 components)
        a = ca.densify(ca.jtimes(fs, vs, ca.DM.ones(vs.numel())))
        nonlinear = set(ca.jacobian_sparsity(a, vs).get_triplet()[0])
        syms = ca.symvar(a)
        varying = [x for x in syms if x.element_hash() not in param_h]
        not_param = set(ca.jacobian_sparsity(a, ca.vertcat(*varying)).get_triplet()[0]) \
            if varying else set()
        not_const = set(ca.jacobian_sparsity(a, ca.vertcat(*syms)).get_triplet()[0]) \
            if syms else set()
        rest = ca.substitute(fs, vs, ca.SX.zeros(vs.numel()))
        sol = ca.vertsplit(-rest / a)
        constant = [k for k in range(len(members)) if k not in not_const]
        if constant:
            # a constant pivot folds into one factor, -1/a: one operation instead of two
            # (v = m / rho gives m = 1050 v, not -(v / -1/1050)); a parameter pivot keeps
            # the division, which CasADi simplifies better (m / p, not -(m * (-1/p)))
            for k, e in zip(constant, ca.vertsplit(rest[constant] * (-1 / a[constant]))):
                sol[k] = e
        pivot_nonzero = set(ca.sparsify(a).sparsity().row())  # constant zeros dropped
        for k, (i, j) in enumerate(members):
            if k in nonlinear or k in not_param or k not in pivot_nonzero:
                continue
            out[(i, j)] = (([unknowns[j]], [sol[k]]), "parameter" if k in not_const else "constant")
    return out


def _solve_block(b, res, unknowns, param_h, pivots):
    """``(unknowns, expressions)`` if block ``b`` is linear with parameter coefficients, else None."""
    if b.is_scalar:
        sol, _ = pivots.get((b.equations[0], b.unknowns[0]), (None, None))
        return sol
    elif len(b.equations) <= MAX_LINEAR_BLOCK:
        vs = ca.vertcat(*[unknowns[j] for j in b.unknowns])
        fs = ca.vertcat(*[res[i] for i in b.equations])
        A = ca.jacobian(fs, vs)
        if not ca.depends_on(A, vs) and _only_parameters(A, param_h):
            # a linear loop with parameter coefficients (rigidly joined inertias):
            # solved once, symbolically, instead of by Newton at every step
            sol = ca.solve(A, -ca.substitute(fs, vs, ca.SX.zeros(vs.numel())))
            return [unknowns[j] for j in b.unknowns], [sol[k] for k in range(len(b.unknowns))]
    return None


def _only_parameters(expr, param_hashes):
    if expr.is_constant():
        return True
    return all(s.element_hash() in param_hashes for s in ca.symvar(expr))


def _is_potential(sym):
    return declares_potential(lookup(sym))


def _is_stream(sym):
    d = lookup(sym)
    return bool(getattr(d, "is_stream", False))


def _derivative_candidates(decls):
    """Every derivative declaration (der(x), der2(x)...) of the variables ``decls``."""
    out = []
    for v in decls:
        d = v
        while d.der_sym is not None:
            d = lookup(d.der_sym)
            out.append(d)
    return out


def _sorted_derivatives(ders):
    return sorted(ders, key=lambda d: (d.order, d.of.path or ""))


class _SymbolColumn:
    """The symbols of ``decls`` (declarations) as one SX column, from which any subset is
    picked by element hash in C++: an index list costs a fraction of a microsecond an
    element, a vertcat of Python SX objects 1.3-1.8 us."""

    def __init__(self, decls):
        self.position = {d.h: k for k, d in enumerate(decls)}
        self.column = _vec([d.sym for d in decls])

    def pick(self, hashes):
        """The column of the symbols with element hashes ``hashes``, in that order; None
        if one is not among them (a symbol made after this column, by index reduction)."""
        position = self.position
        index = []
        for h in hashes:
            k = position.get(h)
            if k is None:
                return None
            index.append(k)
        return self.column[index] if index else ca.SX(0, 1)


class _Pattern:
    """Which of the symbols of ``decls`` each residual uses, from one CasADi sparsity
    call; ``rows`` gives the incidence on any list of them (as :func:`incidence` would)."""

    def __init__(self, residuals, decls, wide=(), symbols=None):
        """``residuals``: a column SX; ``decls``: declarations; ``wide``: indices of rows
        known to be long, whose pattern is read by a call of their own; ``symbols``: a
        :class:`_SymbolColumn` to pick the declarations' symbols from."""
        self.n_rows = residuals.numel()
        self.column = {d.h: k for k, d in enumerate(decls)}
        self._cols = [[] for _ in range(self.n_rows)]
        if not (self.n_rows and decls):
            return
        syms = symbols.pick([d.h for d in decls]) if symbols is not None else None
        if syms is None:
            syms = ca.vertcat(*[d.sym for d in decls])
        wide = sorted(set(wide))
        parts = [list(range(self.n_rows))]
        if wide:
            taken = set(wide)
            parts = [[i for i in range(self.n_rows) if i not in taken], wide]
        for part in parts:
            if not part:
                continue
            selected = residuals if len(part) == self.n_rows else residuals[part]
            spt = ca.jacobian_sparsity(selected, syms).T
            colind, row = spt.colind(), spt.row()
            for k, i in enumerate(part):
                self._cols[i] = row[colind[k]:colind[k + 1]]

    def used_columns(self):
        return sorted({c for cols in self._cols for c in cols})

    def rows(self, hashes):
        """Incidence on the symbols with element hashes ``hashes``, in that order."""
        index = {self.column[h]: j for j, h in enumerate(hashes)}
        out = []
        for cols in self._cols:
            r = [index[c] for c in cols if c in index]
            r.sort()
            out.append(r)
        return out


def _match(res_vec, remaining, wide=(), symbols=None):
    """Pattern, derivatives used, states, algebraic variables, unknowns (der(states)
    then algebraics), incidence rows, a maximum matching of the residuals ``res_vec`` on
    the variables ``remaining``, and the unknowns' element hashes (``wide``: rows known
    to be long, see :class:`_Pattern`; ``symbols``: a :class:`_SymbolColumn`)."""
    # one sparsity pattern of the residuals on every derivative and variable symbol
    # serves the derivatives used, the incidence on the unknowns and that on the states
    candidates = _derivative_candidates(remaining)
    pattern = _Pattern(res_vec, candidates + remaining, wide, symbols)
    der_decls = _sorted_derivatives([candidates[k] for k in pattern.used_columns()
                                     if k < len(candidates)])
    # matching with states known: unknowns are der(states) and algebraics
    state_h = {d.of.h for d in der_decls}
    states = [v for v in remaining if v.h in state_h]
    algebraic = [v for v in remaining if v.h not in state_h]
    unknowns = [derivative_symbol(v) for v in states] + [v.sym for v in algebraic]
    first = {d.of.h: d for d in der_decls if d.order == 1}  # der(x) declarations by x
    unknown_h = [(first.get(v.h) or lookup(derivative_symbol(v))).h for v in states] \
        + [v.h for v in algebraic]
    rows = pattern.rows(unknown_h)
    return pattern, der_decls, states, algebraic, unknowns, rows, \
        maximum_matching(rows, len(unknowns)), unknown_h


def _check_well_posed(equations, variables, der_decls, flat):
    """Matching with each derivative counted as its variable; DM on failure."""
    base_h = {}
    cols = []
    for v in variables:
        base_h[v.sym.element_hash()] = len(cols)
        cols.append(v)
    res = [e.residual for e in equations]
    syms = [v.sym for v in variables] + [d.sym for d in der_decls]
    rows_raw = incidence(res, syms)
    n = len(variables)
    col_of = list(range(n))
    for d in der_decls:
        col_of.append(base_h.get(d.of.sym.element_hash(), 0))
    rows = [sorted({col_of[j] for j in r}) for r in rows_raw]
    m = maximum_matching(rows, n)
    if len(m) == len(rows) == n:
        return
    dm = dulmage_mendelsohn(rows, n, m)
    raise structural_error(dm, equations, variables)


def structural_error(dm, equations, variables):
    """A :class:`StructuralError` naming the over- and under-determined sets."""
    lines = []
    report = {"over_equations": [], "over_variables": [], "under_equations": [],
              "under_variables": []}
    if dm.over_equations:
        report["over_equations"] = [equations[i].describe() for i in dm.over_equations]
        report["over_variables"] = [variables[j].path for j in dm.over_unknowns]
        lines.append(
            f"over-determined: {len(dm.over_equations)} equations for "
            f"{len(dm.over_unknowns)} unknowns {{{', '.join(report['over_variables'])}}}:\n    "
            + "\n    ".join(report["over_equations"]))
    if dm.under_unknowns:
        report["under_equations"] = [equations[i].describe() for i in dm.under_equations]
        report["under_variables"] = [variables[j].path for j in dm.under_unknowns]
        lines.append(
            f"under-determined: {len(dm.under_unknowns)} unknowns "
            f"{{{', '.join(report['under_variables'])}}} with only "
            f"{len(dm.under_equations)} equations"
            + (":\n    " + "\n    ".join(report["under_equations"]) if report["under_equations"] else ""))
    comps = sorted({e.split(":")[0].split(" (")[0] for e in report["over_equations"] + report["under_equations"]}
                   | {v.rsplit(".", 1)[0] for v in report["over_variables"] + report["under_variables"] if "." in v})
    return StructuralError(
        f"the system is structurally singular ({len(equations)} equations, "
        f"{len(variables)} unknowns after alias elimination).\n  " + "\n  ".join(lines),
        hint="remove one of the over-determining equations or add an equation for each "
             "under-determined unknown" + (" (components involved: " + ", ".join(comps[:12])
                                           + ")" if comps else ""),
        report=report)
