"""Range checks shared by the tribology laws and the qualification workflow.

A value that is NaN or outside its physical range raises a benchtwin error that
names the quantity, its unit, the offending value and, for tables, the row (or
the file and line when the table was read from a file).
"""

from dataclasses import dataclass

import numpy as np

from ...errors import DataFileError, InputError


@dataclass(frozen=True)
class Where:
    """Where a column of values came from.

    ``labels[i]`` names element ``i``: a row label of an in-memory table, or the
    line number in ``path`` when the table was read from a file.
    """

    labels: tuple = ()
    path: str = None

    def describe(self, i):
        if self.path is not None:
            return f"line {self.labels[i]}"
        if self.labels:
            return f"row {self.labels[i]}"
        return f"element {i}"


def check(name, values, *, unit, lo=None, hi=None, lo_open=False, hi_open=False,
          where=None, hint=None):
    """Return ``values`` as a float array after checking they lie in range.

    Parameters
    ----------
    name : str
        Quantity named in the message (``"load_N"``, ``"ball diameter"``).
    values : float or array_like
    unit : str
        Unit printed in the message.
    lo, hi : float, optional
        Bounds; open (strict) when ``lo_open`` / ``hi_open``.
    where : Where, optional
        Row labels (and file) for messages about table columns.

    Raises
    ------
    InputError
        For arguments and in-memory tables (names the row).
    DataFileError
        For tables read from a file (names file and line).
    """
    arr = np.asarray(values, dtype=float)
    flat = np.atleast_1d(arr).ravel()
    bad = ~np.isfinite(flat)
    why = "is not a finite number"
    if lo is not None:
        low = flat <= lo if lo_open else flat < lo
        bad |= low
    if hi is not None:
        high = flat >= hi if hi_open else flat > hi
        bad |= high
    if not bad.any():
        return arr
    i = int(np.flatnonzero(bad)[0])
    v = flat[i]
    if np.isfinite(v):
        rel = [f"{'>' if lo_open else '>='} {lo:g}" if lo is not None else None,
               f"{'<' if hi_open else '<='} {hi:g}" if hi is not None else None]
        why = "must be " + " and ".join(r for r in rel if r)
    msg = f"{name} {why} {unit}, got {v:g} {unit}".replace("  ", " ")
    if not np.isfinite(v):
        msg = f"{name} {why} (got {float(v)!r})"
    n_bad = int(bad.sum())
    more = f" ({n_bad - 1} more bad value{'s' if n_bad > 2 else ''})" if n_bad > 1 else ""
    fail(msg + more, i, where=where, size=flat.size, quantity=name,
         hint=hint or f"correct {name}; it must be a finite value in {unit}")


def fail(message, index, *, where=None, size=1, quantity=None, hint=None):
    """Raise the error for element ``index``: names its row (or file line) if known.

    Raises
    ------
    InputError
        For arguments and in-memory tables.
    DataFileError
        For tables read from a file (``where.path`` set).
    """
    i = int(index)
    if where is None:
        prefix = f"element {i}: " if size > 1 else ""
        raise InputError(prefix + message, hint=hint, quantity=quantity, index=i)
    if where.path is not None:
        raise DataFileError(message, path=where.path, line=where.labels[i], hint=hint,
                            quantity=quantity)
    raise InputError(f"{where.describe(i)}: {message}", hint=hint, quantity=quantity,
                     row=where.labels[i] if where.labels else i)
