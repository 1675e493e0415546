"""Solutions of constant-coefficient linear equations as numeric linear forms.

Structure solves the equations of a network in BLT order and substitutes each
solution into the ones after it. A chain of linear equations, such as the mass
balances along a cooling manifold's return header (``q_i = r_i + q_(i+1)``
with each branch flow ``r_i = s_i - s_(i+1)`` and ``m = rho V``), then becomes
a nested expression that depends, structurally, on every flow of the chain:
the sums telescope (``q_i = s_i``), but symbolic substitution cannot see it.
The fill limits then keep such flows as algebraic unknowns every few branches,
and every residual evaluation pays the long arithmetic.

Here the solution of every equation that is linear with numeric coefficients
in the unknowns is composed as a *form*: numbers times *atoms*, an atom being
an unknown that is not itself solved by such a form (kept algebraic, or solved
from a nonlinear equation) or the part of an equation free of unknowns (terms
in states, inputs and parameters). Composition is numeric, so cancellations
are exact (a telescoping sum leaves one term, ``(rho V_a - rho V_b) / rho``
leaves ``V_a - V_b``), and the fill limits see what a solution really depends
on. The solution's expression is built from its form.
"""

import casadi as ca
import numpy as np

from .sx import constant_entries

#: forms longer than this are not composed (the equation is solved as before)
MAX_FORM_TERMS = 16
#: a composed coefficient this small relative to the terms it came from is a
#: cancellation (a flow that entered a sum twice with opposite signs)
CANCELLATION = 1e-12
#: find the rows that are not linear in the unknowns by a numeric second difference
#: (:func:`_curved`) instead of CasADi's second-order dependency sweep
#: (``which_depends(..., 2)``: 45 ms at 999 components, 0.62 s at 9,999). The probe only
#: drops rows; the symbolic Jacobian below still judges every row it lets through
NUMERIC_PROBE = True
#: a second difference above this fraction of the change between the probe points (and
#: above ROUNDING of the values) is a row's curvature
CURVATURE = 1e-6
ROUNDING = 1e-12


class LinearForms:
    """The numeric rows of the equations solvable with a constant pivot, and the forms
    of the unknowns solved from them so far.

    Parameters
    ----------
    res_vec : SX column, the residuals
    unknowns : list of SX, the unknowns the incidence rows index
    rows : iterable of int, the equations to look at (those with a constant pivot)
    unknown_vec : SX column of ``unknowns``, if the caller has it
    widths : sequence of int, per equation the number of unknowns it uses, if the caller
        has its incidence (else found here by one sparsity call)
    """

    def __init__(self, res_vec, unknowns, rows, unknown_vec=None, widths=None):
        rows = sorted(set(rows))
        self.unknowns = unknowns
        self.coef = {}   # equation -> {unknown: coefficient}, for linear equations only
        self.base = {}   # equation -> its unknown-free part (SX), where not zero
        self.forms = {}  # unknown solved by a form -> {atom: coefficient}
        self._built = {}  # form (sorted items) -> its expression
        if not rows or not unknowns:
            return
        if unknown_vec is None:
            unknown_vec = ca.vertcat(*unknowns)
        # only rows short enough to give a short form (one long row, a loop through
        # every series segment, would colour the Jacobian below with 250 colours) and
        # with another unknown to compose (one with a single unknown is solved as before)
        width = [widths[i] for i in rows] if widths is not None else \
            np.diff(np.asarray(ca.jacobian_sparsity(res_vec[rows], unknown_vec).T.colind()))
        rows = [i for i, w in zip(rows, width) if 1 < w <= MAX_FORM_TERMS + 1]
        if rows:
            # then the linear ones (the Jacobian of every row with a constant pivot,
            # losses and heat balances, cost 1.9 s at 999 parts; of the short ones 0.27 s):
            # those a numeric second difference finds curved are dropped first, and the
            # Jacobian below judges the rest exactly
            curved = _curved(res_vec[rows], unknown_vec) if NUMERIC_PROBE else \
                ca.which_depends(res_vec[rows], unknown_vec, 2, True)
            rows = [i for i, nl in zip(rows, curved) if not nl]
        if not rows:
            return
        r, c, constant, value = constant_entries(ca.jacobian(res_vec[rows], unknown_vec))
        varying = set(r[~constant].tolist())  # a parameter coefficient: not numeric
        for a, k, v in zip(r.tolist(), c.tolist(), value.tolist()):
            if a not in varying and v != 0.0:
                self.coef.setdefault(rows[a], {})[k] = v
        linear = sorted(self.coef)
        if linear:
            bases = ca.substitute(res_vec[linear], unknown_vec, ca.DM.zeros(len(unknowns)))
            for i, e in zip(linear, ca.vertsplit(bases)):
                if not e.is_zero():
                    self.base[i] = e

    def compose(self, i, j):
        """The form of unknown ``j`` solved from equation ``i``, or None when ``i`` is
        not linear with numeric coefficients or the form would be too long."""
        row = self.coef.get(i)
        if row is None or j not in row:
            return None
        pivot = row[j]
        out = {}
        for k, c in row.items():
            if k == j:
                continue
            f = -c / pivot
            inner = self.forms.get(k)
            if inner is None:
                _accumulate(out, ("u", k), f)
            else:
                for atom, v in inner.items():
                    _accumulate(out, atom, f * v)
        if i in self.base:
            _accumulate(out, ("b", i), -1.0 / pivot)
        return out if len(out) <= MAX_FORM_TERMS else None

    def dependencies(self, form, solved_deps, state_rows):
        """What an expression of ``form`` depends on once every solution is substituted:
        kept unknowns ``k`` and states (``-1 - s``), as the fill tracker counts them."""
        out = set()
        for kind, k in form:
            if kind == "u":
                d = solved_deps.get(k)
                if d is None:
                    out.add(k)
                else:
                    out |= d
            else:
                out.update(-1 - s for s in state_rows[k])
        return out

    def expression(self, form):
        """``form`` as an SX expression: terms of equal magnitude summed first, one
        multiplication per magnitude. Equal forms (a branch's mass flow, its port flows)
        get the same expression, and multiples of one sum share it."""
        key = tuple(sorted(form.items()))
        e = self._built.get(key)
        if e is None:
            e = self._built[key] = self._build(key)
        return e

    def _build(self, items):
        if not items:
            return ca.SX(0.0)
        lead = items[0][1]
        if len(items) > 1 and lead != 1.0 and all(abs(v) == abs(lead) for _, v in items):
            # c (a - b): the sum itself is shared with every other multiple of it
            return ca.SX.binary(ca.OP_MUL, ca.SX(lead),
                                self.expression({a: v / lead for a, v in items}))
        groups = {}
        for (kind, k), v in items:
            sym = self.unknowns[k] if kind == "u" else self.base[k]
            groups.setdefault(abs(v), []).append((v > 0, sym))
        total = None
        for mag in sorted(groups, key=lambda m: (m != 1.0, m)):
            members = groups[mag]
            positive, acc = members[0]
            for sign, sym in members[1:]:
                acc = ca.SX.binary(ca.OP_ADD if sign == positive else ca.OP_SUB, acc, sym)
            if mag != 1.0:
                acc = ca.SX.binary(ca.OP_MUL, ca.SX(mag), acc)
            if total is None:
                total = acc if positive else ca.SX.unary(ca.OP_NEG, acc)
            else:
                total = ca.SX.binary(ca.OP_ADD if positive else ca.OP_SUB, total, acc)
        return total


