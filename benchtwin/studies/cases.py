"""Case sets for a study: a grid, a Latin hypercube, seeded random draws, a table.

Each returns a pandas DataFrame, one row per case, one column per varied
parameter (flat path, e.g. ``radiator.UA``) or constant input; the index is
the case id.
"""

import itertools

import numpy as np
import pandas as pd

from ..errors import InputError


def grid(**axes):
    """Full factorial grid: ``grid(**{"wall.G": [1, 2], "mass.C": [5, 10]})`` gives 4 cases."""
    if not axes:
        raise InputError("grid() needs at least one axis, e.g. grid(**{'pipe.K': [1e4, 2e4]})")
    names = list(axes)
    rows = list(itertools.product(*[_numbers(n, np.atleast_1d(axes[n])) for n in names]))
    return _frame(rows, names)


def latin_hypercube(n, seed, **ranges):
    """``n`` cases stratified in each ``name=(low, high)`` range (uniform), seeded."""
    rng = np.random.default_rng(seed)
    names = list(ranges)
    cols = []
    for name in names:
        lo, hi = _range(name, ranges[name])
        strata = (rng.permutation(n) + rng.random(n)) / n
        cols.append(lo + strata * (hi - lo))
    return _frame(np.column_stack(cols) if cols else np.zeros((n, 0)), names)


def random_draws(n, seed, **distributions):
    """``n`` seeded draws; each value is ``("normal", mean, std)`` or ``("uniform", lo, hi)``.

    Tolerances are usually normal: ``random_draws(200, 1, **{"radiator.UA": ("normal", 1800, 90)})``.
    """
    rng = np.random.default_rng(seed)
    names = list(distributions)
    cols = []
    for name in names:
        spec = distributions[name]
        kind = spec[0] if isinstance(spec, tuple) else None
        if kind == "normal":
            mean, std = _numbers(name, spec[1:3])
            if not std >= 0:
                raise InputError(f"random_draws: the standard deviation of {name} cannot be "
                                 f"negative, got {std}")
            cols.append(rng.normal(mean, std, n))
        elif kind == "uniform":
            lo, hi = _range(name, spec[1:])
            cols.append(rng.uniform(lo, hi, n))
        else:
            raise InputError(f"random_draws: {name} must be ('normal', mean, std) or "
                             f"('uniform', low, high), got {spec!r}")
    return _frame(np.column_stack(cols) if cols else np.zeros((n, 0)), names)


def table(rows):
    """Explicit cases from a DataFrame or a list of dicts."""
    df = rows.copy() if isinstance(rows, pd.DataFrame) else pd.DataFrame(list(rows))
    df.index = pd.RangeIndex(len(df), name="case")
    return df


def _numbers(name, values):
    try:
        return [float(v) for v in values]
    except (TypeError, ValueError):
        raise InputError(f"the values of {name} must be numbers, got "
                         f"{', '.join(str(v) for v in values)}") from None


def _range(name, r):
    lo, hi = _numbers(name, r)
    if not hi > lo:
        raise InputError(f"range of {name} must have high > low, got ({lo}, {hi})")
    return lo, hi


def _frame(rows, names):
    df = pd.DataFrame(np.asarray(rows, dtype=float).reshape(-1, len(names)), columns=names)
    df.index = pd.RangeIndex(len(df), name="case")
    return df
