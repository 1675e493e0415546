"""Small CasADi SX helpers the solver passes share."""

import casadi as ca
import numpy as np


def column(items):
    """One SX column of the scalars ``items`` (a 0 x 1 column for none)."""
    return ca.vertcat(*items) if len(items) else ca.SX(0, 1)


def constant_entries(matrix):
    """The structural nonzeros of the SX ``matrix``: ``(rows, columns, constant,
    values)``, numpy arrays in CasADi's (column-major) order; ``constant`` says which
    entry depends on no symbol, ``values`` holds those entries' values (others 0).
    Two CasADi calls for all entries, not one per entry."""
    rows, cols = (np.asarray(v, dtype=int) for v in matrix.sparsity().get_triplet())
    entries = matrix.nz[:]
    symbols = ca.symvar(entries)
    constant = np.ones(entries.numel(), dtype=bool)
    if symbols:
        varying = ca.vertcat(*symbols)
        constant[np.asarray(ca.jacobian_sparsity(entries, varying).get_triplet()[0],
                            dtype=int)] = False
        entries = ca.substitute(entries, varying, ca.DM.zeros(varying.shape))
    values = np.array(ca.evalf(entries)).ravel() if entries.numel() else np.zeros(0)
    values[~constant] = 0.0
    return rows, cols, constant, values
