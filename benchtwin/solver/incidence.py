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
    rows = [[] for _ in residuals]
    if not residuals or not unknowns:
        return rows
    sp = ca.jacobian_sparsity(ca.vertcat(*residuals), ca.vertcat(*unknowns))
    r, c = sp.get_triplet()
    for i, j in zip(r, c):
        rows[i].append(j)
    for row in rows:
        row.sort()
    return rows
