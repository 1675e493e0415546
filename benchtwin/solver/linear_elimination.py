"""Elimination of the potentials that only constant-coefficient linear equations use.

A hydraulic network's node pressures appear in nothing but the element
equations ``p_a - p_b - dp = 0`` (Kirchhoff's voltage law); the laws use the
drop ``dp``. Substitution, which the later passes use, can only express a
pressure as a sum of drops along a path and a branch's drop as the difference of
two such sums: long rows, and sums of large numbers whose small difference
drives a starved branch (at rtol 1e-10 their rounding outweighed its flow
tolerance). Eliminating the pressures by row operations instead leaves the loop
equations, sums of drops around cycles: local, and free of absolute pressures.

The pivots follow a breadth-first spanning tree of the potentials from the
references (each potential, deepest first, by the row joining it to its parent),
so a row closing a cycle is carried to the common ancestor of its two ends only,
where that ancestor cancels: a loop as short as the tree allows (a ladder's rung
loops hold four drops; a greedy Markowitz order built loops of 300). What the
tree does not reach is eliminated greedily (Markowitz, threshold pivoting).

Only unknowns that every equation using them uses linearly, with constant
coefficients, are eliminated, so no nonlinear equation changes; the eliminated
unknowns come back with their expressions in the remaining ones, for results.
"""

import heapq

import casadi as ca
import numpy as np

from .flatten import FlatEquation
from .sx import column, constant_entries

#: a pivot must be at least this fraction of the largest coefficient of its row
PIVOT_THRESHOLD = 0.1
#: coefficients below this (relative to the row's largest) after a row operation are
#: cancellations (a pressure that entered twice with opposite signs), dropped
CANCELLATION = 1e-12
#: a combined row of more rows than this is reported as wide: CasADi's sparsity pattern of
#: a vector holding one such row costs several times that of the rest (0.68 s against
#: 0.22 s at 10,000 components, the wide row alone 0.006 s), so structure reads it apart
WIDE_ROW = 64


def eliminate_linear_only(equations, res_vec, unknowns, rows_using=None, syms=None):
    """Eliminate those of ``unknowns`` (declarations, with ``.sym``) that only
    constant-coefficient linear equations use. ``rows_using``: the indices of the
    equations that use any of them, if known (only those are differentiated); ``syms``:
    the unknowns' symbols as one SX column, if the caller has it.

    Returns ``(equations, res_vec, eliminated, expressions, wide)``: the equations with
    the pivot rows removed and the other linear rows combined, their residual vector,
    the eliminated symbols with their expressions in the remaining unknowns (in an
    order where each expression only uses symbols after it or none eliminated), and
    the indices of the returned equations combined from more than :data:`WIDE_ROW`
    rows (a loop through every series segment: 2,504 drops at 10,000 components).
    ``eliminated`` is empty when nothing qualifies; the inputs are then returned as
    they are.
    """
    if not equations or not unknowns:
        return equations, res_vec, [], [], []
    if syms is None:
        syms = ca.vertcat(*[u.sym for u in unknowns])
    n_rows, n_cols = res_vec.numel(), syms.numel()
    subset = np.arange(n_rows) if rows_using is None else np.asarray(sorted(rows_using), int)
    rows_of, cols_of, constant, value = constant_entries(
        ca.jacobian(res_vec[subset.tolist()], syms))
    rows_of = subset[rows_of]
    linear_row = np.ones(n_rows, dtype=bool)
    linear_row[rows_of[~constant]] = False
    # a column qualifies when every row using it is linear with constant coefficients
    in_nonlinear = np.zeros(n_cols, dtype=bool)
    in_nonlinear[cols_of[~linear_row[rows_of]]] = True
    candidate = ~in_nonlinear
    used = np.zeros(n_cols, dtype=bool)
    used[cols_of] = True
    candidate &= used
    if not candidate.any():
        return equations, res_vec, [], [], []
    # the linear rows that hold a candidate, as {column: coefficient}
    rows = {}
    for r, c, v in zip(rows_of, cols_of, value):
        if linear_row[r] and v != 0.0:
            rows.setdefault(int(r), {})[int(c)] = v
    rows = {r: row for r, row in rows.items() if any(candidate[c] for c in row)}
    if not rows:
        return equations, res_vec, [], [], []
    row_ids = sorted(rows)
    # the constant part of each such row: its residual with every unknown at zero
    base = ca.substitute(res_vec[row_ids], syms, ca.DM.zeros(n_cols))
    # each row's constant part as a combination of those (numbers only while eliminating;
    # the expressions are formed once at the end, by one sparse product)
    position = {r: k for k, r in enumerate(row_ids)}
    constant = {r: {position[r]: 1.0} for r in row_ids}
    where = {}  # column -> rows holding it
    for r, row in rows.items():
        for c in row:
            where.setdefault(c, set()).add(r)

    order = []  # (column, pivot row, pivot row's constant mix) in elimination order

    def eliminate(c, pivot):
        prow, pconst = rows.pop(pivot), constant.pop(pivot)
        for k in prow:
            where[k].discard(pivot)
        a = prow[c]
        for r in list(where[c]):
            row = rows[r]
            f = row[c] / a
            scale = max(abs(v) for v in row.values())
            for k, v in prow.items():
                new = row.get(k, 0.0) - f * v
                if k == c or abs(new) <= CANCELLATION * scale:
                    if k in row:
                        del row[k]
                        where[k].discard(r)
                else:
                    if k not in row:
                        where.setdefault(k, set()).add(r)
                    row[k] = new
            mix = constant[r]
            for k, v in pconst.items():
                mix[k] = mix.get(k, 0.0) - f * v
        order.append((c, prow, pconst))
        return prow

    # first along a breadth-first spanning tree of the potentials from the references:
    # each potential, deepest first, by the row joining it to its parent, so a row
    # that closes a cycle is carried to the two ends' common ancestor only, where the
    # ancestor cancels: a loop equation as short as the tree allows (a ladder's rung
    # loops have four drops). A greedy order built long loops (rows of 300 drops).
    for c, pivot in _tree_pivots(rows, candidate):
        if pivot in rows and c in rows[pivot] and where.get(c):
            row = rows[pivot]
            if abs(row[c]) >= PIVOT_THRESHOLD * max(abs(v) for v in row.values()):
                eliminate(c, pivot)
    # what the tree did not reach (rows joining three or more potentials): greedy
    heap = [(len(where[c]), c) for c in where if candidate[c] and where[c]]
    heapq.heapify(heap)
    while heap:
        count, c = heapq.heappop(heap)
        holders = where.get(c)
        if not holders:
            continue
        if count != len(holders):
            heapq.heappush(heap, (len(holders), c))
            continue
        pivot = _pivot_row(rows, holders, c)
        if pivot is None:
            continue  # no stable pivot for this column: it stays an unknown
        prow = eliminate(c, pivot)
        for k in prow:
            if k != c and candidate[k] and where.get(k):
                heapq.heappush(heap, (len(where[k]), k))
    if not order:
        return equations, res_vec, [], [], []

    sym_list = ca.vertsplit(syms)
    eliminated = [sym_list[c] for c, _, _ in order]
    # x_c = -(sum_k a_k x_k + b) / a_c over the other entries of its pivot row: one sparse
    # product for all of them. Each uses only columns eliminated after it (or none), so
    # back-substitution runs in reverse order.
    exprs = ca.vertsplit(-(_times(
        [{k: v / prow[c] for k, v in prow.items() if k != c} for c, prow, _ in order],
        syms, n_cols) + _times([{k: v / prow[c] for k, v in mix.items()}
                                for c, prow, mix in order], base, len(row_ids))))
    full, _ = ca.substitute_inplace(eliminated[::-1], exprs[::-1], [], False)
    full = full[::-1]

    pivots = {r for r in row_ids if r not in rows}
    combined = sorted(rows)
    combined_vec = _times([rows[r] for r in combined], syms, n_cols) \
        + _times([constant[r] for r in combined], base, len(row_ids)) if combined else None
    combined_res = dict(zip(combined, ca.vertsplit(combined_vec))) if combined else {}
    kept, wide, kept_rows = [], [], []
    for r, e in enumerate(equations):
        if r in pivots:
            continue
        if r in combined_res:
            # a loop equation (drops around a cycle) in place of one of its rows
            e = FlatEquation(combined_res[r], e.origin,
                             (e.label + ", " if e.label else "") + "combined", e.kind)
            if len(constant[r]) > WIDE_ROW:
                wide.append(len(kept))
        kept.append(e)
        kept_rows.append(r)
    # the residual vector from the given one, in C++: the combined rows written in, the
    # pivot rows left out (a vertcat of the kept residuals cost 1.3 us each)
    res_new = ca.SX(res_vec)
    if combined:
        res_new[combined] = combined_vec
    return kept, res_new[kept_rows] if kept_rows else column([]), eliminated, full, wide


