"""Like terms of a sum collected over their parameter coefficients.

A network's loop equation is a sum of the pressure drops around the loop. Two
hoses in series carry one flow, so their losses are ``K1 Q sqrt(Q^2 + e^2)``
and ``K2 Q sqrt(Q^2 + e^2)``, and the elevation terms ``rho g dz`` of every
part are free of unknowns. Collected, the row reads ``(K1 + K2) Q sqrt(...) +
rho g (dz1 + dz2)``: the parameter sums are evaluated once per run (the
compiler hoists parameter-only subexpressions), and each residual call pays
two products and an addition fewer per pair of hoses. A hand-written model
has these numbers folded; a modelling tool must collect them, as Modelica
tools do in their symbolic simplification.

Only the top level of each expression is rewritten (its chain of additions,
subtractions and negations, and each term's chain of products); the terms'
subexpressions are reused as they are, so nothing merged before is copied.
"""

import casadi as ca

from .sx import column

#: most factors a term's product chain is split into (longer chains stay one factor)
MAX_FACTORS = 8


def collect_like_terms(exprs, varying):
    """``exprs`` (a list of SX scalars) with like terms of their sums collected.

    Parameters
    ----------
    exprs : list of SX scalars
    varying : SX column, every symbol that is not a parameter (states, unknowns,
        inputs, time): a factor depending on none of them is a coefficient

    Two terms are alike when their products have the same factors that depend on
    ``varying`` (the same subexpression nodes: merge common subexpressions first);
    their coefficients, the products of the other factors, are summed. Terms free
    of ``varying`` are summed apart, into one term. An expression without two like
    terms is returned as the very same node.
    """
    sums, terms = [], []
    for e in exprs:
        ts = _sum_terms(e)
        sums.append((len(terms), len(ts)) if len(ts) >= 2 else None)
        if len(ts) >= 2:
            terms.extend(ts)
    if not terms or not varying.numel():
        return list(exprs)
    # which varying symbols each term uses, from one sparsity call: only terms using
    # the same ones can be alike, so only those are split into factors (a loop row's
    # two hoses on one flow, not its radiator branches on two)
    used = _columns(ca.jacobian_sparsity(column([t for _, t in terms]), varying))
    candidates, plans = [], []
    for span in sums:
        if span is None:
            plans.append(None)
            continue
        start, n = span
        by_columns = {}
        for k in range(start, start + n):
            by_columns.setdefault(used[k], []).append(k)
        if all(len(ks) == 1 for ks in by_columns.values()):
            plans.append(None)  # nothing alike
            continue
        plans.append(by_columns)
        for cols, ks in by_columns.items():
            if cols and len(ks) > 1:
                candidates.extend(ks)
    factors = {}  # term index -> (sign, factors)
    for k in candidates:
        factors[k] = _product_factors(terms[k][1])
    flat = [f for k in candidates for f in factors[k][1]]
    depends = iter(ca.which_depends(column(flat), varying, 1, True) if flat else [])
    split = {}  # term index -> (sign, coefficient factors, varying factors, key)
    for k in candidates:
        sign, fs = factors[k]
        marks = [next(depends) for _ in fs]
        vary = [f for f, d in zip(fs, marks) if d]
        split[k] = (sign * terms[k][0], [f for f, d in zip(fs, marks) if not d], vary,
                    tuple(sorted(f.element_hash() for f in vary)))
    out = []
    for e, plan in zip(exprs, plans):
        if plan is None:
            out.append(e)
            continue
        groups = []  # [(sign, term)] of the collected sum, in the order terms first appear
        for cols, ks in plan.items():
            if len(ks) == 1:
                groups.append(terms[ks[0]])
            elif not cols:  # free of unknowns: one sum, hoisted as one parameter expression
                groups.append((1.0, _signed_sum([terms[k] for k in ks])))
            else:
                alike = {}
                for k in ks:
                    alike.setdefault(split[k][3], []).append(k)
                for members in alike.values():
                    if len(members) == 1:
                        groups.append(terms[members[0]])
                        continue
                    coefficient = _signed_sum([(split[k][0], _product(split[k][1]))
                                               for k in members])
                    groups.append((1.0, _product([coefficient] + split[members[0]][2])))
        if len(groups) == _plan_size(plan):
            out.append(e)  # same columns, but no two with the same factors
            continue
        total = None
        for sign, term in groups:
            total = _add(total, sign, term)
        out.append(total)
    return out


def _plan_size(plan):
    return sum(len(ks) for ks in plan.values())


def _columns(sparsity):
    """Per row of ``sparsity``, the tuple of its columns."""
    spt = sparsity.T
    colind, row = spt.colind(), spt.row()
    return [tuple(row[colind[i]:colind[i + 1]]) for i in range(sparsity.size1())]


def _sum_terms(e):
    """``[(sign, term)]`` of the top-level sum ``e`` (additions, subtractions, negations)."""
    out, stack = [], [(1.0, e)]
    while stack:
        sign, node = stack.pop()
        op = node.op()  # a symbol's is OP_PARAMETER, a number's OP_CONST
        if op == ca.OP_ADD:
            stack.append((sign, node.dep(1)))
            stack.append((sign, node.dep(0)))
        elif op == ca.OP_SUB:
            stack.append((-sign, node.dep(1)))
            stack.append((sign, node.dep(0)))
        elif op == ca.OP_NEG:
            stack.append((-sign, node.dep(0)))
        else:
            out.append((sign, node))
    return out


def _product_factors(term):
    """``(sign, [factors])`` of the product chain ``term`` (negations taken out)."""
    sign, out, stack = 1.0, [], [term]
    while stack:
        node = stack.pop()
        op = node.op()
        if op == ca.OP_MUL and len(out) + len(stack) + 2 <= MAX_FACTORS:
            stack.append(node.dep(1))
            stack.append(node.dep(0))
        elif op == ca.OP_NEG:
            sign = -sign
            stack.append(node.dep(0))
        else:
            out.append(node)
    return sign, out


# SX.binary and SX.unary: 2.7 us an operation where Python's operators take 18 us
def _product(factors):
    if not factors:
        return _ONE
    p = factors[0]
    for f in factors[1:]:
        p = ca.SX.binary(ca.OP_MUL, p, f)
    return p


def _add(total, sign, term):
    """``total + sign * term``; ``total`` None for the first term."""
    if total is None:
        return term if sign > 0 else ca.SX.unary(ca.OP_NEG, term)
    return ca.SX.binary(ca.OP_ADD if sign > 0 else ca.OP_SUB, total, term)


def _signed_sum(terms):
    total = None
    for sign, t in terms:
        total = _add(total, sign, t)
    return total


_ONE = ca.SX(1.0)


__all__ = ["collect_like_terms"]
