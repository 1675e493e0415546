"""Block lower triangular (BLT) ordering by strongly connected components.

With every equation matched to the unknown it computes, draw an edge from
the equation defining ``w`` to every other equation that uses ``w``. The
strongly connected components of that graph are the blocks (a scalar
assignment or an algebraic loop), and a topological order of the
condensation is an evaluation order: each block needs only unknowns that
blocks before it computed.

References
----------
Tarjan, R. (1972). Depth-first search and linear graph algorithms. SIAM J.
Comput. 1(2), 146-160. https://doi.org/10.1137/0201010

Kahn, A. B. (1962). Topological sorting of large networks. Commun. ACM
5(11), 558-562. https://doi.org/10.1145/368996.369025
"""

import heapq
from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components


@dataclass
class Block:
    """Equations and the unknowns they compute together (same length)."""

    equations: list
    unknowns: list

    @property
    def is_scalar(self):
        return len(self.equations) == 1


def blt(rows, matching):
    """Order a perfectly matched system into blocks.

    Parameters
    ----------
    rows : list of list of int
        Unknowns used by each equation.
    matching : dict {equation: unknown}, perfect.

    Returns
    -------
    list of Block
        In evaluation order; the equations of a block sorted.

    Notes
    -----
    The strongly connected components come from scipy's compiled Tarjan
    (``connected_components(connection='strong')``); the blocks are then put
    in topological order by Kahn's algorithm on the condensation, taking the
    ready block that holds the lowest equation first, so the order is
    deterministic. Both steps are linear in the number of incidences.

    Examples
    --------
    ``e0: x = 1``; ``e1, e2`` couple ``y`` and ``z`` and use ``x``:

    >>> [(b.equations, b.unknowns) for b in blt([[0], [0, 1, 2], [1, 2]], {0: 0, 1: 1, 2: 2})]
    [([0], [0]), ([1, 2], [1, 2])]
    """
    n = len(rows)
    if n == 0:
        return []
    var_eq = np.full(max((j for r in rows for j in r), default=-1) + 1, -1, dtype=np.int64)
    for e, v in matching.items():
        if v < len(var_eq):
            var_eq[v] = e
    lens = np.fromiter((len(r) for r in rows), dtype=np.int64, count=n)
    users = np.repeat(np.arange(n, dtype=np.int64), lens)  # equation using ...
    used = np.fromiter((j for r in rows for j in r), dtype=np.int64, count=int(lens.sum()))
    src = var_eq[used]                                     # ... the equation defining it
    keep = (src >= 0) & (src != users)
    src, dst = src[keep], users[keep]
    g = csr_matrix((np.ones(len(src), dtype=np.int8), (src, dst)), shape=(n, n))
    n_comp, label = connected_components(g, directed=True, connection="strong")
    # condensation edges and in-degrees
    cs, cd = label[src], label[dst]
    cross = cs != cd
    edges = np.unique(np.stack([cs[cross], cd[cross]]), axis=1) if cross.any() \
        else np.zeros((2, 0), dtype=np.int64)
    indeg = np.bincount(edges[1], minlength=n_comp)
    order = np.argsort(edges[0], kind="stable")
    succ_ptr = np.zeros(n_comp + 1, dtype=np.int64)
    succ_ptr[1:] = np.cumsum(np.bincount(edges[0], minlength=n_comp))
    succ = edges[1][order]
    members = [[] for _ in range(n_comp)]
    for e, c in enumerate(label.tolist()):
        members[c].append(e)
    # Kahn: ready components by their lowest equation
    ready = [(members[c][0], c) for c in range(n_comp) if indeg[c] == 0]
    heapq.heapify(ready)
    indeg = indeg.tolist()
    succ_ptr, succ = succ_ptr.tolist(), succ.tolist()
    blocks = []
    while ready:
        _, c = heapq.heappop(ready)
        eqs = members[c]
        blocks.append(Block(eqs, [matching[e] for e in eqs]))
        for k in range(succ_ptr[c], succ_ptr[c + 1]):
            d = succ[k]
            indeg[d] -= 1
            if indeg[d] == 0:
                heapq.heappush(ready, (members[d][0], d))
    return blocks
