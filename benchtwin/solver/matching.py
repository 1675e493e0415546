"""Maximum bipartite matching of equations to unknowns (Hopcroft-Karp).

The equations are the rows (the ``top_nodes`` side) of the sparse
incidence matrix; scipy's compiled Hopcroft-Karp does the search, so a
chain of thousands of stages neither recurses in Python nor costs Python
time per edge.

References
----------
Hopcroft, J. E., Karp, R. M. (1973). An n^5/2 algorithm for maximum
matchings in bipartite graphs. SIAM J. Comput. 2(4), 225-231.
https://doi.org/10.1137/0202019
"""

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import maximum_bipartite_matching


def incidence_matrix(rows, n_unknowns):
    """``rows`` (unknowns used by each equation) as a sparse 0/1 CSR matrix."""
    indptr = np.zeros(len(rows) + 1, dtype=np.int64)
    indptr[1:] = np.cumsum([len(r) for r in rows])
    indices = np.fromiter((j for r in rows for j in r), dtype=np.int32, count=int(indptr[-1]))
    data = np.ones(len(indices), dtype=np.int8)
    return csr_matrix((data, indices, indptr), shape=(len(rows), n_unknowns))


def maximum_matching(rows, n_unknowns):
    """Match equations to unknowns.

    Parameters
    ----------
    rows : list of list of int
        ``rows[i]``: unknowns used by equation ``i``.
    n_unknowns : int

    Returns
    -------
    dict
        ``{equation index: unknown index}`` for every matched equation,
        sorted by equation.

    Examples
    --------
    >>> maximum_matching([[0, 1], [1]], 2)
    {0: 0, 1: 1}
    """
    if not rows or n_unknowns == 0:
        return {}
    a = incidence_matrix(rows, n_unknowns)
    match = maximum_bipartite_matching(a, perm_type="column")  # row i -> column or -1
    return {i: int(j) for i, j in enumerate(match) if j >= 0}