def _curved(rows, unknowns):
    """Per row of the SX column ``rows``: True where it is certainly not linear in the SX
    column ``unknowns``, from ``f(a) + f(b) - 2 f((a + b) / 2)`` at two fixed
    pseudo-random points, every other symbol held at one value. A linear row's second
    difference is rounding; a row that is curved but straight between the two points
    passes, as does one whose values are not finite there: those are left to the exact
    test."""
    probe = ca.Function("probe", [unknowns], [rows], {"allow_free": True})
    free = probe.free_sx()
    if free:
        probe = ca.Function("probe", [unknowns, ca.vertcat(*free)], [rows])
    rng = np.random.default_rng(20261218)
    others = [rng.uniform(0.5, 1.5, len(free))] if free else []
    # unknowns of either sign, so a smooth absolute value (sqrt(m^2 + eps^2), straight away
    # from zero) shows its bend between the points, and each at least 0.5 from its value
    # at the other point (close points see little of a curve); the other symbols positive
    n = unknowns.numel()
    a = rng.uniform(-1.5, 1.5, n)
    b = a + rng.choice([-1.0, 1.0], n) * rng.uniform(0.5, 1.5, n)
    fa, fb, fm = (np.array(probe(u, *others)).ravel() for u in (a, b, 0.5 * (a + b)))
    with np.errstate(invalid="ignore", over="ignore"):
        second = np.abs(fa + fb - 2.0 * fm)
        # against the change between the points, not the values: a large constant part
        # (an elevation head) would hide the bend; the rounding of a linear row is of
        # its values
        change = np.abs(fa - fm) + np.abs(fb - fm)
        size = np.abs(fa) + np.abs(fb) + 2.0 * np.abs(fm)
        curved = second > CURVATURE * change + ROUNDING * size
    return (curved & np.isfinite(second) & np.isfinite(size)).tolist()


def _accumulate(out, atom, v):
    old = out.get(atom, 0.0)
    new = old + v
    if abs(new) <= CANCELLATION * max(abs(old), abs(v)):
        out.pop(atom, None)
    else:
        out[atom] = new
