"""Incidence of equations on unknowns, from one CasADi sparsity call."""

import casadi as ca


def incidence(residuals, unknowns):
    """Return the (equation, unknown) pairs where an unknown occurs.

    Parameters
    ----------
    residuals : list of SX (scalar)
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
    if not residuals or not unknowns:
        return [[] for _ in residuals]
    sp = ca.jacobian_sparsity(ca.vertcat(*residuals), ca.vertcat(*unknowns))
    # the transpose's columns are the equations, each with its unknowns in ascending order
    spt = sp.T
    colind, row = spt.colind(), spt.row()
    return [row[colind[i]:colind[i + 1]] for i in range(len(residuals))]
