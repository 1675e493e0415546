"""Maximum bipartite matching of equations to unknowns (Hopcroft-Karp).

References
----------
Hopcroft, J. E., Karp, R. M. (1973). An n^5/2 algorithm for maximum
matchings in bipartite graphs. SIAM J. Comput. 2(4), 225-231.
https://doi.org/10.1137/0202019
"""

import networkx as nx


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
        ``{equation index: unknown index}`` for every matched equation.

    Examples
    --------
    >>> maximum_matching([[0, 1], [1]], 2)
    {0: 0, 1: 1}
    """
    g = nx.Graph()
    top = [("e", i) for i in range(len(rows))]
    g.add_nodes_from(top)
    g.add_nodes_from(("v", j) for j in range(n_unknowns))
    g.add_edges_from((("e", i), ("v", j)) for i, row in enumerate(rows) for j in row)
    m = nx.bipartite.hopcroft_karp_matching(g, top_nodes=top)
    return dict(sorted((i, m[("e", i)][1]) for _, i in top if ("e", i) in m))
