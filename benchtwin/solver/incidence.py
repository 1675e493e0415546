"""Incidence of equations on unknowns, from one CasADi sparsity call."""

import casadi as ca


def incidence(residuals, unknowns):
    """Return the (equation, unknown) pairs where an unknown occurs.

    Parameters
    ----------
    residuals : list of SX (scalar), or an SX column
    unknowns : list of SX (scalar symbols)

    Returns
    -------
    list of list of int
        ``rows[i]`` lists the indices of the unknowns equation ``i`` uses.

    Examples
    --------
    >>> import casadi as ca
    >>> x, y = ca.SX.sym("x"), ca.SX.sym("y")
    >>> incidence([x + y, y * y], [x, y])
    [[0, 1], [1]]
    """
    return incidences(residuals, unknowns)[0]


def incidences(residuals, *unknown_lists):
    """:func:`incidence` of the same residuals on several lists of unknowns at once.

    The residuals are gathered into one CasADi column and their sparsity taken
    once, on all the lists together (each gathering costs about a microsecond per
    residual through the bindings, a few milliseconds a pass on a 1,000-component
    system). ``residuals`` may already be an SX column.

    Examples
    --------
    >>> import casadi as ca
    >>> x, y, z = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("z")
    >>> incidences([x + y, y * z], [x, y], [z])
    [[[0, 1], [1]], [[], [0]]]
    """
    column = residuals if isinstance(residuals, ca.SX) else None
    n_rows = column.numel() if column is not None else len(residuals)
    if not n_rows or not any(unknown_lists):
        return [[[] for _ in range(n_rows)] for _ in unknown_lists]
    if column is None:
        column = ca.vertcat(*residuals)
    syms = [s for unknowns in unknown_lists for s in unknowns]
    # the transpose's columns are the equations, each with its unknowns in ascending order
    spt = ca.jacobian_sparsity(column, ca.vertcat(*syms)).T
    colind, row = spt.colind(), spt.row()
    rows = [row[colind[i]:colind[i + 1]] for i in range(n_rows)]
    if len(unknown_lists) == 1:
        return [rows]
    out, start = [], 0
    for unknowns in unknown_lists:
        stop = start + len(unknowns)
        out.append([[j - start for j in r if start <= j < stop] for r in rows])
        start = stop
    return out
