"""State selection by dummy derivatives (Mattsson and Soederlind 1993).

After Pantelides' algorithm the system has one equation more for every
differentiation. For each of them one derivative becomes an algebraic
unknown, a *dummy derivative*, so that the system is square again and of
index 1. Level by level from the most differentiated equations down:

1. ``H_1``: the differentiated equations at their highest derivative;
   ``z_1``: the highest derivatives they use.
2. Choose ``len(H_j)`` columns of the Jacobian ``dH_j/dz_j`` forming a
   non-singular block: those derivatives are the dummies.
3. ``H_{j+1}``: the equations of ``H_j`` one derivative lower, where that
   is still a differentiated equation; ``z_{j+1}``: the chosen derivatives
   one order lower. Repeat until ``H`` is empty.

The Jacobians are evaluated at the start values, one connected block of
the differentiated equations at a time, so the dense work is limited to
the parts of the system that were differentiated. Among the candidates,
derivatives created by the differentiation are made dummies first (the
user's own variables stay states where the Jacobian allows), then those of
variables declared ``fixed=False``, then the rest; ``fixed=True`` asks to
keep a variable as a state.

The choice is static: it holds while the chosen block stays non-singular
along the solution. For a pendulum released at 30 degrees, ``y`` computed
from ``x`` is regular for the whole swing; released at 60 degrees the
pivots at the start pick ``x`` as the dummy, singular at the bottom, and
the integrator stops there (declare ``x`` and ``vx`` ``fixed=True`` to keep
them as states). Switching the selection during the run (dynamic
pivoting) is not done.

References
----------
Mattsson, S. E., Soederlind, G. (1993). Index reduction in
differential-algebraic equations using dummy derivatives. SIAM J. Sci.
Comput. 14(3), 677-692. https://doi.org/10.1137/0914043
"""

import casadi as ca
import networkx as nx
import numpy as np
import scipy.linalg
import scipy.sparse
import scipy.sparse.csgraph
import scipy.sparse.linalg

from ..components.variables import lookup
from ..errors import StructuralError

#: a column whose part independent of the chosen ones is below this
#: fraction of the largest column is treated as dependent
RANK_TOL = 1e-9
#: blocks with more equations than this are chosen by a sparse transversal
DENSE_MAX = 150


def select_columns(G, priority=None, tol=RANK_TOL):
    """Choose ``G.shape[0]`` columns of ``G`` forming a non-singular block.

    Greedy over a linear matroid: columns are taken in order of
    ``priority`` (lower first) and, within a priority, by the largest part
    orthogonal to the columns already taken (Gram-Schmidt with column
    pivoting). Any independent set extends to a basis, so the greedy
    choice completes whenever ``G`` has full row rank.

    Parameters
    ----------
    G : array (m, n), m <= n
    priority : sequence of int, length n, optional
    tol : float
        Relative rank tolerance.

    Returns
    -------
    list of int
        Column indices in the order chosen; fewer than ``m`` if ``G`` is
        rank deficient.

    Examples
    --------
    The pendulum's second-derivative block: rows ``d2/dt2 (x^2 + y^2)``,
    ``d/dt (der(x) = vx)``, ``d/dt (der(y) = vy)``; columns ``der2(x)``,
    ``der2(y)``, ``der(vx)``, ``der(vy)`` at ``x = 0.5, y = -0.866``.
    Preferring the second derivatives, ``der(vy)`` completes the block:

    >>> G = [[1.0, -1.732, 0, 0], [1, 0, -1, 0], [0, 1, 0, -1]]
    >>> select_columns(G, priority=[0, 0, 1, 1])
    [1, 0, 3]
    """
    G = np.array(G, dtype=float)
    m, n = G.shape
    priority = np.asarray(priority if priority is not None else [0] * n)
    floor = tol * (np.linalg.norm(G, axis=0).max() if n else 0.0)
    chosen = []
    Q = np.zeros((m, 0))  # orthonormal basis of the chosen columns
    for tier in np.unique(priority):
        if len(chosen) == m:
            break
        cols = np.flatnonzero(priority == tier)
        R = G[:, cols] - Q @ (Q.T @ G[:, cols])  # parts independent of the chosen columns
        # column-pivoted QR (LAPACK geqp3) takes the largest remaining part first
        _, r, piv = scipy.linalg.qr(R, mode="economic", pivoting=True)
        d = np.abs(np.diag(r))
        k = min(int(np.sum(d > floor)), m - len(chosen))
        chosen += [int(cols[p]) for p in piv[:k]]
        Q = np.linalg.qr(G[:, chosen])[0]
    return chosen


