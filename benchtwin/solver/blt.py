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
"""

from dataclasses import dataclass

import networkx as nx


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
        In evaluation order.

    Examples
    --------
    ``e0: x = 1``; ``e1, e2`` couple ``y`` and ``z`` and use ``x``:

    >>> [(b.equations, b.unknowns) for b in blt([[0], [0, 1, 2], [1, 2]], {0: 0, 1: 1, 2: 2})]
    [([0], [0]), ([1, 2], [1, 2])]
    """
    var_eq = {v: e for e, v in matching.items()}
    g = nx.DiGraph()
    g.add_nodes_from(range(len(rows)))
    for i, row in enumerate(rows):
        for j in row:
            k = var_eq[j]
            if k != i:
                g.add_edge(k, i)
    cond = nx.condensation(g)
    blocks = []
    for c in nx.topological_sort(cond):
        eqs = sorted(cond.nodes[c]["members"])
        blocks.append(Block(eqs, [matching[e] for e in eqs]))
    return blocks