def _times(row_dicts, syms, n_cols):
    """``A syms`` for the sparse rows ``row_dicts`` ({column: coefficient}), one product."""
    ri, ci, vi = [], [], []
    for i, row in enumerate(row_dicts):
        for k, v in row.items():
            ri.append(i)
            ci.append(k)
            vi.append(v)
    # DM.triplet places each value at its (row, column); DM(sparsity, values) would
    # take the values in column-major order instead
    a = ca.DM.triplet(ri, ci, ca.DM(vi), len(row_dicts), n_cols) if ri else \
        ca.DM(len(row_dicts), n_cols)
    return ca.mtimes(a, syms)


def _tree_pivots(rows, candidate):
    """``(column, row)`` pairs, deepest first, of a breadth-first spanning tree of the
    potentials: a row holding two candidate columns joins them, a row holding one joins
    it to the references (the root)."""
    ROOT = -1
    adjacency = {}
    for r, row in rows.items():
        cs = [c for c in row if candidate[c]]
        if len(cs) == 1:
            cs = [cs[0], ROOT]
        if len(cs) != 2:
            continue
        a, b = cs
        adjacency.setdefault(a, []).append((b, r))
        adjacency.setdefault(b, []).append((a, r))
    parent_row, order = {}, []
    frontier, seen = [ROOT], {ROOT}
    while frontier:
        nxt = []
        for v in frontier:
            for u, r in sorted(adjacency.get(v, ()), key=lambda ur: ur[1]):
                if u not in seen:
                    seen.add(u)
                    parent_row[u] = r
                    order.append(u)
                    nxt.append(u)
        frontier = nxt
    return [(c, parent_row[c]) for c in reversed(order)]


def _pivot_row(rows, holders, c):
    """The shortest row holding column ``c`` whose coefficient there is at least
    :data:`PIVOT_THRESHOLD` of its largest (Markowitz with threshold pivoting)."""
    best = None
    for r in holders:
        row = rows[r]
        a = abs(row[c])
        if a < PIVOT_THRESHOLD * max(abs(v) for v in row.values()):
            continue
        key = (len(row), r)
        if best is None or key < best[0]:
            best = (key, r)
    return None if best is None else best[1]