def select_columns_sparse(G, priority=None, tol=RANK_TOL):
    """Sparse variant of :func:`select_columns` for large blocks, or None.

    A minimum-weight full matching of rows to columns (LAPJVsp), weighted
    by priority first and by ``-log |G_ij|`` within a priority (a maximum
    product transversal, as static pivoting in sparse LU uses), chooses the
    columns; a sparse LU of the chosen square block confirms it is
    non-singular. Returns None if either step fails, so the caller can fall
    back to the dense choice.

    Examples
    --------
    >>> select_columns_sparse([[1.0, -3.0]])
    [1]
    >>> select_columns_sparse([[1.0, -3.0]], priority=[0, 1])
    [0]
    """
    G = scipy.sparse.coo_array(G)
    m, n = G.shape
    priority = np.asarray(priority if priority is not None else [0] * n, dtype=float)
    nz = G.data != 0
    rows, cols, a = G.row[nz], G.col[nz], np.abs(G.data[nz])
    if a.size == 0:
        return None
    spread = np.log(a.max() / a)
    big = m * (spread.max() + 1.0) + 1.0  # one priority step outweighs any pivot sizes
    W = scipy.sparse.csr_array((big * priority[cols] + spread + 1.0, (rows, cols)), shape=(m, n))
    try:
        r, c = scipy.sparse.csgraph.min_weight_full_bipartite_matching(W)
    except ValueError:  # no full matching: structurally singular
        return None
    chosen = [int(k) for k in c[np.argsort(r)]]
    try:
        lu = scipy.sparse.linalg.splu(G.tocsc()[:, chosen].tocsc())
    except RuntimeError:  # exactly singular
        return None
    d = np.abs(lu.U.diagonal())
    return chosen if d.min() > tol * d.max() else None


def select_dummies(pr, residuals, syms, tiers, point, name=str, eq_name=str):
    """Dummy derivatives of a system differentiated by Pantelides' algorithm.

    Parameters
    ----------
    pr : PantelidesResult
    residuals : list of SX
        Every equation, indexed as in ``pr.rows``.
    syms : list of SX
        Every variable and derivative, indexed as in ``pr.derivative``.
    tiers : dict {variable: int}
        Preference for making a variable a dummy (lower first).
    point : callable SX -> float
        Value of any symbol at the point where the choice is made.
    name, eq_name : callable
        Names of variables and equations for the report and errors.

    Returns
    -------
    dummies : list of int
        The variables (derivatives) demoted to algebraic unknowns.
    levels : list of dict
        Per level: the equations, the candidate derivatives, the dummies.

    Raises
    ------
    StructuralError
        If a block is singular at ``point`` for every choice.
    """
    lower = {d: j for j, d in enumerate(pr.derivative) if d is not None}
    H = [i for i in range(len(pr.rows))
         if pr.eq_parent[i] is not None and pr.eq_derivative[i] is None]
    z = sorted({j for i in H for j in pr.rows[i] if pr.derivative[j] is None and j in lower})
    dummies, levels = [], []
    while H:
        chosen = []
        for rows, cols in _blocks(H, z, pr.rows):
            chosen += _choose(rows, cols, residuals, syms, tiers, point, name, eq_name)
        levels.append({"equations": [eq_name(i) for i in H],
                       "candidates": [name(j) for j in z],
                       "dummies": [name(j) for j in chosen]})
        dummies += chosen
        H = [pr.eq_parent[i] for i in H if pr.eq_parent[pr.eq_parent[i]] is not None]
        z = sorted(lower[j] for j in chosen if lower[j] in lower)
    return dummies, levels


def _blocks(H, z, rows):
    """Connected parts of the (equations H) x (derivatives z) incidence."""
    zs = set(z)
    g = nx.Graph()
    g.add_nodes_from(("e", i) for i in H)
    g.add_edges_from((("e", i), ("v", j)) for i in H for j in rows[i] if j in zs)
    for comp in nx.connected_components(g):
        yield (sorted(k for t, k in comp if t == "e"), sorted(k for t, k in comp if t == "v"))


def _choose(rows, cols, residuals, syms, tiers, point, name, eq_name):
    if len(cols) < len(rows):
        raise StructuralError(
            "the differentiated equations " + "; ".join(eq_name(i) for i in rows)
            + f" use only {len(cols)} highest derivatives", hint="report this model; "
            "it is a benchtwin bug")
    J = ca.jacobian(ca.vertcat(*[residuals[i] for i in rows]), ca.vertcat(*[syms[j] for j in cols]))
    args = ca.symvar(J)
    f = ca.Function("dummy_block", [ca.vertcat(*args)] if args else [ca.SX(0, 1)], [J])
    D = f([point(s) for s in args])
    r, c = D.sparsity().get_triplet()
    G = scipy.sparse.coo_array((np.array(D.nonzeros(), dtype=float), (r, c)),
                               shape=(len(rows), len(cols))).tocsr()
    # scale: a column by its variable's nominal value, a row by its largest entry
    nominal = np.array([abs(getattr(lookup(syms[j]), "nominal", 1.0) or 1.0) for j in cols])
    G = G @ scipy.sparse.diags_array(nominal)
    rmax = np.asarray(abs(G).max(axis=1).todense()).ravel()
    G = scipy.sparse.diags_array(1.0 / np.where(rmax > 0, rmax, 1.0)) @ G
    prio = [tiers.get(j, 2) for j in cols]
    finite = np.all(np.isfinite(G.data))
    picked = select_columns_sparse(G, prio) if finite and len(rows) > DENSE_MAX else None
    if picked is None:
        picked = select_columns(G.toarray(), prio)
    if len(picked) < len(rows) or not finite:
        raise StructuralError(
            "no states can be chosen: at the start values the differentiated equations "
            + "; ".join(eq_name(i) for i in rows) + " are singular with respect to "
            + ", ".join(name(j) for j in cols),
            hint="give start values (start=...) that describe a regular configuration of "
                 "these components, not a singular one")
    return [cols[k] for k in picked]
