"""Dulmage-Mendelsohn partition: which equations and unknowns are to blame.

References
----------
Pothen, A., Fan, C.-J. (1990). Computing the block triangular form of a
sparse matrix. ACM Trans. Math. Softw. 16(4), 303-324.
https://doi.org/10.1145/98267.98287
"""

from collections import deque
from dataclasses import dataclass


@dataclass
class DMPartition:
    """Equation and unknown indices by part.

    ``over_equations``/``over_unknowns``: more equations than unknowns (the
    unmatched equations and all reachable from them by alternating paths).
    ``under_equations``/``under_unknowns``: more unknowns than equations.
    ``square_*``: the well-determined rest.
    """

    over_equations: list
    over_unknowns: list
    under_equations: list
    under_unknowns: list
    square_equations: list
    square_unknowns: list

    @property
    def is_square(self):
        return not (self.over_equations or self.under_unknowns)


def dulmage_mendelsohn(rows, n_unknowns, matching):
    """Partition a bipartite incidence given a maximum matching.

    Parameters
    ----------
    rows : list of list of int
        Unknowns used by each equation.
    n_unknowns : int
    matching : dict {equation: unknown}
        A maximum matching (from :func:`maximum_matching`).

    Examples
    --------
    Two equations in ``x`` alone, and ``y`` in none:

    >>> dm = dulmage_mendelsohn([[0], [0]], 2, {0: 0})
    >>> dm.over_equations, dm.under_unknowns
    ([0, 1], [1])
    """
    var_eq = {v: e for e, v in matching.items()}
    cols = [[] for _ in range(n_unknowns)]
    for i, row in enumerate(rows):
        for j in row:
            cols[j].append(i)
    # over-determined: from unmatched equations, eq -> any var -> its matched eq
    over_e, over_v = set(), set()
    queue = deque(i for i in range(len(rows)) if i not in matching)
    over_e.update(queue)
    while queue:
        i = queue.popleft()
        for j in rows[i]:
            if j not in over_v:
                over_v.add(j)
                k = var_eq.get(j)
                if k is not None and k not in over_e:
                    over_e.add(k)
                    queue.append(k)
    # under-determined: from unmatched unknowns, var -> any eq -> its matched var
    under_e, under_v = set(), set()
    queue = deque(j for j in range(n_unknowns) if j not in var_eq)
    under_v.update(queue)
    while queue:
        j = queue.popleft()
        for i in cols[j]:
            if i not in under_e:
                under_e.add(i)
                k = matching.get(i)
                if k is not None and k not in under_v:
                    under_v.add(k)
                    queue.append(k)
    sq_e = [i for i in range(len(rows)) if i not in over_e and i not in under_e]
    sq_v = [j for j in range(n_unknowns) if j not in over_v and j not in under_v]
    return DMPartition(sorted(over_e), sorted(over_v), sorted(under_e), sorted(under_v),
                       sq_e, sq_v)
