"""Alias elimination: equations ``a = b`` or ``a = -b`` removed by union-find.

Each alias set keeps one canonical member (a state if the set has one, else
the variable with the shortest path); every other member is recorded as
``member = sign * canonical`` so results still report it.
"""

from dataclasses import dataclass

import casadi as ca


@dataclass
class Alias:
    """``path = sign * canonical`` (``canonical`` a symbol kept in the system)."""

    decl: object
    canonical: ca.SX
    sign: float


def find_aliases(equations, unknown_hashes, state_hashes, decl_of, der_of):
    """Find alias equations among ``equations``.

    Parameters
    ----------
    equations : list of FlatEquation
    unknown_hashes : set of int
        Element hashes of the unknown variables (not parameters/inputs).
    state_hashes : set of int
        Unknowns whose derivative appears.
    decl_of : callable hash -> declaration
    der_of : dict hash -> derivative symbol

    Returns
    -------
    keep : list of FlatEquation
        The equations that are not aliases.
    aliases : dict hash -> (canonical symbol, sign)
        Every eliminated variable.
    """
    parent, sign = {}, {}  # non-roots only: h = sign[h] * parent[h]

    def find(h):
        """Root of h and the sign with h = sign * root (path-compressing)."""
        path = []
        while h in parent:
            path.append(h)
            h = parent[h]
        acc = 1.0
        for node in reversed(path):
            acc = sign[node] * acc
            parent[node], sign[node] = h, acc
        return h, (sign[path[0]] if path else 1.0)

    sym_of = {}
    keep = []
    for e in equations:
        hint = getattr(e, "alias", None)
        if hint is False:
            keep.append(e)
            continue
        pair = _alias_pair(e.residual, unknown_hashes) if hint is None \
            else _hinted_pair(hint, unknown_hashes)
        if pair is None:
            keep.append(e)
            continue
        (a, ha), (b, hb), rel = pair  # a = rel * b
        sym_of[ha], sym_of[hb] = a, b
        ra, sa = find(ha)
        rb, sb = find(hb)
        if ra == rb:
            keep.append(e)  # a loop of aliases: keep it, the structure check judges it
            continue
        # a = sa*ra, b = sb*rb, a = rel*b  => ra = (rel*sb/sa) rb
        s = rel * sb / sa
        # keep a state as root; else the shorter path
        if _rank(rb, state_hashes, decl_of) <= _rank(ra, state_hashes, decl_of):
            parent[ra], sign[ra] = rb, s
        else:
            parent[rb], sign[rb] = ra, 1.0 / s
    aliases = {}
    for h in list(parent):
        root, s = find(h)
        aliases[h] = (sym_of[root], s)
    return keep, aliases


def _rank(h, state_hashes, decl_of):
    d = decl_of(h)
    is_port_flow = getattr(d, "is_flow", False)
    return (0 if h in state_hashes else 1, 1 if is_port_flow else 0,
            (d.path or "").count("."), len(d.path or ""))


def _hinted_pair(hint, unknown_hashes):
    """The pair of a residual already known to read ``a = rel * b`` (from flatten)."""
    a, b, rel = hint
    ha, hb = a.element_hash(), b.element_hash()
    if ha == hb or ha not in unknown_hashes or hb not in unknown_hashes:
        return None
    return (a, ha), (b, hb), rel


def alias_form(res):
    """``(a, b, rel)`` if ``res`` reads ``a - b`` or ``a + b`` of two symbols, so that
    ``a = rel * b``; else None."""
    if res.is_op(ca.OP_SUB):
        rel = 1.0
    elif res.is_op(ca.OP_ADD):
        rel = -1.0
    else:
        return None
    a, b = res.dep(0), res.dep(1)
    if not (a.is_symbolic() and b.is_symbolic()):
        return None
    return a, b, rel


def _alias_pair(res, unknown_hashes):
    """The pair of ``res`` if it is an alias of two unknowns (see :func:`alias_form`)."""
    form = alias_form(res)
    return None if form is None else _hinted_pair(form, unknown_hashes)
